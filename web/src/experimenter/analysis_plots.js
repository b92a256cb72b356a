// The intent-analysis figures of a catching study's plots section, from GET
// /api/studies/{id}/analyses: Table 4.1, the catch-rate tables (4.2–4.3), the
// distributions of K (eq. 4.4) and R (eq. 4.5, Fig. 4.20), Figs. 4.14,
// 4.15, 4.16, 4.17 and 4.18. Each says what data it lacks when it has none.
import { h } from './dom.js';
import {
  alphaByModel, alphaBySubject, bestThreshold, classificationSeries, kOf, medianDeviationSeries, outsideSeries, rOf, skippedReasons,
  trialValuesBySystem,
} from './analysis_data.js';
import { cumulativeBelow } from './plot_data.js';
import { lineCurves, stepCurves } from './svg_plots.js';

const fixed = (v, digits) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(digits) : '—');
const percent = (v) => (typeof v === 'number' && Number.isFinite(v) ? `${Math.round(v * 100)}%` : '—');
const meanSd = (s, digits, scale = 1) => (s.n > 0 ? `${fixed(s.mean * scale, digits)} ± ${s.n > 1 ? fixed(s.sd * scale, digits) : '—'}` : '—');

function empty(plot, text) {
  return h('p', { class: 'empty-plot muted', dataset: { plot } }, text);
}

function figure(plot, svg, caption) {
  return h('figure', { dataset: { plot } }, svg, h('figcaption', {}, caption));
}

function table41(a) {
  const rows = a.table_4_1.filter((r) => r.first_mj_duration_s.n > 0);
  if (rows.length === 0) return empty('table-4-1', 'Table 4.1: no first MJ yet: no analysed trial has a reach to fit (it needs operator targets during the throw)');
  return h('figure', { dataset: { plot: 'table-4-1' } },
    h('table', { class: 'data' },
      h('thead', {}, h('tr', {}, ['subject', 'n', 'first MJ duration [s] mean ± sd', 'extent [m] mean ± sd', 'caught'].map((t) => h('th', {}, t)))),
      h('tbody', {}, a.table_4_1.map((r) => h('tr', { dataset: { subject: r.total ? 'all' : r.subject_code, n: String(r.first_mj_duration_s.n) } },
        h('td', {}, r.total ? 'all' : r.subject_code), h('td', {}, String(r.first_mj_duration_s.n)),
        h('td', {}, meanSd(r.first_mj_duration_s, 3)), h('td', {}, meanSd(r.first_mj_extent_m, 3)),
        h('td', {}, `${r.catches.caught}/${r.catches.throws} (${percent(r.catches.rate)})`))))),
    h('figcaption', {}, 'Table 4.1: duration and extent of the first MJ component of each analysed trial, per subject'));
}

function catchTables(a) {
  const bySystem = a.catch_rates.by_system;
  if (bySystem.length === 0) return empty('catch-table', 'Tables 4.2–4.3: no throw with an outcome yet');
  const systems = bySystem.map((r) => r.system);
  const subjects = [...new Set(a.catch_rates.by_subject_system.map((r) => r.subject_code))];
  const cell = (code, system) => a.catch_rates.by_subject_system.find((r) => r.subject_code === code && r.system === system);
  const text = (r) => (r ? `${r.caught}/${r.throws} (${percent(r.rate)})` : '—');
  return h('figure', { dataset: { plot: 'catch-table' } },
    h('table', { class: 'data' },
      h('thead', {}, h('tr', {}, h('th', {}, 'subject'), systems.map((s) => h('th', {}, `system ${s}`)))),
      h('tbody', {},
        subjects.map((code) => h('tr', { dataset: { subject: code } }, h('td', {}, code),
          systems.map((s) => h('td', { dataset: { system: s, caught: String(cell(code, s)?.caught ?? ''), throws: String(cell(code, s)?.throws ?? '') } }, text(cell(code, s)))))),
        h('tr', { dataset: { subject: 'all' } }, h('td', {}, 'all'),
          bySystem.map((r) => h('td', { dataset: { system: r.system, caught: String(r.caught), throws: String(r.throws) } }, text(r)))))),
    h('figcaption', {}, 'Tables 4.2–4.3: balls caught per system, per subject and over all'));
}

function cdf(plot, bySystem, caption, xLabel, missing) {
  const series = Object.entries(bySystem).map(([key, values]) => ({ key, n: values.length, steps: cumulativeBelow(values) }));
  if (series.length === 0) return empty(plot, `${caption}: ${missing}`);
  return figure(plot, stepCurves({ title: caption, series, xLabel, yLabel: 'proportion' }), caption);
}

function fig414(a) {
  const series = outsideSeries(a);
  const caption = `Fig. 4.14: share of predictions farther than ${Math.round(a.fig_4_14.radius_m * 100)} cm from the catch position`;
  if (series.length === 0) return empty('fig-4-14', `${caption}: no analysed trial in which the hand left that radius`);
  const g = a.fig_4_14.time_gain;
  const gain = g.n > 0
    ? `prediction time gain over ${g.n} trials: median ${Math.round(g.median_s * 1000)} ms (15 %: ${Math.round(g.p15_s * 1000)} ms, 85 %: ${Math.round(g.p85_s * 1000)} ms)`
    : 'no prediction time gain: no trial came within the radius for good';
  return h('figure', { dataset: { plot: 'fig-4-14', gainN: String(g.n), gainMedianS: String(g.median_s ?? '') } },
    lineCurves({ title: caption, series, xLabel: 'time before impact [s]', yLabel: 'proportion outside', proportion: true, xReversed: true }),
    h('figcaption', {}, `${caption}; ${gain}; ${a.fig_4_14.excluded_within_radius} trials never left it and are left out`));
}

function fig415(a) {
  const series = medianDeviationSeries(a);
  const caption = 'Fig. 4.15: median distance of the prediction from the catch position [m]';
  if (series.length === 0) return empty('fig-4-15', `${caption}: no analysed trial in which the hand left ${Math.round(a.fig_4_14.radius_m * 100)} cm of it`);
  const point200 = a.fig_4_15.points.find((p) => p.trials > 0 && Math.abs(p.before_impact_s - 0.2) < 1e-9);
  const at200 = point200
    ? `; 200 ms before impact: prediction ${Math.round(point200.median_predicted_m * 100)} cm, hand ${Math.round(point200.median_hand_m * 100)} cm`
    : '';
  return h('figure', { dataset: { plot: 'fig-4-15', n: String(series[0].n) } },
    lineCurves({ title: caption, series, xLabel: 'time before impact [s]', yLabel: 'median distance [m]', xReversed: true }),
    h('figcaption', {}, `${caption}, over the trials of Fig. 4.14${at200}`));
}

function fig416(a) {
  const series = classificationSeries(a);
  const caption = 'Fig. 4.16: catch-attempt classification, false negatives against false positives per threshold';
  if (series.length === 0) return empty('fig-4-16', `${caption}: it needs at least two analysed trials`);
  const best = bestThreshold(a, 0.2);
  const at200 = best
    ? `; at 200 ms the best threshold is ${Math.round(best.threshold_m * 100)} cm: ${percent(best.false_positive_rate)} false positives, ${percent(best.false_negative_rate)} false negatives`
    : '';
  return figure('fig-4-16', lineCurves({ title: caption, series, xLabel: 'false positives (of other trials\' paths)', yLabel: 'false negatives', proportion: true, xMax: 1 }),
    `${caption} (1–${Math.round(series[0].thresholds.at(-1) * 100)} cm)${at200}`);
}

function alphaFigure(plot, series, caption, missing) {
  if (series.length === 0) return empty(plot, `${caption}: ${missing}`);
  return figure(plot, lineCurves({ title: caption, series, xLabel: 'fraction α of the first MJ', yLabel: 'mean error', xMax: 1 }), caption);
}

export function analysisFigures(a) {
  const skipped = skippedReasons(a);
  const counts = h('p', { class: 'muted', dataset: { plot: 'analysis-counts', analysed: String(a.counts.analysed), skipped: String(a.counts.skipped) } },
    `intent analyses: ${a.counts.analysed} of ${a.counts.trials} trials analysed`,
    skipped.length ? `; skipped: ${skipped.map((s) => `${s.n} × ${s.reason}`).join('; ')}` : '',
    ` (computed in ${Math.round(a.computed_in_ms)} ms)`);
  return [
    counts,
    table41(a),
    catchTables(a),
    cdf('k', trialValuesBySystem(a, kOf), 'Improvement factor K (eq. 4.4) at the peak prediction: proportion below x', 'K',
      'no analysed trial has a prediction at a speed peak'),
    cdf('inaccuracy', trialValuesBySystem(a, rOf), 'Fig. 4.20: proportion of catch attempts with relative inaccuracy below x',
      'relative inaccuracy R (eq. 4.5)', 'no analysed trial has a relative inaccuracy (it needs operator targets and the ball\'s path)'),
    fig414(a),
    fig415(a),
    fig416(a),
    alphaFigure('fig-4-17', alphaBySubject(a), 'Fig. 4.17: MJ prediction error after fraction α of the first MJ, to its end, per subject [m]',
      'no analysed trial has an MJ prediction within its first MJ'),
    alphaFigure('fig-4-18', alphaByModel(a), 'Fig. 4.18: prediction error after fraction α, to the catch position: MJ against zeroth, first and second order [m]',
      'no analysed trial has a first MJ inside its samples'),
  ];
}
