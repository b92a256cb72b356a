// A study's sessions: schedule one for a subject (the Latin-square order and
// seed the server chose are shown), the list with each session's state, the
// moves the server allows in that state, the operator console link of a
// started one, and its notes.
import { ExportControl } from './export_control.js';
import { clear, h, writeButton } from './dom.js';
import { fieldRow, formError, onSubmit, select } from './forms.js';
import { ACTIONS, allowed } from './session_actions.js';
import { reasonText } from './status_text.js';

// The join links of the live sessions this tab made (POST /api/sessions tells
// its maker alone, docs/access.md), kept for the tab; a session made
// elsewhere gets its observer link.
const JOIN_KEY = 'leadtime.joinUrls';
function joinUrls() {
  try {
    return JSON.parse(sessionStorage.getItem(JOIN_KEY) ?? '{}');
  } catch {
    return {};
  }
}

export function rememberJoinUrl(session) {
  if (!session || !Number.isInteger(session.id) || typeof session.join_url !== 'string') return;
  try {
    sessionStorage.setItem(JOIN_KEY, JSON.stringify({ ...joinUrls(), [session.id]: session.join_url }));
  } catch {
    // storage refused: the link is shown as the observer's
  }
}

export function consoleLink(sessionId) {
  return joinUrls()[sessionId] ?? `/?session=${sessionId}`;
}

export class SchedulePanel {
  // app: {api, canWrite, notice}; study; subjects(): the study's subjects;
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
    const rows = this.sessions.map((s) => [this.row(s), this.notesOpen.has(s.id) ? this.notesRow(s) : null]);
    const table = h('table', { class: 'data', id: 'sessions-table' },
      h('thead', {}, h('tr', {}, ['session', 'subject', 'state', 'order', 'progress', 'operator console', ''].map((t) => h('th', {}, t)))),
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
      h('td', {}, s.session_id ? h('a', { href: consoleLink(s.session_id), target: '_blank', class: 'console-link' }, consoleLink(s.session_id)) : '—'),
      h('td', { class: 'actions' },
        ACTIONS.map((a) => writeButton(write && allowed(a, s.state), a, () => this.act(s, a), { dataset: { action: a } })),
        h('button', { type: 'button', dataset: { action: 'monitor' }, on: { click: () => this.onMonitor(s.id) } }, 'monitor'),
        h('button', { type: 'button', dataset: { action: 'notes' }, on: { click: () => this.toggleNotes(s.id) } }, this.notesOpen.has(s.id) ? 'hide notes' : 'notes'),
        new ExportControl(this.app, { scope: 'study_session', id: s.id }).element));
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
      await this.app.api.post(`/api/study-sessions/${s.id}/notes`, { text: text.value });
      await this.load();
    });
    return h('tr', { class: 'notes-row', dataset: { notesOf: s.id } }, h('td', { colSpan: 7 },
      h('ul', { class: 'notes' }, notes.map((n) => h('li', {}, h('span', { class: 'muted' }, `${n.written_at}${n.trial_id ? ` · trial ${n.trial_id}` : ''} `), n.text))),
      notes.length ? null : h('p', { class: 'muted' }, 'no notes'),
      form));
  }

  async toggleNotes(id) {
    if (this.notesOpen.has(id)) this.notesOpen.delete(id);
    else this.notesOpen.set(id, (await this.app.api.get(`/api/study-sessions/${id}/notes`)).notes);
    this.render();
  }

  // Start and resume need a live teleoperation session in the catching room:
  // start makes one; resume goes on in its old one, or a new one when that has ended.
  async act(s, action) {
    try {
      if (action === 'start') {
        const live = await this.newLiveSession(s);
        await this.app.api.post(`/api/study-sessions/${s.id}/start`, { session_id: live.id });
      } else if (action === 'resume') {
        await this.resume(s);
      } else {
        await this.app.api.post(`/api/study-sessions/${s.id}/${action}`);
      }
      await this.load();
      this.onChange();
      if (action === 'start') this.onMonitor(s.id);
    } catch (err) {
      this.app.notice(`${action} study session ${s.id}: ${err.message}`);
      await this.load().catch(() => {});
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
      await this.app.api.post(`/api/study-sessions/${s.id}/resume`, {});
    } catch (err) {
      if (err.status !== 409 || !/is not active/.test(err.message)) throw err;
      const live = await this.newLiveSession(s);
      await this.app.api.post(`/api/study-sessions/${s.id}/resume`, { session_id: live.id });
    }
  }
}
