// The haptic bridge's WebSocket against the real server: hello, 1 kHz device
// frames answered by handle frames, the handle driving the robot, one bridge
// at a time, bad input named and refused.

import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import crypto from 'node:crypto';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import WebSocket from 'ws';
import { ChildProcess } from '../lib/processes.mjs';
import { api, HANG_MS, operatorUrl, serverBinary, startStack, waitFor } from '../lib/stack.mjs';
import { deviceFrame, parseHandleFrame, HANDLE_ACTIVE } from '../lib/bridge_wire.mjs';

const hello = { type: 'hello', device: 'sim', name: 'test bridge', force_limit_n: 12, rate_hz: 1000 };

// Opens the bridge socket and resolves with it and a log of what came back.
function openBridge(url) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(url, { perMessageDeflate: false });
    const log = { texts: [], handles: [], closed: null };
    ws.on('message', (data, isBinary) => {
      if (isBinary) log.handles.push(parseHandleFrame(data));
      else log.texts.push(JSON.parse(data.toString()));
    });
    ws.on('close', (code, reason) => { log.closed = { code, reason: reason.toString() }; });
    ws.once('open', () => resolve({ ws, log }));
    ws.once('error', reject);
  });
}

describe('haptic bridge WebSocket', () => {
  let stack;
  let session;

  before(async () => {
    stack = await startStack();
    session = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'haptics test' })).json;
  });

  after(async () => {
    await stack?.stop();
  });

  test('carries over 1000 device/handle exchanges a second, and the handle drives the robot', async () => {
    const { ws, log } = await openBridge(operatorUrl(stack.wsUrl, session, '/haptics'));
    ws.send(JSON.stringify(hello));
    await waitFor(() => log.texts.length > 0, HANG_MS, 'the welcome');
    assert.equal(log.texts[0].type, 'welcome', JSON.stringify(log.texts[0]));
    assert.equal(log.texts[0].session_id, session.id);

    // Ping-pong: each handle frame answered by the next device frame, holding
    // the handle at 1 m/s straight ahead (y = kv · v, kv = 0.05 m per m/s).
    let seq = 0;
    const send = () => ws.send(deviceFrame({ seq: ++seq, position: [0, 0.05, 0] }));
    ws.on('message', (_d, isBinary) => { if (isBinary && seq < 1e9) send(); });
    send();
    // Past the first exchanges, 2 s of them, counted on the server's clock
    // (the handle frames' own stamps).
    await waitFor(() => log.handles.length >= 100, HANG_MS, 'the first 100 exchanges', 20, () => log.handles.length);
    const n0 = log.handles.length;
    const t0 = log.handles[n0 - 1].serverTimeNs;
    await waitFor(() => log.handles.at(-1).serverTimeNs - t0 >= 2_000_000_000n, HANG_MS, '2 s of exchanges on the server\'s clock', 20,
      () => log.handles.length - n0);
    const rate = (log.handles.length - n0) / (Number(log.handles.at(-1).serverTimeNs - t0) / 1e9);
    console.log(`bridge exchanges: ${rate.toFixed(0)} per second`);
    assert.ok(rate >= 1000, `only ${rate.toFixed(0)} exchanges per second`);

    const last = log.handles.at(-1);
    assert.ok(last.flags & HANDLE_ACTIVE);
    assert.ok(Number(last.seq) > 0 && Number(last.seq) <= seq);
    assert.ok(last.stiffness > 0);
    // The coupling holds the virtual handle near the device.
    assert.ok(Math.abs(last.position[1] - 0.05) < 0.01, `handle y ${last.position[1]}`);

    const s = await waitFor(async () => {
      const j = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
      return j.command.speed_mps > 0.9 && j.robot.speed_mps > 0.5 ? j : null;
    }, HANG_MS, 'the handle to drive the robot');
    assert.equal(s.input.source, 'haptic');
    assert.ok(Math.abs(s.command.speed_mps - 1.0) < 0.1, `command ${s.command.speed_mps}`);
    assert.equal(s.haptics.bridge.device, 'sim');
    assert.ok(s.haptics.bridge.device_frames > 1000);
    const loop = s.haptics.loop;
    console.log(`haptic loop: ${loop.rate_hz.toFixed(0)} Hz, period p50 ${loop.period_us.p50} µs, p99 ${loop.period_us.p99} µs, max ${loop.period_us.max.toFixed(0)} µs; realtime ${loop.realtime}`);
    assert.ok(loop.running);
    assert.ok(loop.rate_hz >= 500, `haptic loop at ${loop.rate_hz} Hz`);
    assert.ok(loop.period_us.p50 > 900 && loop.period_us.p50 < 1100, `period p50 ${loop.period_us.p50} µs`);

    // A second bridge is turned away while this one drives.
    const second = await openBridge(operatorUrl(stack.wsUrl, session, '/haptics'));
    second.ws.send(JSON.stringify(hello));
    await waitFor(() => second.log.closed, HANG_MS, 'the second bridge to be closed');
    assert.match(second.log.texts[0].error, /another bridge drives this session/);

    seq = 1e9;  // stop the ping-pong
    ws.close();
    await waitFor(async () => {
      const j = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
      return j.haptics.bridge === null;
    }, HANG_MS, 'the bridge to be detached');
  });

  test('bad hellos and frames are refused with a reason', async () => {
    const url = operatorUrl(stack.wsUrl, session, '/haptics');
    const cases = [
      [JSON.stringify({ ...hello, force_limit_n: -3 }), /force_limit_n/],
      [JSON.stringify({ type: 'hello', device: 'sim', rate_hz: 1000 }), /force_limit_n' is required/],
      [JSON.stringify({ ...hello, colour: 'red' }), /colour/],
      ['{nope', /not valid JSON/],
      [deviceFrame({ seq: 1 }), /hello before any device frame/],
    ];
    for (const [message, reason] of cases) {
      const { ws, log } = await openBridge(url);
      ws.send(message);
      await waitFor(() => log.closed, HANG_MS, `a refusal of ${message}`);
      assert.match(log.texts[0]?.error ?? '', reason, JSON.stringify(log.texts));
    }
    // After a good hello, malformed frames are answered and not acted on.
    const { ws, log } = await openBridge(url);
    ws.send(JSON.stringify(hello));
    await waitFor(() => log.texts.length > 0, HANG_MS, 'the welcome');
    ws.send(deviceFrame({ seq: 1, position: [NaN, 0, 0] }));
    ws.send(Buffer.from([0x4c, 0x42, 1]));
    ws.send(deviceFrame({ seq: 2, position: [50, 0, 0] }));
    await waitFor(() => log.texts.length > 1, HANG_MS, 'an error');
    assert.match(log.texts[1].error, /NaN/);
    assert.equal(log.handles.length, 0);
    ws.close();
  });

  test('the route needs an active session', async () => {
    const res = await new Promise((resolve) => {
      const ws = new WebSocket(`${stack.wsUrl}/ws/sessions/9999/haptics`);
      ws.on('unexpected-response', (_req, r) => resolve(r.statusCode));
      ws.on('error', () => {});
    });
    assert.equal(res, 404);
  });
});

// Without the right to real-time scheduling (not root, no CAP_SYS_NICE) the
// haptics thread says so once and runs at normal priority.
describe('haptics thread without real-time scheduling', () => {
  const canDrop = process.getuid?.() === 0 && spawnSync('setpriv', ['--version']).status === 0;

  test('logs one line and reports realtime false', { skip: canDrop ? false : 'needs root and setpriv to run the server as an unprivileged user' }, async () => {
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'leadtime-nort-'));
    fs.chmodSync(dir, 0o777);
    const key = path.join(dir, 'link.key');
    fs.writeFileSync(key, crypto.randomBytes(32), { mode: 0o644 });
    const server = new ChildProcess('server', 'setpriv', ['--reuid=65534', '--regid=65534', '--clear-groups', serverBinary,
      '--http-port', '0', '--db', path.join(dir, 'test.db'), '--agent', '127.0.0.1:9', '--link-key', key, '--open-practice']);
    try {
      const match = await server.waitForLine(/listening on http:\/\/127\.0\.0\.1:(\d+)/, HANG_MS);
      const baseUrl = `http://127.0.0.1:${match[1]}`;
      const session = (await api(baseUrl, 'POST', '/api/sessions', {})).json;
      // The session's haptics thread runs while a bridge is attached.
      const { ws } = await openBridge(operatorUrl(baseUrl.replace(/^http/, 'ws'), session, '/haptics'));
      ws.send(JSON.stringify(hello));
      const loop = await waitFor(async () => {
        const l = (await api(baseUrl, 'GET', `/api/sessions/${session.id}`)).json.haptics.loop;
        return l.cycles > 200 ? l : null;
      }, HANG_MS, 'the haptic loop to run');
      assert.equal(loop.realtime, false);
      assert.ok(loop.rate_hz >= 500, `haptic loop at ${loop.rate_hz} Hz without real-time scheduling`);
      assert.match(server.stderr, /session \d+ haptics: real-time scheduling \(SCHED_FIFO 80\) not permitted/);
      ws.close();
    } finally {
      await server.stop();
    }
  });
});
