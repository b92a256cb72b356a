// Browser test of the operator console against the real server and agent:
// the page connects, renders the scene, and drives the simulated robot.
//
// Run from the repo root: node --test tests/browser/
// Needs: the built binaries (LEADTIME_BUILD_DIR, default <repo>/build),
// web/dist (cd web && npm ci && npm run build), Debian's /usr/bin/chromium,
// and tests/node_modules (cd tests && npm ci).

import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import { browserFixture, canvasPixels, distinctColours, holdUntilSent, loadConsole, quietWindow, robotOrangePixels, saveScreenshot } from '../lib/console_page.mjs';
import { SUITE_HANG_MS, TEST_HANG_MS } from '../lib/stack.mjs';

const CONNECT_MS = 20000;
const VIEWPORT = { width: 1280, height: 720 };

// A canvas the page never drew on reads back as one colour (cleared or blank),
// and a flat fill or a lone clear colour with a few lines gives a handful.
// The real scene has the background, a fogged floor whose shade changes with
// distance, two grid line colours, a lit robot shaded across its curved body,
// and antialiased edges blending all of these: over a thousand colours at
// 1280x720 (the test prints the count). 256 sits far from both.
const MIN_DISTINCT_COLOURS = 256;
// The robot body is the only orange object. From the chase camera it covers
// about 2,500 pixels at 1280x720; 500 proves the robot is drawn where the
// camera looks, not just a stray edge.
const MIN_ROBOT_PIXELS = 500;

const DRIVE_HOLD_MS = 1500;
// The keyboard ramps the command to 1 m/s and the robot accelerates at 1 m/s²,
// so 1.5 s of ArrowUp covers about a metre; 0.3 m leaves room for the command
// delay and a slow, software-rendered browser.
const MIN_FORWARD_M = 0.3;
const MAX_SIDEWAYS_M = 0.1;

describe('operator console', { timeout: SUITE_HANG_MS }, () => {
  let page;
  let baseUrl;
  let newPage;
  const { withLogs, requireSetup, errors } = browserFixture(async (fixture) => {
    newPage = (options) => fixture.newPage(options);
    const dir = fixture.tempDir();
    const agent = await fixture.startAgent({ dir });
    baseUrl = (await fixture.startServer({ agentAddress: agent.address, dir })).baseUrl;
    // Opened here, loaded by the first test: connecting is what it checks.
    page = await fixture.newPage({ viewport: VIEWPORT, timeout: CONNECT_MS, label: 'console' });
  });

  async function pose() {
    return page.evaluate(() => {
      const { robot } = window.leadtime.lastState;
      return { x: robot.x_m, y: robot.y_m, heading: robot.heading_rad, speed: robot.speed_mps };
    });
  }

  test('connects to a session and receives live state', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    await loadConsole(page, baseUrl, { timeout: CONNECT_MS });
    assert.equal((await page.textContent('#status')).trim(), 'connected');
    assert.match(await page.textContent('#pose'), /x [+-]\d+\.\d\d m {2}y [+-]\d+\.\d\d m/);
    assert.match(await page.textContent('#sim-badge'), /simulated robot/i);

    // State keeps flowing (60 Hz, docs/http-api.md); 10 frames in 2 s of the
    // server's clock (the frames' own stamps) is a loose floor.
    const before = await page.evaluate(() => window.__wire.frames.length);
    await page.waitForFunction((n) => window.__wire.frames.length >= n + 11, before);
    const stamps = await page.evaluate((n) => window.__wire.frames.slice(n, n + 11).map((f) => Number(f.server_time_ns)), before);
    const spanMs = (stamps.at(-1) - stamps[0]) / 1e6;
    assert.ok(spanMs <= 2000, `10 state frames took ${spanMs.toFixed(0)} ms of the server's clock`);
  }));

  test('renders the scene into the WebGL canvas', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    await page.waitForFunction(() => window.leadtime.framesRendered >= 10);
    const canvas = await canvasPixels(page);
    const pixels = { width: canvas.width, height: canvas.height, distinct: distinctColours(canvas), robot: robotOrangePixels(canvas) };
    console.log(`canvas ${pixels.width}x${pixels.height}: ${pixels.distinct} distinct colours, ${pixels.robot} robot-orange pixels`);
    assert.ok(pixels.distinct > MIN_DISTINCT_COLOURS, `only ${pixels.distinct} distinct colours in the canvas`);
    assert.ok(pixels.robot > MIN_ROBOT_PIXELS, `only ${pixels.robot} robot-coloured pixels: is the robot drawn?`);
  }));

  test('holding ArrowUp drives the robot forward, releasing stops it', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    // Motion commands flow once the server has synchronized with the agent's clock.
    await page.waitForFunction(() => (window.leadtime.lastState?.link?.commands_sent ?? 0) > 0);
    const start = await pose();
    const mark = await page.evaluate(() => window.__wire.sent.length);
    await page.keyboard.down('ArrowUp');
    await holdUntilSent(page, mark, { minMs: DRIVE_HOLD_MS });
    await page.keyboard.up('ArrowUp');
    // After release the robot must come to rest (1 m/s at 1 m/s² plus the
    // command delay is well under 5 s).
    await page.waitForFunction(() => Math.abs(window.leadtime.lastState.robot.speed_mps) < 0.02);
    const end = await pose();

    const dx = end.x - start.x;
    const dy = end.y - start.y;
    const forward = dx * Math.cos(start.heading) + dy * Math.sin(start.heading);
    const sideways = -dx * Math.sin(start.heading) + dy * Math.cos(start.heading);
    console.log(`drove ${forward.toFixed(3)} m forward, ${sideways.toFixed(3)} m sideways`);
    assert.ok(forward > MIN_FORWARD_M, `robot moved only ${forward.toFixed(3)} m forward (from ${JSON.stringify(start)} to ${JSON.stringify(end)})`);
    assert.ok(Math.abs(sideways) < MAX_SIDEWAYS_M, `robot drifted ${sideways.toFixed(3)} m sideways on a straight command`);
  }));

  test('the driving room\'s HUD has the driving rows and no catching row', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const shown = (id) => page.evaluate((i) => {
      const r = document.getElementById(i).getBoundingClientRect();
      return r.width > 0 && r.height > 0;
    }, id);
    for (const id of ['pose', 'speed', 'command', 'link', 'delay']) assert.equal(await shown(id), true, `${id} is not shown in a driving room`);
    assert.equal(await shown('catching'), false, 'the catching row is shown in a driving room');
    assert.equal(await page.evaluate(() => document.getElementById('hud').dataset.room), 'driving');
  }));

  test('a console opened to observe shows it, and sends no input when keys are held', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const sessionId = await page.evaluate(() => window.leadtime.sessionId);
    const watcher = await newPage({ viewport: VIEWPORT, timeout: CONNECT_MS, label: 'observer' });
    await loadConsole(watcher, baseUrl, { query: `?session=${sessionId}&observe=1`, timeout: CONNECT_MS });
    assert.match(await watcher.textContent('#session'), new RegExp(`session ${sessionId}.*observing \\(read-only\\)`));
    await watcher.keyboard.down('ArrowUp');
    await quietWindow(watcher, 1000);
    await watcher.keyboard.up('ArrowUp');
    const sent = await watcher.evaluate(() => window.__wire.sent.length);
    assert.equal(sent, 0, `an observer sent ${sent} input messages`);
    const speed = await watcher.evaluate(() => window.leadtime.lastState.robot.speed_mps);
    assert.ok(Math.abs(speed) < 0.02, `the robot moves at ${speed} m/s under an observer's keys`);
    await watcher.close();
  }));

  test('saves a screenshot and shows no errors', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const file = await saveScreenshot(page, 'console');
    console.log(`screenshot: ${file}`);
    assert.deepEqual(errors, []);
    // The HUD's error box shows rejected frames and server error replies (for
    // instance to an input frame the server found invalid).
    const hudError = await page.locator('#error');
    assert.equal(await hudError.isHidden(), true, `HUD shows an error: ${await hudError.textContent()}`);
  }));
});
