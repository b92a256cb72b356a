// An on/off option of the console with a keyboard shortcut and a control on
// the page: a checkbox (checked = on) or a button (aria-pressed = on). The
// owner keeps the state; this widget shows it and reports the operator's
// changes through onToggle(on).

function isTextEntry(target) {
  if (!target || !target.tagName) return false;
  const tag = target.tagName.toLowerCase();
  if (tag === 'textarea' || tag === 'select' || target.isContentEditable) return true;
  return tag === 'input' && !['checkbox', 'radio', 'button', 'range'].includes(target.type);
}

export class ToggleControl {
  // code: KeyboardEvent.code of the shortcut (e.g. 'KeyG').
  constructor({ element, code, initial = false, onToggle, keyTarget = window }) {
    this.element = element;
    this.code = code;
    this.onToggle = onToggle;
    this.isCheckbox = element.tagName.toLowerCase() === 'input';
    this.show(initial);
    if (this.isCheckbox) element.addEventListener('change', () => this.onToggle(element.checked));
    else element.addEventListener('click', () => this.onToggle(!this.on));
    keyTarget.addEventListener('keydown', (event) => {
      if (event.code !== this.code || event.repeat || event.ctrlKey || event.metaKey || event.altKey) return;
      if (isTextEntry(event.target)) return;
      event.preventDefault();
      this.onToggle(!this.on);
    });
  }

  get on() {
    return this.isCheckbox ? this.element.checked : this.element.getAttribute('aria-pressed') === 'true';
  }

  show(on) {
    if (this.isCheckbox) this.element.checked = on;
    else this.element.setAttribute('aria-pressed', String(on));
  }
}
