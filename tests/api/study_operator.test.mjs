// A study session's live session and its operator, on a real leadtime-server
// and the simulated catching site: started without a session, the server
// makes one with the protocol's τv and link emulation and hands back its
// join link; no trial starts until an operator is connected and ready (the
// console's "ready" or the experimenter's go); the operator leaving aborts
// the trial under way, which is redone, and the run waits; abort and
// completion end the session the start made, so the next subject starts at
// once; a given session must run at the protocol's τv and is left to its
// maker; the join link is re-issued with the old one revoked; and the
// session says what the agent reports as simulated.

import assert from 'node:assert/strict';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { api, HANG_MS, operatorUrl, repoRoot, startStack, TEST_HANG_MS, waitFor } from '../lib/stack.mjs';
import { openReadyOperator } from '../lib/ready_operator.mjs';
import { consentedSubject } from '../lib/subjects.mjs';
import { openSocket, upgradeStatus } from '../lib/socket.mjs';
import { query } from '../lib/sqlite.mjs';

const catchingMap = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');
const TAU_V_MS = 150;  // not the server's default (100 ms); more than it, for a loaded machine

// Automatic catching: the arm catches by itself, so no operator input is needed for a trial to end.
const protocol = (trials, extra = {}) => ({
  format: 'leadtime-protocol 1', name: 'gated', task: 'catching', instruction: 'informed',
  launcher_pattern: 'shared/data/throw-patterns/catching-window.throws', counterbalance: false,
  virtual_delay_ms: TAU_V_MS, link_emulation: 'delay=2ms',
  conditions: [{ system: 'automatic', practice_trials: 0, recorded_sets: 1, trials_per_set: trials, pause_s: 0 }],
  ...extra,
});

describe('a study session\'s live session and its operator', () => {
  let stack;

  before(async () => {
    stack = await startStack({ agentArgs: ['--map', catchingMap], serverArgs: ['--map', catchingMap] });
  });

  after(async () => {
    await stack?.stop();
  });

  async function scheduled(name, definition, subjects = 1) {
    const study = (await api(stack.baseUrl, 'POST', '/api/studies', { name, protocol_definition: definition })).json;
    assert.ok(study.id, JSON.stringify(study));
    const out = [];
    for (let i = 1; i <= subjects; ++i) {
      const subject = (await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject(`P${i}`))).json;
      out.push((await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subject.id })).json);
    }
    return out;
  }
  const trialsOf = (id) => query(stack.dbPath, `SELECT t.id, t.number, t.state, t.redo_of, t.outcome, t.started_at_ns
    FROM trials t JOIN blocks b ON b.id = t.block_id WHERE b.study_session_id = ${id} ORDER BY t.id`);
  const started = (id) => trialsOf(id).filter((t) => t.started_at_ns !== null).length;
  const studySession = async (id) => (await api(stack.baseUrl, 'GET', `/api/study-sessions/${id}`)).json;
  const session = async (id) => (await api(stack.baseUrl, 'GET', `/api/sessions/${id}`)).json;

  // State frames of an observer spanning `seconds` of server time in which every trial row
  // says `state` (none other), from the first that says it: the run had that long to start a
  // trial, had it not been gated.
  async function holdsFor(observer, state, seconds, what) {
    const from = observer.frames.length;
    return waitFor(() => {
      const since = observer.frames.slice(from).filter((f) => f.type === 'state' && f.trial);
      const first = since.findIndex((f) => f.trial.state === state);
      if (first < 0) return null;
      const states = since.slice(first);
      assert.ok(states.every((f) => f.trial.state === state), `${what}: ${[...new Set(states.map((f) => f.trial.state))]}`);
      if (states.length < 2) return null;
      const span = (Number(states.at(-1).server_time_ns) - Number(states[0].server_time_ns)) / 1e9;
      return span >= seconds ? states : null;
    }, HANG_MS, what);
  }

  async function watch(liveId) {
    const link = (await api(stack.baseUrl, 'POST', `/api/sessions/${liveId}/watch-link`, {})).json;
    return openSocket(`${stack.wsUrl}/ws/sessions/${liveId}?watch=${link.watch_token}`);
  }

  test('no trial runs before an operator is connected and ready; one that leaves aborts the trial, which is redone', async () => {
    const [s] = await scheduled('gate', protocol(3));
    const start = await api(stack.baseUrl, 'POST', `/api/study-sessions/${s.id}/start`, {});
    assert.equal(start.status, 200, start.text);
    assert.equal(start.json.state, 'running');
    assert.match(start.json.join_token, /^[0-9a-f]{64}$/);
    assert.equal(start.json.join_url, `/?session=${start.json.session_id}&token=${start.json.join_token}`);
    assert.deepEqual(start.json.operator, { connected: 0, ready: false });
    const liveId = start.json.session_id;
    // The protocol's τv and link, not the server's.
    const live = await session(liveId);
    assert.equal(live.virtual_delay_ms, TAU_V_MS);
    assert.equal(live.provenance.tau_v_ms, TAU_V_MS);
    assert.equal(query(stack.dbPath, `SELECT virtual_delay_ms FROM sessions WHERE id = ${liveId}`)[0].virtual_delay_ms, TAU_V_MS);
    assert.match(JSON.stringify(live.provenance.link), /delay=2ms/);
    await waitFor(async () => (await session(liveId)).catching?.arm?.measured_joints_rad, HANG_MS, 'the arm to report');
    // The go with nobody there is refused, naming why.
    const early = await api(stack.baseUrl, 'POST', `/api/study-sessions/${s.id}/go`, {});
    assert.equal(early.status, 409);
    assert.match(early.json.error, /no operator is connected to session \d+/);

    const observer = await watch(liveId);
    await holdsFor(observer, 'waiting_operator', 3, 'the run to wait 3 s for an operator');
    assert.equal(started(s.id), 0, 'trials started before an operator connected');
    // An observer's ready is refused.
    observer.ws.send(JSON.stringify({ type: 'ready' }));
    await waitFor(() => observer.frames.some((f) => f.type === 'error' && /this console observes/.test(f.message)), HANG_MS, "the observer's ready refused");

    // An operator who has not said ready: still nothing starts.
    const silent = await openSocket(operatorUrl(stack.wsUrl, { id: liveId, join_token: start.json.join_token }));
    await holdsFor(observer, 'waiting_ready', 3, 'the run to wait 3 s for ready');
    assert.equal(started(s.id), 0, 'trials started before ready');
    assert.deepEqual((await studySession(s.id)).operator, { connected: 1, ready: false });
    assert.deepEqual(observer.frames.filter((f) => f.type === 'state').at(-1).trial.operator, { connected: 1, ready: false });

    // The experimenter's go: the first trial runs.
    const go = await api(stack.baseUrl, 'POST', `/api/study-sessions/${s.id}/go`, {});
    assert.equal(go.status, 200, go.text);
    assert.deepEqual(go.json.operator, { connected: 1, ready: true });
    await waitFor(() => trialsOf(s.id).some((t) => t.state === 'running'), HANG_MS, 'a trial to run after go');
    const cut = trialsOf(s.id).find((t) => t.state === 'running');

    // The operator leaves mid-trial: that trial is aborted at once and a new row runs it again.
    silent.ws.close();
    await waitFor(() => trialsOf(s.id).find((t) => t.id === cut.id).state === 'aborted', 5000, 'the cut trial to be aborted');
    const rows = trialsOf(s.id);
    assert.equal(JSON.parse(rows.find((t) => t.id === cut.id).outcome).aborted, 'the operator left');
    const again = rows.find((t) => t.redo_of === cut.id);
    assert.ok(again, 'a new row runs the aborted trial again');
    assert.equal(again.number, cut.number);
    assert.equal(again.state, 'pending');
    assert.deepEqual((await studySession(s.id)).operator, { connected: 0, ready: false });
    const startedWhenLeft = started(s.id);
    await holdsFor(observer, 'waiting_operator', 3, 'the run to wait again for an operator');
    assert.equal(started(s.id), startedWhenLeft, 'no trial started while nobody operated');
    assert.equal(trialsOf(s.id).filter((t) => t.state === 'running').length, 0);

    // An operator that says ready: the study completes, every planned trial once.
    const operator = await openReadyOperator(stack.wsUrl, { id: liveId, join_token: start.json.join_token });
    const done = await waitFor(async () => {
      const j = await studySession(s.id);
      return j.state === 'completed' ? j : null;
    }, TEST_HANG_MS, 'the study session to complete');
    assert.deepEqual(done.progress, { trials: 3, completed: 3 });
    assert.equal(operator.seen.readies, 1);
    assert.equal(done.operator, null);
    const end = trialsOf(s.id);
    assert.equal(end.filter((t) => t.state === 'completed').length, 3);
    assert.equal(end.filter((t) => t.state === 'aborted').length, 1);
    // Completion ended the session the start made: its consoles closed, the agent free.
    assert.equal((await session(liveId)).status, 'ended');
    assert.equal((await operator.closed).code, 1000);
    observer.ws.close();
  });

  test('abort ends the session the start made: the next subject starts at once', async () => {
    const [first, second] = await scheduled('one after another', protocol(2), 2);
    const a = await api(stack.baseUrl, 'POST', `/api/study-sessions/${first.id}/start`, {});
    assert.equal(a.status, 200, a.text);
    const operator = await openReadyOperator(stack.wsUrl, a.json);
    await waitFor(async () => (await studySession(first.id)).operator?.ready, HANG_MS, 'the operator to be ready');
    // While the first runs, the agent is its session's: a second start is refused, naming that session.
    const busy = await api(stack.baseUrl, 'POST', `/api/study-sessions/${second.id}/start`, {});
    assert.equal(busy.status, 409);
    assert.match(busy.json.error, new RegExp(`already driven by active session ${a.json.session_id}`));
    assert.equal((await studySession(second.id)).state, 'scheduled');
    const aborted = await api(stack.baseUrl, 'POST', `/api/study-sessions/${first.id}/abort`, {});
    assert.equal(aborted.json.state, 'aborted');
    assert.equal((await session(a.json.session_id)).status, 'ended');
    assert.equal((await operator.closed).code, 1000);
    const b = await api(stack.baseUrl, 'POST', `/api/study-sessions/${second.id}/start`, {});
    assert.equal(b.status, 200, b.text);
    assert.notEqual(b.json.session_id, a.json.session_id);
    assert.equal((await api(stack.baseUrl, 'POST', `/api/study-sessions/${second.id}/abort`, {})).status, 200);
    assert.equal((await session(b.json.session_id)).status, 'ended');
    assert.equal((await api(stack.baseUrl, 'GET', '/api/sessions')).json.sessions.filter((x) => x.status === 'active').length, 0);
  });

  test('a given session must run at the protocol\'s τv, and is left to its maker, uninformed, after an abort', async () => {
    const [wrong] = await scheduled('given, other τv', protocol(2));
    const made = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'made by hand' })).json;
    assert.equal(made.virtual_delay_ms, 100);
    const refused = await api(stack.baseUrl, 'POST', `/api/study-sessions/${wrong.id}/start`, { session_id: made.id });
    assert.equal(refused.status, 409);
    assert.match(refused.json.error, new RegExp(`session ${made.id} runs at τv 100 ms but protocol 'gated' asks for ${TAU_V_MS} ms: start without session_id`));
    assert.equal((await studySession(wrong.id)).state, 'scheduled');
    assert.equal((await session(made.id)).status, 'active', 'the refused start leaves the session as it was');

    // At the protocol's τv (100 ms here), uninformed.
    const [given] = await scheduled('given', protocol(3, { virtual_delay_ms: 100, instruction: 'uninformed', link_emulation: undefined }));
    const ok = await api(stack.baseUrl, 'POST', `/api/study-sessions/${given.id}/start`, { session_id: made.id });
    assert.equal(ok.status, 200, ok.text);
    assert.equal(ok.json.session_id, made.id);
    assert.equal(ok.json.join_token, undefined, 'the join link of a given session stays with its maker');
    const operator = await openReadyOperator(stack.wsUrl, made);
    await waitFor(() => trialsOf(given.id).some((t) => t.state === 'running'), HANG_MS, 'a trial to run');
    assert.equal((await session(made.id)).catching.informed, false);
    assert.equal((await api(stack.baseUrl, 'POST', `/api/study-sessions/${given.id}/abort`, {})).status, 200);
    // Released, not ended: still active, its operator still there, the subject's view still uninformed,
    // and the arm held at home rather than catching by itself.
    const released = await waitFor(async () => {
      const j = await session(made.id);
      return j.trial?.state === 'aborted' && j.catching.arm.mode === 'home' ? j : null;
    }, HANG_MS, 'the released session to hold the arm home', 50, async () => (await session(made.id)).catching?.arm?.mode);
    assert.equal(released.status, 'active');
    assert.equal(released.operator.connected, 1);
    assert.equal(released.catching.informed, false);
    assert.equal(operator.ws.readyState, operator.ws.OPEN);
    await operator.close();
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${made.id}`)).status, 200);
  });

  test('the join link is re-issued: the old one revoked, its operators closed; the session says the robot is simulated', async () => {
    const made = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'links' })).json;
    const link = await api(stack.baseUrl, 'GET', `/api/sessions/${made.id}/join-link`);
    assert.deepEqual(link.json, { session_id: made.id, join_token: made.join_token, join_url: made.join_url });
    assert.equal((await api(stack.baseUrl, 'GET', `/api/sessions/${made.id}/join-link`, undefined, { token: null })).status, 401);
    const operator = await openSocket(operatorUrl(stack.wsUrl, made));
    const closed = new Promise((resolve) => operator.ws.once('close', (code, reason) => resolve({ code, reason: reason.toString() })));
    const fresh = await api(stack.baseUrl, 'POST', `/api/sessions/${made.id}/join-link`, {});
    assert.equal(fresh.status, 201, fresh.text);
    assert.notEqual(fresh.json.join_token, made.join_token);
    assert.equal(fresh.json.join_url, `/?session=${made.id}&token=${fresh.json.join_token}`);
    const { code, reason } = await closed;
    assert.equal(code, 1008);
    assert.match(reason, /the join link was re-issued/);
    assert.ok(operator.frames.some((f) => f.type === 'error' && /re-issued/.test(f.message)));
    assert.equal(await upgradeStatus(operatorUrl(stack.wsUrl, made)), 403);
    assert.equal(await upgradeStatus(operatorUrl(stack.wsUrl, { id: made.id, join_token: fresh.json.join_token })), 101);
    // What the simulated agent reports: the arm and the ball are simulations.
    const reported = await waitFor(async () => {
      const j = await session(made.id);
      return j.simulated?.arm !== null && j.simulated?.ball !== null ? j : null;
    }, HANG_MS, 'the agent to report its arm and ball');
    assert.equal(reported.simulated_robot, true);
    assert.deepEqual(reported.simulated, { odometry: null, arm: true, ball: true });
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${made.id}`)).status, 200);
    assert.equal((await session(made.id)).simulated_robot, null);
    assert.equal((await api(stack.baseUrl, 'POST', `/api/sessions/${made.id}/join-link`, {})).status, 409);
    assert.equal((await api(stack.baseUrl, 'GET', '/api/sessions/999999/join-link')).status, 404);
  });
});
