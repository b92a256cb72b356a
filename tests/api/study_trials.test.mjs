// The trial table of a study (GET /api/studies/{id}/trials) on a real
// leadtime-server: every trial of every study session in the order run,
// with its subject's code, its block and its outcome; a redone trial and the
// one that replaced it both listed; each row's redo_allowed and
// redo_refusal are what POST /api/trials/{id}/redo answers. The outcomes are
// written into the database as the runner writes them, so no agent is needed.

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { after, before, describe, test } from 'node:test';
import { api, startServer } from '../lib/stack.mjs';
import { consentedSubject } from '../lib/subjects.mjs';

const protocol = {
  format: 'leadtime-protocol 1', name: 'table', task: 'catching', launcher_pattern: 'p.throws', counterbalance: false,
  conditions: [{ system: 'A', practice_trials: 1, recorded_sets: 2, trials_per_set: 2 }, { system: 'automatic', interface: 'xr', trials_per_set: 1 }],
};

describe('the trials of a study', () => {
  let server;

  before(async () => {
    server = await startServer();
  });

  after(async () => {
    await server?.server.stop();
  });

  const sql = (text) => execFileSync('sqlite3', [server.dbPath, text], { encoding: 'utf8' });

  test('lists each trial with subject code, block and outcome, redone ones with their replacement', async () => {
    const study = (await api(server.baseUrl, 'POST', '/api/studies', { name: 'trial table', protocol_definition: protocol })).json;
    const s1 = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('P01'))).json;
    const s2 = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('P02'))).json;
    const first = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: s1.id })).json;
    const second = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: s2.id })).json;
    // Another study's trials stay out of this one's table.
    const other = (await api(server.baseUrl, 'POST', '/api/studies', { name: 'other table', protocol_definition: protocol })).json;
    const o1 = (await api(server.baseUrl, 'POST', `/api/studies/${other.id}/subjects`, consentedSubject('P01'))).json;
    assert.equal((await api(server.baseUrl, 'POST', `/api/studies/${other.id}/sessions`, { subject_id: o1.id })).status, 201);

    const empty = await api(server.baseUrl, 'GET', `/api/studies/${study.id}/trials`);
    assert.equal(empty.status, 200, empty.text);
    // 1 practice + 2 × 2 recorded, then 1 recorded: 6 per session.
    assert.equal(empty.json.trials.length, 12);
    assert.ok(empty.json.trials.every((t) => t.state === 'pending' && t.outcome === null && t.started_at_ns === null));

    // The first session's first trial caught, its second missed and redone, as the runner writes them.
    const ids = empty.json.trials.filter((t) => t.study_session_id === first.id).map((t) => t.id);
    sql(`UPDATE trials SET state = 'completed', started_at_ns = 1000000000, ended_at_ns = 3500000000, outcome = '{"caught":true,"closest_m":0.0000,"throw_number":1}' WHERE id = ${ids[0]};
         UPDATE trials SET state = 'redone', started_at_ns = 4000000000, ended_at_ns = 6000000000, outcome = '{"caught":false,"closest_m":0.1234,"throw_number":2}' WHERE id = ${ids[1]};
         INSERT INTO trials(block_id, number, set_number, recorded, redo_of) SELECT block_id, number, set_number, recorded, id FROM trials WHERE id = ${ids[1]};`);

    const r = await api(server.baseUrl, 'GET', `/api/studies/${study.id}/trials`);
    assert.equal(r.status, 200, r.text);
    const trials = r.json.trials;
    assert.equal(trials.length, 13);
    const mine = trials.filter((t) => t.study_session_id === first.id);
    assert.deepEqual(mine.map((t) => [t.subject_code, t.block_position, t.block_kind, t.condition, t.system, t.interface, t.number, t.set_number, t.recorded, t.state]), [
      ['P01', 0, 'condition', 'A', 'A', 'display', 1, 0, false, 'completed'],
      ['P01', 0, 'condition', 'A', 'A', 'display', 2, 1, true, 'redone'],
      ['P01', 0, 'condition', 'A', 'A', 'display', 2, 1, true, 'pending'],
      ['P01', 0, 'condition', 'A', 'A', 'display', 3, 1, true, 'pending'],
      ['P01', 0, 'condition', 'A', 'A', 'display', 4, 2, true, 'pending'],
      ['P01', 0, 'condition', 'A', 'A', 'display', 5, 2, true, 'pending'],
      ['P01', 1, 'condition', 'automatic/xr', 'automatic', 'xr', 1, 1, true, 'pending'],
    ]);
    assert.ok(mine.every((t) => t.subject_id === s1.id));
    assert.deepEqual(mine[0].outcome, { caught: true, closest_m: 0, throw_number: 1 });
    assert.equal(mine[0].ended_at_ns - mine[0].started_at_ns, 2500000000);
    assert.equal(mine[1].outcome.closest_m, 0.1234);
    assert.equal(mine[2].redo_of, mine[1].id);
    assert.equal(mine[1].redo_of, null);
    // The second subject's six follow the first's, all still to run.
    assert.equal(mine.length, 7);
    assert.deepEqual(trials.slice(0, 7), mine);
    assert.deepEqual(trials.slice(7).map((t) => t.subject_code), Array(6).fill('P02'));
    assert.ok(trials.slice(7).every((t) => t.study_session_id === second.id && t.state === 'pending'));

    const missing = await api(server.baseUrl, 'GET', '/api/studies/999999/trials');
    assert.equal(missing.status, 404);
    assert.match(missing.json.error, /no study 999999/);
    const post = await api(server.baseUrl, 'POST', `/api/studies/${study.id}/trials`, {});
    assert.equal(post.status, 405);
    assert.equal(post.headers.get('allow'), 'GET');
  });

  test('each row says whether the redo would take it, as the redo itself answers', async () => {
    const study = (await api(server.baseUrl, 'POST', '/api/studies', { name: 'redo table', protocol_definition: protocol })).json;
    const p = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('R01'))).json;
    const ss = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: p.id })).json;
    const list = async () => (await api(server.baseUrl, 'GET', `/api/studies/${study.id}/trials`)).json.trials;
    const ids = (await list()).map((t) => t.id);
    // Scheduled: none.
    const scheduled = await list();
    assert.deepEqual(scheduled.map((t) => t.redo_allowed), Array(6).fill(false));
    assert.equal(scheduled[0].redo_refusal, `trial ${ids[0]} is pending: only a completed or aborted trial can be redone`);
    // Paused with one trial completed, one aborted, one running (as a run the server stopped leaves them).
    sql(`UPDATE study_sessions SET state = 'paused', started_at = '2026-12-24T10:00:00Z' WHERE id = ${ss.id};
         UPDATE trials SET state = 'completed', started_at_ns = 1, ended_at_ns = 2, outcome = '{"caught":false,"closest_m":0.2,"throw_number":1}' WHERE id = ${ids[0]};
         UPDATE trials SET state = 'aborted', started_at_ns = 3, ended_at_ns = 4, outcome = '{"aborted":"no throw outcome in time"}' WHERE id = ${ids[1]};
         UPDATE trials SET state = 'running', started_at_ns = 5 WHERE id = ${ids[2]};`);
    const rows = await list();
    assert.deepEqual(rows.slice(0, 4).map((t) => [t.state, t.redo_allowed]), [['completed', true], ['aborted', true], ['running', false], ['pending', false]]);
    assert.equal(rows[2].redo_refusal, `trial ${ids[2]} is running: only a completed or aborted trial can be redone`);
    assert.ok(rows.filter((t) => t.redo_allowed).every((t) => t.redo_refusal === null));
    // The redo answers each row as the row said.
    for (const t of rows.slice(0, 4)) {
      const r = await api(server.baseUrl, 'POST', `/api/trials/${t.id}/redo`);
      if (t.redo_allowed) assert.equal(r.status, 201, r.text);
      else assert.deepEqual([r.status, r.json.error], [409, t.redo_refusal]);
    }
    // Redone now: the old rows are refused, naming their replacement's state; the session over, every row.
    const after = await list();
    assert.equal(after.find((t) => t.id === ids[0]).redo_refusal, `trial ${ids[0]} is redone: only a completed or aborted trial can be redone`);
    sql(`UPDATE trials SET state = 'aborted', ended_at_ns = 6, outcome = '{"aborted":"x"}' WHERE id = ${ids[2]};
         UPDATE study_sessions SET state = 'aborted', ended_at = '2026-12-24T11:00:00Z' WHERE id = ${ss.id};`);
    const over = (await list()).find((t) => t.id === ids[2]);
    assert.deepEqual([over.redo_allowed, over.redo_refusal],
      [false, `study session ${ss.id} is aborted: a trial can be redone only while its session is running or paused`]);
    const r = await api(server.baseUrl, 'POST', `/api/trials/${ids[2]}/redo`);
    assert.deepEqual([r.status, r.json.error], [409, over.redo_refusal]);
  });
});
