// A study's protocol in the words an experimenter checks before scheduling:
// conditions, blocks and trial counts, and how the study runs.

function blockTrials(b) {
  return (b.practice_trials ?? 0) + (b.recorded_sets ?? 1) * (b.trials_per_set ?? 1);
}

export function conditionLabel(c) {
  return c.interface && c.interface !== 'display' ? `${c.system}/${c.interface}` : c.system;
}

// [{label, value}] rows, then one row per block.
export function protocolSummary(p) {
  const rows = [
    { label: 'protocol', value: p.title ? `${p.name} — ${p.title}` : p.name },
    { label: 'task', value: p.task },
    // The protocol's wish; what the site runs is its agent's word (live_text.js).
    { label: 'robot', value: p.robot === 'real' ? 'real (the protocol\'s wish)' : p.robot },
    { label: 'instruction', value: p.instruction },
  ];
  if (p.task === 'catching') rows.push({ label: 'balls', value: p.balls === 'recorded' ? `recorded (${p.recorded_balls})` : 'live' });
  rows.push({ label: 'order', value: p.counterbalance ? 'balanced Latin square per subject' : 'as listed' });
  rows.push({ label: 'τv', value: `${p.virtual_delay_ms} ms` });
  if (p.redo_missed) rows.push({ label: 'missed throws', value: 'redone' });
  const blocks = [];
  if (p.familiarisation) {
    blocks.push({ name: 'familiarisation', practice: p.familiarisation.practice_trials ?? 0, recorded: 0, sets: 0, total: p.familiarisation.practice_trials ?? 0 });
  }
  for (const c of p.conditions) {
    const sets = c.recorded_sets ?? 1;
    const perSet = c.trials_per_set ?? 1;
    blocks.push({ name: conditionLabel(c), practice: c.practice_trials ?? 0, recorded: sets * perSet, sets, perSet, total: blockTrials(c) });
  }
  const total = blocks.reduce((n, b) => n + b.total, 0);
  const recorded = blocks.reduce((n, b) => n + b.recorded, 0);
  rows.push({ label: 'conditions', value: p.conditions.map(conditionLabel).join(', ') });
  rows.push({ label: 'per subject', value: `${total} trials, ${recorded} recorded` });
  return { rows, blocks, total, recorded };
}
