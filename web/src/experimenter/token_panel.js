// The experimenter token: asked for once in a small form and kept in
// sessionStorage by the ApiClient. Without one the pages are an observer's,
// read-only; a refused token (401/403) brings the form back with the
// server's message.

export class TokenPanel {
  // elements: {form, input, error, role, button, observe}; onChange(): the token changed.
  constructor(elements, api, onChange) {
    this.el = elements;
    this.api = api;
    this.onChange = onChange;
    elements.form.addEventListener('submit', (e) => {
      e.preventDefault();
      this.api.setToken(elements.input.value);
      elements.input.value = '';
      this.close();
      this.onChange();
    });
    elements.observe.addEventListener('click', () => {
      this.api.setToken(null);
      this.close();
      this.onChange();
    });
    elements.button.addEventListener('click', () => (this.api.token ? this.forget() : this.ask()));
    this.showRole();
    if (!this.api.token) this.ask();
  }

  get canWrite() {
    return Boolean(this.api.token);
  }

  // message: why it is asked again (the server's refusal), or none.
  ask(message = null) {
    this.el.form.hidden = false;
    this.el.error.hidden = !message;
    this.el.error.textContent = message ?? '';
    this.el.input.focus();
  }

  // The server refused the token: it goes, and the form says why.
  refused(message, status) {
    this.api.setToken(null);
    this.ask(`${status === 401 ? 'token needed' : 'token refused'}: ${message}`);
    this.onChange();
  }

  forget() {
    this.api.setToken(null);
    this.onChange();
    this.ask();
  }

  close() {
    this.el.form.hidden = true;
    this.showRole();
  }

  showRole() {
    const writes = this.canWrite;
    this.el.role.textContent = writes ? 'experimenter' : 'observer: read-only';
    this.el.role.dataset.role = writes ? 'experimenter' : 'observer';
    this.el.button.textContent = writes ? 'forget token' : 'enter token';
  }
}
