// A study's subjects: the table, the form that registers one (with the
// identity and consent its protocol requires unless it is anonymous) or edits
// its answers, stereo settings and identity (its history on request), the
// identity shown only when asked for, and archiving.
import { ActionErrors } from './action_error.js';
import { clear, h, writeButton } from './dom.js';
import { fieldRow, formBody, formError, numberInput, onSubmit, select } from './forms.js';
import { identityHistoryTable, localDate } from './identity_history.js';

const SEX = [['', '—'], ['female'], ['male'], ['other'], ['undisclosed']];
const HANDEDNESS = [['', '—'], ['right'], ['left'], ['ambidextrous']];
const STEREO_MODES = [['', '—'], ['mono'], ['anaglyph'], ['side-by-side'], ['cross-eyed'], ['top-bottom'], ['xr']];
const FAMILIARITY = [['ball_sports', 'ball sports'], ['video_games', 'video games'], ['rc_models', 'RC models']];

const dash = (v) => (v === null || v === undefined ? '—' : String(v));

function stereoText(st) {
  if (!st || st.eye_separation_mm === null) return st?.mode ?? '—';
  return `${st.mode ?? '—'} · ${st.eye_separation_mm} mm · ${dash(st.zero_parallax_m)} m · ${dash(st.screen_width_m)} m`;
}

export class SubjectsPanel {
  // app: {api, canWrite}; study: the study; onChange(): the subjects changed.
  constructor(root, app, study, onChange) {
    this.root = root;
    this.app = app;
    this.study = study;
    this.onChange = onChange;
    this.subjects = [];
    this.editing = null; // the subject being edited, or null: registering
    this.identities = new Map(); // subject id → identity, shown on request
    this.errors = new ActionErrors();
  }

  async load() {
    this.subjects = (await this.app.api.get(`/api/studies/${this.study.id}/subjects`)).subjects;
    this.render();
  }

  render() {
    const write = this.app.canWrite();
    const rows = this.subjects.map((s) => {
      const identity = this.identities.get(s.id);
      return [h('tr', { dataset: { subjectId: s.id, code: s.code, status: s.status } },
        h('td', {}, s.code, s.status === 'archived' ? h('span', { class: 'badge-archived' }, 'archived') : null),
        h('td', {}, dash(s.age)), h('td', {}, dash(s.sex)), h('td', {}, dash(s.handedness)),
        h('td', {}, FAMILIARITY.map(([k]) => dash(s.familiarity[k])).join(' / ')),
        h('td', {}, stereoText(s.stereo)),
        h('td', { class: 'actions' },
          writeButton(write, 'edit', () => this.edit(s)),
          // A subject's identity is the experimenter's alone, even to read.
          writeButton(write, identity ? 'hide identity' : 'identity', () => this.toggleIdentity(s)),
          writeButton(write && s.status === 'active', 'archive', () => this.archive(s)),
          this.errors.element(`subject ${s.id}`))),
      identity ? h('tr', { class: 'identity-row', dataset: { identityOf: s.id } }, h('td', { colSpan: 7 },
        `identity: ${dash(identity.full_name)} · ${dash(identity.contact)} · consent ${dash(identity.consent_given_at)} (${dash(identity.consent_document)})`)) : null];
    });
    const table = h('table', { class: 'data', id: 'subjects-table' },
      h('thead', {}, h('tr', {}, ['code', 'age', 'sex', 'handedness', 'familiarity (ball / games / RC, 0–4)', 'stereo', ''].map((t) => h('th', {}, t)))),
      h('tbody', {}, rows));
    clear(this.root, h('h2', {}, 'Subjects'), this.subjects.length ? table : h('p', { class: 'muted' }, 'no subjects yet'), this.form());
  }

  form() {
    const s = this.editing;
    const write = this.app.canWrite();
    const anonymous = this.study.protocol?.anonymous === true;
    // What registering in a study that is not anonymous must give (server/experiments/consent.hpp).
    const required = !s && !anonymous;
    const need = (label, control) => {
      if (!required) return [label, control];
      control.required = true;
      control.setAttribute('aria-required', 'true');
      return [`${label} (required)`, control];
    };
    const val = (v) => (v === null || v === undefined ? '' : String(v));
    // A new subject's code is required in any study; it never changes.
    const code = h('input', { type: 'text', value: s ? s.code : '', disabled: Boolean(s), maxLength: 32, required: !s, 'aria-required': s ? null : 'true' });
    // The edited subject's identity history, shown on request without redrawing what the form holds.
    const history = h('div', { class: 'identity-history', style: 'grid-column: 1 / -1', hidden: true });
    const form = h('form', { id: 'subject-form', class: 'grid-form', noValidate: true },
      h('h3', {}, s ? `Edit subject ${s.code}` : 'Register a subject'),
      required ? h('p', { class: 'hint', id: 'consent-rule', style: 'grid-column: 1 / -1' },
        "The study's protocol is not anonymous: registering needs who the subject is, the date they gave consent, their age and sex.") : null,
      fieldRow(s ? 'code' : 'code (required)', code, 'code'),
      fieldRow(...need('age', numberInput({ min: 5, max: 120, step: 1, value: val(s?.age) })), 'age'),
      fieldRow(...need('sex', select(SEX, s?.sex ?? '')), 'sex'),
      fieldRow('handedness', select(HANDEDNESS, s?.handedness ?? ''), 'handedness'),
      FAMILIARITY.map(([k, label]) => fieldRow(`familiarity: ${label}`, numberInput({ min: 0, max: 4, step: 1, value: val(s?.familiarity[k]) }), `familiarity.${k}`)),
      fieldRow('stereo mode', select(STEREO_MODES, s?.stereo.mode ?? ''), 'stereo.mode'),
      fieldRow('eye separation [mm]', numberInput({ step: 0.1, value: val(s?.stereo.eye_separation_mm) }), 'stereo.eye_separation_mm'),
      fieldRow('zero parallax [m]', numberInput({ step: 0.01, value: val(s?.stereo.zero_parallax_m) }), 'stereo.zero_parallax_m'),
      fieldRow('screen width [m]', numberInput({ step: 0.01, value: val(s?.stereo.screen_width_m) }), 'stereo.screen_width_m'),
      this.identityRows(s, anonymous, need),
      h('div', { class: 'form-buttons' },
        writeButton(write, s ? 'save' : 'register', null, { type: 'submit' }),
        s ? h('button', { type: 'button', on: { click: () => this.edit(null) } }, 'cancel') : null,
        s ? writeButton(write, 'identity history', (e) => this.toggleHistory(s, history, e.currentTarget), { id: 'identity-history-button' }) : null),
      formError(),
      history);
    return onSubmit(form, async () => {
      const body = formBody(form);
      if (s) await this.app.api.patch(`/api/subjects/${s.id}`, body);
      else await this.app.api.post(`/api/studies/${this.study.id}/subjects`, body);
      this.editing = null;
      // A changed identity shown on request is read again.
      if (s && this.identities.has(s.id)) this.identities.set(s.id, await this.app.api.get(`/api/subjects/${s.id}/identity`));
      await this.load();
      this.onChange();
    });
  }

  // Registering: the identity and consent the study asks for. Editing: a
  // field filled changes that field (the others stay), each change kept.
  identityRows(s, anonymous, need) {
    const unchanged = s ? { placeholder: 'unchanged' } : {};
    const text = () => h('input', { type: 'text', maxLength: 200, ...unchanged });
    // A date picker that offers no day after the experimenter's today.
    const consent = h('input', { type: 'date', min: '1900-01-01', max: localDate() });
    return [
      h('h3', {}, s ? 'Identity and consent: a field filled in changes it, every change is kept' : 'Identity and consent'),
      anonymous
        ? h('p', { class: 'hint', style: 'grid-column: 1 / -1' }, "The study's protocol is anonymous: no name or contact is kept.")
        : [fieldRow(...need('full name', text()), 'identity.full_name'), fieldRow('contact', text(), 'identity.contact')],
      fieldRow(...need('consent date', consent), 'identity.consent_given_at'),
      fieldRow('consent document', h('input', { type: 'text', maxLength: 200, placeholder: s ? 'unchanged' : 'e.g. form v2' }), 'identity.consent_document'),
    ];
  }

  edit(subject) {
    this.errors.clear();
    this.editing = subject;
    this.render();
  }

  async toggleHistory(s, box, button) {
    if (!box.hidden) {
      box.hidden = true;
      button.textContent = 'identity history';
      return;
    }
    try {
      const { changes } = await this.app.api.get(`/api/subjects/${s.id}/identity/history`);
      clear(box, identityHistoryTable(s.id, changes));
      box.hidden = false;
      button.textContent = 'hide identity history';
    } catch (err) {
      this.app.notice(err.message);
    }
  }

  async toggleIdentity(s) {
    this.errors.clear();
    if (this.identities.has(s.id)) this.identities.delete(s.id);
    else {
      await this.errors.run(`subject ${s.id}`, 'identity', async () => {
        this.identities.set(s.id, await this.app.api.get(`/api/subjects/${s.id}/identity`));
      });
    }
    this.render();
  }

  async archive(s) {
    const done = await this.errors.run(`subject ${s.id}`, `archive ${s.code}`, () => this.app.api.post(`/api/subjects/${s.id}/archive`));
    await this.load().catch(() => this.render());
    if (done) this.onChange();
  }
}
