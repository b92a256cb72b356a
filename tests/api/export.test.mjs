// Exports on a real leadtime-server (docs/export.md): a study whose subject
// ran a short catching study session end to end (the automatic catcher,
// a simulated agent), exported per study session, per trial and per study,
// in CSV and JSON lines; the zips unpacked with Debian's unzip and their
// rows checked against the database; identities never in them; bad bodies
// named; 404 and 405; finished exports listed again after a restart.

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { api, HANG_MS, repoRoot, startServer, startStack, TEST_HANG_MS, waitFor } from '../lib/stack.mjs';
import { openReadyOperator } from '../lib/ready_operator.mjs';
import { CONSENT_DATE, consentedSubject } from '../lib/subjects.mjs';
import { query } from '../lib/sqlite.mjs';

const map = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');

// The runner's automatic catcher catches, so trials flow without an operator.
const automaticProtocol = {
  format: 'leadtime-protocol 1', name: 'auto', task: 'catching',
  launcher_pattern: 'shared/data/throw-patterns/catching-window.throws', counterbalance: false,
  conditions: [{ system: 'automatic', practice_trials: 1, recorded_sets: 1, trials_per_set: 1, pause_s: 0, pause_message: 'Rest' }],
};

function unzip(file, entry) {
  return execFileSync('unzip', ['-p', file, entry], { encoding: 'utf8', maxBuffer: 1 << 28 });
}

function unzipList(file) {
  const out = execFileSync('unzip', ['-Z1', file], { encoding: 'utf8' });
  return out.trim().split('\n').sort();
}

// CSV lines without the header (the exported text fields here have no newlines).
function dataLines(text) {
  return text.split('\n').filter((l) => l !== '').slice(1);
}

describe('exports', () => {
  let stack;
  let server;
  let study;
  let studySession;
  let trials;

  async function exportDone(body) {
    const r = await api(server.baseUrl, 'POST', '/api/exports', body);
    assert.equal(r.status, 202, r.text);
    assert.equal(r.json.state, 'running');
    assert.equal(r.json.url, `/api/exports/${r.json.id}`);
    assert.equal(r.json.file, `/api/exports/${r.json.id}/file`);
    const done = await waitFor(async () => {
      const j = (await api(server.baseUrl, 'GET', r.json.url)).json;
      return j.state !== 'running' ? j : null;
    }, HANG_MS, 'the export to finish');
    assert.equal(done.state, 'done', JSON.stringify(done));
    assert.ok(done.rows_total > 0);
    assert.equal(done.rows_done, done.rows_total);
    const file = await api(server.baseUrl, 'GET', done.file);
    assert.equal(file.status, 200, file.text);
    assert.equal(file.headers.get('content-type'), 'application/zip');
    assert.equal(file.bytes.length, done.bytes);
    const local = path.join(server.tmp, `download-${done.id}.zip`);
    fs.writeFileSync(local, file.bytes);
    return { job: done, file: local, disposition: file.headers.get('content-disposition') };
  }

  before(async () => {
    stack = await startStack({ agentArgs: ['--map', map], serverArgs: ['--map', map] });
    server = stack;
    study = (await api(server.baseUrl, 'POST', '/api/studies', { name: 'exported', protocol_definition: automaticProtocol })).json;
    const subject = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('S01', {
      age: 29, handedness: 'left', identity: { full_name: 'Ada Unexported', contact: 'ada@identity.example' },
    }))).json;
    await api(server.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('S02'));
    // A changed identity: its history holds the old name, never exported either.
    assert.equal((await api(server.baseUrl, 'PATCH', `/api/subjects/${subject.id}`, { identity: { full_name: 'Ada Unexported Renamed' } })).status, 200);
    studySession = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subject.id })).json;
    const live = (await api(server.baseUrl, 'POST', '/api/sessions', { name: 'study' })).json;
    await waitFor(async () => (await api(server.baseUrl, 'GET', `/api/sessions/${live.id}`)).json.catching?.arm?.measured_joints_rad,
      HANG_MS, 'the arm to report');
    // An operator who says ready: no trial starts before.
    const operator = await openReadyOperator(server.wsUrl, live);
    assert.equal((await api(server.baseUrl, 'POST', `/api/study-sessions/${studySession.id}/start`, { session_id: live.id })).status, 200);
    await waitFor(async () => (await api(server.baseUrl, 'GET', `/api/study-sessions/${studySession.id}`)).json.state === 'completed',
      TEST_HANG_MS, 'the study session to complete');
    await api(server.baseUrl, 'POST', `/api/study-sessions/${studySession.id}/notes`, { text: 'ran, "smoothly"' });
    assert.equal((await api(server.baseUrl, 'DELETE', `/api/sessions/${live.id}`)).status, 200);
    await operator.closed;
    // Everything recorded is in the database before it is exported.
    await waitFor(async () => (await api(server.baseUrl, 'GET', '/api/health')).json.recorder.pending === 0, HANG_MS, 'the recorder to drain');
    // Nanosecond times as text: a JSON number would round them.
    trials = query(server.dbPath, `SELECT t.id, CAST(t.started_at_ns AS TEXT) AS started_at_ns, CAST(t.ended_at_ns AS TEXT) AS ended_at_ns
      FROM trials t JOIN blocks b ON b.id = t.block_id
      WHERE b.study_session_id = ${studySession.id} ORDER BY t.number`);
    studySession.session_id = query(server.dbPath, `SELECT session_id FROM study_sessions WHERE id = ${studySession.id}`)[0].session_id;
  });

  after(async () => {
    await server?.server.stop();
    await stack?.agent.agent.stop();
  });

  test('a study session: every stream of its session, row for row, and its trials with their outcome', async () => {
    const { file, disposition } = await exportDone({ scope: 'study_session', id: studySession.id, format: 'csv' });
    assert.equal(disposition, `attachment; filename="leadtime-study_session-${studySession.id}.zip"`);
    const names = unzipList(file);
    for (const n of ['arm_commands.csv', 'arm_states.csv', 'ball_estimates.csv', 'events.csv', 'haptic_samples.csv',
      'trials.csv', 'subjects.csv', 'studies.csv', 'study_sessions.csv', 'blocks.csv', 'notes.csv', 'sessions.csv',
      'data_dictionary.csv', 'manifest.json']) {
      assert.ok(names.includes(n), `${n} in ${names}`);
    }
    const sid = studySession.session_id;
    for (const table of ['arm_states', 'arm_commands', 'ball_estimates', 'events', 'time_exchanges']) {
      const want = query(server.dbPath, `SELECT count(*) AS n FROM ${table} WHERE session_id = ${sid}`)[0].n;
      const lines = dataLines(unzip(file, `${table}.csv`));
      assert.equal(lines.length, want, table);
      if (table !== 'events') assert.ok(want > 10, `${table} has ${want} rows`);
    }
    // The first arm state's values as the database holds them.
    const first = query(server.dbPath, `SELECT CAST(measured_at_ns AS TEXT) AS measured_at_ns, q1_rad FROM arm_states WHERE session_id = ${sid} ORDER BY measured_at_ns LIMIT 1`)[0];
    const [header, row] = unzip(file, 'arm_states.csv').split('\n');
    const cols = header.split(',');
    const values = row.split(',');
    assert.equal(Number(values[cols.indexOf('q1_rad')]), first.q1_rad);
    assert.equal(values[cols.indexOf('measured_at_ns')], first.measured_at_ns);
    const trialLines = unzip(file, 'trials.csv').trim().split('\n');
    const tcols = trialLines[0].split(',');
    assert.equal(trialLines.length, 3);  // practice and recorded
    for (const line of trialLines.slice(1)) {
      const v = line.split(',');
      assert.equal(v[tcols.indexOf('subject_code')], 'S01');
      assert.equal(v[tcols.indexOf('state')], 'completed');
      assert.ok(['0', '1'].includes(v[tcols.indexOf('outcome_caught')]), line);
      assert.ok(Number(v[tcols.indexOf('outcome_throw_number')]) >= 1, line);
      assert.ok(Number(v[tcols.indexOf('duration_s')]) > 0, line);
    }
    assert.match(unzip(file, 'notes.csv'), /"ran, ""smoothly"""/);
    const manifest = JSON.parse(unzip(file, 'manifest.json'));
    assert.equal(manifest.scope, 'study_session');
    assert.deepEqual(manifest.sessions, [sid]);
  });

  test('a trial: only the rows of its time range', async () => {
    const t = trials[1];
    const { file } = await exportDone({ scope: 'trial', id: t.id });
    const sid = studySession.session_id;
    const want = query(server.dbPath, `SELECT count(*) AS n FROM arm_states WHERE session_id = ${sid}
      AND received_at_ns BETWEEN ${t.started_at_ns} AND ${t.ended_at_ns}`)[0].n;
    const all = query(server.dbPath, `SELECT count(*) AS n FROM arm_states WHERE session_id = ${sid}`)[0].n;
    assert.ok(want > 0 && want < all, `${want} of ${all}`);
    const text = unzip(file, 'arm_states.csv');
    const lines = dataLines(text);
    assert.equal(lines.length, want);
    const at = text.split('\n')[0].split(',').indexOf('received_at_ns');
    for (const line of lines) {
      const received = BigInt(line.split(',')[at]);
      assert.ok(received >= BigInt(t.started_at_ns) && received <= BigInt(t.ended_at_ns));
    }
    assert.equal(dataLines(unzip(file, 'trials.csv')).length, 1);
  });

  test('a study in JSON lines: both subjects, no identity anywhere', async () => {
    const { file, disposition } = await exportDone({ scope: 'study', id: study.id, format: 'jsonl' });
    assert.equal(disposition, `attachment; filename="leadtime-study-${study.id}-jsonl.zip"`);
    const names = unzipList(file);
    assert.ok(names.includes('subjects.jsonl') && names.includes('haptic_samples.jsonl') && names.includes('data_dictionary.csv'));
    assert.ok(!names.some((n) => n.includes('identit')), `${names}`);
    const subjects = unzip(file, 'subjects.jsonl').trim().split('\n').map((l) => JSON.parse(l));
    assert.deepEqual(subjects.map((s) => s.code), ['S01', 'S02']);
    assert.equal(subjects[0].age, 29);
    assert.equal(subjects[0].handedness, 'left');
    assert.equal(subjects[1].handedness, null);
    const everything = execFileSync('unzip', ['-p', file], { encoding: 'utf8', maxBuffer: 1 << 28 });
    // Neither the identity, its earlier name in the history, nor the consent date.
    assert.ok(!everything.includes('Unexported') && !everything.includes('identity.example') && !everything.includes('Subject S02'));
    assert.ok(!everything.includes(CONSENT_DATE));
    const states = unzip(file, 'arm_states.jsonl').trim().split('\n');
    const want = query(server.dbPath, `SELECT count(*) AS n FROM arm_states WHERE session_id = ${studySession.session_id}`)[0].n;
    assert.equal(states.length, want);
    assert.equal(typeof JSON.parse(states[0]).q1_rad, 'number');
  });

  test('bad bodies are refused naming the field', async () => {
    const cases = [
      [{}, /field 'scope' is required/],
      [{ scope: 'planet', id: 1 }, /field 'scope' must be "study", "study_session" or "trial"/],
      [{ scope: 'study' }, /field 'id' is required/],
      [{ scope: 'study', id: 0 }, /field 'id'/],
      [{ scope: 'study', id: '1' }, /field 'id'/],
      [{ scope: 'study', id: 1.5 }, /field 'id'/],
      [{ scope: 'study', id: study.id, format: 'xml' }, /field 'format' must be "csv" or "jsonl"/],
      [{ scope: 'study', id: study.id, colour: 'red' }, /colour/],
      ['{"scope":', /malformed JSON/],
      ['[1]', /JSON object/],
    ];
    for (const [body, message] of cases) {
      const r = await api(server.baseUrl, 'POST', '/api/exports', body);
      assert.equal(r.status, 400, `${JSON.stringify(body)}: ${r.text}`);
      assert.match(r.json.error, message);
    }
  });

  test('what does not exist is 404, other methods 405 with Allow', async () => {
    for (const [scope, id] of [['study', 999999], ['study_session', 999999], ['trial', 999999]]) {
      const r = await api(server.baseUrl, 'POST', '/api/exports', { scope, id });
      assert.equal(r.status, 404, r.text);
      assert.equal(r.json.error, `no ${scope} 999999`);
    }
    assert.equal((await api(server.baseUrl, 'GET', '/api/exports/999999')).status, 404);
    assert.equal((await api(server.baseUrl, 'GET', '/api/exports/999999/file')).status, 404);
    assert.equal((await api(server.baseUrl, 'GET', '/api/exports/abc')).status, 404);
    for (const [method, route, allow] of [['PUT', '/api/exports', 'GET, POST'], ['DELETE', '/api/exports/1', 'GET'],
      ['POST', '/api/exports/1/file', 'GET']]) {
      const r = await api(server.baseUrl, method, route);
      assert.equal(r.status, 405, `${method} ${route}`);
      assert.equal(r.headers.get('allow'), allow);
    }
  });

  test('finished exports are listed again after a restart, and still download', async () => {
    const before = (await api(server.baseUrl, 'GET', '/api/exports')).json.exports;
    assert.ok(before.length >= 3);
    await server.server.stop();
    server = await startServer({ dir: stack.tmp, agentAddress: stack.agent.address, args: ['--map', map] });
    const again = (await api(server.baseUrl, 'GET', '/api/exports')).json.exports;
    assert.deepEqual(again.map((e) => [e.id, e.scope, e.scope_id, e.format, e.state, e.rows_total, e.bytes]),
      before.map((e) => [e.id, e.scope, e.scope_id, e.format, e.state, e.rows_total, e.bytes]));
    const file = await api(server.baseUrl, 'GET', again[0].file);
    assert.equal(file.status, 200);
    assert.equal(file.bytes.length, again[0].bytes);
    assert.ok(fs.existsSync(path.join(stack.tmp, 'exports', `${again[0].id}-${again[0].scope}-${again[0].scope_id}.zip`)));
  });
});

describe('a large export', () => {
  let server;

  before(async () => {
    server = await startServer();
  });

  after(async () => {
    await server?.server.stop();
  });

  test('its file is 409 while it runs, its progress grows, and it is whole when done', async () => {
    const study = (await api(server.baseUrl, 'POST', '/api/studies', { name: 'large', protocol_definition: automaticProtocol })).json;
    const subject = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('L1'))).json;
    const scheduled = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subject.id })).json;
    const live = (await api(server.baseUrl, 'POST', '/api/sessions', { name: 'large' })).json;
    assert.equal((await api(server.baseUrl, 'DELETE', `/api/sessions/${live.id}`)).status, 200);
    // 600,000 odometry rows in the session the study session is bound to, written beside the server.
    const rows = 600000;
    execFileSync('sqlite3', [server.dbPath, `PRAGMA busy_timeout = 5000;
      UPDATE study_sessions SET session_id = ${live.id} WHERE id = ${scheduled.id};
      WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < ${rows})
      INSERT INTO odometry SELECT ${live.id}, i, i * 50000000, i * 50000000 + 1000000, i * 0.001, 0, 0, 1, 0, i FROM n;`]);
    const started = await api(server.baseUrl, 'POST', '/api/exports', { scope: 'study_session', id: scheduled.id, format: 'csv' });
    assert.equal(started.status, 202, started.text);
    const early = await api(server.baseUrl, 'GET', started.json.file);
    assert.equal(early.status, 409, `the file while the export runs: ${early.status}`);
    assert.equal(early.json.error, `export ${started.json.id} is still running`);
    const progress = [];
    const done = await waitFor(async () => {
      const j = (await api(server.baseUrl, 'GET', started.json.url)).json;
      progress.push(j.rows_done);
      return j.state !== 'running' ? j : null;
    }, TEST_HANG_MS, 'the large export to finish', 100);
    assert.equal(done.state, 'done', JSON.stringify(done));
    assert.ok(done.rows_total >= rows, `${done.rows_total} rows`);
    assert.ok(progress.some((p) => p > 0 && p < done.rows_total), `progress seen while running: ${progress.slice(0, 5)}…`);
    assert.ok(progress.every((p, i) => i === 0 || p >= progress[i - 1]), 'progress never goes back');
    const file = await api(server.baseUrl, 'GET', done.file);
    assert.equal(file.status, 200);
    const local = path.join(server.tmp, 'large.zip');
    fs.writeFileSync(local, file.bytes);
    const odometry = dataLines(unzip(local, 'odometry.csv'));
    assert.equal(odometry.length, rows);
    assert.match(odometry.at(-1), new RegExp(`^${live.id},${rows},`));
  });
});
