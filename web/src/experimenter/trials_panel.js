// A study's trials with their metrics, in the order run: subject, block,
// set, state (redone ones marked with what replaced them), outcome, times;
// per trial a redo, the replay link and the exports.
import { ExportControl } from './export_control.js';
import { clear, h, writeButton } from './dom.js';
import { durationText, outcomeText, replacements, timeText } from './trial_text.js';

export class TrialsPanel {
  // app: {api, canWrite, notice}; study; onChange(): a redo changed the trials.
  constructor(root, app, study, onChange) {
    this.root = root;
    this.app = app;
    this.study = study;
    this.onChange = onChange;
    this.trials = [];
    this.onlyRun = true; // pending trials make a long table: hidden unless asked for
  }

  // A table that cannot be read says why in its place; the rest of the page stands.
  async load() {
    try {
      this.trials = (await this.app.api.get(`/api/studies/${this.study.id}/trials`)).trials;
      this.render();
    } catch (err) {
      clear(this.root, h('h2', {}, 'Trials'), h('p', { class: 'error-text' }, `the trials cannot be read: ${err.message}`));
    }
    return this.trials;
  }

  render() {
    const write = this.app.canWrite();
    const replaced = replacements(this.trials);
    const shown = this.onlyRun ? this.trials.filter((t) => t.state !== 'pending') : this.trials;
    const toggle = h('label', { class: 'toggle' },
      h('input', { type: 'checkbox', checked: !this.onlyRun, on: { change: (e) => { this.onlyRun = !e.target.checked; this.render(); } } }),
      ` show pending trials (${this.trials.filter((t) => t.state === 'pending').length})`);
    const rows = shown.map((t) => h('tr', { dataset: { trialId: t.id, state: t.state, subject: t.subject_code } },
      h('td', {}, String(t.id)),
      h('td', {}, t.subject_code),
      h('td', {}, `${t.block_position + 1} · ${t.block_kind === 'familiarisation' ? 'familiarisation' : t.condition}`),
      h('td', {}, t.system), h('td', {}, t.interface),
      h('td', {}, String(t.number)),
      h('td', {}, t.set_number === 0 ? 'practice' : String(t.set_number)),
      h('td', {}, t.recorded ? 'yes' : 'no'),
      h('td', { class: 'state', dataset: { state: t.state } }, t.state,
        replaced.has(t.id) ? h('span', { class: 'muted replaced-by' }, ` → trial ${replaced.get(t.id)}`) : null,
        t.redo_of ? h('span', { class: 'muted' }, ` (redo of ${t.redo_of})`) : null),
      h('td', { class: 'outcome' }, outcomeText(t.outcome)),
      h('td', {}, timeText(t.started_at_ns)),
      h('td', {}, durationText(t.started_at_ns, t.ended_at_ns)),
      h('td', { class: 'actions' },
        writeButton(write && (t.state === 'completed' || t.state === 'aborted') && !replaced.has(t.id), 'redo', () => this.redo(t), { dataset: { action: 'redo' } }),
        // rel=opener: the replay's tab starts with this tab's token (sessionStorage is copied to it).
        h('a', { href: `/?replay=${t.id}`, target: '_blank', rel: 'opener', class: 'replay-link' }, 'replay'),
        t.state === 'pending' ? null : new ExportControl(this.app, { scope: 'trial', id: t.id }).element)));
    const table = h('table', { class: 'data', id: 'trials-table' },
      h('thead', {}, h('tr', {}, ['trial', 'subject', 'block', 'system', 'interface', 'no.', 'set', 'recorded', 'state', 'outcome', 'started (UTC)', 'duration', ''].map((x) => h('th', {}, x)))),
      h('tbody', {}, rows));
    clear(this.root, h('h2', {}, 'Trials'), toggle,
      shown.length ? table : h('p', { class: 'muted' }, this.trials.length ? 'no trial has run yet' : 'no trials: schedule a session'));
  }

  async redo(t) {
    try {
      const again = await this.app.api.post(`/api/trials/${t.id}/redo`);
      this.app.notice(`trial ${t.id} will be run again as trial ${again.id}`, 'info');
      await this.load();
      this.onChange();
    } catch (err) {
      this.app.notice(`redo trial ${t.id}: ${err.message}`);
    }
  }
}
