// Form rows with a place for the server's word on each field: a refusal
// naming a field (ApiError.field) is shown next to it, any other under the form.
import { h } from './dom.js';

// field: the API's name for it ("age", "stereo.mode"); the control gets data-field.
export function fieldRow(label, control, field) {
  control.dataset.field = field;
  control.name = field;
  return h('label', { class: 'field' },
    h('span', { class: 'field-label' }, label),
    control,
    h('span', { class: 'field-error', role: 'alert', dataset: { errorFor: field }, hidden: true }));
}

export function clearErrors(form) {
  for (const el of form.querySelectorAll('.field-error, .form-error')) {
    el.hidden = true;
    el.textContent = '';
  }
  for (const el of form.querySelectorAll('[aria-invalid]')) el.removeAttribute('aria-invalid');
}

export function showError(form, err) {
  clearErrors(form);
  const at = err.field ? form.querySelector(`[data-error-for="${CSS.escape(err.field)}"]`) : null;
  const target = at ?? form.querySelector('.form-error');
  target.textContent = err.message;
  target.hidden = false;
  if (at) form.querySelector(`[data-field="${CSS.escape(err.field)}"]`)?.setAttribute('aria-invalid', 'true');
}

// action() runs on submit; a refusal it throws is shown at its field.
export function onSubmit(form, action) {
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    clearErrors(form);
    try {
      await action();
    } catch (err) {
      showError(form, err);
    }
  });
  return form;
}

export function formError() {
  return h('div', { class: 'form-error error', role: 'alert', hidden: true });
}

export function select(options, value = '') {
  return h('select', {}, options.map(([v, label]) => h('option', { value: v, selected: v === value }, label ?? v)));
}

export function numberInput(props = {}) {
  return h('input', { type: 'number', ...props });
}

// The form's controls as a body: empty ones left out, numbers as numbers,
// dotted names ("stereo.mode") as nested objects.
export function formBody(form) {
  const body = {};
  for (const el of form.querySelectorAll('[data-field]')) {
    if (el.disabled || el.value.trim() === '') continue;
    const value = el.type === 'number' ? Number(el.value) : el.value.trim();
    const path = el.dataset.field.split('.');
    let at = body;
    for (const key of path.slice(0, -1)) at = at[key] ??= {};
    at[path.at(-1)] = value;
  }
  return body;
}
