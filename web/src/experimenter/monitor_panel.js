// The live monitor of a study session: its progress (n of N trials), the
// block and system now running, the trial's state as the runner shows it to
// the operator, the last outcomes, the session's watch link (to copy, renew
// or revoke), and the operator's view: the console embedded read-only with
// that link (?watch=…; docs/access.md).
import { absoluteUrl, clear, copyButton, h, writeButton } from './dom.js';
import { live } from './session_actions.js';
import { trialText } from '../hud.js';
import { outcomeText } from './trial_text.js';
import { consoleLink } from './schedule_panel.js';
import { databaseText, reasonText } from './status_text.js';

const POLL_MS = 1000;
const LAST_OUTCOMES = 5;

export class MonitorPanel {
  // app: {api}; study; onProgress(): a trial ended or the session's state changed.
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
  }

  watch(id) {
    this.stop();
    this.id = id;
    this.seen = null;
    this.frameFor = null;
    clear(this.root, h('h2', {}, `Monitor: study session ${id}`), h('p', { class: 'muted' }, 'loading…'));
    this.poll();
  }

  stop() {
    clearTimeout(this.timer);
    this.timer = null;
  }

  async poll() {
    const id = this.id;
    try {
      const s = await this.app.api.get(`/api/study-sessions/${id}`);
      // Without the trial table (an older server) the progress still shows.
      const table = await this.app.api.get(`/api/studies/${this.study.id}/trials`).catch(() => ({ trials: [] }));
      const trials = table.trials.filter((t) => t.study_session_id === id);
      const health = await this.app.api.get('/api/health').catch(() => null);
      let liveTrial = null;
      if (s.session_id && live(s.state)) {
        liveTrial = await this.app.api.get(`/api/sessions/${s.session_id}`).then((x) => x.trial ?? null, () => null);
      }
      if (s.session_id && live(s.state)) await this.ensureWatchLink(s.session_id);
      if (id !== this.id) return; // another session is watched now
      this.render(s, trials, liveTrial, health);
      const seen = `${s.state} ${s.progress.completed}`;
      if (seen !== this.seen) {
        if (this.seen !== null) this.onProgress();
        this.seen = seen;
      }
      if (live(s.state) || s.state === 'scheduled') this.timer = setTimeout(() => this.poll(), POLL_MS);
    } catch (err) {
      if (id !== this.id) return;
      this.app.notice(`monitor: ${err.message}`);
      this.timer = setTimeout(() => this.poll(), POLL_MS * 3);
    }
  }

  // The experimenter's link to watch the live session: the one it has, or a new one.
  async ensureWatchLink(sessionId) {
    if (!this.app.canWrite() || this.watchLink?.session_id === sessionId || this.revokedFor === sessionId) return;
    const path = `/api/sessions/${sessionId}/watch-link`;
    const current = await this.app.api.get(path);
    this.watchLink = current.watch_token ? current : await this.app.api.post(path, {});
  }

  async renewWatchLink(sessionId) {
    try {
      this.watchLink = await this.app.api.post(`/api/sessions/${sessionId}/watch-link`, {});
      this.revokedFor = null;
      this.frameFor = null; // the next poll embeds the console again, with the new link
    } catch (err) {
      this.app.notice(`watch link: ${err.message}`);
    }
  }

  async revokeWatchLink(sessionId) {
    try {
      await this.app.api.delete(`/api/sessions/${sessionId}/watch-link`);
      this.watchLink = null;
      this.revokedFor = sessionId;
      this.frameFor = null; // the next poll takes the console away
    } catch (err) {
      this.app.notice(`watch link: ${err.message}`);
    }
  }

  watchRow(s) {
    const link = this.watchLink?.session_id === s.session_id ? this.watchLink : null;
    if (!s.session_id || !live(s.state)) return '—';
    if (!this.app.canWrite()) return h('span', { class: 'muted' }, 'the experimenter gives watch links');
    const url = link ? absoluteUrl(link.watch_url) : null;
    return h('span', { class: 'watch-link' },
      url ? [h('a', { href: url, target: '_blank', rel: 'noopener', id: 'monitor-watch-link' }, url), ' ',
        copyButton(url, 'copy', { id: 'copy-watch-link' }), ' '] : h('span', { class: 'muted' }, 'revoked '),
      writeButton(true, url ? 'new link' : 'make a link', () => this.renewWatchLink(s.session_id), { id: 'renew-watch-link' }), ' ',
      writeButton(Boolean(url), 'revoke', () => this.revokeWatchLink(s.session_id), { id: 'revoke-watch-link' }));
  }

  render(s, trials, liveTrial, health) {
    const { trials: total, completed } = s.progress;
    const current = trials.find((t) => t.state === 'running') ?? trials.find((t) => t.state === 'pending') ?? null;
    const block = current ? s.blocks.find((b) => b.id === current.block_id) : null;
    const finished = trials.filter((t) => t.ended_at_ns !== null).sort((a, b) => a.ended_at_ns - b.ended_at_ns).slice(-LAST_OUTCOMES).reverse();
    const info = h('dl', { class: 'monitor-grid' },
      h('dt', {}, 'state'), h('dd', { id: 'monitor-state', dataset: { state: s.state } }, s.state, h('span', { class: 'muted state-reason' }, reasonText(s))),
      h('dt', {}, 'database'), h('dd', { id: 'monitor-database', dataset: { database: health?.database ?? '' } }, databaseText(health)),
      h('dt', {}, 'progress'), h('dd', { id: 'monitor-progress', dataset: { completed, trials: total } },
        h('progress', { max: total, value: completed }), ` ${completed} of ${total} trials (${total ? Math.round((100 * completed) / total) : 0}%)`),
      h('dt', {}, 'block'), h('dd', { id: 'monitor-block' }, block ? `${block.position + 1} of ${s.blocks.length} · ${block.kind === 'familiarisation' ? 'familiarisation' : block.condition} · system ${block.system} · ${block.interface}` : '—'),
      h('dt', {}, 'trial'), h('dd', { id: 'monitor-trial', dataset: { state: liveTrial?.state ?? current?.state ?? '' } },
        liveTrial ? trialText(liveTrial) : current ? `trial ${current.number} ${current.state}` : '—'),
      h('dt', {}, 'last outcomes'), h('dd', {}, h('ol', { id: 'monitor-outcomes' },
        finished.map((t) => h('li', { dataset: { trialId: t.id } }, `trial ${t.number} (${t.system}, ${t.set_number === 0 ? 'practice' : `set ${t.set_number}`}): ${outcomeText(t.outcome)}${t.state === 'redone' ? ' · redone' : ''}`)))),
      h('dt', {}, 'operator console'), h('dd', {}, s.session_id ? h('a', { href: consoleLink(s.session_id), target: '_blank', id: 'monitor-console-link' }, consoleLink(s.session_id)) : 'not started'),
      h('dt', {}, 'watch link'), h('dd', { id: 'monitor-watch' }, this.watchRow(s)));
    if (!this.root.querySelector('.monitor-info')) {
      clear(this.root, h('h2', {}, `Monitor: study session ${s.id}`), h('div', { class: 'monitor-info' }), h('div', { class: 'monitor-view' }));
    }
    clear(this.root.querySelector('.monitor-info'), info);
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
