// The token the pages read and write with: the experimenter's, or an
// observer token the experimenter made (docs/access.md). Asked for in a
// small form (and asked of the server before it is taken), or taken from
// the page's link (?token=, then removed from the address), and kept in
// sessionStorage by the ApiClient. The server says
// whose it is (GET /api/access): the experimenter's pages write, an
// observer's only read, and without a token nothing of the study data
// shows. A refused token (401, 403) brings the form back with the server's
// message.

export const Roles = Object.freeze({ none: 'none', experimenter: 'experimenter', observer: 'observer' });

// The token in a page link (/experimenter.html?token=…), or null; `strip`
// takes it out of the address bar so it is not bookmarked or shared by accident.
export function tokenFromLink(location, history) {
  const params = new URLSearchParams(location.search);
  const token = params.get('token');
  if (token === null) return null;
  params.delete('token');
  const search = params.toString();
  history.replaceState(null, '', `${location.pathname}${search ? `?${search}` : ''}${location.hash}`);
  return token;
}

export class TokenPanel {
  // elements: {form, input, error, role, button}; onChange(): the role changed.
  constructor(elements, api, onChange) {
    this.el = elements;
    this.api = api;
    this.onChange = onChange;
    this.role = Roles.none;
    this.label = null;
    elements.form.addEventListener('submit', (e) => {
      e.preventDefault();
      this.enter(elements.input.value);
    });
    elements.button.addEventListener('click', () => (this.api.token ? this.forget() : this.ask()));
    this.showRole();
  }

  get canWrite() {
    return this.role === Roles.experimenter;
  }

  get canRead() {
    return this.role !== Roles.none;
  }

  // Asks the server whose the token is; without one, asks for one.
  async check() {
    this.role = Roles.none;
    this.label = null;
    if (!this.api.token) {
      this.showRole();
      this.ask();
      return;
    }
    try {
      this.take(await this.api.get('/api/access'));
      this.close();
    } catch (err) {
      // A refusal has come through refused(); anything else is said on the form.
      if (this.api.token) this.ask(err.message);
    }
    this.showRole();
  }

  // A token typed in: asked of the server first (GET /api/access with it);
  // refused, it is not taken (the tab keeps what it had) and the form says
  // the server's word; taken, the pages follow its role.
  async enter(value) {
    const submit = this.el.form.querySelector('button[type=submit]');
    submit.disabled = true;
    this.el.error.hidden = true;
    try {
      const me = await this.api.probe(value);
      this.api.setToken(value);
      this.el.input.value = '';
      this.take(me);
      this.close();
      this.showRole();
      this.onChange();
    } catch (err) {
      this.ask(`token refused: ${err.message}`);
    } finally {
      submit.disabled = false;
    }
  }

  take(me) {
    this.role = me.role === Roles.experimenter ? Roles.experimenter : Roles.observer;
    this.label = me.label ?? null;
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
    // An observer refused a write or the experimenter's own reads keeps reading.
    if (status === 403 && this.role === Roles.observer) return;
    const had = this.role;
    this.api.setToken(null);
    this.role = Roles.none;
    this.label = null;
    this.showRole();
    this.ask(`${status === 401 ? 'token needed' : 'token refused'}: ${message}`);
    if (had !== Roles.none) this.onChange();
  }

  forget() {
    this.api.setToken(null);
    this.role = Roles.none;
    this.label = null;
    this.showRole();
    this.onChange();
    this.ask();
  }

  close() {
    this.el.form.hidden = true;
  }

  showRole() {
    const text = { experimenter: 'experimenter', observer: 'observer: read-only', none: 'no token' }[this.role];
    this.el.role.textContent = text;
    this.el.role.title = this.label ? `observer token "${this.label}"` : '';
    this.el.role.dataset.role = this.role;
    this.el.button.textContent = this.api.token ? 'forget token' : 'enter token';
  }
}
