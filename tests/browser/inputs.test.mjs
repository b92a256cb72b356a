// Browser test of the console's inputs against the real server and agent:
// keys and pad drags become input messages with rising sequence numbers and
// client timestamps (seen in the page and in the server's recorded
// operator_inputs), and a gamepad drives only while its dead-man button is
// held (a fake gamepad: headless Chromium has none).

import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import { frameProblem } from '../../web/src/frame_schema.js';
import { browserFixture, holdUntilSent, serverStopMs, waitCommandsFlow, waitReleased } from '../lib/console_page.mjs';
import { query } from '../lib/sqlite.mjs';
import { HANG_MS, SUITE_HANG_MS, TEST_HANG_MS, waitFor } from '../lib/stack.mjs';

const HOLD_MS = 1500;
const MIN_MOTION_MESSAGES = 5;

// Every message the page sent carries the next sequence number and a client
// time that never goes back, and is one docs/console-frames.schema.json
// defines (`at` is the recorder's, not sent).
function assertRisingSequence(sent) {
  assert.ok(sent.length > 0, 'no input messages sent');
  for (const { at, ...m } of sent) assert.equal(frameProblem(`${m.type}_frame`, m), null, `${JSON.stringify(m)} at ${at}`);
  for (let i = 1; i < sent.length; i += 1) {
    assert.equal(sent[i].seq, sent[i - 1].seq + 1, `message ${i}: seq ${sent[i].seq} after ${sent[i - 1].seq}`);
    assert.ok(sent[i].client_time_ms >= sent[i - 1].client_time_ms, `message ${i}: client time ${sent[i].client_time_ms} before ${sent[i - 1].client_time_ms}`);
  }
}

describe('console inputs', { timeout: SUITE_HANG_MS }, () => {
  let stack;
  let page;
  let sessionId;
  const { withLogs, requireSetup, errors } = browserFixture(async (fixture) => {
    stack = await fixture.startStack();
    page = await fixture.openConsole(stack.baseUrl, { gamepad: true });
    sessionId = await page.evaluate(() => window.leadtime.sessionId);
    await waitCommandsFlow(page);
  });

  const sent = () => page.evaluate(() => window.__wire.sent);
  const recorded = () => query(stack.dbPath,
    `SELECT client_seq, client_time_ms, speed_mps, curvature_per_m, source FROM operator_inputs WHERE session_id = ${sessionId} ORDER BY rowid`);

  test('held arrow keys send keyboard input with rising sequence numbers; the server records them in order', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const mark = (await sent()).length;
    // The page's clock on either side of the press: the ramp is timed from it.
    const beforeDown = await page.evaluate(() => performance.now());
    await page.keyboard.down('ArrowUp');
    await page.keyboard.down('ArrowLeft');
    const afterDown = await page.evaluate(() => performance.now());
    await holdUntilSent(page, mark, { minMs: HOLD_MS, minMotion: MIN_MOTION_MESSAGES });
    await page.keyboard.up('ArrowLeft');
    await page.keyboard.up('ArrowUp');
    await waitReleased(page, mark);
    const all = await sent();
    assertRisingSequence(all);
    const mine = all.slice(mark);
    const motion = mine.filter((m) => m.speed_mps > 0);
    console.log(`keys: ${mine.length} messages (${motion.length} with motion), seq ${mine[0].seq}..${mine.at(-1).seq}`);
    // 1.5 s at the 30 Hz input rate is 45 messages; software WebGL on a busy
    // machine can hold the page's timers to a few per second.
    assert.ok(motion.length >= MIN_MOTION_MESSAGES, `only ${motion.length} motion messages in ${HOLD_MS} ms`);
    for (const m of motion) {
      assert.equal(m.source, 'keyboard');
      assert.equal(m.curvature_per_m, 1.5, 'ArrowLeft is +1.5 1/m');
    }
    // Each message's speed is the ramp's (2 m/s² up to 1 m/s: arm_target_parts
    // tests the law) at the page's time of sending, however late a busy page sent it.
    const ramp = (ms) => Math.min(1, (2 * Math.max(0, ms)) / 1000);
    for (const m of motion) {
      const low = ramp(m.client_time_ms - 0.05 - afterDown);
      const high = ramp(m.client_time_ms + 0.05 - beforeDown);
      assert.ok(m.speed_mps >= low - 1e-9 && m.speed_mps <= high + 1e-9,
        `seq ${m.seq} at ${(m.client_time_ms - beforeDown).toFixed(1)} ms after the press: ${m.speed_mps} m/s, the ramp's ${low.toFixed(3)}–${high.toFixed(3)}`);
    }
    for (let i = 1; i < motion.length; i += 1) assert.ok(motion[i].speed_mps >= motion[i - 1].speed_mps, 'the speed never falls while held');
    const last = mine.at(-1);
    assert.equal(last.speed_mps, 0, 'no zero sent after the keys were released');

    // The server's record: the same messages, in the order sent.
    const rows = await waitFor(() => {
      const r = recorded();
      return r.some((row) => row.client_seq === last.seq) && r;
    }, HANG_MS, 'the released keys\' zero in operator_inputs');
    for (let i = 1; i < rows.length; i += 1) assert.ok(rows[i].client_seq > rows[i - 1].client_seq, `recorded seq ${rows[i].client_seq} after ${rows[i - 1].client_seq}`);
    const bySeq = new Map(rows.map((r) => [r.client_seq, r]));
    for (const m of motion) {
      const row = bySeq.get(m.seq);
      assert.ok(row, `message seq ${m.seq} not recorded`);
      assert.equal(row.source, 'keyboard');
      assert.ok(Math.abs(row.speed_mps - m.speed_mps) < 1e-9 && Math.abs(row.client_time_ms - m.client_time_ms) < 1e-6, `recorded ${JSON.stringify(row)} for ${JSON.stringify(m)}`);
    }
  }));

  test('a pad drag sends pad input with rising sequence numbers, and the server says the pad is live', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const mark = (await sent()).length;
    const box = await page.locator('#pad').boundingBox();
    const cx = box.x + box.width / 2;
    const cy = box.y + box.height / 2;
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    await page.mouse.move(cx, cy - box.height * 0.3, { steps: 5 }); // 60 % of the half-height up
    await page.waitForFunction(() => window.leadtime.lastState.input?.source === 'pad' && window.leadtime.lastState.input.live);
    await page.waitForFunction(() => document.querySelector('#live-input').textContent.startsWith('pad'));
    await holdUntilSent(page, mark, { minMs: HOLD_MS, minMotion: MIN_MOTION_MESSAGES });
    await page.mouse.up();
    await waitReleased(page, mark);
    const all = await sent();
    assertRisingSequence(all);
    const mine = all.slice(mark);
    const motion = mine.filter((m) => m.speed_mps > 0);
    console.log(`pad: ${mine.length} messages, ${motion.length} with motion, last speed ${motion.at(-1)?.speed_mps.toFixed(3)} m/s`);
    assert.ok(motion.length >= MIN_MOTION_MESSAGES, `only ${motion.length} motion messages from the pad`);
    for (const m of motion) assert.equal(m.source, 'pad');
    // 0.6 of the half-height, less the 6 % dead zone, of 1 m/s.
    const top = motion.at(-1).speed_mps;
    assert.ok(Math.abs(top - (0.6 - 0.06) / 0.94) < 0.03, `pad speed ${top} m/s, expected about 0.57`);
    assert.equal(mine.at(-1).speed_mps, 0, 'no zero after the pad was released');
    const rows = await waitFor(() => {
      const r = recorded();
      return r.some((row) => row.client_seq === mine.at(-1).seq) && r;
    }, HANG_MS, 'the pad release in operator_inputs');
    assert.ok(rows.filter((r) => r.source === 'pad' && r.speed_mps > 0).length >= motion.length, 'pad messages missing from operator_inputs');
  }));

  test('a gamepad stick without the dead-man button commands nothing; with it, it drives', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    await page.waitForFunction(() => Math.abs(window.leadtime.lastState.command.speed_mps) < 1e-9);
    const mark = (await sent()).length;
    // Full stick forward, button up, for 2 s and 60 state frames (1 s of the
    // server's 60 Hz) at least: watch the server's command.
    const watched = await page.evaluate(async () => {
      Object.assign(window.__pad, { connected: true, axes: [0, -1, 0, 0], pressed: false });
      const speeds = [];
      const until = performance.now() + 2000;
      const states = window.leadtime.statesReceived + 60;
      while (performance.now() < until || window.leadtime.statesReceived < states) {
        speeds.push(window.leadtime.lastState.command.speed_mps);
        await new Promise((r) => setTimeout(r, 50));
      }
      return { speeds, hud: document.querySelector('#input').textContent, gamepad: window.leadtime.gamepad };
    });
    const without = (await sent()).slice(mark);
    console.log(`gamepad without button: ${watched.speeds.length} command samples, max |v| ${Math.max(...watched.speeds.map(Math.abs))}; ${without.length} messages sent; HUD "${watched.hud}"`);
    assert.equal(watched.gamepad.connected, true);
    assert.ok(watched.speeds.length >= 5, `only ${watched.speeds.length} samples of the command`);
    assert.ok(watched.speeds.every((v) => v === 0), `the server commanded ${Math.max(...watched.speeds)} m/s without the dead-man button`);
    assert.ok(without.every((m) => m.speed_mps === 0 && m.curvature_per_m === 0 && m.source !== 'gamepad'), 'motion sent without the dead-man button');
    assert.match(watched.hud, /gamepad: hold A to drive/);

    // Button down: the stick drives at full speed, the server says the gamepad is live.
    const markDown = (await sent()).length;
    await page.evaluate(() => { window.__pad.pressed = true; });
    await page.waitForFunction(() => window.leadtime.lastState.command.speed_mps > 0.5 && window.leadtime.lastState.input?.source === 'gamepad');
    await page.waitForFunction(() => document.querySelector('#live-input').textContent.startsWith('gamepad'));
    const withButton = (await sent()).slice(markDown).filter((m) => m.source === 'gamepad');
    const speed = await page.evaluate(() => window.leadtime.lastState.command.speed_mps);
    console.log(`gamepad with button: server command ${speed.toFixed(3)} m/s, ${withButton.length} gamepad messages`);
    assert.ok(withButton.length > 0 && withButton.every((m) => m.speed_mps === 1 && m.curvature_per_m === 0), JSON.stringify(withButton.slice(0, 3)));

    // Button up with the stick still forward: zero at once (within 3 s of the server's clock).
    const releasedAt = await page.evaluate(() => { window.__pad.pressed = false; return performance.now(); });
    const stopped = await serverStopMs(page, releasedAt);
    console.log(`gamepad button released: server command zero ${stopped.serverMs.toFixed(0)} ms after the zero reached it (${stopped.pageMs.toFixed(0)} ms on the page's clock)`);
    assert.ok(stopped.serverMs <= 3000, `the server commanded zero ${stopped.serverMs} ms after the release reached it`);
    await page.evaluate(() => { window.__pad.connected = false; });
    assertRisingSequence(await sent());
  }));

  test('a driving room gets drive input only, never an arm target, and refuses none', () => withLogs(async () => {
    requireSetup();
    const all = await sent();
    assert.deepEqual(all.filter((m) => m.type !== 'input'), []);
    assert.deepEqual(await page.evaluate(() => window.__wire.errors), []);
  }));

  test('shows no errors', () => {
    requireSetup();
    assert.deepEqual(errors, []);
  });
});
