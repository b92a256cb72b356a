// A study's plots: from its trial table the catch (or course completion)
// rate per subject and system and, from the detections' outcome fields, the
// cumulative distribution of thesis Fig. 4.19; for a catching study, the
// intent analyses (GET /api/studies/{id}/analyses: Table 4.1, Tables
// 4.2–4.3, K, R and Fig. 4.20, Figs. 4.14–4.18), of all interfaces or of
// one when the protocol has several (the thesis's Table 4.1 (a) and (b)).
import { analysisFigures } from './analysis_plots.js';
import { clear, h } from './dom.js';
import { cumulativeAtLeast, outcomeValues, successRates } from './plot_data.js';
import { groupedBars, stepCurves } from './svg_plots.js';

function curves(bySystem, cumulative) {
  return Object.entries(bySystem).map(([key, values]) => ({ key, n: values.length, steps: cumulative(values), upTo: cumulative === cumulativeAtLeast }));
}

export class PlotsPanel {
  // api: the page's ApiClient (analyses are fetched with it); null draws the trial-table plots only.
  constructor(root, study, api = null) {
    this.root = root;
    this.study = study;
    this.api = api;
    this.recordedOnly = true;
    this.trials = [];
    this.analyses = null;
    this.analysesError = null;
    this.asked = 0;  // the newest analyses request: an older answer is dropped
    this.interface = '';  // the analyses of one interface only ('' for all), as the thesis's Table 4.1 (a) and (b)
  }

  // The protocol's interfaces, in order; a choice only when there are several (Experiment 2).
  interfaces() {
    return [...new Set((this.study.protocol.conditions ?? []).map((c) => c.interface ?? 'display'))];
  }

  analysesQuery() {
    return `recorded=${this.recordedOnly}${this.interface ? `&interface=${encodeURIComponent(this.interface)}` : ''}`;
  }

  show(trials) {
    this.trials = trials;
    this.render();
    this.loadAnalyses();
  }

  async loadAnalyses() {
    if (!this.api || this.study.protocol.task !== 'catching') return;
    const ask = ++this.asked;
    try {
      const analyses = await this.api.get(`/api/studies/${this.study.id}/analyses?${this.analysesQuery()}`);
      if (ask !== this.asked) return;
      this.analyses = analyses;
      this.analysesError = null;
    } catch (err) {
      if (ask !== this.asked) return;
      this.analyses = null;
      this.analysesError = err.message;
    }
    this.render();
  }

  analysisSection() {
    const interfaces = this.interfaces();
    const choice = interfaces.length < 2 ? null : h('label', { class: 'toggle' }, 'interface ',
      h('select', {
        id: 'analyses-interface',
        on: { change: (e) => { this.interface = e.target.value; this.analyses = null; this.render(); this.loadAnalyses(); } },
      }, [['', 'all'], ...interfaces.map((i) => [i, i])].map(([value, text]) => h('option', { value, selected: value === this.interface }, text))));
    if (this.analysesError) return h('div', {}, choice, h('p', { class: 'empty-plot muted', dataset: { plot: 'analyses' } }, `intent analyses unavailable: ${this.analysesError}`));
    if (!this.analyses) return h('div', {}, choice, h('p', { class: 'muted', dataset: { plot: 'analyses' } }, 'intent analyses: computing…'));
    return h('div', {}, choice, h('div', { id: 'analyses', dataset: { plot: 'analyses', analysed: String(this.analyses.counts.analysed), interface: this.interface } },
      analysisFigures(this.analyses)));
  }

  render() {
    const catching = this.study.protocol.task === 'catching';
    const what = catching ? 'catch rate' : 'course completion rate';
    const options = { recordedOnly: this.recordedOnly };
    const rates = successRates(this.trials, options);
    const toggle = h('label', { class: 'toggle' },
      h('input', { type: 'checkbox', checked: this.recordedOnly, on: { change: (e) => { this.recordedOnly = e.target.checked; this.analyses = null; this.render(); this.loadAnalyses(); } } }),
      ' recorded trials only');
    const rateFigure = rates.subjects.length === 0
      ? h('p', { class: 'empty-plot muted', dataset: { plot: 'rates' } },
        `no ${what} yet: no ${this.recordedOnly ? 'recorded ' : ''}trial has ${catching ? 'a throw outcome' : 'a course outcome'}`)
      : h('figure', { dataset: { plot: 'rates' } },
        groupedBars({
          title: `${what} per subject and system`,
          groups: [...rates.subjects.map((code) => ({ label: code, cells: rates.cells[code] })), { label: 'all', cells: rates.bySystem }],
          keys: rates.systems,
          yLabel: what,
        }),
        h('figcaption', {}, `${what}: ${rates.systems.map((s) => `${s} ${rates.bySystem[s].successes} of ${rates.bySystem[s].attempts} (${Math.round(100 * rates.bySystem[s].rate)}%)`).join(' · ')}`));
    const detection = outcomeValues(this.trials, 'detection_remaining_m', options);
    const cdf = (plot, bySystem, figure) => (Object.keys(bySystem).length === 0
      ? h('p', { class: 'empty-plot muted', dataset: { plot } }, `${figure.caption}: no intent-detection data yet`)
      : h('figure', { dataset: { plot } }, stepCurves({ title: figure.caption, series: curves(bySystem, figure.cumulative), xLabel: figure.x, yLabel: 'proportion' }),
        h('figcaption', {}, figure.caption)));
    clear(this.root, h('h2', {}, 'Plots'), toggle, rateFigure,
      catching ? cdf('detection', detection, {
        caption: 'Fig. 4.19: proportion of catch attempts detected with at least this ball distance remaining',
        x: 'remaining ball distance at detection [m]', cumulative: cumulativeAtLeast,
      }) : null,
      catching && this.api ? this.analysisSection() : null);
  }
}
