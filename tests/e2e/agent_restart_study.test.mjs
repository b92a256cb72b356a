// A catching study whose agent is killed mid-study and started again: the
// link comes back by itself, the server reconciles the throw numbering with
// the new agent (which counts its throws from one), the trial in progress is
// aborted, and the study goes on: throws fire again and later trials complete.

import assert from 'node:assert/strict';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { api, repoRoot, startAgent, startServer, tempDir, waitFor } from '../lib/stack.mjs';
import { openReadyOperator } from '../lib/ready_operator.mjs';
import { consentedSubject } from '../lib/subjects.mjs';
import { query } from '../lib/sqlite.mjs';

const catchingMap = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');
const trials = 6;
const protocol = {
  format: 'leadtime-protocol 1', name: 'restart', task: 'catching',
  launcher_pattern: 'shared/data/throw-patterns/catching-window.throws', counterbalance: false,
  conditions: [{ system: 'automatic', recorded_sets: 1, trials_per_set: trials, pause_s: 0 }],
};

describe('agent restart during a catching study', () => {
  const dir = tempDir();
  let agent;
  let server;

  before(async () => {
    agent = await startAgent({ dir, args: ['--map', catchingMap] });
    server = await startServer({ agentAddress: agent.address, dir, args: ['--map', catchingMap] });
  });

  after(async () => {
    await server?.server.stop();
    await agent?.agent.stop();
  });

  test('after the agent restarts, throws fire again and the later trials complete', async () => {
    const { baseUrl, dbPath } = server;
    const session = (await api(baseUrl, 'POST', '/api/sessions', { name: 'restart study' })).json;
    await waitFor(async () => (await api(baseUrl, 'GET', `/api/sessions/${session.id}`)).json.catching?.arm?.measured_joints_rad,
      15000, 'the arm to report');
    const study = (await api(baseUrl, 'POST', '/api/studies', { name: 'restart', protocol_definition: protocol })).json;
    const person = (await api(baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('R01'))).json;
    const scheduled = (await api(baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: person.id })).json;
    // An operator who says ready: no trial starts before.
    await openReadyOperator(server.wsUrl, session);
    const started = await api(baseUrl, 'POST', `/api/study-sessions/${scheduled.id}/start`, { session_id: session.id });
    assert.equal(started.status, 200, started.text);

    const trialRows = () => query(dbPath, `SELECT t.id, t.state, t.outcome, t.started_at_ns, t.ended_at_ns FROM trials t
      JOIN blocks b ON b.id = t.block_id WHERE b.study_session_id = ${scheduled.id} ORDER BY t.id`);
    const outcomes = () => query(dbPath, `SELECT at_ns, detail FROM events WHERE session_id = ${session.id} AND kind = 'throw_outcome'`);
    // Two trials done, the third running: the agent dies.
    await waitFor(() => trialRows().filter((t) => t.state === 'completed').length >= 2
      && trialRows().some((t) => t.state === 'running'), 30000, 'two trials to complete and a third to start');
    const before = { completed: trialRows().filter((t) => t.state === 'completed').length, outcomes: outcomes().length };
    agent.agent.child.kill('SIGKILL');
    await agent.agent.exited;
    await waitFor(async () => (await api(baseUrl, 'GET', `/api/sessions/${session.id}`)).json.link.state === 'down', 5000,
      'the link to go down');
    const restartedAt = Date.now();
    agent = await startAgent({ dir, port: agent.port, args: ['--map', catchingMap] });

    const link = await waitFor(async () => {
      const s = (await api(baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
      return s.link.state === 'up' ? s.link : null;
    }, 10000, 'the link to come back by itself');
    console.log(`link back ${Date.now() - restartedAt} ms after the agent started again`);
    assert.equal(link.agent_restarts, 1);

    const done = await waitFor(async () => {
      const j = (await api(baseUrl, 'GET', `/api/study-sessions/${scheduled.id}`)).json;
      return j.state === 'completed' ? j : null;
    }, 60000, 'the study session to complete').catch((err) => {
      err.message += `\ntrials: ${JSON.stringify(trialRows())}\nthrow outcomes: ${JSON.stringify(outcomes())}`;
      throw err;
    });
    // Every planned trial completed; the interrupted one was redone in a row of its own.
    assert.equal(done.progress.completed, trials);
    const rows = trialRows();
    assert.equal(rows.filter((t) => t.state === 'completed').length, trials);
    const after = { completed: rows.filter((t) => t.state === 'completed').length - before.completed, outcomes: outcomes().length - before.outcomes };
    console.log(`before the restart: ${before.completed} trials completed, ${before.outcomes} throws; after: ${after.completed} trials, `
      + `${after.outcomes} throws; ${rows.filter((t) => t.state !== 'completed').length} trials not completed (${rows.map((t) => t.state).join(', ')})`);
    assert.ok(after.completed >= trials - before.completed, `${after.completed} trials completed after the restart`);
    assert.ok(after.outcomes >= after.completed, `${after.outcomes} throws fired and finished after the restart`);
    // The trial that was running when the agent died did not complete.
    assert.ok(rows.some((t) => t.state !== 'completed' && t.state !== 'pending'), JSON.stringify(rows));
    // Each completed trial has a throw of its own, numbered on in the session across the restart (in the order run).
    const numbers = rows.filter((t) => t.state === 'completed').sort((a, b) => a.started_at_ns - b.started_at_ns)
      .map((t) => JSON.parse(t.outcome).throw_number);
    assert.equal(new Set(numbers).size, numbers.length, `throw numbers ${numbers}`);
    assert.ok(numbers.every((n, i) => i === 0 || n > numbers[i - 1]), `throw numbers ${numbers}`);
    const s = (await api(baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
    assert.equal(s.link.agent_restarts, 1);
  });
});
