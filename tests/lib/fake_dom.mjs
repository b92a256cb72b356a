// Just enough of the DOM for the HUD in node: elements found by id
// (`#id`), each with textContent, hidden and dataset, made on first use.
// `hidden` lists the ids that start hidden, as in web/index.html.
export function fakeRoot({ hidden = [] } = {}) {
  const elements = new Map();
  return {
    elements,
    dataset: {},
    querySelector(selector) {
      const id = selector.slice(1);
      if (!elements.has(id)) elements.set(id, { textContent: '', hidden: hidden.includes(id), dataset: {} });
      return elements.get(id);
    },
  };
}
