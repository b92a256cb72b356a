// The session WebSocket: state frames at the stream rate, operator input in,
// bad input answered with an error naming the field.

import assert from 'node:assert/strict';
import { after, before, describe, test } from 'node:test';
import WebSocket from 'ws';
import { api, HANG_MS, operatorUrl, startStack, waitFor } from '../lib/stack.mjs';

function open(url) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(url);
    ws.once('open', () => resolve(ws));
    ws.once('error', reject);
    ws.once('unexpected-response', (_req, res) => reject(Object.assign(new Error(`HTTP ${res.statusCode}`), { status: res.statusCode })));
  });
}

describe('session WebSocket', () => {
  let stack;
  let session;

  before(async () => {
    stack = await startStack();
    session = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'ws test' })).json;
  });

  after(async () => {
    await stack?.stop();
  });

  test('streams state frames at 50 Hz or more', async () => {
    const ws = await open(operatorUrl(stack.wsUrl, session));
    const frames = [];
    ws.on('message', (data) => frames.push({ at: performance.now(), frame: JSON.parse(data.toString()) }));
    // 2 s of frames at 60 Hz, the rate counted on the server's clock (the
    // frames' own stamps), which a loaded test machine does not blur.
    const stateFrames = () => frames.filter((f) => f.frame.type === 'state');
    await waitFor(() => stateFrames().length >= 121, HANG_MS, '121 state frames', 50, () => frames.length);
    const counted = stateFrames().slice(1, 121); // the first may have waited for the socket to open
    const count = counted.length - 1;
    const spanS = (Number(counted.at(-1).frame.server_time_ns) - Number(counted[0].frame.server_time_ns)) / 1e9;
    const rate = count / spanS;
    ws.close();
    console.log(`state frames: ${count} in ${spanS.toFixed(2)} s of the server's clock, ${rate.toFixed(1)} Hz`);
    assert.ok(rate >= 50, `state frames at ${rate.toFixed(1)} Hz`);
    const last = frames.at(-1).frame;
    assert.equal(last.type, 'state');
    assert.equal(last.session_id, session.id);
    for (const key of ['x_m', 'y_m', 'heading_rad', 'speed_mps', 'turn_rate_radps']) {
      assert.equal(typeof last.robot[key], 'number', key);
    }
    assert.ok(['up', 'down'].includes(last.link.state));
    // State frames' sequence numbers only grow (the role message that opens
    // the socket has none, and is recorded when it comes apart from the upgrade).
    const states = frames.filter((f) => f.frame.type === 'state');
    assert.ok(states.length >= frames.length - 1, `${frames.length - states.length} frames are not state frames`);
    for (let i = 1; i < states.length; ++i) assert.ok(states[i].frame.seq > states[i - 1].frame.seq);
  });

  test('input moves the commanded speed; bad input is answered and ignored', async () => {
    const ws = await open(operatorUrl(stack.wsUrl, session));
    const errors = [];
    let latest = null;
    ws.on('message', (data) => {
      const m = JSON.parse(data.toString());
      if (m.type === 'error') errors.push(m.message);
      else latest = m;
    });
    const send = (m) => ws.send(typeof m === 'string' ? m : JSON.stringify(m));
    send({ type: 'input', seq: 1, client_time_ms: performance.now(), speed_mps: 0.6, curvature_per_m: 0.2, source: 'script' });
    send({ type: 'input', seq: 2, speed_mps: 'fast', curvature_per_m: 0 });
    send('{not json');
    send({ type: 'input', seq: 3, speed_mps: 0.5 });
    send('é');  // valid UTF-8 the parser's message quotes only half of
    const answered = (...patterns) => patterns.every((p) => errors.some((e) => p.test(e)));
    await waitFor(() => answered(/field 'speed_mps' must be a number/, /malformed JSON/, /field 'curvature_per_m' is required/), HANG_MS,
      'the bad input answered', 50, () => errors);
    ws.send(Buffer.from([1, 2, 3]));  // binary
    // Speeds past the robot's limit are clamped, not refused.
    send({ type: 'input', seq: 4, speed_mps: 7, curvature_per_m: 0, source: 'script' });
    await waitFor(() => answered(/binary/) && latest?.command.speed_mps === 1.5, HANG_MS,
      'the binary frame answered and the clamped speed in a state frame', 50, () => ({ errors, command: latest?.command }));
    assert.ok(errors.some((e) => /field 'speed_mps' must be a number/.test(e)), errors.join(' | '));
    assert.ok(errors.some((e) => /malformed JSON/.test(e)), errors.join(' | '));
    assert.ok(errors.some((e) => /field 'curvature_per_m' is required/.test(e)), errors.join(' | '));
    assert.ok(errors.some((e) => /binary/.test(e)), errors.join(' | '));
    assert.equal(latest.type, 'state');
    assert.equal(latest.command.speed_mps, 1.5);
    assert.equal(latest.input.live, true);
    assert.equal(ws.readyState, WebSocket.OPEN);
    ws.close();
  });

  test('a console that stops reading gets the newest state afterwards, not a backlog', async () => {
    const ws = await open(operatorUrl(stack.wsUrl, session));
    const seqs = [];
    ws.on('message', (data) => {
      const m = JSON.parse(data.toString());
      if (m.type === 'state') seqs.push(m.seq);
    });
    await waitFor(() => seqs.length > 0, HANG_MS, 'a first state frame');
    // Stop reading long enough to fill every socket buffer on the way.
    ws._socket.pause();
    await new Promise((r) => setTimeout(r, 6000));
    const before = seqs.length;
    ws._socket.resume();
    await waitFor(() => seqs.length >= before + 30, HANG_MS, '30 frames after resuming', 50, () => seqs.length - before);
    ws.close();
    const after = seqs.slice(before);
    let gap = 0;
    for (let i = 1; i < seqs.length; ++i) gap = Math.max(gap, seqs[i] - seqs[i - 1]);
    console.log(`slow console: ${after.length} frames after resuming, largest sequence gap ${gap}`);
    // About 360 frames were made while it did not read; those the server held back were dropped.
    assert.ok(gap > 30, `largest gap ${gap}: the server queued stale frames instead of dropping them`);
    for (let i = 1; i < seqs.length; ++i) assert.ok(seqs[i] > seqs[i - 1], 'frames stay in order');
  });

  test('an unknown session refuses the upgrade with 404', async () => {
    await assert.rejects(open(`${stack.wsUrl}/ws/sessions/424242`), (e) => e.status === 404);
    await assert.rejects(open(`${stack.wsUrl}/ws/nothing`), (e) => e.status === 404);
  });

  test('ending the session closes its sockets', async () => {
    const ws = await open(operatorUrl(stack.wsUrl, session));
    const closed = new Promise((resolve) => ws.once('close', (code, reason) => resolve({ code, reason: reason.toString() })));
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${session.id}`)).status, 200);
    const c = await closed;
    assert.equal(c.code, 1000);
    assert.equal(c.reason, 'session ended');
  });
});
