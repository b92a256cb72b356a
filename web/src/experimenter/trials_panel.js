// A study's trials with their metrics, in the order run: subject, block,
// set, state (redone ones marked with what replaced them) and what it came
// to (a miss is a miss, not a success), outcome, times in the
// experimenter's time zone; per trial a redo where the server allows one
// (redo_allowed, with its refusal as the reason where not), the replay link
// and the exports.
import { ActionErrors } from './action_error.js';
import { ExportControl } from './export_control.js';
import { clear, h, writeButton } from './dom.js';
import { durationText, outcomeText, replacements, resultOf, succeeded } from './trial_text.js';
import { localClock } from './time_text.js';

// Whether the server would redo trial t, and why not: its own word
// (redo_allowed, redo_refusal) or, from a server without it, the trial's state alone.
export function redoRule(t, replaced) {
  if (typeof t.redo_allowed === 'boolean') return { allowed: t.redo_allowed, why: t.redo_refusal ?? null };
  const allowed = (t.state === 'completed' || t.state === 'aborted') && !replaced.has(t.id);
  return { allowed, why: allowed ? null : `trial ${t.id} is ${t.state}` };
}

export class TrialsPanel {
  // app: {api, canWrite}; study; onChange(): a redo changed the trials.
  constructor(root, app, study, onChange) {
    this.root = root;
    this.app = app;
    this.study = study;
    this.onChange = onChange;
    this.trials = [];
    this.onlyRun = true; // pending trials make a long table: hidden unless asked for
    this.errors = new ActionErrors();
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

  stateCell(t, replaced) {
    const result = t.state === 'completed' ? resultOf(t.outcome) : null;
    return h('td', { class: 'state', dataset: { state: t.state, result: result ?? '', success: result ? String(succeeded(result)) : '' } },
      result && result !== 'aborted' ? `${t.state} · ${result}` : t.state,
      replaced.has(t.id) ? h('span', { class: 'muted replaced-by' }, ` → trial ${replaced.get(t.id)}`) : null,
      t.redo_of ? h('span', { class: 'muted' }, ` (redo of ${t.redo_of})`) : null);
  }

  render() {
    const write = this.app.canWrite();
    const replaced = replacements(this.trials);
    const shown = this.onlyRun ? this.trials.filter((t) => t.state !== 'pending') : this.trials;
    const toggle = h('label', { class: 'toggle' },
      h('input', { type: 'checkbox', checked: !this.onlyRun, on: { change: (e) => { this.onlyRun = !e.target.checked; this.render(); } } }),
      ` show pending trials (${this.trials.filter((t) => t.state === 'pending').length})`);
    const rows = shown.map((t) => {
      const redo = redoRule(t, replaced);
      const key = `redo ${t.id}`;
      return h('tr', { dataset: { trialId: t.id, state: t.state, subject: t.subject_code } },
        h('td', {}, String(t.id)),
        h('td', {}, t.subject_code),
        h('td', {}, `${t.block_position + 1} · ${t.block_kind === 'familiarisation' ? 'familiarisation' : t.condition}`),
        h('td', {}, t.system), h('td', {}, t.interface),
        h('td', {}, String(t.number)),
        h('td', {}, t.set_number === 0 ? 'practice' : String(t.set_number)),
        h('td', {}, t.recorded ? 'yes' : 'no'),
        this.stateCell(t, replaced),
        h('td', { class: 'outcome' }, outcomeText(t.outcome)),
        h('td', { class: 'time' }, localClock(t.started_at_ns)),
        h('td', {}, durationText(t.started_at_ns, t.ended_at_ns)),
        h('td', { class: 'actions' },
          redo.allowed || !write
            ? writeButton(write, 'redo', () => this.redo(t), { dataset: { action: 'redo' } })
            : h('button', { type: 'button', disabled: true, title: redo.why ?? '', dataset: { action: 'redo', write: '' } }, 'redo'),
          // rel=opener: the replay's tab starts with this tab's token (sessionStorage is copied to it).
          h('a', { href: `/?replay=${t.id}`, target: '_blank', rel: 'opener', class: 'replay-link' }, 'replay'),
          t.state === 'pending' ? null : new ExportControl(this.app, { scope: 'trial', id: t.id, compact: true }).element,
          this.errors.element(key)));
    });
    const table = h('table', { class: 'data', id: 'trials-table' },
      h('thead', {}, h('tr', {}, ['trial', 'subject', 'block', 'system', 'interface', 'no.', 'set', 'rec.', 'state', 'outcome', 'started', 'duration', ''].map((x) => h('th', {}, x)))),
      h('tbody', {}, rows));
    clear(this.root, h('h2', {}, 'Trials'), toggle,
      shown.length ? table : h('p', { class: 'muted' }, this.trials.length ? 'no trial has run yet' : 'no trials: schedule a session'));
  }

  async redo(t) {
    const key = `redo ${t.id}`;
    let again = null;
    const done = await this.errors.run(key, `redo trial ${t.id}`, async () => {
      again = await this.app.api.post(`/api/trials/${t.id}/redo`);
    });
    // The answer is {trial: the new one, redone: the old one}.
    if (done) this.errors.say(key, `trial ${t.id} will be run again as trial ${again.trial?.id ?? again.id}`);
    await this.load();
    if (done) this.onChange();
  }
}
