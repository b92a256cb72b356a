// Browser test of the console's input in a catching room against the real
// server and agent, both with shared/data/maps/catching.map (the agent simulates the
// catching site): a pad drag, held keys and a gamepad (fake: headless
// Chromium has none) send arm_target frames whose base_m follows the mapping
// of web/src/arm_target.js by the numbers, never a drive `input` frame; the
// server takes them (no error frame), reports the operator's target, bounded
// by its virtual walls, in the session's catching block, and goes back to
// automatic catching when the input stops.

import assert from 'node:assert/strict';
import path from 'node:path';
import { describe, test } from 'node:test';
import { frameProblem } from '../../web/src/frame_schema.js';
import { browserFixture, loadConsole, quietWindow } from '../lib/console_page.mjs';
import { api, HANG_MS, repoRoot, SUITE_HANG_MS, TEST_HANG_MS, waitFor } from '../lib/stack.mjs';

const catchingMap = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');
// The can's base at home (shared/data/maps/catching.map's arm on its 0.75 m table) and
// the arm's joint 2, the virtual walls' centre, in the room frame.
const HOME = [0.45, -0.1, 1.4];
const JOINT2 = [0, 0, 1.05];
const OUTER_WALL_M = 0.63;
const MM = 1e-3;
const VIEWPORT = { width: 960, height: 540 }; // the pad clear of the view options
// No test here reads the canvas: a quarter of its pixels (and small eyes for
// the headset) leaves a loaded machine's page more time for its input timers
// and frames (the controller drives only while frames come within 500 ms).
const SCALE = 0.5;

const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

function assertNear(actual, expected, tolerance, what) {
  actual.forEach((v, i) => assert.ok(Math.abs(v - expected[i]) <= tolerance, `${what}: ${JSON.stringify(actual)} not ${JSON.stringify(expected)}`));
}

describe('console input in a catching room', { timeout: SUITE_HANG_MS }, () => {
  let stack;
  let page;
  let sessionId;
  const fixture = browserFixture(async (f) => {
    stack = await f.startStack({ agentArgs: ['--map', catchingMap], serverArgs: ['--map', catchingMap] });
    page = await f.openConsole(stack.baseUrl, { gamepad: true, world: true, viewport: VIEWPORT, deviceScaleFactor: SCALE });
    sessionId = await page.evaluate(() => window.leadtime.sessionId);
    await waitFor(async () => (await session()).catching?.link.arm_commands_sent > 0, HANG_MS, 'arm commands to flow');
  });
  const { withLogs, requireSetup, errors } = fixture;

  const session = async () => (await api(stack.baseUrl, 'GET', `/api/sessions/${sessionId}`)).json;
  const sent = () => page.evaluate(() => window.__wire.sent);
  let lastArm = null;
  const waitArmMode = (mode) => waitFor(async () => {
    const s = await session();
    lastArm = s.catching.arm;
    return s.catching.arm.mode === mode && s;
  }, HANG_MS, `the session's arm in mode ${mode}`, 50, () => lastArm);

  test('the home target is the drawn arm\'s can base; nothing is sent while no input is held', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    assertNear(await page.evaluate(() => window.leadtime.armHome), HOME, 1e-9, 'home target');
    await quietWindow(page, 500);
    assert.deepEqual(await sent(), [], 'an idle console in a catching room sent input');
    assert.equal((await waitArmMode('automatic')).catching.arm.target_m, null);
    assert.match(await page.textContent('#pad'), /up[\s\S]*down/);
  }));

  test('a pad drag to the right edge: arm_target at y − 0.30 m, x and z home; the server bounds it by its walls and has the arm', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const mark = (await sent()).length;
    const box = await page.locator('#pad').boundingBox();
    const cx = box.x + box.width / 2;
    const cy = box.y + box.height / 2;
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    await page.mouse.move(cx + box.width * 0.7, cy, { steps: 5 }); // past the right edge: the knob stops there
    await page.waitForFunction((n) => window.__wire.sent.length >= n + 10, mark);
    const live = await waitArmMode('operator_target');
    await page.waitForFunction(() => window.leadtime.lastState.catching?.arm.mode === 'operator_target');
    await page.waitForFunction(() => document.querySelector('#live-input').textContent.startsWith('pad target'));
    const hud = await page.evaluate(() => ({ catching: document.querySelector('#catching').textContent, live: document.querySelector('#live-input').textContent, input: document.querySelector('#input').textContent }));
    await page.mouse.up();
    const mine = (await sent()).slice(mark);
    const last = mine.at(-1);
    console.log(`pad: ${mine.length} arm_target frames, last ${JSON.stringify(last.base_m)}; server target ${JSON.stringify(live.catching.arm.target_m)}, ${live.catching.link.targets_bounded} bounded; HUD "${hud.catching}" / "${hud.live}" / "${hud.input}"`);
    assert.ok(mine.every((m) => m.type === 'arm_target' && m.source === 'pad'), JSON.stringify(mine.slice(0, 3)));
    assertNear(last.base_m, [HOME[0], HOME[1] - 0.3, HOME[2]], MM, 'pad at the right edge');
    // 0.70 m from joint 2 is beyond the outer wall: the server's target is on it.
    const target = live.catching.arm.target_m;
    assert.ok(Math.abs(distance(target, JOINT2) - OUTER_WALL_M) < MM, `server target ${JSON.stringify(target)} is ${distance(target, JOINT2).toFixed(4)} m from joint 2`);
    assert.ok(target[1] < HOME[1] - 0.15, `server target ${JSON.stringify(target)} not to the operator's right`);
    assert.ok(live.catching.link.targets_bounded > 0);
    assert.match(hud.catching, /arm: operator target/);
    assert.match(hud.live, /^pad target x \+0\.\d\d y -0\.\d\d z \+1\.\d\d m$/);
    assert.match(hud.input, /^target x \+0\.45 y -0\.40 z \+1\.40 m {2}\(pad\)/);

    // Released: nothing more is sent, and after the input timeout the arm is automatic again.
    const releasedAt = Date.now();
    const afterRelease = (await sent()).length;
    const back = await waitArmMode('automatic');
    console.log(`pad released: automatic after ${Date.now() - releasedAt} ms`);
    assert.equal(back.catching.arm.target_m, null);
    assert.ok((await sent()).length <= afterRelease + 1, 'arm targets sent after the pad was released');
    await page.waitForFunction(() => document.querySelector('#live-input').textContent === 'none');
  }));

  test('a held key moves the target at 0.5 m/s from home at each press, up to 0.30 m; x and y stay home', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    // A loaded machine's software rendering may hold the page's timers to a
    // tick or two in the 0.6 s the target takes to its reach: press again
    // (each press starts from home) until enough of the rise was sent.
    const presses = [];
    for (let press = 0; press < 40 && presses.reduce((n, p) => n + p.rising.length, 0) < 4; press += 1) {
      const mark = (await sent()).length;
      await page.keyboard.down('ArrowUp');
      // When the console took the press, on the clock of client_time_ms (a listener of the
      // test's own would run after the console's, later by however long that took).
      const keyDownAt = await page.evaluate(() => window.leadtime.keysHeldSince.forward);
      assert.ok(Number.isFinite(keyDownAt), 'the console holds the key');
      // Held until a target at the reach (home + 0.30 m) was sent.
      await page.waitForFunction(({ n, top }) => window.__wire.sent.slice(n).some((m) => m.base_m[2] > top), { n: mark, top: HOME[2] + 0.3 - 1e-9 });
      await page.keyboard.up('ArrowUp');
      const mine = (await sent()).slice(mark);
      presses.push({ keyDownAt, mine, rising: mine.filter((m) => m.base_m[2] - HOME[2] < 0.3 - 1e-9), top: mine.filter((m) => m.base_m[2] - HOME[2] > 0.3 - 1e-9) });
      await page.waitForFunction(() => window.leadtime.keysHeldSince.forward === undefined); // the console let go
    }
    await waitArmMode('operator_target').catch(() => {}); // it may already be back to automatic
    let num = 0;
    let den = 0;
    for (const { keyDownAt, mine, rising, top } of presses) {
      assert.ok(mine.every((m) => m.type === 'arm_target' && m.source === 'keyboard'), JSON.stringify(mine.slice(0, 3)));
      for (const m of mine) assertNear([m.base_m[0], m.base_m[1]], [HOME[0], HOME[1]], 1e-9, 'x and y');
      // From home at the press, at 0.5 m/s: z = home + 0.5 m/s · (t − press).
      for (const m of rising) {
        const t_s = (m.client_time_ms - keyDownAt) / 1000;
        const expected = HOME[2] + 0.5 * t_s;
        assert.ok(Math.abs(m.base_m[2] - expected) < MM, `z ${m.base_m[2]} ${t_s.toFixed(3)} s after the press, expected ${expected}`);
        num += (m.base_m[2] - HOME[2]) * t_s;
        den += t_s * t_s;
      }
      // Then at the reach, no earlier than the rise allows.
      assert.ok(top.length >= 1, 'the target never reached its 0.30 m reach');
      for (const m of top) {
        assert.ok(Math.abs(m.base_m[2] - (HOME[2] + 0.3)) < 1e-9);
        assert.ok(m.client_time_ms - keyDownAt >= 600 - 2, `at the reach ${m.client_time_ms - keyDownAt} ms after the press`);
      }
    }
    const rising = presses.reduce((n, p) => n + p.rising.length, 0);
    const slope = num / den;
    console.log(`keys: ${presses.length} presses, ${presses.map((p) => p.mine.length).join('+')} frames, ${rising} while rising, fitted ${slope.toFixed(4)} m/s`);
    assert.ok(rising >= 3, `only ${rising} messages while the target rose`);
    assert.ok(Math.abs(slope - 0.5) < 0.005, `the target rose at ${slope} m/s`);
    await waitArmMode('automatic');
  }));

  test('a gamepad places the target only while A is held: left stick y/z, right stick x', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const mark = (await sent()).length;
    await page.evaluate(() => Object.assign(window.__pad, { connected: true, axes: [1, -1, 0, -1], pressed: false }));
    await page.waitForFunction(() => window.leadtime.gamepad.connected);
    await quietWindow(page, 500);
    assert.equal((await sent()).length, mark, 'the gamepad sent targets without its dead-man button');
    await page.evaluate(() => { window.__pad.pressed = true; });
    await page.waitForFunction((n) => window.__wire.sent.length >= n + 5, mark);
    await waitArmMode('operator_target');
    await page.evaluate(() => { window.__pad.pressed = false; });
    const mine = (await sent()).slice(mark);
    assert.ok(mine.every((m) => m.type === 'arm_target' && m.source === 'gamepad'));
    assertNear(mine.at(-1).base_m, [HOME[0] + 0.15, HOME[1] - 0.3, HOME[2] + 0.3], MM, 'full sticks');
    await page.evaluate(() => { window.__pad.connected = false; });
    await waitArmMode('automatic');
  }));

  test('a VR controller with its trigger held: the target is home plus the hand\'s 3D displacement, 1:1 in the room', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const headset = await fixture.newPage({ xr: 'fake', viewport: { width: 640, height: 360 }, deviceScaleFactor: SCALE, xrEye: { width: 100, height: 100 }, label: 'headset' });
    try {
      await loadConsole(headset, stack.baseUrl, { world: true });
      assert.equal(await headset.evaluate(() => window.leadtime.sessionId), sessionId, 'the headset page chose another session');
      await headset.waitForFunction(() => window.leadtime.xr.state === 'ready');
      await headset.locator('#xr-toggle').click();
      await headset.waitForFunction(() => window.leadtime.xr.presenting);
      await headset.evaluate(() => Object.assign(window.__xr.controller, { connected: true, tracked: true, trigger: false, position: [0.2, 1.1, -0.3] }));
      await headset.waitForFunction(() => window.leadtime.xr.controller.connected);
      await quietWindow(headset, 300);
      const wire = () => headset.evaluate(() => window.__wire.sent);
      assert.deepEqual(await wire(), [], 'targets sent without the trigger');
      // The hand 5 cm right, 5 cm up and 5 cm back (the reference space's +Z, the view's −x).
      const expected = [HOME[0] - 0.05, HOME[1] - 0.05, HOME[2] + 0.05];
      // A press the console drops when its frames stall past 500 ms until the
      // trigger is pressed again (web/src/xr_controller_input.js), as a loaded
      // machine's software rendering can make them: press again from the
      // start pose until the moved hand's target was sent three times.
      for (let press = 1; ; press += 1) {
        assert.ok(press <= 30, 'the console dropped every press: its frames kept stalling past 500 ms');
        await headset.evaluate(() => Object.assign(window.__xr.controller, { trigger: false, position: [0.2, 1.1, -0.3] }));
        await headset.waitForFunction(() => !window.leadtime.xr.controller.trigger); // the release seen in a frame
        const frames = await headset.evaluate(() => { window.__xr.controller.trigger = true; return window.__xr.frames; });
        const taken = await headset.waitForFunction((f) => (window.leadtime.xr.controller.start !== null ? 'held' : window.__xr.frames >= f + 4 && 'dropped'), frames);
        if ((await taken.jsonValue()) !== 'held') continue;
        await headset.evaluate(() => { window.__xr.controller.position = [0.25, 1.15, -0.25]; });
        const moved = await headset.waitForFunction((e) => (window.__wire.sent.filter((m) => Math.abs(m.base_m[2] - e[2]) < 1e-6).length >= 3 ? 'sent'
          : window.leadtime.xr.controller.start === null && 'dropped'), expected);
        if ((await moved.jsonValue()) === 'sent') break;
      }
      const live = await waitArmMode('operator_target');
      await headset.evaluate(() => { window.__xr.controller.trigger = false; });
      const mine = await wire();
      const moved = mine.filter((m) => Math.abs(m.base_m[2] - expected[2]) < 1e-6);
      console.log(`VR: ${mine.length} arm_target frames, first ${JSON.stringify(mine[0].base_m)}, moved ${JSON.stringify(moved.at(-1).base_m)}; server target ${JSON.stringify(live.catching.arm.target_m)}`);
      assert.ok(mine.every((m) => m.type === 'arm_target' && m.source === 'xr'), JSON.stringify(mine.slice(0, 3)));
      assertNear(moved.at(-1).base_m, expected, MM, 'the hand\'s displacement');
      // Inside the walls (0.585 m from joint 2), so the server sends it as it came.
      assertNear(live.catching.arm.target_m, expected, MM, 'the server\'s target');
      await waitArmMode('automatic');
      assert.deepEqual(await headset.evaluate(() => window.__wire.errors), []);
    } finally {
      await headset.close().catch(() => {});
    }
  }));

  test('no drive input was sent in the catching room, the server refused nothing, sequence numbers rose', () => {
    requireSetup();
    return withLogs(async () => {
      const all = await sent();
      assert.deepEqual(all.filter((m) => m.type !== 'arm_target'), []);
      for (let i = 1; i < all.length; i += 1) assert.equal(all[i].seq, all[i - 1].seq + 1);
      // Each as docs/console-frames.schema.json defines it (`at` is the recorder's, not sent).
      for (const { at, ...m } of all) assert.equal(frameProblem('arm_target_frame', m), null, `${JSON.stringify(m)} at ${at}`);
      assert.deepEqual(await page.evaluate(() => window.__wire.errors), []);
      assert.deepEqual(errors, []);
    });
  });
});
