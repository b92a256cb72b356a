// The scheduler's first part on a real leadtime-server: scheduling a study
// session gives the subject a row of the balanced Latin square (kept
// balanced across cancellations), plans its blocks and trials, moves
// through its states, takes notes, and a session the server was killed in
// is paused with its running trial aborted when the server comes back.

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { after, before, describe, test } from 'node:test';
import { api, startServer, tempDir } from '../lib/stack.mjs';
import { query } from '../lib/sqlite.mjs';

async function studyWithSubjects(baseUrl, name, protocol, count) {
  const study = (await api(baseUrl, 'POST', '/api/studies', { name, protocol, seed: 11 })).json;
  const subjects = [];
  for (let i = 1; i <= count; ++i) {
    const r = await api(baseUrl, 'POST', `/api/studies/${study.id}/subjects`, { code: `S${String(i).padStart(2, '0')}` });
    assert.equal(r.status, 201, r.text);
    subjects.push(r.json);
  }
  return { study, subjects };
}

describe('scheduling study sessions', () => {
  let server;
  const dir = tempDir();

  before(async () => {
    server = await startServer({ dir });
  });

  after(async () => {
    await server?.server.stop();
  });

  test('six subjects of Experiment 3 get the six orders, a cancelled row is given again', async () => {
    const { study, subjects } = await studyWithSubjects(server.baseUrl, 'balance', 'experiment-3', 7);
    const orders = [];
    const sessions = [];
    for (const s of subjects.slice(0, 6)) {
      const r = await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: s.id });
      assert.equal(r.status, 201, r.text);
      assert.equal(r.json.state, 'scheduled');
      assert.equal(r.json.blocks.length, 4);
      assert.equal(r.json.blocks[0].kind, 'familiarisation');
      assert.equal(r.json.blocks[0].trials, 20);
      assert.deepEqual(r.json.blocks.slice(1).map((b) => b.trials), [48, 48, 48]);
      assert.deepEqual(r.json.blocks.slice(1).map((b) => b.recorded_trials), [36, 36, 36]);
      assert.deepEqual(r.json.progress, { trials: 164, completed: 0 });
      orders.push(r.json.condition_order.join(''));
      sessions.push(r.json);
    }
    assert.equal(new Set(orders).size, 6, `orders ${orders}`);
    for (const order of orders) assert.deepEqual([...order].sort().join(''), 'ABC');
    // Every system first, second and third for two subjects each.
    for (let position = 0; position < 3; ++position) {
      for (const system of 'ABC') assert.equal(orders.filter((o) => o[position] === system).length, 2);
    }
    // Subject 3's session is cancelled before it ran: the seventh subject gets its row.
    const cancelled = await api(server.baseUrl, 'POST', `/api/study-sessions/${sessions[2].id}/cancel`);
    assert.equal(cancelled.json.state, 'cancelled');
    const seventh = await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subjects[6].id });
    assert.equal(seventh.json.square_row, sessions[2].square_row);
    assert.deepEqual(seventh.json.condition_order, sessions[2].condition_order);
    // One open session per subject.
    const again = await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subjects[0].id });
    assert.equal(again.status, 409);
    assert.match(again.json.error, /has study session \d+ scheduled already/);
    // The plan is in the database, trial by trial.
    const n = query(server.dbPath, `SELECT COUNT(*) AS n FROM trials t JOIN blocks b ON b.id = t.block_id WHERE b.study_session_id = ${sessions[0].id}`)[0].n;
    assert.equal(n, 164);
    // A scheduled subject is kept: archive instead.
    const del = await api(server.baseUrl, 'DELETE', `/api/subjects/${subjects[0].id}`);
    assert.equal(del.status, 409);
    assert.match(del.json.error, /has a schedule: it is kept; archive it instead/);
  });

  test('states move only as allowed, notes are kept, wrong input is named', async () => {
    const { study, subjects } = await studyWithSubjects(server.baseUrl, 'states', 'experiment-4', 1);
    const s = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subjects[0].id })).json;
    const to = async (action) => api(server.baseUrl, 'POST', `/api/study-sessions/${s.id}/${action}`);
    const pause = await to('pause');
    assert.equal(pause.status, 409);
    assert.match(pause.json.error, /is scheduled: it cannot pause \(only a running one can\)/);
    assert.equal((await to('start')).json.state, 'running');
    assert.ok((await api(server.baseUrl, 'GET', `/api/study-sessions/${s.id}`)).json.started_at);
    assert.equal((await to('pause')).json.state, 'paused');
    assert.equal((await to('resume')).json.state, 'running');
    assert.equal((await to('cancel')).status, 409);
    const note = await api(server.baseUrl, 'POST', `/api/study-sessions/${s.id}/notes`, { text: 'subject adjusted the chair' });
    assert.equal(note.status, 201, note.text);
    assert.equal((await api(server.baseUrl, 'POST', `/api/study-sessions/${s.id}/notes`, { text: '  ' })).status, 400);
    const badTrial = await api(server.baseUrl, 'POST', `/api/study-sessions/${s.id}/notes`, { text: 'x', trial_id: 999999 });
    assert.equal(badTrial.status, 400);
    assert.match(badTrial.json.error, /field 'trial_id' 999999 is not a trial of study session/);
    assert.equal((await to('abort')).json.state, 'aborted');
    assert.equal((await to('resume')).status, 409);
    assert.equal((await to('fly')).status, 404);
    assert.equal((await api(server.baseUrl, 'GET', `/api/study-sessions/${s.id}/start`)).status, 405);
    const notes = (await api(server.baseUrl, 'GET', `/api/study-sessions/${s.id}/notes`)).json.notes;
    assert.deepEqual(notes.map((n) => n.text), ['subject adjusted the chair']);
    const wrong = [
      [{}, 400, /field 'subject_id' is required/],
      [{ subject_id: 'S01' }, 400, /field 'subject_id' must be a whole number/],
      [{ subject_id: 999999 }, 404, /no subject 999999/],
    ];
    for (const [body, status, pattern] of wrong) {
      const r = await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, body);
      assert.equal(r.status, status, r.text);
      assert.match(r.json.error, pattern);
    }
    const other = await studyWithSubjects(server.baseUrl, 'other', 'experiment-4', 1);
    const cross = await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: other.subjects[0].id });
    assert.equal(cross.status, 400);
    assert.match(cross.json.error, /is a subject of study \d+, not/);
  });

  test('a session running when the server is killed is paused on restart, its running trial aborted', async () => {
    const { study, subjects } = await studyWithSubjects(server.baseUrl, 'crash', 'experiment-4', 1);
    const s = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subjects[0].id })).json;
    await api(server.baseUrl, 'POST', `/api/study-sessions/${s.id}/start`);
    // The trial runner (to come) marks a trial running; here the test does, as it would.
    execFileSync('sqlite3', [server.dbPath, `UPDATE trials SET state = 'running' WHERE id = (SELECT t.id FROM trials t JOIN blocks b ON b.id = t.block_id WHERE b.study_session_id = ${s.id} ORDER BY b.position, t.number LIMIT 1)`]);
    server.server.child.kill('SIGKILL');
    await server.server.exited;
    server = await startServer({ dir });
    const after = (await api(server.baseUrl, 'GET', `/api/study-sessions/${s.id}`)).json;
    assert.equal(after.state, 'paused');
    const states = query(server.dbPath, `SELECT t.state, COUNT(*) AS n FROM trials t JOIN blocks b ON b.id = t.block_id WHERE b.study_session_id = ${s.id} GROUP BY t.state ORDER BY t.state`);
    assert.deepEqual(states.map((r) => [r.state, r.n]), [['aborted', 1], ['pending', 115]]);
    const notes = (await api(server.baseUrl, 'GET', `/api/study-sessions/${s.id}/notes`)).json.notes;
    assert.match(notes.at(-1).text, /interrupted: the server stopped while this session ran/);
    assert.equal(query(server.dbPath, 'PRAGMA integrity_check')[0].integrity_check, 'ok');
    assert.equal((await api(server.baseUrl, 'POST', `/api/study-sessions/${s.id}/resume`)).json.state, 'running');
  });
});
