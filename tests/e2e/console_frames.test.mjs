// What a real leadtime-server sends on the console's sockets passes
// docs/console-frames.schema.json as the console compiles it (ajv,
// web/src/frame_schema.js), and the console's own reader takes every frame:
// a driving room with a haptic bridge attached and without, the server's
// answers to bad frames, and the session's replay. The catching room's
// frames are checked the same way where a test already has them:
// tests/e2e/catching.test.mjs (ball, funnel, outcome), tests/api/schedule.test.mjs
// (a study's trial frames and a trial's replay), tests/api/driving_study.test.mjs.

import assert from 'node:assert/strict';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import WebSocket from 'ws';
import { frameProblem, undeclaredFields } from '../../web/src/frame_schema.js';
import { parseServerFrame } from '../../web/src/state_frame.js';
import { deviceFrame } from '../lib/bridge_wire.mjs';
import { api, HANG_MS, operatorUrl, repoRoot, startStack, TEST_HANG_MS, waitFor } from '../lib/stack.mjs';

const officeMap = path.join(repoRoot, 'shared', 'data', 'maps', 'office.map');

// A socket whose every text frame is kept as it came.
async function record(url) {
  const ws = new WebSocket(url, { perMessageDeflate: false });
  const texts = [];
  ws.on('message', (data, isBinary) => { if (!isBinary) texts.push(data.toString()); });
  await new Promise((resolve, reject) => { ws.once('open', resolve); ws.once('error', reject); });
  const frames = () => texts.map((t) => JSON.parse(t));
  return { ws, texts, frames, send: (m) => ws.send(JSON.stringify(m)) };
}

// Every frame passes the whole schema, declares no field the schema does not,
// and passes the console's reader; returns the count of each type.
function assertAllPass(texts) {
  const kinds = {};
  for (const text of texts) {
    const frame = JSON.parse(text);
    assert.equal(frameProblem('', frame), null, text.slice(0, 400));
    assert.deepEqual(undeclaredFields('', frame), [], text.slice(0, 400));
    assert.doesNotThrow(() => parseServerFrame(text), text.slice(0, 400));
    kinds[frame.type] = (kinds[frame.type] ?? 0) + 1;
  }
  return kinds;
}

// The whole session replayed: at 1×, then from the start at 4× for `seconds`.
async function replayOf(stack, sessionId, { seconds = 1 } = {}) {
  // The recorder writes in batches: the replay opens once the first are in.
  const replay = await waitFor(() => record(`${stack.wsUrl}/ws/replay/sessions/${sessionId}?token=${stack.token}`).catch(() => null), HANG_MS, 'a recording to replay', 200);
  await waitFor(() => replay.frames().filter((f) => f.type === 'state').length >= 20, HANG_MS, 'replayed frames');
  replay.send({ type: 'replay', speed: 4, seek_s: 0 });
  replay.send({ type: 'replay', speed: 40 });  // refused: answered with an error frame
  await new Promise((r) => setTimeout(r, seconds * 1000));
  replay.ws.close();
  return replay;
}

describe('console frames from a driving room', () => {
  let stack;

  before(async () => {
    stack = await startStack({ serverArgs: ['--map', officeMap] });
  });

  after(async () => {
    await stack?.stop();
  });

  test('role, scene, state (with a bridge attached and without), error and the replay all pass', { timeout: TEST_HANG_MS }, async () => {
    const session = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'frames' })).json;
    const consoleSocket = await record(operatorUrl(stack.wsUrl, session));
    await waitFor(() => consoleSocket.frames().some((f) => f.type === 'state' && f.link.state === 'up'), HANG_MS, 'the link to come up');
    for (let seq = 1; seq <= 20; seq += 1) {
      consoleSocket.send({ type: 'input', seq, client_time_ms: seq * 33, speed_mps: 0.5, curvature_per_m: 0.3, source: 'script' });
      await new Promise((r) => setTimeout(r, 33));
    }
    consoleSocket.send({ type: 'input', seq: 21, speed_mps: 'fast', curvature_per_m: 0 });
    // A bridge attached for a second: the haptics block names it.
    const bridge = new WebSocket(operatorUrl(stack.wsUrl, session, '/haptics'), { perMessageDeflate: false });
    await new Promise((resolve, reject) => { bridge.once('open', resolve); bridge.once('error', reject); });
    bridge.send(JSON.stringify({ type: 'hello', device: 'sim', name: 'frames test', force_limit_n: 8, rate_hz: 1000 }));
    for (let seq = 1; seq <= 200; seq += 1) {
      bridge.send(deviceFrame({ seq, position: [0, 0.02, 0] }));
      await new Promise((r) => setTimeout(r, 5));
    }
    await waitFor(() => consoleSocket.frames().some((f) => f.haptics?.bridge), HANG_MS, 'the bridge in the frames');
    bridge.close();
    await new Promise((r) => setTimeout(r, 300));
    consoleSocket.ws.close();

    const kinds = assertAllPass(consoleSocket.texts);
    assert.equal(kinds.role, 1);
    assert.equal(kinds.scene, 1);
    assert.ok(kinds.state > 50, `${kinds.state} state frames`);
    assert.ok(kinds.error >= 1, 'the bad input was answered');
    const states = consoleSocket.frames().filter((f) => f.type === 'state');
    assert.ok(states.some((f) => f.haptics.bridge === null) && states.some((f) => f.haptics.bridge !== null));
    assert.ok(states.some((f) => f.debug_ground_truth && f.input.source === 'script'));

    const replay = await replayOf(stack, session.id);
    const replayed = assertAllPass(replay.texts);
    assert.equal(replayed.role, 1);
    assert.equal(replayed.scene, 1);
    assert.ok(replayed.state >= 20, `${replayed.state} replayed frames`);
    assert.ok(replayed.error >= 1, 'the bad replay control was answered');
    assert.ok(replay.frames().every((f) => f.type !== 'state' || (f.replay && f.state_source === 'measured')));
  });
});
