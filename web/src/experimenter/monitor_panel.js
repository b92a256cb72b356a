// The live monitor of a study session: its progress (n of N trials), the
// block and system now running, the trial's state as the runner shows it to
// the operator, who is connected (the study session's operator and the
// live session's consoles), the live session's τv beside the protocol's and
// whether its robot is simulated, the last outcomes, the subject's join
// link (to copy or re-issue), the session's watch link (to copy, renew or
// revoke), a button to end the live session, and the operator's view: the
// console embedded read-only with the watch link (?watch=…; docs/access.md).
// Each action's refusal is shown beside its button.
import { ActionErrors } from './action_error.js';
import { absoluteUrl, clear, copyButton, h, writeButton } from './dom.js';
import { live } from './session_actions.js';
import { trialText } from '../hud.js';
import { outcomeText } from './trial_text.js';
import { joinLink, joinLinkFrom } from './join_links.js';
import { databaseText, reasonText } from './status_text.js';
import { connectedText, robotText, tauText } from './live_text.js';

const POLL_MS = 1000;
const LAST_OUTCOMES = 5;

export class MonitorPanel {
  // app: {api, canWrite}; study; onProgress(): a trial ended or the session's state changed.
  constructor(root, app, study, onProgress) {
    this.root = root;
    this.app = app;
    this.study = study;
    this.onProgress = onProgress;
    this.id = null;
    this.timer = null;
    this.frameFor = null; // the teleoperation session the embedded console shows
    this.seen = null; // the state and completed count last reported
    this.watchLink = null; // {session_id, watch_token, watch_url} of the live session
    this.revokedFor = null; // the session whose link the experimenter revoked: none is made again
    this.confirmingEnd = null; // the live session whose end waits for a yes
    this.errors = new ActionErrors();
    this.last = null; // the last poll's {s, trials, session, health}
    this.polling = false;
    this.pollAgain = false;
  }

  watch(id) {
    this.stop();
    this.id = id;
    this.seen = null;
    this.frameFor = null;
    this.confirmingEnd = null;
    this.errors.clear();
    clear(this.root, h('h2', {}, `Monitor: study session ${id}`), h('p', { class: 'muted' }, 'loading…'));
    this.poll();
  }

  stop() {
    clearTimeout(this.timer);
    this.timer = null;
  }

  // One poll at a time: a poll asked for while one runs follows it.
  async poll() {
    if (this.polling) {
      this.pollAgain = true;
      return;
    }
    this.polling = true;
    try {
      await this.pollOnce();
    } finally {
      this.polling = false;
    }
    if (this.pollAgain) {
      this.pollAgain = false;
      await this.poll();
    }
  }

  async pollOnce() {
    const id = this.id;
    clearTimeout(this.timer);
    try {
      // Asked together: the embedded console's rendering can hold this page's turns to a few a second.
      const [s, table, health] = await Promise.all([
        this.app.api.get(`/api/study-sessions/${id}`),
        // Without the trial table (an older server) the progress still shows.
        this.app.api.get(`/api/studies/${this.study.id}/trials`).catch(() => ({ trials: [] })),
        this.app.api.get('/api/health').catch(() => null),
      ]);
      const trials = table.trials.filter((t) => t.study_session_id === id);
      const session = s.session_id ? await this.app.api.get(`/api/sessions/${s.session_id}`).catch(() => null) : null;
      if (s.session_id && live(s.state)) await this.ensureWatchLink(s.session_id).catch(() => {});
      if (session?.status === 'active') await this.ensureJoinLink(s.session_id).catch(() => {});
      if (id !== this.id) return; // another session is watched now
      this.last = { s, trials, session, health };
      this.render();
      const seen = `${s.state} ${s.progress.completed}`;
      if (seen !== this.seen) {
        if (this.seen !== null) this.onProgress();
        this.seen = seen;
      }
      // An ended study session whose live session is still active is watched on, so it can be ended here.
      if (live(s.state) || s.state === 'scheduled' || session?.status === 'active') this.timer = setTimeout(() => this.poll(), POLL_MS);
    } catch (err) {
      if (id !== this.id) return;
      this.errors.messages.set('poll', { text: `monitor: ${err.message}`, kind: 'error' });
      if (this.last) this.render();
      else clear(this.root, h('h2', {}, `Monitor: study session ${id}`), this.errors.element('poll'));
      this.timer = setTimeout(() => this.poll(), POLL_MS * 3);
    }
  }

  // An action of the monitor: its refusal beside its button (key), then the monitor again.
  async act(key, what, action) {
    await this.errors.run(key, what, action);
    this.render();
    await this.poll();
  }

  // The experimenter's link to watch the live session: the one it has, or a new one.
  async ensureWatchLink(sessionId) {
    if (!this.app.canWrite() || this.watchLink?.session_id === sessionId || this.revokedFor === sessionId) return;
    const path = `/api/sessions/${sessionId}/watch-link`;
    const current = await this.app.api.get(path);
    this.watchLink = current.watch_token ? current : await this.app.api.post(path, {});
  }

  renewWatchLink(sessionId) {
    return this.act('watch', 'watch link', async () => {
      this.watchLink = await this.app.api.post(`/api/sessions/${sessionId}/watch-link`, {});
      this.revokedFor = null;
      this.frameFor = null; // embedded again, with the new link
    });
  }

  revokeWatchLink(sessionId) {
    return this.act('watch', 'watch link', async () => {
      await this.app.api.delete(`/api/sessions/${sessionId}/watch-link`);
      this.watchLink = null;
      this.revokedFor = sessionId;
      this.frameFor = null; // the console goes
    });
  }

  // The subject's link in a tab that did not start the session: the server tells the experimenter again.
  async ensureJoinLink(sessionId) {
    if (!this.app.canWrite() || joinLink(sessionId)) return;
    joinLinkFrom(await this.app.api.get(`/api/sessions/${sessionId}/join-link`));
  }

  // A new join link for the subject, the old one revoked (its consoles closed).
  renewJoinLink(sessionId) {
    return this.act('join', 'join link', async () => {
      const made = await this.app.api.post(`/api/sessions/${sessionId}/join-link`, {});
      joinLinkFrom({ session_id: made.session_id ?? sessionId, join_url: made.join_url });
      this.errors.say('join', 'a new join link: the old one no longer admits');
    });
  }

  endSession(sessionId) {
    this.confirmingEnd = null;
    return this.act('end', `end session ${sessionId}`, async () => {
      await this.app.api.delete(`/api/sessions/${sessionId}`);
      this.errors.say('end', `session ${sessionId} ended: its agent is free for the next subject`);
    });
  }

  watchRow(s) {
    const link = this.watchLink?.session_id === s.session_id ? this.watchLink : null;
    if (!s.session_id || !live(s.state)) return '—';
    if (!this.app.canWrite()) return h('span', { class: 'muted' }, 'the experimenter gives watch links');
    const url = link ? absoluteUrl(link.watch_url) : null;
    return h('span', { class: 'link-row' },
      url ? [h('a', { href: url, target: '_blank', rel: 'noopener', id: 'monitor-watch-link', class: 'long-link' }, url), ' ',
        copyButton(url, 'copy', { id: 'copy-watch-link' }), ' '] : h('span', { class: 'muted' }, 'revoked '),
      writeButton(true, url ? 'new link' : 'make a link', () => this.renewWatchLink(s.session_id), { id: 'renew-watch-link' }), ' ',
      writeButton(Boolean(url), 'revoke', () => this.revokeWatchLink(s.session_id), { id: 'revoke-watch-link' }),
      this.errors.element('watch'));
  }

  // The subject's console link: readable, to copy, and re-issued from any tab.
  joinRow(s, session) {
    if (!s.session_id) return h('span', { class: 'muted' }, 'the link appears once the session starts');
    const active = session?.status === 'active';
    const path = joinLink(s.session_id);
    const url = path ? absoluteUrl(path) : null;
    return h('span', { class: 'link-row' },
      url ? [h('a', { href: path, target: '_blank', id: 'monitor-console-link', class: 'long-link' }, url), ' ',
        copyButton(url, 'copy', { id: 'copy-join-link' }), ' ']
        : h('span', { class: 'muted', id: 'monitor-console-none' }, active ? 'the join link could not be read: make a new one ' : 'none: the live session has ended '),
      active ? writeButton(this.app.canWrite(), 'new join link', () => this.renewJoinLink(s.session_id), { id: 'renew-join-link' }) : null,
      this.errors.element('join'));
  }

  // The live session: its state, and a button to end it (asked once more).
  liveRow(s, session) {
    if (!s.session_id) return 'not started';
    const status = session?.status ?? 'unknown';
    const active = status === 'active';
    const ask = this.confirmingEnd === s.session_id;
    return h('span', { class: 'link-row' },
      h('span', { id: 'monitor-live-status', dataset: { status } }, `session ${s.session_id} · ${status}`), ' ',
      active && !ask ? writeButton(this.app.canWrite(), 'end live session', () => { this.errors.clear(); this.confirmingEnd = s.session_id; this.render(); },
        { id: 'end-live-session', title: 'DELETE /api/sessions/N: the robot stops, the consoles close, the agent is free' }) : null,
      ask ? [h('span', {}, `End session ${s.session_id}? Its consoles close and a running trial is aborted. `),
        writeButton(true, 'end it', () => this.endSession(s.session_id), { id: 'confirm-end-session', class: 'danger' }), ' ',
        h('button', { type: 'button', id: 'keep-session', on: { click: () => { this.confirmingEnd = null; this.render(); } } }, 'keep it')] : null,
      this.errors.element('end'));
  }

  render() {
    if (!this.last) return;
    const { s, trials, session, health } = this.last;
    const liveTrial = live(s.state) ? session?.trial ?? null : null;
    const { trials: total, completed } = s.progress;
    const current = trials.find((t) => t.state === 'running') ?? trials.find((t) => t.state === 'pending') ?? null;
    const block = current ? s.blocks.find((b) => b.id === current.block_id) : null;
    const finished = trials.filter((t) => t.ended_at_ns !== null).sort((a, b) => a.ended_at_ns - b.ended_at_ns).slice(-LAST_OUTCOMES).reverse();
    const connected = connectedText(s.operator, session);
    const tau = tauText(session, this.study.protocol);
    const info = h('dl', { class: 'monitor-grid' },
      h('dt', {}, 'state'), h('dd', { id: 'monitor-state', dataset: { state: s.state } }, s.state, h('span', { class: 'muted state-reason' }, reasonText(s))),
      h('dt', {}, 'connected'), h('dd', { id: 'monitor-connected', dataset: connected.data }, connected.text),
      h('dt', {}, 'τv'), h('dd', { id: 'monitor-tau', dataset: tau.data }, tau.text),
      h('dt', {}, 'robot'), h('dd', { id: 'monitor-robot', dataset: { simulated: String(session?.simulated_robot ?? '') } }, robotText(session, this.study.protocol)),
      h('dt', {}, 'database'), h('dd', { id: 'monitor-database', dataset: { database: health?.database ?? '' } }, databaseText(health)),
      h('dt', {}, 'progress'), h('dd', { id: 'monitor-progress', dataset: { completed, trials: total } },
        h('progress', { max: total, value: completed }), ` ${completed} of ${total} trials (${total ? Math.round((100 * completed) / total) : 0}%)`),
      h('dt', {}, 'block'), h('dd', { id: 'monitor-block' }, block ? `${block.position + 1} of ${s.blocks.length} · ${block.kind === 'familiarisation' ? 'familiarisation' : block.condition} · system ${block.system} · ${block.interface}` : '—'),
      h('dt', {}, 'trial'), h('dd', { id: 'monitor-trial', dataset: { state: liveTrial?.state ?? current?.state ?? '' } },
        liveTrial ? trialText(liveTrial) : current ? `trial ${current.number} ${current.state}` : '—'),
      h('dt', {}, 'last outcomes'), h('dd', {}, h('ol', { id: 'monitor-outcomes' },
        finished.map((t) => h('li', { dataset: { trialId: t.id } }, `trial ${t.number} (${t.system}, ${t.set_number === 0 ? 'practice' : `set ${t.set_number}`}): ${outcomeText(t.outcome)}${t.state === 'redone' ? ' · redone' : ''}`)))),
      h('dt', {}, 'live session'), h('dd', { id: 'monitor-live' }, this.liveRow(s, session)),
      h('dt', {}, 'subject\'s console'), h('dd', { id: 'monitor-join' }, this.joinRow(s, session)),
      h('dt', {}, 'watch link'), h('dd', { id: 'monitor-watch' }, this.watchRow(s)));
    if (!this.root.querySelector('.monitor-info')) {
      clear(this.root, h('h2', {}, `Monitor: study session ${s.id}`), h('div', { class: 'monitor-info' }), h('div', { class: 'monitor-view' }));
    }
    clear(this.root.querySelector('.monitor-info'), info, this.errors.element('poll'));
    // The console is embedded once per teleoperation session (reloading it
    // every poll would drop its connection), and only while the study
    // session runs: a 3D view nobody needs costs the experimenter's machine.
    if (!live(s.state)) {
      if (this.frameFor !== 'ended') {
        this.frameFor = 'ended';
        clear(this.root.querySelector('.monitor-view'), h('p', { class: 'muted', id: 'monitor-view-note' },
          s.state === 'scheduled' ? 'the operator\'s view appears once the session starts' : `the study session is ${s.state}: no live view`));
      }
    } else if (s.session_id && s.session_id !== this.frameFor) {
      this.frameFor = s.session_id;
      const link = this.watchLink?.session_id === s.session_id ? this.watchLink : null;
      clear(this.root.querySelector('.monitor-view'), link ? h('iframe', {
        id: 'monitor-frame', src: link.watch_url, title: `operator console of session ${s.session_id}, observing`,
      }) : h('p', { class: 'muted', id: 'monitor-view-note' }, 'watching the session live needs its watch link from the experimenter'));
    }
  }
}
