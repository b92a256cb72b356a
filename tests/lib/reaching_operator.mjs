// A scripted operator for catching studies: over the console WebSocket it
// says "ready" when the run waits for it, holds the can at home (the
// console's armHome) until a trial runs, then
// reaches along a known minimum-jerk path — trial k to one of four corners,
// 0.15 s after "go", in 0.4 s — holds there until the trial ends and goes
// home again. Targets go at 60 Hz with source "script".

import assert from 'node:assert/strict';
import WebSocket from 'ws';
import { api, HANG_MS, operatorUrl, TEST_HANG_MS, waitFor } from './stack.mjs';

export const HOME = [0.45, -0.1, 1.4];
export const REACH_DELAY_S = 0.15;
export const REACH_S = 0.4;
export const reachGoal = (k) => [HOME[0], HOME[1] + (k % 2 ? 0.2 : -0.2), HOME[2] + (k % 4 < 2 ? 0.15 : -0.1)];
const mj = (tau) => (tau <= 0 ? 0 : tau >= 1 ? 1 : tau ** 3 * (10 - 15 * tau + 6 * tau ** 2));
const lerp = (a, b, f) => a.map((v, i) => v + f * (b[i] - v));

// One subject's protocol of `system`: one practice throw, then trials - 1 recorded.
export const reachingProtocol = (trials, system = 'A') => ({
  format: 'leadtime-protocol 1', name: 'reaching', task: 'catching',
  launcher_pattern: 'shared/data/throw-patterns/catching-window.throws', counterbalance: false,
  conditions: [{ system, practice_trials: 1, recorded_sets: 1, trials_per_set: trials - 1, pause_s: 0, pause_message: 'Rest' }],
});

// Makes a live catching session, starts the study session in it and operates until it completes.
export async function runReachingSession(server, studySessionId, name = 'reaching') {
  const session = (await api(server.baseUrl, 'POST', '/api/sessions', { name })).json;
  await waitFor(async () => (await api(server.baseUrl, 'GET', `/api/sessions/${session.id}`)).json.catching?.arm?.measured_joints_rad,
    HANG_MS, 'the arm to report');
  const ws = new WebSocket(operatorUrl(server.wsUrl, session));
  await new Promise((resolve, reject) => { ws.once('open', resolve); ws.once('error', reject); });
  let running = null;  // {k, since}
  let readySent = false;
  let k = 0;
  ws.on('message', (data) => {
    const f = JSON.parse(data.toString());
    if (f.type !== 'state' || !f.trial) return;
    // Ready once the run waits for it (no trial starts before).
    if (f.trial.state === 'waiting_ready' && !readySent) {
      ws.send(JSON.stringify({ type: 'ready' }));
      readySent = true;
    }
    if (f.trial.state === 'running' && !running) running = { k: k++, since: performance.now() };
    if (f.trial.state !== 'running') running = null;
  });
  let seq = 0;
  const timer = setInterval(() => {
    const base = running ? lerp(HOME, reachGoal(running.k), mj(((performance.now() - running.since) / 1000 - REACH_DELAY_S) / REACH_S)) : HOME;
    ws.send(JSON.stringify({ type: 'arm_target', seq: ++seq, client_time_ms: performance.now(), base_m: base, source: 'script' }));
  }, 1000 / 60);
  try {
    assert.equal((await api(server.baseUrl, 'POST', `/api/study-sessions/${studySessionId}/start`, { session_id: session.id })).status, 200);
    await waitFor(async () => (await api(server.baseUrl, 'GET', `/api/study-sessions/${studySessionId}`)).json.state === 'completed',
      TEST_HANG_MS, 'the study session to complete');
  } finally {
    clearInterval(timer);
    ws.close();
  }
  await waitFor(async () => (await api(server.baseUrl, 'GET', '/api/health')).json.recorder.pending === 0, HANG_MS, 'the recorder to drain');
  return session;
}
