// The experimenter pages' pure parts in node: the plots' numbers (rates per
// subject and system, the empirical cumulative distributions of Figs. 4.19
// and 4.20, cross-checked against a direct count), the field a server
// refusal names, the moves each study-session state allows, the protocol
// summary's trial counts, the trial table's words (a miss a miss, a redo
// only where the server allows it), a paused session's reason and the
// database's health, the monitor's words on a live session, times in the
// experimenter's time zone; the intent analyses'
// series from an answer of GET /api/studies/{id}/analyses.

// The times below are checked in UTC, whatever the machine's zone (node reads TZ when a date is formatted).
process.env.TZ = 'UTC';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { test } from 'node:test';
import { cumulativeAtLeast, cumulativeBelow, outcomeValues, successRates } from '../../web/src/experimenter/plot_data.js';
import {
  alphaByModel, bestThreshold, classificationSeries, kOf, medianDeviationSeries, outsideSeries, rOf, skippedReasons, trialValuesBySystem,
} from '../../web/src/experimenter/analysis_data.js';
import { fieldOf } from '../../web/src/experimenter/field_error.js';
import { ACTIONS, allowed } from '../../web/src/experimenter/session_actions.js';
import { protocolSummary } from '../../web/src/experimenter/protocol_summary.js';
import { durationText, outcomeText, replacements, resultOf, succeeded } from '../../web/src/experimenter/trial_text.js';
import { localClock, localDateTime, toDate } from '../../web/src/experimenter/time_text.js';
import { connectedText, robotText, siteRobotText, tauText } from '../../web/src/experimenter/live_text.js';
import { redoRule } from '../../web/src/experimenter/trials_panel.js';
import { databaseText, reasonText } from '../../web/src/experimenter/status_text.js';

let nextId = 1;
function trial(code, system, outcome, { state = 'completed', recorded = true } = {}) {
  return { id: nextId++, subject_code: code, system, recorded, state, outcome, redo_of: null };
}

test('rates count attempts per subject and system, leaving out practice, pending and aborted trials', () => {
  const trials = [
    trial('S1', 'A', { caught: true }), trial('S1', 'A', { caught: false }), trial('S1', 'A', { caught: true }),
    trial('S1', 'B', { caught: false }),
    trial('S2', 'A', { caught: true }),
    trial('S2', 'B', { caught: true }), trial('S2', 'B', { caught: false }, { state: 'redone' }),
    trial('S2', 'A', { caught: true }, { recorded: false }), // practice
    trial('S2', 'A', null, { state: 'pending' }),
    trial('S2', 'A', { aborted: 'no throw outcome in time' }, { state: 'aborted' }),
  ];
  const r = successRates(trials);
  assert.deepEqual(r.subjects, ['S1', 'S2']);
  assert.deepEqual(r.systems, ['A', 'B']);
  assert.deepEqual(r.cells.S1.A, { successes: 2, attempts: 3, rate: 2 / 3 });
  assert.deepEqual(r.cells.S1.B, { successes: 0, attempts: 1, rate: 0 });
  assert.deepEqual(r.cells.S2.A, { successes: 1, attempts: 1, rate: 1 });
  assert.deepEqual(r.cells.S2.B, { successes: 1, attempts: 2, rate: 0.5 });
  assert.deepEqual(r.bySystem.A, { successes: 3, attempts: 4, rate: 0.75 });
  assert.deepEqual(r.bySystem.B, { successes: 1, attempts: 3, rate: 1 / 3 });
  // With practice: S2's practice catch counts too.
  assert.deepEqual(successRates(trials, { recordedOnly: false }).cells.S2.A, { successes: 2, attempts: 2, rate: 1 });
  // A driving course's completion counts the same way.
  assert.deepEqual(successRates([trial('D1', 'forces', { completed: true, course_time_s: 41.2 }), trial('D1', 'forces', { completed: false })]).cells.D1.forces,
    { successes: 1, attempts: 2, rate: 0.5 });
  assert.deepEqual(successRates([]).subjects, []);
});

// A seeded generator, so the sweep below is the same every run.
function lcg(seed) {
  let s = seed >>> 0;
  return () => ((s = (s * 1664525 + 1013904223) >>> 0) / 2 ** 32);
}

test('the cumulative proportions match a direct count at every value, ties included', () => {
  const random = lcg(7);
  for (let round = 0; round < 200; ++round) {
    const n = 1 + Math.floor(random() * 30);
    // Rounded to 0.1 so ties happen.
    const values = Array.from({ length: n }, () => Math.round(random() * 20) / 10);
    const below = cumulativeBelow(values);
    const atLeast = cumulativeAtLeast(values);
    const distinct = [...new Set(values)].sort((a, b) => a - b);
    assert.deepEqual(below.map((s) => s.x), distinct);
    assert.deepEqual(atLeast.map((s) => s.x), distinct);
    for (const s of below) assert.equal(s.p, values.filter((v) => v <= s.x).length / n);
    for (const s of atLeast) assert.equal(s.p, values.filter((v) => v >= s.x).length / n);
    assert.equal(below.at(-1).p, 1);
    assert.equal(atLeast[0].p, 1);
  }
  assert.deepEqual(cumulativeBelow([0.3, 0.1, 0.3, 0.2]), [{ x: 0.1, p: 0.25 }, { x: 0.2, p: 0.5 }, { x: 0.3, p: 1 }]);
  assert.deepEqual(cumulativeAtLeast([1.5, 0.5, 1.0, 0.5]), [{ x: 0.5, p: 1 }, { x: 1.0, p: 0.5 }, { x: 1.5, p: 0.25 }]);
  assert.deepEqual(cumulativeBelow([]), []);
});

test('the intent-detection fields are gathered per system only where present', () => {
  const trials = [
    trial('S1', 'C', { caught: true, detection_remaining_m: 1.2, relative_inaccuracy: 0.25 }),
    trial('S1', 'C', { caught: false, detection_remaining_m: 0.4 }),
    trial('S1', 'A', { caught: true, relative_inaccuracy: 0.5 }),
    trial('S1', 'A', { caught: true }),
    trial('S1', 'C', { caught: true, detection_remaining_m: 2 }, { recorded: false }),
  ];
  assert.deepEqual(outcomeValues(trials, 'detection_remaining_m'), { C: [1.2, 0.4] });
  assert.deepEqual(outcomeValues(trials, 'relative_inaccuracy'), { C: [0.25], A: [0.5] });
  assert.deepEqual(outcomeValues(trials.slice(3), 'detection_remaining_m'), {});
});

test('the field a refusal names, nested ones dotted', () => {
  assert.equal(fieldOf("field 'age' must be a whole number from 5 to 120"), 'age');
  assert.equal(fieldOf("stereo: field 'mode' must be one of \"mono\", \"anaglyph\""), 'stereo.mode');
  assert.equal(fieldOf("familiarity: field 'ball_sports' must be a whole number from 0 to 4"), 'familiarity.ball_sports');
  assert.equal(fieldOf("unknown field 'colour'"), 'colour');
  assert.equal(fieldOf("study 3 has a subject 'S01' already (id 4)"), null);
  assert.equal(fieldOf(undefined), null);
});

test('each state allows exactly the moves the server allows', () => {
  const table = Object.fromEntries(['scheduled', 'running', 'paused', 'completed', 'aborted', 'cancelled']
    .map((state) => [state, ACTIONS.filter((a) => allowed(a, state))]));
  assert.deepEqual(table, {
    scheduled: ['start', 'cancel'], running: ['pause', 'abort'], paused: ['resume', 'abort'],
    completed: [], aborted: [], cancelled: [],
  });
});

test("the moves it offers are the experimenter's of the server's transition table", () => {
  const header = fs.readFileSync(new URL('../../server/experiments/study_states.hpp', import.meta.url), 'utf8');
  const from = header.indexOf('study_session_transitions = ');
  const table = header.slice(from, header.indexOf('}};', from));
  const moves = [...table.matchAll(/\{(\w+), (\w+), (\w+)\}/g)].map((m) => ({ from: m[1], event: m[2], to: m[3] }));
  assert.equal(moves.length, 9, 'the study session table has its nine moves');
  for (const state of ['scheduled', 'running', 'paused', 'completed', 'aborted', 'cancelled']) {
    for (const action of ACTIONS) {
      const inTable = moves.some((m) => m.from === state && m.event === action);
      assert.equal(allowed(action, state), inTable, `${action} from ${state}`);
    }
  }
  // The page offers each of the table's events but the runner's own.
  assert.deepEqual([...new Set(moves.map((m) => m.event))].filter((e) => !ACTIONS.includes(e)).sort(), ['complete', 'interrupt']);
});

test('the protocol summary counts Experiment 3 as the scheduler plans it', () => {
  const e3 = {
    name: 'experiment-3', task: 'catching', robot: 'real', instruction: 'uninformed', balls: 'live', counterbalance: true,
    virtual_delay_ms: 100, redo_missed: false, familiarisation: { practice_trials: 20 },
    conditions: ['A', 'B', 'C'].map((system) => ({ system, interface: 'display', practice_trials: 12, recorded_sets: 3, trials_per_set: 12 })),
  };
  const s = protocolSummary(e3);
  // 20 + 3 × (12 + 3 × 12) = 164, 108 recorded: as GET /api/protocols says.
  assert.equal(s.total, 164);
  assert.equal(s.recorded, 108);
  assert.deepEqual(s.blocks.map((b) => [b.name, b.total]), [['familiarisation', 20], ['A', 48], ['B', 48], ['C', 48]]);
  const row = (label) => s.rows.find((r) => r.label === label).value;
  // A real robot is the protocol's wish; what the site runs, its agent says (live_text.js).
  assert.equal(row('robot'), 'real (the protocol\'s wish)');
  assert.equal(protocolSummary({ ...e3, robot: 'simulated' }).rows.find((r) => r.label === 'robot').value, 'simulated');
  assert.equal(row('instruction'), 'uninformed');
  assert.equal(row('balls'), 'live');
  assert.equal(row('per subject'), '164 trials, 108 recorded');
  const e2 = protocolSummary({ ...e3, familiarisation: undefined, balls: 'recorded', recorded_balls: 'var/r.csv', conditions: [{ system: 'A', interface: 'xr' }] });
  assert.equal(e2.total, 1);
  assert.equal(e2.rows.find((r) => r.label === 'conditions').value, 'A/xr');
  assert.equal(e2.rows.find((r) => r.label === 'balls').value, 'recorded (var/r.csv)');
});

test('outcomes, durations and replacements in the trial table', () => {
  assert.equal(outcomeText({ caught: true, closest_m: 0, throw_number: 1 }), 'caught, closest 0.0 cm');
  assert.equal(outcomeText({ caught: false, closest_m: 0.1234, throw_number: 2 }), 'missed, closest 12.3 cm');
  assert.equal(outcomeText({ aborted: 'no throw outcome in time' }), 'aborted: no throw outcome in time');
  assert.equal(outcomeText({ course_time_s: 41.25, collisions: 1 }), 'course 41.25 s, 1 collision');
  assert.equal(outcomeText({ completed: true, course_time_s: 2.3456, collisions: 0, closest_m: 0.3512, closest_to: 'post' }),
    'course 2.35 s, 0 collisions, closest 35.1 cm to post');
  assert.equal(outcomeText({ completed: false, course_time_s: null, collisions: 2, reason: 'did not cross the finish line within 30 s' }),
    'not finished (did not cross the finish line within 30 s), 2 collisions');
  assert.equal(outcomeText(null), '—');
  assert.equal(durationText(1e9, 3.5e9), '2.50 s');
  assert.equal(durationText(1e9, null), '—');
  assert.deepEqual([...replacements([{ id: 5, redo_of: null }, { id: 9, redo_of: 5 }])], [[5, 9]]);
  assert.equal(outcomeText({ aborted: 'its teleoperation session ended' }),
    'aborted: its teleoperation session ended');
});

test('a miss is a miss: each outcome\'s result, and which count as successes', () => {
  assert.deepEqual([{ caught: true }, { caught: false, closest_m: 0.2 }, { completed: true }, { completed: false }, { aborted: 'x' }, null, {}].map(resultOf),
    ['caught', 'missed', 'finished', 'not finished', 'aborted', null, null]);
  assert.deepEqual(['caught', 'missed', 'finished', 'not finished', 'aborted', null].map(succeeded), [true, false, true, false, false, false]);
});

test('redo is offered where the server says it would redo, and from an older server by the trial\'s state', () => {
  const none = new Map();
  assert.deepEqual(redoRule({ id: 4, state: 'completed', redo_allowed: false, redo_refusal: 'study session 1 is completed: no' }, none),
    { allowed: false, why: 'study session 1 is completed: no' });
  assert.deepEqual(redoRule({ id: 4, state: 'aborted', redo_allowed: true, redo_refusal: null }, none), { allowed: true, why: null });
  // Without the server's word: ended trials not yet replaced.
  assert.deepEqual(redoRule({ id: 4, state: 'completed' }, none), { allowed: true, why: null });
  assert.deepEqual(redoRule({ id: 4, state: 'completed' }, new Map([[4, 9]])), { allowed: false, why: 'trial 4 is completed' });
  assert.deepEqual(redoRule({ id: 5, state: 'pending' }, none), { allowed: false, why: 'trial 5 is pending' });
});

test('times in the experimenter\'s zone: ISO strings and nanosecond stamps alike', () => {
  assert.equal(localDateTime('2026-12-24T15:04:05.678Z'), '2026-12-24 15:04:05 UTC');
  assert.equal(localDateTime('2026-12-24T15:04:05.678Z', 'America/New_York'), '2026-12-24 10:04:05 GMT-5');
  assert.equal(localDateTime('2026-07-01T12:00:00Z', 'America/New_York'), '2026-07-01 08:00:00 GMT-4');
  const ns = Date.UTC(2026, 11, 24, 15, 4, 5, 678) * 1e6;
  assert.equal(localClock(ns), '15:04:05.678 UTC');
  assert.equal(localClock(String(ns), 'Asia/Kolkata'), '20:34:05.678 GMT+5:30');
  assert.equal(toDate(ns).toISOString(), '2026-12-24T15:04:05.678Z');
  assert.deepEqual([localDateTime(null), localClock(undefined), localDateTime('not a time')], ['—', '—', '—']);
});

test('the monitor\'s words on a live session: who is connected, its τv beside the protocol\'s, its robot', () => {
  const session = { consoles: { operators: 1, observers: 2 }, virtual_delay_ms: 100, simulated_robot: true };
  assert.deepEqual(connectedText({ connected: 1, ready: false }, session),
    { text: '1 operator connected, not ready yet · 2 observers watching', data: { operators: '1', ready: 'false', observers: '2' } });
  assert.equal(connectedText({ connected: 0, ready: false }, session).text, 'no operator: the run waits · 2 observers watching');
  // An older server: the session's consoles alone.
  assert.deepEqual(connectedText(undefined, { consoles: { operators: 0, observers: 1 } }),
    { text: 'no operator console · 1 observer watching', data: { operators: '0', observers: '1' } });
  assert.equal(connectedText(null, null).text, '—');
  assert.deepEqual(tauText(session, { virtual_delay_ms: 100 }), { text: 'live session 100 ms · protocol 100 ms', data: { live: '100', protocol: '100', match: 'true' } });
  assert.equal(tauText({ virtual_delay_ms: 100 }, { virtual_delay_ms: 20 }).text, 'live session 100 ms · protocol 20 ms · NOT the protocol\'s');
  assert.equal(tauText(null, { virtual_delay_ms: 20 }).text, 'live session — · protocol 20 ms');
  assert.deepEqual([true, false, null].map(siteRobotText), ['simulated robot (the agent says so)', 'real robot', 'not reported yet']);
  assert.equal(robotText(session, { robot: 'real' }), 'simulated robot (the agent says so) · the protocol asks for a real robot');
  assert.equal(robotText(session, { robot: 'simulated' }), 'simulated robot (the agent says so)');
  assert.equal(robotText({ status: 'ended', simulated_robot: null }, { robot: 'real' }), 'not known: the live session has ended');
  assert.equal(robotText({ status: 'active', simulated_robot: null }, { robot: 'real' }), 'not reported yet');
});

test("why the server paused a study session, and the database's health with its failures as history", () => {
  assert.equal(reasonText({ state: 'paused', state_reason: 'the server stopped while it ran' }), ' (the server stopped while it ran)');
  assert.equal(reasonText({ state: 'running', state_reason: null }), '');
  const recorder = { pending: 0, failed_commits: 0, last_error: '', last_error_at: null };
  assert.equal(databaseText({ database: 'ok', recorder }), 'ok');
  assert.equal(databaseText({ database: 'degraded', recorder: { ...recorder, pending: 120, failed_commits: 3, last_error: 'database or disk is full', last_error_at: '2026-12-24T15:00:00Z' } }),
    'degraded (120 records waiting) · 3 failed commits, the last at 2026-12-24 15:00:00 UTC: database or disk is full');
  assert.equal(databaseText({ database: 'ok', recorder: { ...recorder, failed_commits: 1, last_error: 'x', last_error_at: '2026-12-24T15:00:00Z' } }),
    'ok · 1 failed commit, the last at 2026-12-24 15:00:00 UTC: x');
  assert.equal(databaseText(null), '—');
});

test('the intent analyses\' series: values per system, skipped reasons, Figs. 4.14, 4.15, 4.16 and 4.18', () => {
  const cell = (threshold, fp, fn) => ({ threshold_m: threshold, false_positives: fp, other_pairs: 6, false_positive_rate: fp / 6, false_negatives: fn, own: 3, false_negative_rate: fn / 3 });
  const a = {
    trials: [
      { system: 'A', skipped: null, k_peak: { k: 0.5 }, relative_inaccuracy: 0.2 },
      { system: 'A', skipped: null, k_peak: null, relative_inaccuracy: null },
      { system: 'C', skipped: null, k_peak: { k: -0.25 }, relative_inaccuracy: 0.4 },
      { system: 'C', skipped: '3 usable operator targets in the trial, at least 10 needed' },
      { system: 'C', skipped: '3 usable operator targets in the trial, at least 10 needed' },
      { system: 'A', skipped: 'no throw outcome' },
    ],
    fig_4_14: { points: [{ before_impact_s: 0, trials: 3, proportion_predicted: 0, proportion_hand: 0 }, { before_impact_s: 0.005, trials: 2, proportion_predicted: 0.5, proportion_hand: 1 }, { before_impact_s: 0.01, trials: 0, proportion_predicted: null, proportion_hand: null }] },
    fig_4_15: { points: [{ before_impact_s: 0, trials: 3, median_predicted_m: 0.01, median_hand_m: 0 }, { before_impact_s: 0.005, trials: 2, median_predicted_m: 0.04, median_hand_m: 0.09 }, { before_impact_s: 0.01, trials: 0, median_predicted_m: null, median_hand_m: null }] },
    fig_4_16: { curves: [{ before_impact_s: 0.2, cells: [cell(0.01, 0, 3), cell(0.02, 1, 1), cell(0.03, 4, 0)] }, { before_impact_s: 0.3, cells: [] }] },
    fig_4_18: [{ system: 'A', points: [] }, { system: null, points: [{ alpha: 0.5, trials: 3, mj_trials: 2, mj_m: 0.05, zeroth_m: 0.1, first_m: 0.07, second_m: 0.09 }] }],
  };
  assert.deepEqual(trialValuesBySystem(a, kOf), { A: [0.5], C: [-0.25] });
  assert.deepEqual(trialValuesBySystem(a, rOf), { A: [0.2], C: [0.4] });
  assert.deepEqual(skippedReasons(a), [{ reason: '3 usable operator targets in the trial, at least 10 needed', n: 2 }, { reason: 'no throw outcome', n: 1 }]);
  assert.deepEqual(outsideSeries(a), [
    { key: 'prediction', n: 3, points: [[0, 0], [0.005, 0.5]] },
    { key: 'hand (no prediction)', n: 3, points: [[0, 0], [0.005, 1]] }]);
  assert.deepEqual(medianDeviationSeries(a), [
    { key: 'prediction', n: 3, points: [[0, 0.01], [0.005, 0.04]] },
    { key: 'hand (no prediction)', n: 3, points: [[0, 0], [0.005, 0.09]] }]);
  assert.deepEqual(medianDeviationSeries({}), []);
  const series = classificationSeries(a);
  assert.equal(series.length, 1);  // the curve without cells is left out
  assert.deepEqual(series[0].points, [[0, 1], [1 / 6, 1 / 3], [4 / 6, 0]]);
  assert.equal(series[0].key, '200 ms before impact');
  // 2 cm: 1/6 + 1/3 = 0.5 beats 1 (1 cm) and 0.67 (3 cm).
  assert.equal(bestThreshold(a, 0.2).threshold_m, 0.02);
  assert.equal(bestThreshold(a, 0.1), null);
  assert.deepEqual(alphaByModel(a).map((c) => [c.key, c.n, c.points]), [
    ['MJ', 3, [[0.5, 0.05]]], ['zeroth order', 3, [[0.5, 0.1]]], ['first order', 3, [[0.5, 0.07]]], ['second order', 3, [[0.5, 0.09]]]]);
});

test('a token in the pages\' link is taken and left out of the address', async () => {
  const { tokenFromLink } = await import('../../web/src/experimenter/token_panel.js');
  const replaced = [];
  const history = { replaceState: (_s, _t, url) => replaced.push(url) };
  const at = (href) => new URL(href);
  assert.equal(tokenFromLink(at('http://h/experimenter.html?token=abc&x=1#study=3'), history), 'abc');
  assert.deepEqual(replaced, ['/experimenter.html?x=1#study=3']);
  assert.equal(tokenFromLink(at('http://h/experimenter.html?token=t2'), history), 't2');
  assert.equal(replaced.at(-1), '/experimenter.html');
  assert.equal(tokenFromLink(at('http://h/experimenter.html#study=3'), history), null);
  assert.equal(replaced.length, 2, 'an address without a token is left alone');
});
