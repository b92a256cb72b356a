// Browser test of the console's VR headset mode against the real server and
// agent. Headless Chromium has WebXR but no XR runtime, so a page without
// navigator.xr and one with Chromium's own (no headset) must look and drive
// as before, and a fake headset (tests/lib/console_page.mjs, window.__xr)
// stands in for a real one: three.js's WebXRManager runs its real session
// path on it, the page's render loop on the session's frames, the head pose
// and the controller through the same code a headset would feed. What this
// does not exercise: a real headset's compositor, lenses, timing and its
// controllers' tracking; the eyes here are drawn side by side on the page's
// own canvas.

import assert from 'node:assert/strict';
import { after, before, describe, test } from 'node:test';
import { browserFixture, canvasPixels, framesLater, holdUntilSent, quietWindow, saveScreenshot, serverStopMs, waitCommandsFlow, waitReleased } from '../lib/console_page.mjs';
import { query } from '../lib/sqlite.mjs';
import { HANG_MS, SUITE_HANG_MS, TEST_HANG_MS, waitFor } from '../lib/stack.mjs';

// As in inputs.test.mjs: 1.5 s at the 30 Hz input rate is 45 messages, but
// software WebGL on a busy machine can hold the page's timers to a few per second.
const HOLD_MS = 1500;
const MIN_MOTION_MESSAGES = 5;
const IPD_M = 0.064; // the fake headset's
const XR_EYE = { width: 200, height: 200 }; // the fake headset's, per eye
const XR_VIEWPORT = { width: 800, height: 450 }; // not the fake headset's 400×200, so the two are told apart

const positionOf = (m) => [m[12], m[13], m[14]];
const sub = (a, b) => a.map((v, i) => v - b[i]);
const add = (a, b) => a.map((v, i) => v + b[i]);
const scale = (a, k) => a.map((v) => v * k);
const length = (a) => Math.hypot(...a);

function near3(actual, expected, what, tolerance = 1e-3) {
  const d = length(sub(actual, expected));
  assert.ok(d <= tolerance, `${what}: [${actual.map((v) => v.toFixed(4))}], expected [${expected.map((v) => v.toFixed(4))}] (off by ${d.toFixed(4)} m)`);
}

function near(actual, expected, what, tolerance = 1e-9) {
  assert.ok(Math.abs(actual - expected) <= tolerance, `${what}: ${actual}, expected ${expected}`);
}

// The last frame's XR eyes, the console's (chase) camera and the drawn robot,
// read in one go so they belong to the same frame.
function readView(page) {
  return page.evaluate(() => {
    const debug = window.leadtime.stereoDebug();
    const pose = window.leadtime.drawnPose;
    return { debug, camera: window.leadtime.cameraPosition, robot: [pose.x_m, 0, -pose.y_m], head: window.__xr?.head.position };
  });
}

// Robot-orange pixels in each half of the canvas.
function robotPixelsPerHalf({ width, height, data }) {
  const counts = [0, 0];
  for (let y = 0; y < height; y += 1) {
    for (let x = 0; x < width; x += 1) {
      const i = (y * width + x) * 4;
      const r = data[i];
      const g = data[i + 1];
      const b = data[i + 2];
      if (r > 90 && r > 1.3 * g && g > 1.3 * b) counts[x < width / 2 ? 0 : 1] += 1;
    }
  }
  return counts;
}

describe('console in a VR headset', { timeout: SUITE_HANG_MS }, () => {
  let stack;
  const fixture = browserFixture(async (f) => {
    stack = await f.startStack();
  });
  const { withLogs, requireSetup } = fixture;

  test('without navigator.xr there is no Enter-VR control, and the keys drive as before', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const page = await fixture.openConsole(stack.baseUrl, { xr: 'absent', label: 'no-xr' });
    try {
      await waitCommandsFlow(page);
      const xr = await page.evaluate(() => ({ hasXr: 'xr' in navigator, status: window.leadtime.xr, debug: window.leadtime.stereoDebug() }));
      console.log(`no WebXR: state ${xr.status.state} (${xr.status.reason})`);
      assert.equal(xr.hasXr, false);
      assert.equal(xr.status.state, 'absent');
      assert.equal(xr.status.presenting, false);
      assert.equal(xr.debug.xr, false);
      assert.equal(await page.locator('#xr-toggle').isHidden(), true, 'an Enter-VR control is shown without WebXR');

      const mark = await page.evaluate(() => window.__wire.sent.length);
      await page.keyboard.down('ArrowUp');
      await holdUntilSent(page, mark, { minMs: HOLD_MS, minMotion: MIN_MOTION_MESSAGES });
      await page.keyboard.up('ArrowUp');
      await waitReleased(page, mark);
      const mine = await page.evaluate((n) => window.__wire.sent.slice(n), mark);
      const motion = mine.filter((m) => m.speed_mps > 0);
      assert.ok(motion.length >= MIN_MOTION_MESSAGES, `only ${motion.length} keyboard motion messages`);
      assert.ok(motion.every((m) => m.source === 'keyboard'), JSON.stringify(motion.slice(0, 3)));
      assert.equal(mine.at(-1).speed_mps, 0, 'no zero after the key was released');
    } finally {
      await page.close();
    }
  }));

  test('with WebXR but no headset (Chromium\'s own navigator.xr) the control stays hidden', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const page = await fixture.openConsole(stack.baseUrl, { label: 'no-headset' });
    try {
      await page.waitForFunction(() => window.leadtime.xr.reason !== null); // isSessionSupported answered
      const status = await page.evaluate(() => window.leadtime.xr);
      console.log(`no headset: state ${status.state} (${status.reason})`);
      assert.equal(status.state, 'unsupported');
      assert.equal(await page.locator('#xr-toggle').isHidden(), true);
      assert.equal(await page.locator('#error').isHidden(), true);
    } finally {
      await page.close();
    }
  }));

  describe('with a (fake) headset', () => {
    let page;
    let sessionId;
    let pageError = null;

    before(() => withLogs(async () => {
      requireSetup();
      page = await fixture.openConsole(stack.baseUrl, { xr: 'fake', viewport: XR_VIEWPORT, query: '?stereo=side-by-side', label: 'headset' });
      sessionId = await page.evaluate(() => window.leadtime.sessionId);
      await waitCommandsFlow(page);
    }).catch((err) => {
      pageError = err;
    }), { timeout: TEST_HANG_MS });

    after(async () => {
      if (page) await page.close().catch(() => {});
    });

    function requirePage() {
      requireSetup();
      if (pageError) throw new Error(`headset page failed: ${pageError.message}`);
    }

    const sent = () => page.evaluate(() => window.__wire.sent);
    const button = () => page.locator('#xr-toggle');

    test('the Enter-VR control appears; a failed start is shown in the HUD, not thrown', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
      requirePage();
      await page.waitForFunction(() => window.leadtime.xr.state === 'ready');
      assert.equal(await button().isVisible(), true);
      assert.equal((await button().textContent()).trim(), 'Enter VR');
      const debug = await page.evaluate(() => window.leadtime.stereoDebug());
      assert.equal(debug.mode, 'side-by-side');
      assert.equal(debug.xr, false);
      assert.ok(debug.eyes, 'side by side draws two eyes');

      await page.evaluate(() => { window.__xr.failNext = 'the headset is in use'; });
      await button().click();
      await page.waitForFunction(() => !document.querySelector('#error').hidden);
      const problem = await page.textContent('#error');
      console.log(`failed start: HUD says "${problem}"`);
      assert.match(problem, /VR did not start: the headset is in use/);
      assert.equal(await page.evaluate(() => window.leadtime.xr.state), 'ready');
      assert.equal((await button().textContent()).trim(), 'Enter VR');
    }));

    test('Enter VR starts an immersive-vr session with local-floor asked for; the render loop runs on its frames', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
      requirePage();
      await button().click();
      await page.waitForFunction(() => window.leadtime.xr.presenting);
      const { requests, status } = await page.evaluate(() => ({ requests: window.__xr.requests, status: window.leadtime.xr }));
      const request = requests.at(-1);
      assert.equal(request.mode, 'immersive-vr');
      assert.deepEqual(request.init, { optionalFeatures: ['local-floor'] });
      assert.equal(request.userActivation, true, 'requested outside the click');
      assert.equal(status.referenceSpace, 'local-floor');
      assert.equal((await button().textContent()).trim(), 'Exit VR');
      assert.equal(await page.locator('#error').isHidden(), true, 'the failed start is still shown');

      await framesLater(page, 3);
      const before = await page.evaluate(() => ({ xr: window.__xr.frames, drawn: window.leadtime.framesRendered }));
      await framesLater(page, 10);
      const later = await page.evaluate(() => ({ xr: window.__xr.frames, drawn: window.leadtime.framesRendered }));
      console.log(`in VR: ${later.drawn - before.drawn} frames drawn, ${later.xr - before.xr} session frames`);
      assert.equal(later.drawn - before.drawn, later.xr - before.xr, 'frames drawn outside the session\'s frame loop');

      const { debug } = await readView(page);
      assert.equal(debug.xr, true);
      assert.equal(debug.mode, 'side-by-side', 'the chosen mode is kept for after the session');
      assert.deepEqual(debug.canvas, { width: 2 * XR_EYE.width, height: XR_EYE.height, pixelRatio: 1 }, 'the canvas is not the headset layer\'s size');
      assert.deepEqual(debug.eyes.left.viewport, { x: 0, y: 0, ...XR_EYE });
      assert.deepEqual(debug.eyes.right.viewport, { x: XR_EYE.width, y: 0, ...XR_EYE });
      // The headset's projection, not the stereo rig's.
      near(debug.eyes.left.projectionMatrix[5], 1, 'left eye projection [1][1] (90° field of view)', 1e-6);
      const halves = robotPixelsPerHalf(await canvasPixels(page));
      console.log(`robot pixels in the left and right eye: ${halves.join(', ')}`);
      assert.ok(halves[0] > 30 && halves[1] > 30, `the robot is not drawn in both eyes: ${halves}`);
      await saveScreenshot(page, 'xr'); // the canvas at the fake layer's size, stretched
    }));

    test('the head looks around from the chase camera: its start pose there, its motion moving the view', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
      requirePage();
      // The chase camera is 3.2 m straight behind the drawn robot, so in one
      // frame the robot's direction from it is its horizontal forward. (The
      // camera is never quite still: it swings behind the predicted heading,
      // which the agent's simulated noise keeps moving by a few mrad.)
      const eyes = (view) => {
        const eyeL = positionOf(view.debug.eyes.left.matrixWorld);
        const eyeR = positionOf(view.debug.eyes.right.matrixWorld);
        const ahead = sub(view.robot, view.camera);
        ahead[1] = 0;
        const forward = scale(ahead, 1 / length(ahead));
        return { eyeL, eyeR, middle: scale(add(eyeL, eyeR), 0.5), forward, rightward: [-forward[2], 0, forward[0]] };
      };
      const start = await readView(page);
      const s = eyes(start);
      console.log(`head at start: eyes' middle [${s.middle.map((v) => v.toFixed(3))}], chase camera [${start.camera.map((v) => v.toFixed(3))}]`);
      near3(s.middle, start.camera, 'the starting head vs the chase camera');
      near3(sub(s.eyeR, s.eyeL), scale(s.rightward, IPD_M), 'the eyes\' baseline vs the camera\'s right');

      // 0.3 m up and 0.5 m forward in the room.
      await page.evaluate(() => {
        const p = window.__xr.head.position;
        window.__xr.head.position = [p[0], p[1] + 0.3, p[2] - 0.5];
      });
      await framesLater(page, 3);
      const moved = await readView(page);
      const m = eyes(moved);
      near3(m.middle, add(add(moved.camera, [0, 0.3, 0]), scale(m.forward, 0.5)), 'the moved head');
    }));

    test('the controller drives only while its trigger is held, with eq. 3.1\'s numbers, as source xr', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
      requirePage();
      const cameraBefore = (await readView(page)).camera;
      // Tracked, 5 cm forward of where it appeared, no trigger: nothing.
      const mark = (await sent()).length;
      await page.evaluate(() => Object.assign(window.__xr.controller, { connected: true, tracked: true, trigger: false, position: [0.2, 1.1, -0.3] }));
      await page.waitForFunction(() => window.leadtime.xr.controller.connected);
      await page.evaluate(() => { window.__xr.controller.position = [0.2, 1.1, -0.35]; });
      await quietWindow(page, 1000);
      const idle = await page.evaluate(() => ({ xr: window.leadtime.xr.controller, hud: document.querySelector('#input').textContent, speed: window.leadtime.lastState.command.speed_mps }));
      const without = (await sent()).slice(mark);
      console.log(`controller without trigger: ${without.length} messages; HUD "${idle.hud}"`);
      assert.deepEqual(idle.xr.pose.position, [0.2, 1.1, -0.35]);
      assert.equal(idle.xr.pose.orientation.length, 4, 'the 6-DOF pose has an orientation quaternion');
      assert.equal(idle.xr.driving, false);
      assert.ok(without.every((m) => m.source !== 'xr' && m.speed_mps === 0 && m.curvature_per_m === 0), JSON.stringify(without.filter((m) => m.source === 'xr').slice(0, 3)));
      assert.equal(idle.speed, 0);
      assert.match(idle.hud, /VR: hold the trigger to drive/);

      // Trigger down here, then 2 cm forward and 1 cm left: 0.4 m/s, +1 1/m.
      const markDown = (await sent()).length;
      await page.evaluate(() => Object.assign(window.__xr, { maxFrameGapMs: 0, lastFrameAt: null, controller: { ...window.__xr.controller, trigger: true } }));
      await page.waitForFunction(() => window.leadtime.xr.controller.driving);
      await page.evaluate(() => { window.__xr.controller.position = [0.19, 1.1, -0.37]; });
      await page.waitForFunction(() => window.leadtime.lastState.input?.source === 'xr' && window.leadtime.lastState.input.live
        && window.leadtime.lastState.command.speed_mps > 0.3);
      await page.waitForFunction(() => document.querySelector('#live-input').textContent.startsWith('xr'));
      await holdUntilSent(page, markDown, { minMs: HOLD_MS, minMotion: MIN_MOTION_MESSAGES });
      const held = await page.evaluate(() => ({ xr: window.leadtime.xr.controller, hud: document.querySelector('#input').textContent, maxGap: window.__xr.maxFrameGapMs }));
      assert.equal(held.xr.driving, true, `stopped driving while the trigger was held (longest gap between session frames ${held.maxGap} ms)`);
      assert.match(held.hud, /\(xr\) · VR: trigger held/);

      const releasedAt = await page.evaluate(() => { window.__xr.controller.trigger = false; return performance.now(); });
      const stopped = await serverStopMs(page, releasedAt);
      assert.ok(stopped.serverMs <= 3000, `the server commanded zero ${stopped.serverMs} ms after the release reached it`);
      await waitReleased(page, markDown);
      const mine = (await sent()).slice(markDown);
      const motion = mine.filter((m) => m.speed_mps !== 0 || m.curvature_per_m !== 0);
      console.log(`controller with trigger: ${motion.length} motion messages, first ${JSON.stringify(motion[0])}; server command zero ${stopped.serverMs.toFixed(0)} ms after the release reached it (${stopped.pageMs.toFixed(0)} ms on the page's clock); longest gap between session frames while held ${held.maxGap} ms`);
      assert.ok(motion.length >= MIN_MOTION_MESSAGES, `only ${motion.length} motion messages from the controller`);
      for (const m of motion) {
        assert.equal(m.source, 'xr');
        near(m.speed_mps, 0.4, `speed of seq ${m.seq} [m/s]`);
        near(m.curvature_per_m, 1.0, `curvature of seq ${m.seq} [1/m]`);
      }
      const last = mine.at(-1);
      assert.equal(last.speed_mps, 0, 'no zero after the trigger was released');
      assert.equal(last.curvature_per_m, 0);
      assert.deepEqual(Object.keys(last).sort(), ['at', 'client_time_ms', 'curvature_per_m', 'seq', 'source', 'speed_mps', 'type'], 'fields the server does not know');

      const rows = await waitFor(() => {
        const r = query(stack.dbPath, `SELECT client_seq, speed_mps, curvature_per_m, source FROM operator_inputs WHERE session_id = ${sessionId} AND source = 'xr' ORDER BY rowid`);
        return r.some((row) => row.client_seq === last.seq) && r;
      }, HANG_MS, 'the trigger release in operator_inputs');
      assert.ok(rows.filter((r) => Math.abs(r.speed_mps - 0.4) < 1e-9 && Math.abs(r.curvature_per_m - 1) < 1e-9).length >= motion.length, 'xr messages missing from operator_inputs');

      // The view rode along: the chase camera followed the robot, and the
      // (still moved) head with it.
      await page.waitForFunction(() => Math.abs(window.leadtime.lastState.robot.speed_mps) < 0.02);
      // The chase camera's heading eases behind the robot's, over 1.5 s and some renders.
      await Promise.all([page.waitForTimeout(1500), framesLater(page, 10)]);
      const after = await readView(page);
      const eyeL = positionOf(after.debug.eyes.left.matrixWorld);
      const eyeR = positionOf(after.debug.eyes.right.matrixWorld);
      const rightward = scale(sub(eyeR, eyeL), 1 / IPD_M);
      const forward = [rightward[2], 0, -rightward[0]];
      console.log(`chase camera moved ${length(sub(after.camera, cameraBefore)).toFixed(3)} m with the robot`);
      assert.ok(length(sub(after.camera, cameraBefore)) > 0.1, 'the robot did not move the chase camera');
      near3(scale(add(eyeL, eyeR), 0.5), add(add(after.camera, [0, 0.3, 0]), scale(forward, 0.5)), 'the moved head after the drive');
    }));

    test('Exit VR returns to the chosen stereo mode and the page\'s own frame loop', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
      requirePage();
      await page.evaluate(() => { window.__xr.controller.connected = false; });
      await button().click();
      await page.waitForFunction(() => !window.leadtime.xr.presenting);
      assert.equal((await button().textContent()).trim(), 'Enter VR');
      const xrFrames = await page.evaluate(() => window.__xr.frames);
      await framesLater(page, 5);
      const debug = await page.evaluate(() => window.leadtime.stereoDebug());
      assert.equal(await page.evaluate(() => window.__xr.frames), xrFrames, 'session frames after the session ended');
      assert.equal(debug.xr, false);
      assert.equal(debug.mode, 'side-by-side');
      assert.deepEqual(debug.canvas, { width: XR_VIEWPORT.width, height: XR_VIEWPORT.height, pixelRatio: 1 });
      assert.deepEqual(debug.eyes.left.viewport, { x: 0, y: 0, width: 400, height: 450 });
      assert.deepEqual(debug.eyes.right.viewport, { x: 400, y: 0, width: 400, height: 450 });
      const input = await page.evaluate(() => window.leadtime.xr.controller);
      assert.equal(input.connected, false);
      assert.equal(input.driving, false);
      assert.equal(await page.locator('#error').isHidden(), true, `HUD shows an error: ${await page.textContent('#error')}`);
    }));

    test('a headset that does not grant local-floor gets local, the starting head again at the chase camera', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
      requirePage();
      await page.evaluate(() => {
        window.__xr.grantFloor = false;
        window.__xr.head.position = [0, 0, 0]; // 'local': the origin is the starting head
      });
      await button().click();
      await page.waitForFunction(() => window.leadtime.xr.presenting);
      assert.equal(await page.evaluate(() => window.leadtime.xr.referenceSpace), 'local');
      await framesLater(page, 3);
      const view = await readView(page);
      const middle = scale(add(positionOf(view.debug.eyes.left.matrixWorld), positionOf(view.debug.eyes.right.matrixWorld)), 0.5);
      near3(middle, view.camera, 'the starting head vs the chase camera');
      await button().click();
      await page.waitForFunction(() => !window.leadtime.xr.presenting);
      assert.equal(await page.evaluate(() => window.__xr.sessions), 2);
    }));
  });

  test('shows no page errors', () => {
    requireSetup();
    assert.deepEqual(fixture.errors, []);
  });
});
