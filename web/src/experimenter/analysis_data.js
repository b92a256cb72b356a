// The series behind the intent-analysis plots, from GET
// /api/studies/{id}/analyses (docs/analyses.md). Pure functions: no DOM, so
// node tests them directly.

// {system: [value…]} of a per-trial number (null and skipped trials left out).
export function trialValuesBySystem(analyses, pick) {
  const bySystem = {};
  for (const t of analyses?.trials ?? []) {
    if (t.skipped) continue;
    const v = pick(t);
    if (typeof v !== 'number' || !Number.isFinite(v)) continue;
    (bySystem[t.system] ??= []).push(v);
  }
  return bySystem;
}

export const kOf = (t) => t.k_peak?.k;
export const rOf = (t) => t.relative_inaccuracy;

// Why trials were skipped: [{reason, n}], most frequent first.
export function skippedReasons(analyses) {
  const counts = new Map();
  for (const t of analyses?.trials ?? []) if (t.skipped) counts.set(t.skipped, (counts.get(t.skipped) ?? 0) + 1);
  return [...counts].map(([reason, n]) => ({ reason, n })).sort((a, b) => b.n - a.n);
}

// A prediction curve and a hand curve against time before impact, from two fields of a figure's points
// (the points without trials left out).
function predictionAndHand(points, predicted, hand) {
  const kept = (points ?? []).filter((p) => p.trials > 0);
  if (kept.length === 0) return [];
  const n = Math.max(...kept.map((p) => p.trials));
  return [
    { key: 'prediction', n, points: kept.map((p) => [p.before_impact_s, p[predicted]]) },
    { key: 'hand (no prediction)', n, points: kept.map((p) => [p.before_impact_s, p[hand]]) },
  ];
}

// Fig. 4.14: the share outside the radius against time before impact, with the prediction and with the hand.
export function outsideSeries(analyses) {
  return predictionAndHand(analyses?.fig_4_14?.points, 'proportion_predicted', 'proportion_hand');
}

// Fig. 4.15: the median distance from the catch position against time before impact, of the prediction and of the hand.
export function medianDeviationSeries(analyses) {
  return predictionAndHand(analyses?.fig_4_15?.points, 'median_predicted_m', 'median_hand_m');
}

// Fig. 4.16: per time before impact, false negatives against false positives over the thresholds.
export function classificationSeries(analyses) {
  return (analyses?.fig_4_16?.curves ?? [])
    .filter((c) => c.cells.length > 0 && c.cells[0].own > 0 && c.cells[0].other_pairs > 0)
    .map((c) => ({
      key: `${Math.round(c.before_impact_s * 1000)} ms before impact`,
      n: c.cells[0].own,
      points: c.cells.map((cell) => [cell.false_positive_rate, cell.false_negative_rate]),
      thresholds: c.cells.map((cell) => cell.threshold_m),
    }));
}

// The cell of a Fig. 4.16 curve whose false positive + false negative rates are smallest.
export function bestThreshold(analyses, beforeImpactS) {
  const curve = (analyses?.fig_4_16?.curves ?? []).find((c) => Math.abs(c.before_impact_s - beforeImpactS) < 1e-9);
  let best = null;
  for (const cell of curve?.cells ?? []) {
    if (cell.false_positive_rate === null || cell.false_negative_rate === null) continue;
    const sum = cell.false_positive_rate + cell.false_negative_rate;
    if (!best || sum < best.sum) best = { ...cell, sum };
  }
  return best;
}

// Fig. 4.17: the MJ predictor's mean error against α, one series per subject.
export function alphaBySubject(analyses) {
  return (analyses?.fig_4_17 ?? [])
    .map((s) => ({ key: s.subject_code, n: Math.max(0, ...s.points.map((p) => p.mj_trials)), points: s.points.map((p) => [p.alpha, p.mj_m]) }))
    .filter((s) => s.n > 0);
}

// Fig. 4.18: over all trials, the four models' mean errors against α.
export function alphaByModel(analyses) {
  const all = (analyses?.fig_4_18 ?? []).find((s) => s.system === null);
  if (!all || all.points.every((p) => p.trials === 0)) return [];
  const n = Math.max(...all.points.map((p) => p.trials));
  return [['MJ', 'mj_m'], ['zeroth order', 'zeroth_m'], ['first order', 'first_m'], ['second order', 'second_m']]
    .map(([key, field]) => ({ key, n, points: all.points.map((p) => [p.alpha, p[field]]) }));
}
