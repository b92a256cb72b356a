// Browser test of the console's catching visuals against the real server with
// the catching room (shared/data/maps/catching.map): the scene, the arm among it, comes
// from the server; the catching data of each state frame is synthetic
// (web/src/synthetic_throw.js), added to the server's real state frames
// inside the page before the console reads them, since the catching session
// itself comes with the catching site. Checked by numbers: the can drawn where the arm's
// kinematics put it (and moving with a joint), the magenta ball at its
// projected pixel, the trajectory dashed on screen, the funnel blending
// over the room, the can green only while automatic catching moves the arm
// in informed mode, the go/catch cues once per throw, the HUD's trial row,
// and the ball hidden when the picture goes stale. Screenshots go to
// tests/browser/artifacts/catching-*.png.

import assert from 'node:assert/strict';
import path from 'node:path';
import { describe, test } from 'node:test';
import { catchingInPage, project, three } from '../lib/catching_page.mjs';
import { browserFixture, canvasPixels, framesLater, quietWindow, saveScreenshot } from '../lib/console_page.mjs';
import { catchingBlock, HOME_RAD } from '../../web/src/synthetic_throw.js';
import { api, repoRoot, SUITE_HANG_MS, TEST_HANG_MS } from '../lib/stack.mjs';

const catchingMap = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');
const VIEWPORT = { width: 960, height: 540 };
const DEG = Math.PI / 180;

// The can's blue and the takeover green (web/src/arm_model.js), lit: a
// pixel is "blue" or "green" by which channel leads by a margin.
const isCanBlue = (r, g, b) => b > 120 && b > r + 50 && b > g + 15;
const isCanGreen = (r, g, b) => g > 120 && g > r + 50 && g > b + 50;
// The ball's magenta (0xe629d8): red and blue both well over green.
const isMagenta = (r, g, b) => r > 140 && b > 120 && g < 0.6 * Math.min(r, b);

function countIn(pixels, centre, radius, predicate) {
  let n = 0;
  const { width, height, data } = pixels;
  for (let y = Math.max(0, Math.round(centre.y - radius)); y < Math.min(height, centre.y + radius); y += 1) {
    for (let x = Math.max(0, Math.round(centre.x - radius)); x < Math.min(width, centre.x + radius); x += 1) {
      const i = 4 * (y * width + x);
      if (predicate(data[i], data[i + 1], data[i + 2])) n += 1;
    }
  }
  return n;
}

describe('console catching visuals', { timeout: SUITE_HANG_MS }, () => {
  let stack;
  let page;
  const fixture = browserFixture(async (f) => {
    stack = await f.startStack({ serverArgs: ['--map', catchingMap] });
    page = await f.openConsole(stack.baseUrl, { viewport: VIEWPORT, initScripts: [catchingInPage()] });
  });
  const { withLogs, requireSetup } = fixture;

  // What the page adds to every state frame (window.__catching.script): the
  // throw at a flight time [s] — `t_s` while frozen, or counted from when
  // the script turned live —, with these options and joints, and the trial
  // block; `hold` drops every frame (a dead stream).
  const setScript = (changes) => page.evaluate((c) => {
    const script = window.__catching.script;
    if (c.live) c.liveFrom = performance.now();
    Object.assign(script, c);
  }, changes);

  const shown = () => page.evaluate(() => window.leadtime.catching);
  const debug = () => page.evaluate(() => window.leadtime.stereoDebug());

  test('the server\'s catching room: the arm drawn from its joints, the can where the kinematics put it', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    assert.match(await page.evaluate(() => window.leadtime.worldSource), /catching\.map$/);
    const world = await api(stack.baseUrl, 'GET', '/api/world');
    assert.equal(world.status, 200, world.text);
    const { arm } = world.json;
    assert.equal(arm.model, 'puma-like');
    assert.deepEqual(arm.base, { x_m: 0, y_m: 0, z_m: 0.75, heading_rad: 0 });
    assert.deepEqual(arm.links.map((l) => [l.a_m, l.d_m]), [[0, 0.3], [0.35, 0], [0, 0.1], [0, 0.33], [0, 0], [0, 0.12]]);
    assert.deepEqual(arm.can, { radius_m: 0.045, depth_m: 0.12 });
    await framesLater(page, 5);
    const home = await shown();
    assert.ok(home.arm, 'no arm drawn');
    // The base on the 0.75 m table at the origin; the can's base 0.45 m
    // ahead, 0.10 m to the right and 0.65 m above it (home pose).
    const expected = three([0.45, -0.1, 0.75 + 0.65]);
    home.arm.canWorld.forEach((v, i) => assert.ok(Math.abs(v - expected[i]) < 1e-6, `can at ${home.arm.canWorld} not ${expected}`));
    const pixels = await canvasPixels(page);
    const d = await debug();
    const canPixel = project(d, expected, pixels.width, pixels.height);
    const blue = countIn(pixels, canPixel, 30, isCanBlue);
    console.log(`can at pixel (${canPixel.x.toFixed(0)}, ${canPixel.y.toFixed(0)}): ${blue} blue pixels within 30 px`);
    assert.ok(blue > 80, `only ${blue} can-blue pixels where the can should be`);
    await saveScreenshot(page, 'catching-room');

    // Waist to 30°: the can swings left about the base's vertical.
    await setScript({ joints: [30 * DEG, ...HOME_RAD.slice(1)] });
    await page.waitForFunction(() => Math.abs(window.leadtime.catching.arm.joints_rad[0] - Math.PI / 6) < 1e-9);
    const turned = await shown();
    const c = Math.cos(30 * DEG);
    const s = Math.sin(30 * DEG);
    const swung = three([0.45 * c + 0.1 * s, 0.45 * s - 0.1 * c, 1.4]);
    turned.arm.canWorld.forEach((v, i) => assert.ok(Math.abs(v - swung[i]) < 1e-6, `turned can at ${turned.arm.canWorld} not ${swung}`));
    await setScript({ joints: HOME_RAD });
  }));

  // The throw frozen 0.3 s into its flight, every frame the same, so the
  // picture can be measured.
  async function freezeThrow(number, t_s = 0.3) {
    await setScript({ throwNumber: number, t_s, live: false });
    await page.waitForFunction(() => window.leadtime.catching.ballVisible);
    await framesLater(page, 4);
  }

  test('a throw: the ball at its projected pixel, the trajectory dashed on screen, the funnel translucent; one "go"', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const before = await shown();
    await freezeThrow(1);
    await quietWindow(page, 300); // a second "go" would sound in it
    const state = await shown();
    assert.ok(state.trajectorySamples > 20, `${state.trajectorySamples} trajectory samples drawn`);
    assert.equal(state.cues.go, before.cues.go + 1, 'the throw did not sound "go" exactly once');
    const block = catchingBlock(0.3, { throwNumber: 1 });
    // The drawn ball is the frame's, carried on at most 50 ms ballistically.
    const gap = Math.hypot(...state.ballWorld.map((v, i) => v - three(block.ball.position_m)[i]));
    assert.ok(gap < 0.05 * 5.7 + 1e-6, `ball drawn ${gap.toFixed(3)} m from its frame's position`);

    const withFunnel = await canvasPixels(page);
    const d = await debug();
    const { width, height } = withFunnel;
    const ballPixel = project(d, state.ballWorld, width, height);
    const magenta = countIn(withFunnel, ballPixel, 12, isMagenta);
    console.log(`ball at pixel (${ballPixel.x.toFixed(0)}, ${ballPixel.y.toFixed(0)}): ${magenta} magenta pixels within 12 px`);
    assert.ok(magenta >= 15, `only ${magenta} magenta pixels at the ball`);
    await saveScreenshot(page, 'catching-throw');

    // Walk the trajectory's screen path a pixel at a time; a pixel is "on"
    // when the bright dash colour is in its 3x3 neighbourhood.
    const bright = (r, g, b) => Math.min(r, g, b) > 170;
    const path2d = block.trajectory.map((sample) => project(d, three(sample.centre_m), width, height));
    let runs = 0;
    let on = 0;
    let steps = 0;
    let wasOn = false;
    for (let i = 1; i < path2d.length; i += 1) {
      const a = path2d[i - 1];
      const b = path2d[i];
      const n = Math.ceil(Math.hypot(b.x - a.x, b.y - a.y));
      for (let k = 0; k < n; k += 1) {
        const p = { x: a.x + ((b.x - a.x) * k) / n, y: a.y + ((b.y - a.y) * k) / n };
        if (p.x < 2 || p.y < 2 || p.x > width - 3 || p.y > height - 3) continue;
        if (Math.hypot(p.x - ballPixel.x, p.y - ballPixel.y) < 10) continue; // the ball itself
        const lit = countIn(withFunnel, { x: p.x + 0.5, y: p.y + 0.5 }, 1.5, bright) > 0;
        steps += 1;
        if (lit) on += 1;
        if (lit && !wasOn) runs += 1;
        wasOn = lit;
      }
    }
    console.log(`trajectory on screen: ${steps} px walked, ${on} lit, ${runs} dashes`);
    assert.ok(steps > 120, `the trajectory spans only ${steps} px`);
    assert.ok(runs >= 6, `${runs} dashes: the trajectory is not drawn dashed`);
    assert.ok(on / steps > 0.25 && on / steps < 0.85, `lit fraction ${(on / steps).toFixed(2)}: not dashes and gaps`);

    // The funnel near the arm (the widest rings): drawn, so pixels there
    // differ from the same view without it, and translucent, so they are
    // not its own violet (181, 108, 255).
    await setScript({ options: { noTrajectory: true } });
    await page.waitForFunction(() => window.leadtime.catching.trajectorySamples === 0);
    await framesLater(page, 3);
    const without = await canvasPixels(page);
    await setScript({ options: {} });
    const wide = block.trajectory.at(-6);
    const centre = project(d, three(wide.centre_m), width, height);
    const edge = project(d, three(wide.centre_m.map((v, i) => v + wide.ellipse.semi_axes_m[1] * wide.ellipse.axis_b[i])), width, height);
    const radius = Math.hypot(edge.x - centre.x, edge.y - centre.y);
    let changed = 0;
    let opaque = 0;
    let inside = 0;
    for (let y = Math.round(centre.y - radius); y <= centre.y + radius; y += 1) {
      for (let x = Math.round(centre.x - radius); x <= centre.x + radius; x += 1) {
        const r = Math.hypot(x - centre.x, y - centre.y);
        if (r < 0.4 * radius || r > 0.8 * radius || x < 0 || y < 0 || x >= width || y >= height) continue;
        const i = 4 * (y * width + x);
        const f = withFunnel.data;
        const o = without.data;
        inside += 1;
        if (Math.abs(f[i] - o[i]) + Math.abs(f[i + 1] - o[i + 1]) + Math.abs(f[i + 2] - o[i + 2]) > 24) changed += 1;
        if (Math.abs(f[i] - 181) + Math.abs(f[i + 1] - 108) + Math.abs(f[i + 2] - 255) < 30) opaque += 1;
      }
    }
    console.log(`funnel ring of ${radius.toFixed(0)} px: ${inside} px sampled, ${changed} changed by the funnel, ${opaque} of its pure colour`);
    assert.ok(inside > 100, `funnel region only ${inside} px`);
    assert.ok(changed / inside > 0.6, `the funnel changed only ${changed} of ${inside} pixels`);
    assert.ok(opaque / inside < 0.05, `${opaque} of ${inside} pixels are the funnel's own colour: not translucent`);
  }));

  test('the can turns green only while automatic catching moves the arm in informed mode', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const canWorld = three([0.45, -0.1, 1.4]);
    async function canColours() {
      await framesLater(page, 3);
      const pixels = await canvasPixels(page);
      const at = project(await debug(), canWorld, pixels.width, pixels.height);
      return { blue: countIn(pixels, at, 30, isCanBlue), green: countIn(pixels, at, 30, isCanGreen) };
    }
    const cases = [
      [{ assisted: true, informed: true }, 'green'],
      [{ assisted: true, informed: false }, 'blue'],
      [{ assisted: false, informed: true }, 'blue'],
    ];
    for (const [options, colour] of cases) {
      await setScript({ options });
      await page.waitForFunction((o) => window.leadtime.lastState.catching.arm.assisted === o.assisted && window.leadtime.lastState.catching.informed === o.informed, options);
      const seen = await canColours();
      console.log(`${JSON.stringify(options)}: can ${JSON.stringify(seen)}`);
      const other = colour === 'green' ? 'blue' : 'green';
      assert.ok(seen[colour] > 80, `${JSON.stringify(options)}: only ${seen[colour]} ${colour} pixels at the can`);
      assert.ok(seen[other] < 10, `${JSON.stringify(options)}: ${seen[other]} ${other} pixels at the can`);
      if (colour === 'green') await saveScreenshot(page, 'catching-assisted');
    }
    await setScript({ options: {} });
  }));

  test('a caught throw rings once and the ball goes; the HUD shows the trial', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const before = await shown();
    await setScript({ throwNumber: 2, live: true }); // a live throw this time
    await page.waitForFunction((n) => window.leadtime.catching.cues.catch > n, before.cues.catch);
    await page.waitForFunction(() => !window.leadtime.catching.ballVisible);
    await quietWindow(page, 500); // a second ring would sound in it
    const after = await shown();
    assert.equal(after.cues.catch, before.cues.catch + 1);
    assert.equal(after.cues.go, before.cues.go + 1);
    assert.match(await page.textContent('#catching'), /throw 2 caught/);

    await setScript({ trial: { state: 'home_required', number: 2, of: 12 } });
    await page.waitForFunction(() => document.querySelector('#trial').textContent.includes('home position'));
    assert.equal((await page.textContent('#trial')).trim(), 'trial 2 of 12 · bring the can to the marked home position');
    await setScript({ trial: undefined, live: false, t_s: -1 });
  }));

  test('a dead stream: after 0.5 s the ball and funnel are hidden and the arm faint, back when frames return', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    await freezeThrow(3);
    await setScript({ hold: true });
    await page.waitForFunction(() => window.leadtime.stale);
    const stale = await shown();
    assert.equal(stale.ballVisible, false);
    assert.equal(stale.trajectorySamples, 0);
    assert.equal(stale.arm.dimmed, true);
    await setScript({ hold: false });
    await page.waitForFunction(() => !window.leadtime.stale && window.leadtime.catching.ballVisible);
    assert.equal((await shown()).arm.dimmed, false);
    assert.deepEqual(fixture.errors, []);
  }));
});
