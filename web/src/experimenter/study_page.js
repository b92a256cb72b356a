// One study: its protocol summary, archive and export, then its subjects,
// schedule, live monitor, trials and plots, each a panel of its own.
import { ActionErrors } from './action_error.js';
import { ExportControl } from './export_control.js';
import { clear, h, writeButton } from './dom.js';
import { siteRobotText } from './live_text.js';
import { MonitorPanel } from './monitor_panel.js';
import { PlotsPanel } from './plots_panel.js';
import { protocolSummary } from './protocol_summary.js';
import { SchedulePanel } from './schedule_panel.js';
import { SubjectsPanel } from './subjects_panel.js';
import { TrialsPanel } from './trials_panel.js';

export class StudyPage {
  // app: {api, canWrite, studiesChanged()}
  constructor(root, app) {
    this.root = root;
    this.app = app;
    this.study = null;
    this.monitor = null;
    this.errors = new ActionErrors();
  }

  async open(studyId, monitorId = null) {
    this.close();
    this.study = await this.app.api.get(`/api/studies/${studyId}`);
    const part = (id) => h('section', { id, class: 'card' });
    const sections = {
      protocol: part('protocol-section'), subjects: part('subjects-section'), schedule: part('schedule-section'),
      monitor: part('monitor-section'), trials: part('trials-section'), plots: part('plots-section'),
    };
    sections.monitor.hidden = true;
    clear(this.root, Object.values(sections));
    this.renderProtocol(sections.protocol);
    this.showSite();
    this.subjects = new SubjectsPanel(sections.subjects, this.app, this.study, () => this.changed());
    this.schedule = new SchedulePanel(sections.schedule, this.app, this.study, {
      subjects: () => this.subjects.subjects,
      onMonitor: (id) => this.watch(id),
      onChange: () => this.refreshTrials(),
    });
    this.monitor = new MonitorPanel(sections.monitor, this.app, this.study, () => this.progressed());
    this.monitorSection = sections.monitor;
    this.trials = new TrialsPanel(sections.trials, this.app, this.study, () => this.progressed());
    this.plots = new PlotsPanel(sections.plots, this.study, this.app.api);
    await this.subjects.load();
    await this.schedule.load();
    await this.refreshTrials();
    if (monitorId) this.watch(monitorId, false);
  }

  close() {
    this.monitor?.stop();
  }

  renderProtocol(root) {
    const s = this.study;
    const { rows, blocks } = protocolSummary(s.protocol);
    const write = this.app.canWrite();
    clear(root,
      h('header', { class: 'study-header' },
        h('h2', { id: 'study-name' }, s.name),
        h('span', { class: 'muted' }, ` study ${s.id} · seed ${s.seed} · ${s.status}`),
        s.status === 'archived' ? h('span', { class: 'badge-archived' }, 'archived') : null,
        h('span', { class: 'header-actions' },
          writeButton(write && s.status === 'active', 'archive study', () => this.archive(), { id: 'archive-study' }),
          this.errors.element('archive'),
          new ExportControl(this.app, { scope: 'study', id: s.id }).element)),
      h('dl', { class: 'summary', id: 'protocol-summary' }, rows.map((r) => [h('dt', {}, r.label), h('dd', { dataset: { row: r.label } }, r.value)]),
        h('dt', {}, 'this site'), h('dd', { dataset: { row: 'this site' }, id: 'site-robot' }, '…')),
      h('table', { class: 'data', id: 'blocks-table' },
        h('thead', {}, h('tr', {}, ['block', 'practice', 'recorded', 'sets', 'trials'].map((t) => h('th', {}, t)))),
        h('tbody', {}, blocks.map((b) => h('tr', { dataset: { block: b.name } },
          h('td', {}, b.name), h('td', {}, String(b.practice)), h('td', {}, String(b.recorded)),
          h('td', {}, b.sets ? `${b.sets} × ${b.perSet}` : '—'), h('td', {}, String(b.total)))))));
  }

  // What this site's agent runs, as its newest session that has heard from it says.
  async showSite() {
    const el = this.root.querySelector('#site-robot');
    const list = await this.app.api.get('/api/sessions').then((r) => r.sessions ?? [], () => []);
    const heard = list.filter((x) => typeof x.simulated_robot === 'boolean').sort((a, b) => b.id - a.id)[0];
    if (!el?.isConnected) return;
    el.dataset.simulated = String(heard?.simulated_robot ?? '');
    el.textContent = heard ? `${siteRobotText(heard.simulated_robot)}, session ${heard.id}` : 'not known until a session has run';
  }

  async archive() {
    const done = await this.errors.run('archive', 'archive', () => this.app.api.post(`/api/studies/${this.study.id}/archive`));
    if (!done) {
      this.renderProtocol(this.root.querySelector('#protocol-section'));
      this.showSite();
      return;
    }
    await this.app.studiesChanged();
    await this.open(this.study.id);
  }

  watch(id, scroll = true) {
    this.monitorSection.hidden = false;
    this.monitor.watch(id);
    const params = new URLSearchParams({ study: String(this.study.id), monitor: String(id) });
    history.replaceState(null, '', `#${params}`);
    if (scroll) this.monitorSection.scrollIntoView({ block: 'start' });
  }

  async changed() {
    await this.schedule.load();
    await this.app.studiesChanged();
  }

  // A trial ended or was redone: the schedule's progress, the table and the plots follow.
  async progressed() {
    await this.schedule.load();
    await this.refreshTrials();
  }

  async refreshTrials() {
    const trials = await this.trials.load();
    this.plots.show(trials);
  }
}
