// A study's sessions: schedule one for a subject (the Latin-square order and
// seed the server chose are shown), the list with each session's state, the
// moves the server allows in that state (abort asks first, with a reason),
// the live session a started one runs in, and its notes. A refusal is shown
// in the row of the action that caused it.
import { ActionErrors } from './action_error.js';
import { ExportControl } from './export_control.js';
import { clear, h, writeButton } from './dom.js';
import { fieldRow, formError, onSubmit, select } from './forms.js';
import { ACTIONS, allowed } from './session_actions.js';
import { reasonText } from './status_text.js';
import { localDateTime } from './time_text.js';
import { joinLinkFrom, rememberJoinUrl } from './join_links.js';

// The server names the missing field when it cannot make the live session
// itself (an older one): the page makes it, as the server used to need.
function needsOwnSession(err) {
  return err.status === 400 && err.field === 'session_id';
}

export class SchedulePanel {
  // app: {api, canWrite}; study; subjects(): the study's subjects;
  // onMonitor(id): watch a session; onChange(): sessions changed.
  constructor(root, app, study, { subjects, onMonitor, onChange }) {
    this.root = root;
    this.app = app;
    this.study = study;
    this.subjects = subjects;
    this.onMonitor = onMonitor;
    this.onChange = onChange;
    this.sessions = [];
    this.lastScheduled = null;
    this.notesOpen = new Map(); // study session id → its notes, while shown
    this.confirmingAbort = null; // the study session whose abort waits for a yes
    this.errors = new ActionErrors();
  }

  async load() {
    this.sessions = (await this.app.api.get(`/api/studies/${this.study.id}/sessions`)).sessions;
    for (const id of this.notesOpen.keys()) this.notesOpen.set(id, (await this.app.api.get(`/api/study-sessions/${id}/notes`)).notes);
    this.render();
  }

  codeOf(subjectId) {
    return this.subjects().find((s) => s.id === subjectId)?.code ?? `#${subjectId}`;
  }

  render() {
    const rows = this.sessions.map((s) => [this.row(s),
      this.confirmingAbort === s.id ? this.abortRow(s) : null,
      this.notesOpen.has(s.id) ? this.notesRow(s) : null]);
    const table = h('table', { class: 'data', id: 'sessions-table' },
      h('thead', {}, h('tr', {}, ['session', 'subject', 'state', 'order', 'progress', 'live session', ''].map((t) => h('th', {}, t)))),
      h('tbody', {}, rows));
    clear(this.root, h('h2', {}, 'Schedule'), this.scheduleForm(),
      this.sessions.length ? table : h('p', { class: 'muted' }, 'no study sessions yet'));
  }

  scheduleForm() {
    const write = this.app.canWrite();
    const open = new Set(this.sessions.filter((s) => ['scheduled', 'running', 'paused'].includes(s.state)).map((s) => s.subject_id));
    const free = this.subjects().filter((s) => s.status === 'active' && !open.has(s.id));
    const form = h('form', { id: 'schedule-form', class: 'inline-form', noValidate: true },
      fieldRow('subject', select(free.map((s) => [String(s.id), s.code])), 'subject_id'),
      writeButton(write, 'schedule a session', null, { type: 'submit', disabled: free.length === 0 }),
      formError(),
      this.lastScheduled ? h('p', { id: 'schedule-result', class: 'result' },
        `study session ${this.lastScheduled.id} for ${this.codeOf(this.lastScheduled.subject_id)}: order ${this.lastScheduled.condition_order.join(' → ')} ` +
        `(Latin square row ${this.lastScheduled.square_row}), seed ${this.lastScheduled.seed}, ${this.lastScheduled.progress.trials} trials`) : null);
    return onSubmit(form, async () => {
      this.errors.clear();
      const subject = form.querySelector('[data-field="subject_id"]').value;
      this.lastScheduled = await this.app.api.post(`/api/studies/${this.study.id}/sessions`, { subject_id: Number(subject) });
      await this.load();
      this.onChange();
    });
  }

  row(s) {
    const write = this.app.canWrite();
    const p = s.progress;
    return h('tr', { dataset: { studySessionId: s.id, state: s.state } },
      h('td', {}, String(s.id)),
      h('td', {}, this.codeOf(s.subject_id)),
      h('td', { class: 'state', dataset: { state: s.state } }, s.state, h('span', { class: 'muted state-reason' }, reasonText(s))),
      h('td', {}, s.condition_order.join(' → ')),
      h('td', { class: 'progress-cell' }, `${p.completed} of ${p.trials}`),
      h('td', { class: 'live-cell' }, s.session_id ? `session ${s.session_id}` : '—'),
      h('td', { class: 'actions' },
        ACTIONS.map((a) => writeButton(write && allowed(a, s.state), a, () => (a === 'abort' ? this.askAbort(s) : this.act(s, a)), { dataset: { action: a } })),
        h('button', { type: 'button', dataset: { action: 'monitor' }, on: { click: () => this.onMonitor(s.id) } }, 'monitor'),
        h('button', { type: 'button', dataset: { action: 'notes' }, on: { click: () => this.toggleNotes(s.id) } }, this.notesOpen.has(s.id) ? 'hide notes' : 'notes'),
        new ExportControl(this.app, { scope: 'study_session', id: s.id, compact: true }).element,
        this.errors.element(`session ${s.id}`)));
  }

  // Abort ends the subject's run for good: asked once more, with a reason
  // kept as the session's note.
  abortRow(s) {
    const reason = h('input', { type: 'text', class: 'abort-reason', maxLength: 500, placeholder: 'why (kept as a note)' });
    return h('tr', { class: 'confirm-row', dataset: { abortOf: s.id } }, h('td', { colSpan: 7 },
      h('span', {}, `Abort study session ${s.id} of ${this.codeOf(s.subject_id)}? Its trials still to run are not run; this cannot be undone. `),
      reason, ' ',
      writeButton(true, `abort study session ${s.id}`, () => this.abort(s, reason.value), { class: 'danger', dataset: { action: 'confirm-abort' } }), ' ',
      h('button', { type: 'button', dataset: { action: 'keep' }, on: { click: () => { this.confirmingAbort = null; this.render(); } } }, 'keep it')));
  }

  askAbort(s) {
    this.errors.clear();
    this.confirmingAbort = s.id;
    this.render();
    this.root.querySelector(`tr[data-abort-of="${s.id}"] input`)?.focus();
  }

  async abort(s, reason) {
    this.confirmingAbort = null;
    const key = `session ${s.id}`;
    await this.errors.run(key, `abort study session ${s.id}`, async () => {
      await this.app.api.post(`/api/study-sessions/${s.id}/abort`);
      if (reason.trim()) await this.app.api.post(`/api/study-sessions/${s.id}/notes`, { text: `aborted: ${reason.trim()}` });
    });
    await this.load().catch(() => {});
    this.onChange();
  }

  notesRow(s) {
    const notes = this.notesOpen.get(s.id) ?? [];
    const write = this.app.canWrite();
    const text = h('textarea', { rows: 2, maxLength: 10000 });
    const form = h('form', { class: 'inline-form note-form', noValidate: true },
      fieldRow('note', text, 'text'),
      writeButton(write, 'add note', null, { type: 'submit' }),
      formError());
    onSubmit(form, async () => {
      this.errors.clear();
      await this.app.api.post(`/api/study-sessions/${s.id}/notes`, { text: text.value });
      await this.load();
    });
    return h('tr', { class: 'notes-row', dataset: { notesOf: s.id } }, h('td', { colSpan: 7 },
      h('ul', { class: 'notes' }, notes.map((n) => h('li', { dataset: { noteId: n.id } },
        h('time', { class: 'muted', dateTime: n.written_at }, localDateTime(n.written_at)),
        h('span', { class: 'muted' }, `${n.trial_id ? ` · trial ${n.trial_id}` : ''} `), n.text))),
      notes.length ? null : h('p', { class: 'muted' }, 'no notes'),
      form));
  }

  async toggleNotes(id) {
    this.errors.clear();
    if (this.notesOpen.has(id)) this.notesOpen.delete(id);
    else {
      const ok = await this.errors.run(`session ${id}`, 'notes', async () => {
        this.notesOpen.set(id, (await this.app.api.get(`/api/study-sessions/${id}/notes`)).notes);
      });
      if (!ok) this.notesOpen.delete(id);
    }
    this.render();
  }

  // Start: the server makes the live session with the protocol's τv and
  // tells this tab its join link. Resume goes on in the old live session, or
  // a new one when that has ended.
  async act(s, action) {
    this.confirmingAbort = null;
    const done = await this.errors.run(`session ${s.id}`, `${action} study session ${s.id}`, async () => {
      if (action === 'start') await this.start(s);
      else if (action === 'resume') await this.resume(s);
      else await this.app.api.post(`/api/study-sessions/${s.id}/${action}`);
    });
    await this.load().catch(() => {});
    if (done) {
      this.onChange();
      if (action === 'start') this.onMonitor(s.id);
    }
  }

  async start(s) {
    try {
      joinLinkFrom(await this.app.api.post(`/api/study-sessions/${s.id}/start`, {}));
    } catch (err) {
      if (!needsOwnSession(err)) throw err;
      const live = await this.newLiveSession(s);
      await this.app.api.post(`/api/study-sessions/${s.id}/start`, { session_id: live.id });
    }
  }

  async newLiveSession(s) {
    // The list of sessions is open to anyone: its name says nothing of the subject.
    const live = await this.app.api.post('/api/sessions', { name: `${this.study.name} · study session ${s.id}` });
    rememberJoinUrl(live);
    return live;
  }

  async resume(s) {
    try {
      joinLinkFrom(await this.app.api.post(`/api/study-sessions/${s.id}/resume`, {}));
    } catch (err) {
      if (err.status !== 409 || !/is not active/.test(err.message)) throw err;
      const live = await this.newLiveSession(s);
      await this.app.api.post(`/api/study-sessions/${s.id}/resume`, { session_id: live.id });
    }
  }
}
