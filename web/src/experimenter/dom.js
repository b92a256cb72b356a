// A few lines of DOM building for the experimenter pages: h('tag', {props}, …children).
// Props: `class`, `dataset` (object), `on` (event → handler), attributes
// (aria-*, for, …) and element properties (disabled, value, href, …).
export function h(tag, props = {}, ...children) {
  const el = document.createElement(tag);
  for (const [key, value] of Object.entries(props ?? {})) {
    if (value === undefined || value === null || value === false) continue;
    if (key === 'class') el.className = value;
    else if (key === 'dataset') Object.assign(el.dataset, value);
    else if (key === 'on') for (const [event, fn] of Object.entries(value)) el.addEventListener(event, fn);
    else if (key.includes('-') || key === 'for' || key === 'role' || key === 'scope') el.setAttribute(key, value === true ? '' : value);
    else el[key] = value;
  }
  for (const child of children.flat(Infinity)) {
    if (child === null || child === undefined || child === false) continue;
    el.append(child instanceof Node ? child : String(child));
  }
  return el;
}

export function clear(el, ...children) {
  el.replaceChildren(...children.flat(Infinity).filter((c) => c !== null && c !== undefined && c !== false));
  return el;
}

// A write control: disabled, saying why, for an observer (no token).
// onClick null: a form's submit button (props.type 'submit').
export function writeButton(canWrite, label, onClick, props = {}) {
  return h('button', {
    type: 'button',
    ...props,
    dataset: { write: '', ...(props.dataset ?? {}) },
    disabled: !canWrite || props.disabled,
    title: canWrite ? props.title : 'observer: read-only',
    on: onClick ? { click: onClick } : undefined,
  }, label);
}

// A button that copies `text` (a token, a link) to the clipboard, saying
// whether it could; data-copy holds the text.
export function copyButton(text, label, props = {}) {
  const button = h('button', { type: 'button', class: 'copy', ...props, dataset: { copy: text, ...(props.dataset ?? {}) } }, label);
  button.addEventListener('click', async () => {
    try {
      await navigator.clipboard.writeText(text);
      button.textContent = 'copied';
    } catch {
      button.textContent = 'copy refused: select the text';
    }
    setTimeout(() => { button.textContent = label; }, 2000);
  });
  return button;
}

// A page of this server, as a whole URL to hand on.
export function absoluteUrl(path) {
  return new URL(path, location.href).href;
}
