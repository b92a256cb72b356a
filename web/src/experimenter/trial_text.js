// A trial's outcome and times in the trial table's words. Pure.

export function outcomeText(outcome) {
  if (!outcome) return '—';
  if (typeof outcome.aborted === 'string') return `aborted: ${outcome.aborted}`;
  if (typeof outcome.caught === 'boolean') {
    const by = Number.isFinite(outcome.closest_m) ? `, closest ${(100 * outcome.closest_m).toFixed(1)} cm` : '';
    return `${outcome.caught ? 'caught' : 'missed'}${by}`;
  }
  const parts = [];
  if (outcome.completed === false) parts.push(`not finished${typeof outcome.reason === 'string' ? ` (${outcome.reason})` : ''}`);
  if (Number.isFinite(outcome.course_time_s)) parts.push(`course ${outcome.course_time_s.toFixed(2)} s`);
  if (Number.isInteger(outcome.collisions)) parts.push(`${outcome.collisions} collision${outcome.collisions === 1 ? '' : 's'}`);
  if (Number.isFinite(outcome.closest_m) && typeof outcome.closest_to === 'string') {
    parts.push(`closest ${(100 * outcome.closest_m).toFixed(1)} cm to ${outcome.closest_to}`);
  }
  return parts.length ? parts.join(', ') : JSON.stringify(outcome);
}

// What a trial that has ended came to, in one word for its state cell:
// 'caught' or 'missed' (a throw), 'finished' or 'not finished' (a course),
// 'aborted'; null while it has no outcome. A miss is not a success, though
// the trial itself completed.
export function resultOf(outcome) {
  if (!outcome) return null;
  if (typeof outcome.aborted === 'string') return 'aborted';
  if (typeof outcome.caught === 'boolean') return outcome.caught ? 'caught' : 'missed';
  if (typeof outcome.completed === 'boolean') return outcome.completed ? 'finished' : 'not finished';
  return null;
}

// A result that counts as a success (shown green).
export function succeeded(result) {
  return result === 'caught' || result === 'finished';
}

// A trial's duration.
export function durationText(startNs, endNs) {
  return startNs === null || endNs === null || startNs === undefined || endNs === undefined ? '—' : `${((endNs - startNs) / 1e9).toFixed(2)} s`;
}

// trial id → the id of the trial that runs it again.
export function replacements(trials) {
  const by = new Map();
  for (const t of trials) if (t.redo_of !== null && t.redo_of !== undefined) by.set(t.redo_of, t.id);
  return by;
}
