// The disk fills up under a running study, then space comes back: the
// server and its database live on a small tmpfs of the test's own, which a
// filler file fills to the last byte (every write then fails with ENOSPC, as
// on a full disk) and then frees. Needs root to mount the tmpfs; without it
// the test skips and says so.

import assert from 'node:assert/strict';
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { api, repoRoot, startAgent, startServer, tempDir, waitFor } from '../lib/stack.mjs';
import { openReadyOperator } from '../lib/ready_operator.mjs';
import { consentedSubject } from '../lib/subjects.mjs';
import { query } from '../lib/sqlite.mjs';

const TMPFS_SIZE = '96m';
const CHUNK = 1 << 20;

function run(cmd, args) {
  const r = spawnSync(cmd, args, { encoding: 'utf8' });
  return { ok: r.status === 0, out: `${r.stdout}${r.stderr}`.trim() };
}

// A tmpfs at a new folder; why it cannot be made, or null.
function mountTmpfs(dir) {
  if (process.getuid && process.getuid() !== 0) return `needs root to mount a tmpfs (running as uid ${process.getuid()})`;
  const r = run('mount', ['-t', 'tmpfs', '-o', `size=${TMPFS_SIZE}`, 'tmpfs', dir]);
  return r.ok ? null : `cannot mount a tmpfs at ${dir}: ${r.out}`;
}

// Writes `file` until the file system has no byte left; the bytes written.
function fillUp(file) {
  const fd = fs.openSync(file, 'w');
  const chunk = Buffer.alloc(CHUNK, 0x5a);
  let written = 0;
  try {
    for (let size = CHUNK; size >= 1;) {
      try {
        written += fs.writeSync(fd, chunk, 0, size);
      } catch (err) {
        if (err.code !== 'ENOSPC') throw err;
        size = Math.floor(size / 2);
      }
    }
  } finally {
    fs.closeSync(fd);
  }
  return written;
}

// A sqlite3 shell that checkpoints the WAL to an empty file and then holds a
// read transaction on that snapshot (until its stdin ends); again while a
// writer keeps the checkpoint from completing.
async function holdEmptyWal(dbPath) {
  return waitFor(async () => {
    const shell = spawn('sqlite3', ['-cmd', '.timeout 5000', dbPath], { stdio: ['pipe', 'pipe', 'inherit'] });
    let out = '';
    shell.stdout.on('data', (d) => { out += d; });
    shell.stdin.write("PRAGMA wal_checkpoint(TRUNCATE); BEGIN; SELECT 'held', COUNT(*) FROM trials;\n");
    await waitFor(() => /held\|/.test(out), 20000, 'the checkpoint and the read');
    if (out.startsWith('0|')) return shell;
    shell.kill();
    return null;
  }, 30000, 'the WAL checkpointed to nothing and a reader holding it');
}

const map = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');
const protocol = {
  format: 'leadtime-protocol 1', name: 'auto', task: 'catching',
  launcher_pattern: 'shared/data/throw-patterns/catching-window.throws', counterbalance: false,
  conditions: [{ system: 'automatic', practice_trials: 1, recorded_sets: 1, trials_per_set: 3 }],
};

const dir = tempDir();
const skip = mountTmpfs(dir);

test('a full disk stops the study run, paused in the API as on the console; space back: health ok, the run resumes and completes',
  { skip: skip ?? false }, async (t) => {
    const filler = path.join(dir, 'filler');
    let agent;
    let server;
    let reader;
    t.after(async () => {
      reader?.kill();
      fs.rmSync(filler, { force: true });
      await server?.server.stop();
      await agent?.agent.stop();
      run('umount', [dir]);
    });
    // One folder for both, so they share the link key.
    agent = await startAgent({ dir, args: ['--map', map] });
    server = await startServer({ dir, agentAddress: agent.address, args: ['--map', map] });
    const health = async () => (await api(server.baseUrl, 'GET', '/api/health')).json;
    const study = (await api(server.baseUrl, 'POST', '/api/studies', { name: 'full', protocol_definition: protocol })).json;
    const subject = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('S1'))).json;
    const s = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subject.id })).json;
    const live = (await api(server.baseUrl, 'POST', '/api/sessions', { name: 'study' })).json;
    await waitFor(async () => (await api(server.baseUrl, 'GET', `/api/sessions/${live.id}`)).json.catching?.arm?.measured_joints_rad,
      10000, 'the arm to report');
    // An operator who says ready: no trial starts before (it stays ready through the stop and the resume).
    await openReadyOperator(server.wsUrl, live);
    const started = await api(server.baseUrl, 'POST', `/api/study-sessions/${s.id}/start`, { session_id: live.id });
    assert.equal(started.status, 200, started.text);
    const trialsOf = () => query(server.dbPath, `SELECT t.id, t.number, t.state, t.redo_of FROM trials t JOIN blocks b ON b.id = t.block_id WHERE b.study_session_id = ${s.id} ORDER BY t.id`);
    await waitFor(() => trialsOf().some((x) => x.state === 'completed'), 20000, 'the first trial to complete');
    const before = await health();
    assert.equal(before.database, 'ok');

    // The disk fills: the recorder's commits fail, and so does the runner's next write. The WAL is
    // emptied to nothing first and a reader then holds that snapshot, so no checkpoint can
    // reset the WAL and no write finds room in a file the disk gave it before.
    reader = await holdEmptyWal(server.dbPath);
    assert.ok(fillUp(filler) > 0);
    const degraded = await waitFor(async () => {
      const h = await health();
      return h.database === 'degraded' ? h : null;
    }, 60000, 'the recorder to report failed commits');
    assert.ok(degraded.recorder.failed_commits > before.recorder.failed_commits);
    assert.match(degraded.recorder.last_error, /full/);
    const stopped = await waitFor(async () => {
      const j = (await api(server.baseUrl, 'GET', `/api/study-sessions/${s.id}`)).json;
      return j.state === 'paused' ? j : null;
    }, 60000, 'the study session to show paused');
    assert.match(stopped.state_reason, /a write to the database failed: .*full/);
    // The console says the same.
    const view = (await api(server.baseUrl, 'GET', `/api/sessions/${live.id}`)).json.trial;
    assert.equal(view.state, 'paused');
    assert.match(view.message, /full/);
    // Resuming while nothing can be written is refused, naming why.
    const early = await api(server.baseUrl, 'POST', `/api/study-sessions/${s.id}/resume`, {});
    assert.equal(early.status, 503, early.text);
    assert.match(early.json.error, /cannot be written/);

    // Space comes back: the queued records are written and health is ok again, the failure kept as history.
    fs.rmSync(filler);
    reader.stdin.end();
    const recovered = await waitFor(async () => {
      const h = await health();
      return h.database === 'ok' && h.recorder.pending === 0 ? h : null;
    }, 60000, 'health to be ok again');
    assert.ok(recovered.recorder.failed_commits >= degraded.recorder.failed_commits);
    assert.match(recovered.recorder.last_error, /full/);
    assert.ok(Date.parse(recovered.recorder.last_error_at) > 0, `last_error_at ${recovered.recorder.last_error_at}`);
    assert.equal(recovered.recorder.dropped, 0);
    assert.ok(recovered.recorder.written > degraded.recorder.written);
    // The pause is written down with its reason, and the experimenter resumes the run.
    await waitFor(() => query(server.dbPath, `SELECT state FROM study_sessions WHERE id = ${s.id}`)[0].state === 'paused',
      5000, 'the pause to be written');
    const resumed = await api(server.baseUrl, 'POST', `/api/study-sessions/${s.id}/resume`, {});
    assert.equal(resumed.status, 200, resumed.text);
    assert.equal(resumed.json.state, 'running');
    const done = await waitFor(async () => {
      const j = (await api(server.baseUrl, 'GET', `/api/study-sessions/${s.id}`)).json;
      return j.state === 'completed' ? j : null;
    }, 90000, 'the resumed study session to complete');
    assert.deepEqual(done.progress, { trials: 4, completed: 4 });
    const per = new Map();
    for (const x of trialsOf()) per.set(x.number, (per.get(x.number) ?? 0) + (x.state === 'completed' ? 1 : 0));
    assert.deepEqual([...per.entries()].sort((a, b) => a[0] - b[0]), [[1, 1], [2, 1], [3, 1], [4, 1]]);
    assert.equal(query(server.dbPath, 'PRAGMA integrity_check')[0].integrity_check, 'ok');
  });
