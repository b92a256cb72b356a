// Browser test of what the console draws, against the real server and agent:
// the robot interpolated between state frames at the display rate (checked
// against the frames the page received, recorded independently), the
// command arrow, the ghost of the measurement and its toggle, and the orbit
// camera.

import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import { browserFixture, canvasPixels, changedFraction, framesLater, saveScreenshot, waitCommandsFlow, waitConnected } from '../lib/console_page.mjs';
import { SUITE_HANG_MS, TEST_HANG_MS } from '../lib/stack.mjs';

const DRIVE_MS = 5000; // and on until DRIVE_RENDERS renders: a loaded machine's software WebGL draws few
const DRIVE_RENDERS = 30;
// A render is "moving" once the drawn robot goes faster than this.
const MOVING_MPS = 0.2;
// The ghost's pale grey (0xdde4ec, blended over the dark floor): light and
// unsaturated. At rest it outlines the robot: a few hundred such pixels at
// 640x360 (printed); the scene without it has far fewer.
function palePixels(pixels) {
  let n = 0;
  const d = pixels.data;
  for (let i = 0; i < d.length; i += 4) {
    const max = Math.max(d[i], d[i + 1], d[i + 2]);
    const min = Math.min(d[i], d[i + 1], d[i + 2]);
    if (min > 120 && max - min < 40) n += 1;
  }
  return n;
}

// The ghost's neighbourhood on the canvas: a square of half-side `half` px
// about where the mono camera draws the robot's centre (the ghost's ring is
// 0.235 m across the robot, ~25 px at 640x360 from the chase camera).
// Turning the ghost off changed 445-447 pixels there and 0 elsewhere
// (robot without any noise, view at rest); a ghost not drawn changes none,
// a moving view thousands elsewhere.
const GHOST_BOX_HALF_PX = 60;
const GHOST_MIN_CHANGED_PX = 150;
const GHOST_MAX_ELSEWHERE_PX = 150;

function ghostBox(debug, measured, pixels) {
  const m = debug.centre.matrixWorld;
  const p = debug.centre.projectionMatrix;
  // World point (three.js: X = x, Y up, Z = -y) through the inverse camera matrix, then the projection.
  const world = [measured.x_m, 0.12, -measured.y_m];
  const inv = invertRigid(m);
  const v = [0, 1, 2].map((r) => inv[r] * world[0] + inv[4 + r] * world[1] + inv[8 + r] * world[2] + inv[12 + r]);
  const clip = [0, 1, 3].map((r) => p[r] * v[0] + p[4 + r] * v[1] + p[8 + r] * v[2] + p[12 + r]);
  const x = ((clip[0] / clip[2] + 1) / 2) * pixels.width;
  const y = ((1 - clip[1] / clip[2]) / 2) * pixels.height;
  return { x, y, half: GHOST_BOX_HALF_PX };
}

// The inverse of a rigid column-major 4x4 (rotation and translation).
function invertRigid(m) {
  const out = new Array(16).fill(0);
  for (let r = 0; r < 3; r += 1) for (let c = 0; c < 3; c += 1) out[c * 4 + r] = m[r * 4 + c];
  for (let r = 0; r < 3; r += 1) out[12 + r] = -(out[r] * m[12] + out[4 + r] * m[13] + out[8 + r] * m[14]);
  out[15] = 1;
  return out;
}

// The canvas once two captures 300 ms and two renders apart or more differ in
// at most GHOST_MAX_ELSEWHERE_PX / 2 pixels (30 tries at most).
async function stillCanvas(page) {
  let last = await canvasPixels(page);
  for (let tries = 0; tries < 30; tries += 1) {
    await Promise.all([page.waitForTimeout(300), framesLater(page, 2)]);
    const next = await canvasPixels(page);
    const { inside, outside } = changedInAndOut(last, next, { x: -1e9, y: -1e9, half: 0 });
    if (inside + outside <= GHOST_MAX_ELSEWHERE_PX / 2) return next;
    last = next;
  }
  throw new Error('the view never came to rest');
}

// Pixels whose RGB changed by more than 30 in sum, inside the box and outside it.
function changedInAndOut(a, b, box) {
  let inside = 0;
  let outside = 0;
  for (let y = 0; y < a.height; y += 1) {
    for (let x = 0; x < a.width; x += 1) {
      const i = 4 * (y * a.width + x);
      const d = Math.abs(a.data[i] - b.data[i]) + Math.abs(a.data[i + 1] - b.data[i + 1]) + Math.abs(a.data[i + 2] - b.data[i + 2]);
      if (d <= 30) continue;
      if (Math.abs(x - box.x) <= box.half && Math.abs(y - box.y) <= box.half) inside += 1;
      else outside += 1;
    }
  }
  return { inside, outside };
}

describe('console view', { timeout: SUITE_HANG_MS }, () => {
  let page;
  const { withLogs, requireSetup, errors } = browserFixture(async (fixture) => {
    // A perfect robot and no laser noise: at rest the measurement and the
    // prediction agree, so the ghost sits on the robot.
    const stack = await fixture.startStack({ agentArgs: ['--perfect-robot', '--laser-noise', '0', '--laser-heading-noise', '0'] });
    page = await fixture.openConsole(stack.baseUrl);
    await waitCommandsFlow(page);
  });

  // The robot has stopped and the renders show it stopped.
  async function atRest() {
    await page.waitForFunction(() => Math.abs(window.leadtime.lastState.robot.speed_mps) < 0.005);
    await framesLater(page, 5);
  }

  test('while driving, each render draws the robot between two received state frames, and the pose moves every render', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const startFrame = await page.evaluate(() => window.leadtime.framesRendered);
    await page.keyboard.down('ArrowUp');
    const pressedAt = await page.evaluate(() => performance.now());
    await page.waitForFunction((t) => performance.now() - t >= 1000 && window.leadtime.lastState.command.speed_mps > 0.3, pressedAt);
    const arrow = await page.evaluate(() => ({ arrow: window.leadtime.commandArrow, command: window.leadtime.lastState.command }));
    // On until enough renders, and enough of them drawn between two frames
    // (a loaded machine's late frames make the others extrapolated or held).
    await page.waitForFunction(({ t, ms, frame, from }) => performance.now() - t >= ms && window.leadtime.framesRendered >= frame
      && window.leadtime.recentRenders(512).filter((r) => r.frame >= from && r.mode === 'interpolated').length >= 10,
    { t: pressedAt, ms: DRIVE_MS, frame: startFrame + DRIVE_RENDERS, from: startFrame });
    const { renders, frames, playout } = await page.evaluate((from) => ({
      renders: window.leadtime.recentRenders(512).filter((r) => r.frame >= from),
      frames: window.__wire.frames,
      playout: window.leadtime.interpolation,
    }), startFrame);
    await page.keyboard.up('ArrowUp');

    // The command arrow: an arc as long as 2 s at the commanded speed, straight ahead.
    console.log(`command ${JSON.stringify(arrow.command)} drawn as ${JSON.stringify(arrow.arrow)}`);
    assert.equal(arrow.arrow.visible, true);
    assert.equal(arrow.arrow.kind, 'arc');
    assert.ok(arrow.command.speed_mps > 0.3);
    assert.ok(Math.abs(arrow.arrow.length_m - 2 * arrow.command.speed_mps) < 0.25, 'arrow length is not 2 s of the commanded speed');
    assert.ok(arrow.arrow.tip[0] > 0.5 && Math.abs(arrow.arrow.tip[1]) < 0.05, `arrow tip ${arrow.arrow.tip} is not straight ahead`);

    const bySeq = new Map(frames.map((f, i) => [f.seq, { ...f, index: i }]));
    const moving = renders.filter((r) => r.mode !== 'none' && r.mode !== 'held' && bySeq.has(r.from_seq));
    const modes = {};
    for (const r of renders) modes[r.mode] = (modes[r.mode] ?? 0) + 1;
    // Frames per render: the stream is 60 Hz, a software-rendered page draws fewer.
    const renderSpan = (renders.at(-1).time_ms - renders[0].time_ms) / 1000;
    console.log(`${renders.length} renders in ${renderSpan.toFixed(1)} s (${(renders.length / renderSpan).toFixed(1)} fps), `
      + `${frames.length} frames recorded; modes ${JSON.stringify(modes)}`);
    assert.ok(renders.length >= 10, `only ${renders.length} renders in ${DRIVE_MS} ms`);

    let checked = 0;
    let inside = 0;
    let worst = 0;
    for (const r of moving) {
      const a = bySeq.get(r.from_seq);
      if (r.mode !== 'interpolated') continue;
      const b = bySeq.get(r.to_seq);
      assert.ok(b, `render ${r.frame} interpolates towards frame ${r.to_seq}, which the page never received`);
      assert.equal(b.index, a.index + 1, `render ${r.frame} between frames ${r.from_seq} and ${r.to_seq}, not consecutive ones`);
      // The display instant lies between the two frames' server times, at the fraction used.
      const span = b.server_time_ns - a.server_time_ns;
      const f = (r.display_ns - a.server_time_ns) / span;
      assert.ok(f >= -1e-3 && f <= 1 + 1e-3, `render ${r.frame} at ${r.display_ns} ns outside frames ${a.server_time_ns}..${b.server_time_ns}`);
      assert.ok(Math.abs(f - r.fraction) < 1e-3, `render ${r.frame}: fraction ${r.fraction}, its display time says ${f}`);
      // And the drawn pose is the frames' poses blended by it.
      const x = a.x_m + r.fraction * (b.x_m - a.x_m);
      const y = a.y_m + r.fraction * (b.y_m - a.y_m);
      const error = Math.hypot(r.x_m - x, r.y_m - y);
      worst = Math.max(worst, error);
      assert.ok(error < 1e-6, `render ${r.frame} drawn ${error} m off the line between frames ${a.seq} and ${b.seq}`);
      checked += 1;
      if (r.fraction > 0.02 && r.fraction < 0.98) inside += 1;
    }
    console.log(`${checked} interpolated renders checked against the received frames (worst ${worst.toExponential(1)} m); ${inside} strictly between two frames`);
    assert.ok(checked >= 5, `only ${checked} interpolated renders while driving`);
    // Drawing the newest frame as it is would put every render on a frame.
    assert.ok(inside >= 0.5 * checked, `only ${inside} of ${checked} renders strictly between frames`);

    // Extrapolated renders stay within one frame period of travel past the newest frame.
    for (const r of moving.filter((m) => m.mode === 'extrapolated')) {
      const a = bySeq.get(r.from_seq);
      const ahead = Math.hypot(r.x_m - a.x_m, r.y_m - a.y_m);
      // One period at 60 Hz is 16.7 ms; 17.5 ms allows for the measured period.
      assert.ok(ahead <= Math.abs(a.speed_mps) * 0.0175 + 1e-6, `render ${r.frame} extrapolated ${ahead} m past frame ${a.seq}`);
    }

    // Consecutive renders of the moving robot differ, and always forward.
    const fast = renders.filter((r) => r.mode !== 'none' && bySeq.has(r.from_seq) && bySeq.get(r.from_seq).speed_mps > MOVING_MPS);
    let same = 0;
    for (let i = 1; i < fast.length; i += 1) {
      const step = (fast[i].x_m - fast[i - 1].x_m) * Math.cos(fast[i].heading_rad) + (fast[i].y_m - fast[i - 1].y_m) * Math.sin(fast[i].heading_rad);
      assert.ok(step >= 0, `render ${fast[i].frame} drew the robot ${step} m back`);
      if (step === 0) same += 1;
    }
    console.log(`${fast.length} renders while faster than ${MOVING_MPS} m/s, ${same} repeated the pose before; interpolation ${JSON.stringify(playout)}`);
    assert.ok(fast.length >= 5, `only ${fast.length} renders while moving`);
    assert.ok(same <= 0.1 * fast.length, `${same} of ${fast.length} renders repeated the previous pose`);
  }));

  test('at rest the command arrow goes; the ghost sits at the measured pose and G or its checkbox toggle it', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    await atRest();
    assert.equal((await page.evaluate(() => window.leadtime.commandArrow)).visible, false, 'an arrow for a zero command');
    const state = await page.evaluate(() => ({ ghost: window.leadtime.ghost, measured: window.leadtime.lastState.measured }));
    assert.equal(state.ghost.enabled, true);
    assert.equal(state.ghost.visible, true);
    // three.js X = robot x, Z = -robot y.
    assert.ok(Math.abs(state.ghost.x - state.measured.x_m) < 1e-6 && Math.abs(state.ghost.z + state.measured.y_m) < 1e-6,
      `ghost at ${state.ghost.x}, ${state.ghost.z}; measured ${state.measured.x_m}, ${state.measured.y_m}`);
    // The chase camera eases behind the robot's last heading; wait until two
    // renders 300 ms apart agree, so that only the ghost changes below.
    const withGhost = await stillCanvas(page);

    await page.keyboard.press('KeyG');
    await framesLater(page, 3);
    const off = await page.evaluate(() => ({ ghost: window.leadtime.ghost, checked: document.querySelector('#ghost-toggle').checked }));
    assert.deepEqual([off.ghost.enabled, off.ghost.visible, off.checked], [false, false, false]);
    const withoutGhost = await canvasPixels(page);
    // Where the ghost is drawn: around the robot, which it outlines at rest.
    const box = ghostBox(await page.evaluate(() => window.leadtime.stereoDebug()), state.measured, withGhost);
    const changed = changedInAndOut(withGhost, withoutGhost, box);
    const pale = { on: palePixels(withGhost), off: palePixels(withoutGhost) };
    console.log(`ghost off: ${changed.inside} pixels changed within ${box.half} px of the robot, ${changed.outside} elsewhere; pale pixels ${pale.on} with, ${pale.off} without`);
    assert.ok(changed.inside >= GHOST_MIN_CHANGED_PX, `turning the ghost off changed only ${changed.inside} pixels around the robot`);
    assert.ok(changed.outside <= GHOST_MAX_ELSEWHERE_PX, `turning the ghost off changed ${changed.outside} pixels away from the robot`);
    assert.ok(pale.on > pale.off, `no pale ghost pixels went: ${pale.on} with, ${pale.off} without`);

    // The choice is remembered.
    await page.reload({ waitUntil: 'load' });
    await waitConnected(page);
    await framesLater(page, 3);
    assert.equal(await page.evaluate(() => window.leadtime.ghost.enabled), false, 'ghost choice not remembered');
    await page.click('#ghost-toggle');
    await framesLater(page, 3);
    const on = await page.evaluate(() => ({ ghost: window.leadtime.ghost, checked: document.querySelector('#ghost-toggle').checked }));
    assert.deepEqual([on.ghost.enabled, on.ghost.visible, on.checked], [true, true, true]);
  }));

  test('C switches to an orbit camera that a drag turns about the robot, and back to the chase camera', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    await atRest();
    const chase = await page.evaluate(() => ({ mode: window.leadtime.cameraMode, at: window.leadtime.cameraPosition, robot: window.leadtime.drawnPose }));
    assert.equal(chase.mode, 'chase');
    // Behind and above the robot.
    const behind = (chase.robot.x_m - chase.at[0]) * Math.cos(chase.robot.heading_rad) + (-chase.robot.y_m - chase.at[2]) * -Math.sin(chase.robot.heading_rad);
    assert.ok(chase.at[1] > 1.5 && behind > 2.5, `chase camera at ${chase.at}, ${behind} m behind the robot`);
    const chaseView = await canvasPixels(page);

    await page.keyboard.press('KeyC');
    await framesLater(page, 2);
    assert.equal(await page.evaluate(() => window.leadtime.cameraMode), 'orbit');
    assert.equal(await page.getAttribute('#camera-toggle', 'aria-pressed'), 'true');
    // A point of the canvas near its centre that no panel covers.
    const { x, y } = await page.evaluate(() => {
      const canvas = document.querySelector('#view canvas');
      const w = window.innerWidth;
      const h = window.innerHeight;
      let best = null;
      for (let px = 0.05 * w; px < 0.95 * w; px += 10) {
        for (let py = 0.05 * h; py < 0.95 * h; py += 10) {
          if (document.elementFromPoint(px, py) !== canvas) continue;
          const d = Math.hypot(px - w / 2, py - h / 2);
          if (!best || d < best.d) best = { x: px, y: py, d };
        }
      }
      return best;
    });
    await page.mouse.move(x, y);
    await page.mouse.down();
    await page.mouse.move(x + 160, y - 30, { steps: 8 });
    await page.mouse.up();
    await framesLater(page, 8); // the controls' damping settles
    const orbit = await page.evaluate(() => window.leadtime.cameraPosition);
    const moved = Math.hypot(orbit[0] - chase.at[0], orbit[1] - chase.at[1], orbit[2] - chase.at[2]);
    const orbitView = await canvasPixels(page);
    const changed = changedFraction(chaseView, orbitView);
    await saveScreenshot(page, 'console-orbit');
    console.log(`orbit drag moved the camera ${moved.toFixed(2)} m (from ${chase.at.map((v) => v.toFixed(2))} to ${orbit.map((v) => v.toFixed(2))}); ${(100 * changed).toFixed(1)} % of pixels changed`);
    assert.ok(moved > 1, `the drag moved the orbit camera only ${moved} m`);
    assert.ok(changed > 0.2, `the orbit view changed only ${(100 * changed).toFixed(1)} % of the pixels`);

    await page.click('#camera-toggle');
    await framesLater(page, 3);
    const back = await page.evaluate(() => ({ mode: window.leadtime.cameraMode, at: window.leadtime.cameraPosition }));
    assert.equal(back.mode, 'chase');
    const offset = Math.hypot(back.at[0] - chase.at[0], back.at[1] - chase.at[1], back.at[2] - chase.at[2]);
    assert.ok(offset < 0.05, `the chase camera came back ${offset} m from where it was`);
  }));

  test('shows no errors', () => {
    requireSetup();
    assert.deepEqual(errors, []);
  });
});
