// A study's plots from its trial table: the catch (or course completion)
// rate per subject and system, and once intent detection writes its
// outcome fields, the cumulative distributions of thesis Figs. 4.19 and 4.20.
import { clear, h } from './dom.js';
import { cumulativeAtLeast, cumulativeBelow, outcomeValues, successRates } from './plot_data.js';
import { groupedBars, stepCurves } from './svg_plots.js';

function curves(bySystem, cumulative) {
  return Object.entries(bySystem).map(([key, values]) => ({ key, n: values.length, steps: cumulative(values), upTo: cumulative === cumulativeAtLeast }));
}

export class PlotsPanel {
  constructor(root, study) {
    this.root = root;
    this.study = study;
    this.recordedOnly = true;
    this.trials = [];
  }

  show(trials) {
    this.trials = trials;
    this.render();
  }

  render() {
    const catching = this.study.protocol.task === 'catching';
    const what = catching ? 'catch rate' : 'course completion rate';
    const options = { recordedOnly: this.recordedOnly };
    const rates = successRates(this.trials, options);
    const toggle = h('label', { class: 'toggle' },
      h('input', { type: 'checkbox', checked: this.recordedOnly, on: { change: (e) => { this.recordedOnly = e.target.checked; this.render(); } } }),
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
    const inaccuracy = outcomeValues(this.trials, 'relative_inaccuracy', options);
    const cdf = (plot, bySystem, figure) => (Object.keys(bySystem).length === 0
      ? h('p', { class: 'empty-plot muted', dataset: { plot } }, `${figure.caption}: no intent-detection data yet`)
      : h('figure', { dataset: { plot } }, stepCurves({ title: figure.caption, series: curves(bySystem, figure.cumulative), xLabel: figure.x, yLabel: 'proportion' }),
        h('figcaption', {}, figure.caption)));
    clear(this.root, h('h2', {}, 'Plots'), toggle, rateFigure,
      catching ? cdf('detection', detection, {
        caption: 'Fig. 4.19: proportion of catch attempts detected with at least this ball distance remaining',
        x: 'remaining ball distance at detection [m]', cumulative: cumulativeAtLeast,
      }) : null,
      catching ? cdf('inaccuracy', inaccuracy, {
        caption: 'Fig. 4.20: proportion of catch attempts with relative inaccuracy below x',
        x: 'relative inaccuracy R (eq. 4.5)', cumulative: cumulativeBelow,
      }) : null);
  }
}
