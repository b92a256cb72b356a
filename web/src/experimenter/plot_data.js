// The numbers behind the experimenter pages' plots, from the trial table
// (GET /api/studies/{id}/trials): success rates per subject and system, and
// the empirical cumulative distributions of thesis Figs. 4.19 and 4.20.
// Pure functions: no DOM, so node tests them directly.

// A trial whose throw or run happened: completed, or redone after it
// happened (a missed throw run again still counts as an attempt).
function attempted(trial) {
  return (trial.state === 'completed' || trial.state === 'redone') && trial.outcome !== null && typeof trial.outcome === 'object';
}

// Catching: caught; driving: the course completed. null: the outcome says neither.
export function success(outcome) {
  if (typeof outcome?.caught === 'boolean') return outcome.caught;
  if (typeof outcome?.completed === 'boolean') return outcome.completed;
  return null;
}

// {subjects: [code…], systems: [system…], cells: {code: {system: {successes, attempts, rate}}},
//  bySystem: {system: {successes, attempts, rate}}}, in the order first seen.
// recordedOnly: practice trials left out, as the thesis's figures do.
export function successRates(trials, { recordedOnly = true } = {}) {
  const subjects = [];
  const systems = [];
  const cells = {};
  const bySystem = {};
  const add = (cell, ok) => {
    cell.attempts += 1;
    if (ok) cell.successes += 1;
    cell.rate = cell.successes / cell.attempts;
  };
  for (const t of trials) {
    if (!attempted(t) || (recordedOnly && !t.recorded)) continue;
    const ok = success(t.outcome);
    if (ok === null) continue;
    if (!cells[t.subject_code]) {
      subjects.push(t.subject_code);
      cells[t.subject_code] = {};
    }
    if (!bySystem[t.system]) {
      systems.push(t.system);
      bySystem[t.system] = { successes: 0, attempts: 0, rate: 0 };
    }
    cells[t.subject_code][t.system] ??= { successes: 0, attempts: 0, rate: 0 };
    add(cells[t.subject_code][t.system], ok);
    add(bySystem[t.system], ok);
  }
  return { subjects, systems, cells, bySystem };
}

// Finite numbers from the outcome field `field` of the attempted trials, per system.
export function outcomeValues(trials, field, { recordedOnly = true } = {}) {
  const bySystem = {};
  for (const t of trials) {
    if (!attempted(t) || (recordedOnly && !t.recorded)) continue;
    const v = t.outcome[field];
    if (typeof v !== 'number' || !Number.isFinite(v)) continue;
    (bySystem[t.system] ??= []).push(v);
  }
  return bySystem;
}

// The proportion of values below x, as a step function: [{x, p}] sorted by
// x, p the fraction of values ≤ x (ties make one step). Fig. 4.20.
export function cumulativeBelow(values) {
  const sorted = [...values].sort((a, b) => a - b);
  const steps = [];
  sorted.forEach((x, i) => {
    const p = (i + 1) / sorted.length;
    if (steps.length && steps.at(-1).x === x) steps.at(-1).p = p;
    else steps.push({ x, p });
  });
  return steps;
}

// The proportion of values at or above x: [{x, p}] sorted by x, p the
// fraction of values ≥ x. Fig. 4.19: the share of attempts detected while
// at least x of the ball's way remained.
export function cumulativeAtLeast(values) {
  const sorted = [...values].sort((a, b) => a - b);
  const steps = [];
  sorted.forEach((x, i) => {
    if (steps.length && steps.at(-1).x === x) return;
    steps.push({ x, p: (sorted.length - i) / sorted.length });
  });
  return steps;
}
