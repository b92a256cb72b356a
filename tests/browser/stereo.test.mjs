// Browser test of the console's stereo modes against the real server and agent,
// with the office map and a robot at rest. Each mode is rendered, saved to
// tests/browser/artifacts/stereo-<mode>.png, and checked with pixel statistics
// against the geometry the page reports (window.leadtime.stereoDebug()):
// mono is one view; the side-by-side halves are two views of one scene with a
// horizontal shift whose sign flips for cross-eyed; top-bottom stacks the two
// views; the anaglyph's red and cyan channels are the two views, offset by the
// disparity of the off-axis geometry, which grows with the distance from the
// zero-parallax plane, and mixed with Dubois's matrices. The settings panel
// changes, checks and stores the settings.
//
// Run from the repo root: node --test tests/browser/
// Needs what console.test.mjs needs (built binaries, web/dist, /usr/bin/chromium,
// tests/node_modules).

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { describe, test } from 'node:test';
import * as THREE from '../../web/node_modules/three/build/three.module.js';
import { browserFixture, decodePixels, framesLater, loadConsole, saveScreenshot } from '../lib/console_page.mjs';
import { query } from '../lib/sqlite.mjs';
import { api, HANG_MS, repoRoot as repo, SUITE_HANG_MS, TEST_HANG_MS, waitFor } from '../lib/stack.mjs';
import { CYAN, LUMA, RED, alignedDifference, bestShift, blockMatch, orangeBlobs, plane, uniformRuns } from '../lib/stereo_pixels.mjs';

const officeMap = path.join(repo, 'shared', 'data', 'maps', 'office.map');
const consoleVersion = JSON.parse(fs.readFileSync(path.join(repo, 'web', 'package.json'), 'utf8')).version;

const CONNECT_MS = 30000;
// The test's time goes mostly to software rendering (SwiftShader), whose
// cost follows the pixels, and every call to the page waits for the frame it
// is drawing: a 960x540 frame (the world test's size) has 0.56 of the pixels
// of a 1280x720 one. The pixel measures and bounds below are for this size.
const VIEWPORT = { width: 960, height: 540 };
// The settings panel's test reads settings and projection matrices, no
// pixels: a smaller page draws, and so answers, faster.
const PANEL_VIEWPORT = { width: 640, height: 360 };
// No noise and no drift: the robot rests at the origin and the view is still.
const STILL_ROBOT = ['--perfect-robot', '--laser-noise', '0', '--laser-heading-noise', '0'];
// How long a mode is drawn, once the page has connected and built the map,
// before it is captured: at least SETTLE_FRAMES frames and SETTLE_MS. The
// chase camera starts straight behind the robot at the first state frame's
// heading and eases towards the robot's with a time constant of 1/3 s
// (camera_rig.js); the resting robot's predicted heading jitters by a few
// mrad, so after 1 s that first, noisy heading weighs e^-3 = 5 %. Nothing
// else changes: captures 0-3 frames after connecting differed from one 30
// frames later by 0.06-1.37 grey levels per channel (mono, side-by-side,
// anaglyph), as much as any two renders of the resting robot.
// Software rendering on a busy machine can drop to a few frames a second or
// below, and the page then answers slowly too: hence the long timeouts, for
// page actions as well.
const SETTLE_FRAMES = 3;
const SETTLE_MS = 1000;
const FRAMES_MS = 90000;
const DEFAULTS = { eyeSeparation_m: 0.064, zeroParallax_m: 3, screenWidth_m: 0.5 };

// The robot body (robot_model.js): a cylinder of radius 0.22 m, 0.04-0.2 m up.
const ROBOT_RADIUS_M = 0.22;
const ROBOT_CENTRE_UP_M = 0.12;
// The plant of office.map, a cylinder 1.2 m tall at (6.6, -2.6), 9-10 m from
// the camera: the farthest solid thing in view. Its upper part is clear of
// the furniture in front of it.
const PLANT_TOP = { x: 6.6, y: -2.6, up: 0.95 };
// Blocks around the plant's top and the robot, for the anaglyph's red→cyan
// shift there (they were 64x48 and 96x80 px at 1280x720: the same parts of
// the scene).
const PLANT_BLOCK = { width: 48, height: 36 };
const ROBOT_BLOCK = { width: 72, height: 60 };
const MAX_SHIFT = 200; // px; the largest disparity in view is ~123 px (infinity: 0.064 m / 0.5 m of 960 px)

// Block matching of two halves (tests/lib/stereo_pixels.mjs): the median
// best correlation of textured 32-px blocks is 0.76-0.82 for the two views
// of a stereo pair and 0.18-0.46 for two different parts of one view at
// 960x540, over four runs (0.79-0.89 and 0.19-0.43 at 1280x720).
const PAIR_MIN_SCORE = 0.65;
const NOT_PAIR_MAX_SCORE = 0.55;
// The robot's silhouette is centred on its axis, so its disparity is that of
// the body's centre; a pixel of quantisation at each edge of each view.
const SILHOUETTE_SLACK_PX = 2;
// A block's disparity lies between those of the nearest and the farthest
// things in it.
const BLOCK_SLACK_PX = 2.5;
// Two renders of the same view differ by far less than the two eyes' views
// (measured 0.2-0.9 vs 8.9 grey levels per channel at 1280x720), once aligned
// for the few mrad the resting robot's predicted heading, and so the chase
// camera, may turn between them (up to ALIGN_PX). What alignment leaves grows
// with that turn, by about 0.3 grey levels a mrad at 960x540 as at 1280x720:
// 0.13 at 0.3 mrad, 1.33 at 4.9 mrad (two loads of side-by-side, left half),
// and 0.27-1.73 over four runs of this test (0.30 with the cameras 0.7 mrad
// apart, 1.10 at 3.8 mrad); the two eyes' views differ by 9.0-9.4.
const SAME_VIEW_MAX_DIFF = 2;
const OTHER_VIEW_MIN_DIFF = 4;
const ALIGN_PX = 10;
// Anaglyph colours: Dubois's mix of a colour seen by both eyes, ±1.5 grey
// levels for 8-bit rounding at both ends; and a region where that mix differs
// from plain channel masking (which returns the colour unchanged) by more.
const DUBOIS_TOLERANCE = 1.5;
const DUBOIS_VS_MASKING_MIN = 6;
// Wider than any disparity in the scene (~123 px): mono has 27 such regions
// at 960x540 (at 1280x720 it had 39 of 320 px; 320 px at 960x540 leave 1).
const UNIFORM_RUN_PX = 240;

// Dubois's least-squares red–cyan matrices, row-major, as published (copied
// here, not imported, so a changed shader is caught).
const DUBOIS_LEFT = [0.456100, 0.500484, 0.176381, -0.0400822, -0.0378246, -0.0157589, -0.0152161, -0.0205971, -0.00546856];
const DUBOIS_RIGHT = [-0.0434706, -0.0879388, -0.00155529, 0.378476, 0.73364, -0.0184503, -0.0721527, -0.112961, 1.2264];

// ---------------------------------------------------------------------------
// Geometry from the page's own numbers

const matrix = (array) => new THREE.Matrix4().fromArray(array);

// Robot frame (x forward, y left) to three.js world (X = x, Y up, Z = -y).
const world = (x, y, up) => new THREE.Vector3(x, up, -y);

// Canvas pixel (from the top left) where an eye of the last frame drew a world point.
function eyePixel(eye, point) {
  const ndc = point.clone().applyMatrix4(matrix(eye.matrixWorldInverse)).applyMatrix4(matrix(eye.projectionMatrix));
  return { x: eye.viewport.x + ((ndc.x + 1) / 2) * eye.viewport.width, y: eye.viewport.y + ((1 - ndc.y) / 2) * eye.viewport.height };
}

// Where the mono camera drew a point, for a canvas of width × height.
function centrePixel(debug, point, width, height) {
  const ndc = point.clone().applyMatrix4(matrix(debug.centre.matrixWorld).invert()).applyMatrix4(matrix(debug.centre.projectionMatrix));
  return { x: ((ndc.x + 1) / 2) * width, y: ((1 - ndc.y) / 2) * height };
}

// Right eye's x minus left eye's x, each within its own view [px].
function disparity(debug, point) {
  const { left, right } = debug.eyes;
  return (eyePixel(right, point).x - right.viewport.x) - (eyePixel(left, point).x - left.viewport.x);
}

function depth(debug, point) {
  return -point.clone().applyMatrix4(matrix(debug.centre.matrixWorld).invert()).z;
}

// The mono camera's heading in the robot frame: it looks along its -Z axis,
// (cos h, 0, -sin h) in three.js.
function cameraHeading(debug) {
  const m = debug.centre.matrixWorld;
  return Math.atan2(m[10], -m[8]);
}

const angleDifference = (a, b) => Math.atan2(Math.sin(a - b), Math.cos(a - b));

function robotCentre(shot) {
  return world(shot.robot.x_m, shot.robot.y_m, ROBOT_CENTRE_UP_M);
}

// The disparities of the body's centre and of its point nearest the camera,
// which bound those of everything seen of the body.
function robotDisparityRange(shot) {
  const centre = robotCentre(shot);
  const camera = new THREE.Vector3().setFromMatrixPosition(matrix(shot.debug.centre.matrixWorld));
  const front = centre.clone().addScaledVector(camera.clone().sub(centre).setY(0).normalize(), ROBOT_RADIUS_M);
  const a = disparity(shot.debug, centre);
  const b = disparity(shot.debug, front);
  return { low: Math.min(a, b), high: Math.max(a, b), centre: a };
}

// The block of `size` centred where the left eye drew `point`.
function blockAt(shot, point, size) {
  const p = eyePixel(shot.debug.eyes.left, point);
  return { x: Math.round(p.x - size.width / 2), y: Math.round(p.y - size.height / 2), ...size };
}

const srgbToLinear = (v) => {
  const c = v / 255;
  return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
};
const linearToSrgb = (v) => {
  const c = Math.min(1, Math.max(0, v));
  return 255 * (c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055);
};

// The anaglyph of a colour both eyes see: Dubois's matrices on linear RGB.
function duboisOfSame(rgb) {
  const lin = rgb.map(srgbToLinear);
  return [0, 1, 2].map((row) => linearToSrgb([0, 1, 2].reduce((sum, k) => sum + (DUBOIS_LEFT[3 * row + k] + DUBOIS_RIGHT[3 * row + k]) * lin[k], 0)));
}

const fmt = (v, digits = 1) => (v === null || v === undefined ? '—' : Number(v).toFixed(digits));
const halves = (shot) => ({
  left: { x: 0, y: 0, width: shot.width / 2, height: shot.height },
  right: { x: shot.width / 2, y: 0, width: shot.width / 2, height: shot.height },
  top: { x: 0, y: 0, width: shot.width, height: shot.height / 2 },
  bottom: { x: 0, y: shot.height / 2, width: shot.width, height: shot.height / 2 },
});

// Block matching between the left and right halves and between the top and
// bottom halves of a shot's luminance.
function halfMatches(shot) {
  const h = halves(shot);
  return {
    lr: blockMatch(plane(shot, LUMA, h.left), plane(shot, LUMA, h.right), MAX_SHIFT),
    tb: blockMatch(plane(shot, LUMA, h.top), plane(shot, LUMA, h.bottom), MAX_SHIFT),
  };
}

const matchText = (m) => `median best correlation ${fmt(m.medianScore, 2)} over ${m.textured} blocks, median shift ${m.medianShift ?? '—'} px of ${m.good} good`;

// ---------------------------------------------------------------------------

describe('console stereo modes', { timeout: SUITE_HANG_MS }, () => {
  let stack;
  let page; // the page that renders every mode, in turn
  const shots = new Map(); // mode -> shot
  const fixture = browserFixture(async () => {
    stack = await fixture.startStack({ serverArgs: ['--map', officeMap], agentArgs: ['--map', officeMap, ...STILL_ROBOT] });
    page = await newPage('modes', VIEWPORT);
  });
  const { withLogs, requireSetup } = fixture;

  function requireShot(mode) {
    const shot = shots.get(mode);
    if (!shot) throw new Error(`no ${mode} render (its test failed)`);
    return shot;
  }

  // A page of its own (its own localStorage); a busy page answers slowly.
  function newPage(label, viewport) {
    return fixture.newPage({ viewport, timeout: FRAMES_MS, label });
  }

  // Loads the console and lets it draw at least `frames` frames for at least
  // `ms`; returns the page's frame rate meanwhile [frames/s].
  async function open(p, query, frames = SETTLE_FRAMES, ms = SETTLE_MS) {
    await loadConsole(p, stack.baseUrl, { query, world: true, timeout: CONNECT_MS });
    const start = await p.evaluate(() => ({ frame: window.leadtime.framesRendered, at: performance.now() }));
    const rate = await p.waitForFunction(({ frame, at, n, minMs }) => {
      const drawn = window.leadtime.framesRendered - frame;
      const elapsed = performance.now() - at;
      return drawn >= n && elapsed >= minMs && (1000 * drawn) / elapsed;
    }, { ...start, n: frames, minMs: ms }, { timeout: FRAMES_MS });
    return rate.jsonValue();
  }

  // The canvas as RGBA bytes, with the stereo debug state and the robot of
  // that same frame: read in one go, so no frame is drawn in between. The
  // settings and the HUD's mode label come along, as each call to a busy
  // page waits for it to finish a frame.
  async function capture(p) {
    const read = await p.evaluate(() => ({
      ...window.__canvasPixels(),
      debug: window.leadtime.stereoDebug(),
      robot: window.leadtime.lastState.robot,
      stereo: window.leadtime.stereo,
      modeLabel: document.querySelector('#stereo-mode-label').textContent,
    }));
    const { debug, robot, stereo, modeLabel } = read;
    assert.ok(Math.hypot(robot.x_m, robot.y_m) < 0.01, `robot not at rest at the origin: ${JSON.stringify(robot)}`);
    return { ...decodePixels(read), debug, robot, stereo, modeLabel };
  }

  // Sets a number in the stereo panel as an operator would (type, then leave the field).
  async function setField(p, id, value) {
    if (await p.locator('#stereo-form').isHidden()) await p.keyboard.press('Digit3');
    await p.fill(`#${id}`, String(value));
    await p.keyboard.press('Tab'); // from the field fill() focused
  }

  for (const mode of ['mono', 'side-by-side', 'cross-eyed', 'top-bottom', 'anaglyph']) {
    test(`?stereo=${mode} renders ${mode}, reports it and keeps antialiasing`, { timeout: TEST_HANG_MS }, () => withLogs(async () => {
      requireSetup();
      const rate = await open(page, `?stereo=${mode}`);
      const shot = await capture(page);
      const file = await saveScreenshot(page, `stereo-${mode}`);
      console.log(`${mode}: ${fmt(rate)} frames/s at ${shot.width}x${shot.height}; screenshot ${file}`);
      shots.set(mode, shot);
      assert.deepEqual(shot.stereo, { mode, ...DEFAULTS });
      assert.equal(shot.debug.mode, mode);
      assert.equal(shot.modeLabel, mode);
      // Every mode draws its eyes straight onto the multisampled canvas.
      assert.equal(shot.debug.antialias.canvas, true, 'the canvas has no antialiasing');
      assert.ok(shot.debug.antialias.samples >= 2, `the canvas has ${shot.debug.antialias.samples} samples per pixel`);
      if (mode === 'mono') assert.equal(shot.debug.eyes, null);
      else assert.ok(shot.debug.eyes?.left && shot.debug.eyes?.right, 'no eye cameras reported');
    }));
  }

  test('mono is one view: one robot, halves that are not a stereo pair', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const shot = requireShot('mono');
    const blobs = orangeBlobs(shot);
    const expected = centrePixel(shot.debug, robotCentre(shot), shot.width, shot.height);
    const { lr, tb } = halfMatches(shot);
    console.log(`mono: robot regions ${blobs.map((b) => `${b.pixels} px, middle x ${fmt(b.middle)}`).join('; ')} (camera puts it at ${fmt(expected.x)}); `
      + `left vs right half: ${matchText(lr)}; top vs bottom: ${matchText(tb)}`);
    assert.equal(blobs.length, 1, `${blobs.length} robot-orange regions in mono`);
    assert.ok(Math.abs(blobs[0].middle - expected.x) <= SILHOUETTE_SLACK_PX, `robot at x ${blobs[0].middle}, the camera puts it at ${expected.x}`);
    assert.ok(lr.medianScore < NOT_PAIR_MAX_SCORE, `mono's halves match like a stereo pair: ${matchText(lr)}`);
    assert.ok(tb.medianScore < NOT_PAIR_MAX_SCORE, `mono's top and bottom match like a stereo pair: ${matchText(tb)}`);
  }));

  // The robot, once per half: [first, second] by the layout's order.
  function robotPair(shot, split) {
    const blobs = orangeBlobs(shot);
    const h = shot[split === 'lr' ? 'width' : 'height'] / 2;
    const first = blobs.filter((b) => (split === 'lr' ? b.middle : b.y) < h);
    const second = blobs.filter((b) => (split === 'lr' ? b.middle : b.y) >= h);
    assert.equal(first.length, 1, `${first.length} robot regions in the first half: ${JSON.stringify(blobs)}`);
    assert.equal(second.length, 1, `${second.length} robot regions in the second half: ${JSON.stringify(blobs)}`);
    return [first[0], second[0]];
  }

  test('side by side: the halves are the left and right eye\'s views, the robot shifted by its disparity', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const shot = requireShot('side-by-side');
    const mono = orangeBlobs(requireShot('mono'))[0];
    const { lr, tb } = halfMatches(shot);
    const [a, b] = robotPair(shot, 'lr');
    const measured = (b.middle - shot.width / 2) - a.middle; // right half minus left half
    const range = robotDisparityRange(shot);
    console.log(`side-by-side: left vs right half: ${matchText(lr)}; top vs bottom: ${matchText(tb)}; robot at x ${fmt(a.middle)} and ${fmt(b.middle)}: `
      + `disparity ${fmt(measured)} px (centre of the body ${fmt(range.centre)} px at ${fmt(depth(shot.debug, robotCentre(shot)), 2)} m), `
      + `rows ${fmt(a.y)} / ${fmt(b.y)}, width ${a.width} / ${b.width} px (mono ${mono.width})`);
    assert.ok(lr.medianScore >= PAIR_MIN_SCORE, `the halves do not match as two views: ${matchText(lr)}`);
    assert.ok(lr.medianShift > 0, `most of the scene lies beyond the zero-parallax plane, yet the median shift is ${lr.medianShift}`);
    assert.ok(tb.medianScore < NOT_PAIR_MAX_SCORE, `top and bottom match, as if stacked: ${matchText(tb)}`);
    assert.ok(range.centre > 10, `the robot, 0.6 m beyond the zero-parallax plane, should have a clear uncrossed disparity: ${range.centre}`);
    assert.ok(Math.abs(measured - range.centre) <= SILHOUETTE_SLACK_PX, `robot disparity ${measured} px, the eye cameras say ${range.centre}`);
    assert.ok(Math.abs(a.y - b.y) <= 1, `vertical disparity: robot rows ${a.y} and ${b.y}`);
    // Each half keeps the mono view's focal length (a crop, not a squeeze).
    for (const blob of [a, b]) assert.ok(Math.abs(blob.width - mono.width) <= 3, `robot ${blob.width} px wide in a half, ${mono.width} px in mono`);
  }));

  test('cross-eyed: the same two views with the halves swapped, so the shift changes sign', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const shot = requireShot('cross-eyed');
    const parallel = requireShot('side-by-side');
    const h = halves(shot);
    const swapped = [alignedDifference(shot, h.left, parallel, h.right, ALIGN_PX), alignedDifference(shot, h.right, parallel, h.left, ALIGN_PX)];
    const unswapped = [alignedDifference(shot, h.left, parallel, h.left, ALIGN_PX), alignedDifference(shot, h.right, parallel, h.right, ALIGN_PX)];
    const { lr } = halfMatches(shot);
    const [a, b] = robotPair(shot, 'lr');
    const measured = (b.middle - shot.width / 2) - a.middle;
    const range = robotDisparityRange(shot);
    const text = (ds) => ds.map((d) => `${fmt(d.difference, 2)} (aligned by ${d.shift} px)`).join(', ');
    const turned = 1000 * angleDifference(cameraHeading(shot.debug), cameraHeading(parallel.debug));
    console.log(`cross-eyed: mean difference to parallel's other half ${text(swapped)}, to its same half ${text(unswapped)} `
      + `grey levels (chase cameras ${fmt(turned, 2)} mrad apart); left vs right half: ${matchText(lr)}; robot shift right half minus left ${fmt(measured)} px (eye disparity ${fmt(range.centre)} px)`);
    for (const d of swapped) assert.ok(d.difference <= SAME_VIEW_MAX_DIFF, `a cross-eyed half differs from parallel's other half by ${d.difference}`);
    for (const d of unswapped) assert.ok(d.difference >= OTHER_VIEW_MIN_DIFF, `a cross-eyed half is parallel's same half (difference ${d.difference})`);
    assert.ok(lr.medianScore >= PAIR_MIN_SCORE, `the halves do not match as two views: ${matchText(lr)}`);
    assert.ok(measured < 0, `the robot shifts ${measured} px from the left half to the right: the sign did not flip`);
    assert.ok(Math.abs(measured + range.centre) <= SILHOUETTE_SLACK_PX, `robot shift ${measured} px, minus the eye disparity is ${-range.centre}`);
  }));

  test('top-bottom: the left eye\'s view above the right eye\'s, in the same rows', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const shot = requireShot('top-bottom');
    const mono = orangeBlobs(requireShot('mono'))[0];
    const { lr, tb } = halfMatches(shot);
    const [top, bottom] = robotPair(shot, 'tb');
    const measured = bottom.middle - top.middle;
    const range = robotDisparityRange(shot);
    const { left, right } = shot.debug.eyes;
    console.log(`top-bottom: top vs bottom: ${matchText(tb)}; left vs right half: ${matchText(lr)}; robot at (${fmt(top.middle)}, ${fmt(top.y)}) and (${fmt(bottom.middle)}, ${fmt(bottom.y)}): `
      + `disparity ${fmt(measured)} px (eye cameras ${fmt(range.centre)}), width ${top.width} / ${bottom.width} px (mono ${mono.width})`);
    assert.deepEqual([left.viewport.y, right.viewport.y], [0, shot.height / 2], 'the left eye is not on top');
    assert.ok(tb.medianScore >= PAIR_MIN_SCORE, `the top and bottom halves do not match as two views: ${matchText(tb)}`);
    assert.ok(tb.medianShift > 0, `median shift ${tb.medianShift} from top to bottom`);
    assert.ok(lr.medianScore < NOT_PAIR_MAX_SCORE, `left and right halves match, as if side by side: ${matchText(lr)}`);
    assert.ok(Math.abs(bottom.y - top.y - shot.height / 2) <= 1, `robot rows ${top.y} and ${bottom.y}: not half a canvas apart`);
    assert.ok(Math.abs(measured - range.centre) <= SILHOUETTE_SLACK_PX, `robot disparity ${measured} px, the eye cameras say ${range.centre}`);
    for (const blob of [top, bottom]) assert.ok(Math.abs(blob.width - mono.width) <= 3, `robot ${blob.width} px wide in a half, ${mono.width} px in mono`);
  }));

  test('anaglyph: red and cyan are the two views, offset by each object\'s disparity', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const shot = requireShot('anaglyph');
    const red = plane(shot, RED);
    const cyan = plane(shot, CYAN);
    const plant = world(PLANT_TOP.x, PLANT_TOP.y, PLANT_TOP.up);
    const robot = bestShift(red, cyan, blockAt(shot, robotCentre(shot), ROBOT_BLOCK), MAX_SHIFT);
    const far = bestShift(red, cyan, blockAt(shot, plant, PLANT_BLOCK), MAX_SHIFT);
    const robotRange = robotDisparityRange(shot);
    const plantExpected = disparity(shot.debug, plant);
    const all = blockMatch(red, cyan, MAX_SHIFT);
    console.log(`anaglyph: red→cyan at the robot ${robot.shift} px (correlation ${fmt(robot.score, 2)}; its body spans ${fmt(robotRange.low)}..${fmt(robotRange.high)} px), `
      + `at the plant ${far.shift} px (${fmt(far.score, 2)}; expected ${fmt(plantExpected)} px at ${fmt(depth(shot.debug, plant), 2)} m); whole image: ${matchText(all)}`);
    assert.ok(robot.score >= 0.3 && far.score >= 0.3, 'red and cyan do not show the same things');
    assert.ok(robot.shift > 0, `the robot, beyond the zero-parallax plane, has red→cyan shift ${robot.shift}`);
    assert.ok(within(robot.shift, robotRange, BLOCK_SLACK_PX), `robot shift ${robot.shift} px outside ${robotRange.low}..${robotRange.high}`);
    assert.ok(Math.abs(far.shift - plantExpected) <= BLOCK_SLACK_PX, `plant shift ${far.shift} px, the eye cameras say ${plantExpected}`);
    assert.ok(far.shift > robot.shift + 50, `the plant (farther from the zero-parallax plane) shifts ${far.shift} px, the robot ${robot.shift}`);
  }));

  test('anaglyph colours are Dubois\'s mix of mono\'s, not channel masking', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const mono = requireShot('mono');
    const shot = requireShot('anaglyph');
    // Wide one-colour regions of mono: both eyes see that colour in the middle.
    const runs = uniformRuns(mono, UNIFORM_RUN_PX);
    const rows = [];
    let largestMaskingError = 0;
    for (const run of runs) {
      const x = Math.floor((run.x0 + run.x1) / 2);
      const i = 4 * ((run.y0 + 8) * shot.width + x);
      const seen = [shot.data[i], shot.data[i + 1], shot.data[i + 2]];
      const expected = duboisOfSame(run.colour);
      const error = Math.max(...seen.map((v, k) => Math.abs(v - expected[k])));
      largestMaskingError = Math.max(largestMaskingError, ...expected.map((v, k) => Math.abs(v - run.colour[k])));
      rows.push({ at: [x, run.y0 + 8], mono: run.colour, anaglyph: seen, dubois: expected.map((v) => Number(v.toFixed(1))), error });
    }
    console.log(`anaglyph colours at ${rows.length} one-colour regions of mono (first 4): ${JSON.stringify(rows.slice(0, 4))}; `
      + `largest error ${fmt(Math.max(...rows.map((r) => r.error)))}, Dubois vs masking up to ${fmt(largestMaskingError)} grey levels`);
    assert.ok(rows.length >= 2, `only ${rows.length} one-colour regions ${UNIFORM_RUN_PX} px wide in mono`);
    for (const row of rows) assert.ok(row.error <= DUBOIS_TOLERANCE, `anaglyph ${row.anaglyph} at ${row.at} for mono ${row.mono}: Dubois gives ${row.dubois}`);
    assert.ok(largestMaskingError >= DUBOIS_VS_MASKING_MIN, 'no region tells Dubois from channel masking');
  }));

  test('anaglyph: the robot\'s disparity follows the zero-parallax distance, crossed in front of it', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const base = requireShot('anaglyph');
    const robotDepth = Number(depth(base.debug, robotCentre(base)).toFixed(2));
    const baseShift = bestShift(plane(base, RED), plane(base, CYAN), blockAt(base, robotCentre(base), ROBOT_BLOCK), MAX_SHIFT).shift;
    const results = [];
    // On the page that rendered the anaglyph, through the settings panel.
    for (const zeroParallax_m of [2, robotDepth, 5]) {
      await setField(page, 'stereo-zero', zeroParallax_m);
      await page.waitForFunction((d) => window.leadtime.stereo.zeroParallax_m === d, zeroParallax_m, { timeout: FRAMES_MS, polling: 100 });
      await framesLater(page, 2, FRAMES_MS);
      const shot = await capture(page);
      assert.equal(shot.debug.settings.zeroParallax_m, zeroParallax_m);
      const red = plane(shot, RED);
      const cyan = plane(shot, CYAN);
      const match = bestShift(red, cyan, blockAt(shot, robotCentre(shot), ROBOT_BLOCK), MAX_SHIFT);
      results.push({ zeroParallax_m, shift: match.shift, score: match.score, range: robotDisparityRange(shot) });
    }
    console.log(`robot at ${robotDepth} m: zero parallax 3 m → ${baseShift} px; ${results.map((r) => `zero parallax ${r.zeroParallax_m} m → red→cyan ${r.shift} px (${fmt(r.score, 2)}; body ${fmt(r.range.low)}..${fmt(r.range.high)})`).join('; ')}`);
    for (const r of results) {
      assert.ok(within(r.shift, r.range, BLOCK_SLACK_PX), `zero parallax ${r.zeroParallax_m} m: robot shift ${r.shift} px outside ${r.range.low}..${r.range.high}`);
    }
    const [nearPlane, onPlane, farPlane] = results;
    assert.ok(nearPlane.shift > 40, `plane at 2 m, robot 1.6 m behind it: shift ${nearPlane.shift}`);
    assert.ok(Math.abs(onPlane.shift) <= 12, `plane through the robot: shift ${onPlane.shift}`);
    assert.ok(farPlane.shift < -40, `plane at 5 m, robot 1.4 m in front of it (crossed): shift ${farPlane.shift}`);
    // Robot 1.6 m, 0.6 m and 0 m behind the plane: the disparity shrinks with the distance.
    assert.ok(nearPlane.shift > baseShift && baseShift > Math.abs(onPlane.shift),
      `shifts ${nearPlane.shift}, ${baseShift}, ${onPlane.shift} px for the plane 1.6, 0.6 and 0 m in front of the robot`);
  }));

  test('the console shows no problem after all modes', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const error = page.locator('#error');
    assert.equal(await error.isHidden(), true, `HUD shows a problem: ${await error.textContent()}`);
    assert.equal(await page.locator('#stereo-problem').isHidden(), true, `stereo panel shows a problem: ${await page.textContent('#stereo-problem')}`);
    await page.context().close(); // its renders would only slow the next test
  }));

  test('the settings panel sets, refuses and stores the mode and the numbers; ?stereo= overrides only the mode', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const p = await newPage('panel', PANEL_VIEWPORT);
    await open(p, '', 2, 0);
    const stereo = () => p.evaluate(() => window.leadtime.stereo);
    assert.deepEqual(await stereo(), { mode: 'mono', ...DEFAULTS });
    assert.equal(await p.locator('#stereo-form').isHidden(), true);

    await p.keyboard.press('Digit3');
    assert.equal(await p.locator('#stereo-form').isVisible(), true, 'the 3 key did not open the panel');
    await p.selectOption('#stereo-mode', 'top-bottom');
    await p.waitForFunction(() => window.leadtime.stereo.mode === 'top-bottom', null, { timeout: FRAMES_MS, polling: 100 });
    assert.equal(await p.textContent('#stereo-mode-label'), 'top-bottom');
    // The console tells the server (client_info): the session's provenance
    // has the mode shown, and its history the change from mono.
    const sessionId = await p.evaluate(() => window.leadtime.sessionId);
    await waitFor(async () => (await api(stack.baseUrl, 'GET', `/api/sessions/${sessionId}`)).json.provenance?.stereo_mode === 'top-bottom',
      HANG_MS, 'the session provenance to say top-bottom');
    const modes = query(stack.dbPath, `SELECT detail FROM events WHERE session_id = ${sessionId} AND kind = 'provenance' ORDER BY rowid`)
      .map((e) => JSON.parse(e.detail)).filter((d) => d.change === 'stereo_mode');
    const last = modes.at(-1);
    assert.deepEqual([last.stereo_mode, last.previous, last.client, last.client_version], ['top-bottom', 'mono', 'console', consoleVersion]);

    await setField(p, 'stereo-eye', 0.5);
    assert.equal(await p.getAttribute('#stereo-eye', 'aria-invalid'), 'true');
    assert.match(await p.textContent('#stereo-problem'), /eye separation must be a number from 0\.01 to 0\.1 m, not 0\.5/);
    assert.equal((await stereo()).eyeSeparation_m, 0.064, 'an out-of-range eye separation was taken');

    await setField(p, 'stereo-eye', 0.07);
    await setField(p, 'stereo-screen', 0.6);
    await p.waitForFunction(() => window.leadtime.stereo.screenWidth_m === 0.6, null, { timeout: FRAMES_MS, polling: 100 });
    assert.equal(await p.getAttribute('#stereo-eye', 'aria-invalid'), null);
    assert.equal(await p.locator('#stereo-problem').isHidden(), true);
    await p.press('#stereo-screen', 'Escape');
    assert.equal(await p.locator('#stereo-form').isHidden(), true, 'Escape did not close the panel');

    // The numbers reach the eyes: a top-bottom view is the screen's full
    // width, so the frustum shear is 0.07 / 0.6.
    await framesLater(p, 2, FRAMES_MS);
    let debug = await p.evaluate(() => window.leadtime.stereoDebug());
    assert.equal(debug.mode, 'top-bottom');
    assert.ok(Math.abs(debug.eyes.left.projectionMatrix[8] - 0.07 / 0.6) < 1e-9, `left eye shear ${debug.eyes.left.projectionMatrix[8]}`);

    const stored = { mode: 'top-bottom', eyeSeparation_m: 0.07, zeroParallax_m: 3, screenWidth_m: 0.6 };
    await open(p, '', 2, 0);
    assert.deepEqual(await stereo(), stored, 'the settings did not survive a reload');
    await open(p, '?stereo=side-by-side', 2, 0);
    assert.deepEqual(await stereo(), { ...stored, mode: 'side-by-side' });
    debug = await p.evaluate(() => window.leadtime.stereoDebug());
    assert.ok(Math.abs(debug.eyes.right.projectionMatrix[8] + 0.07 / 0.3) < 1e-9, `right eye shear ${debug.eyes.right.projectionMatrix[8]} for a 0.3 m half`);
    await open(p, '', 2, 0);
    assert.deepEqual(await stereo(), stored, '?stereo= changed the stored mode');
    await p.context().close();
  }));

  test('no page errors', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    assert.deepEqual(fixture.errors, []);
  }));
});

function within(value, { low, high }, slack) {
  return value >= low - slack && value <= high + slack;
}
