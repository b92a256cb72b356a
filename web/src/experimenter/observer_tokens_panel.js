// The experimenter's observer tokens (docs/access.md#observer-tokens): make
// one for a colleague with a label and an expiry, see its token and link
// this once (with copy buttons), list them with their state, revoke one.
// An observer token reads the study data and never writes.
import { ActionErrors } from './action_error.js';
import { absoluteUrl, clear, copyButton, h, writeButton } from './dom.js';
import { localDateTime } from './time_text.js';
import { fieldRow, formError, onSubmit, select } from './forms.js';

const DAY_S = 24 * 3600;
const EXPIRIES = [['', 'until revoked'], [String(DAY_S), '1 day'], [String(7 * DAY_S), '7 days'], [String(30 * DAY_S), '30 days']];

export class ObserverTokensPanel {
  // app: {api}
  constructor(root, app) {
    this.root = root;
    this.app = app;
    this.tokens = [];
    this.refusals = null;
    this.made = null; // the token just made, shown this once
    this.errors = new ActionErrors();
  }

  // Only the experimenter sees (and has) the panel.
  async show(experimenter) {
    this.root.hidden = !experimenter;
    if (!experimenter) {
      this.made = null;
      clear(this.root);
      return;
    }
    await this.load();
  }

  async load() {
    const answer = await this.app.api.get('/api/observer-tokens');
    this.tokens = answer.observer_tokens;
    this.refusals = answer.refusals;
    this.render();
  }

  render() {
    clear(this.root, h('h2', {}, 'Observer tokens'),
      h('p', { class: 'hint' }, 'A read-only token for a colleague: it reads the study data, never writes, and stops when revoked or expired.'),
      this.form(), this.madeBox(), this.list(), this.refusalLine());
  }

  form() {
    const form = h('form', { id: 'observer-token-form', class: 'stack', noValidate: true },
      fieldRow('label', h('input', { type: 'text', required: true, maxLength: 100, placeholder: 'whom it is for' }), 'label'),
      fieldRow('expires', select(EXPIRIES), 'expires_in_s'),
      writeButton(true, 'make observer token', null, { type: 'submit' }),
      formError());
    return onSubmit(form, async () => {
      const label = form.querySelector('[data-field=label]').value;
      const expires = form.querySelector('[data-field=expires_in_s]').value;
      this.made = await this.app.api.post('/api/observer-tokens', { label, ...(expires ? { expires_in_s: Number(expires) } : {}) });
      await this.load();
    });
  }

  madeBox() {
    const t = this.made;
    if (!t) return null;
    const link = absoluteUrl(t.url);
    return h('div', { id: 'observer-token-made', class: 'result token-made', dataset: { tokenId: t.id } },
      h('p', {}, `Token for "${t.label}", shown this once:`),
      h('code', { class: 'secret', id: 'observer-token-value' }, t.token), ' ', copyButton(t.token, 'copy token', { id: 'copy-observer-token' }),
      h('p', {}, 'or the link that opens these pages with it:'),
      h('a', { href: link, id: 'observer-token-link', class: 'secret', target: '_blank', rel: 'noopener' }, link), ' ',
      copyButton(link, 'copy link', { id: 'copy-observer-link' }));
  }

  list() {
    if (!this.tokens.length) return h('p', { class: 'muted' }, 'no observer tokens yet');
    return h('table', { class: 'data', id: 'observer-tokens-table' },
      h('thead', {}, h('tr', {}, ['label', 'state', 'expires', ''].map((x) => h('th', {}, x)))),
      h('tbody', {}, this.tokens.map((t) => h('tr', { dataset: { tokenId: t.id, state: t.state } },
        h('td', { title: `made ${localDateTime(t.created_at)}` }, t.label),
        h('td', { class: 'state', dataset: { state: t.state } }, t.state),
        h('td', {}, t.expires_at ? localDateTime(t.expires_at) : '—'),
        h('td', {}, writeButton(true, 'revoke', () => this.revoke(t), { disabled: t.state !== 'active', dataset: { action: 'revoke' } }),
          this.errors.element(`token ${t.id}`))))));
  }

  refusalLine() {
    const r = this.refusals;
    if (!r) return null;
    return h('p', { class: 'hint', id: 'access-refusals' },
      `refused so far: ${r.no_token} without a token, ${r.wrong_token} wrong, ${r.revoked} revoked, ${r.expired} expired, ${r.read_only} observer writes`);
  }

  async revoke(t) {
    const done = await this.errors.run(`token ${t.id}`, `revoke "${t.label}"`, () => this.app.api.delete(`/api/observer-tokens/${t.id}`));
    if (done && this.made?.id === t.id) this.made = null;
    await this.load().catch(() => this.render());
  }
}
