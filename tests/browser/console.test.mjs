// Browser test of the operator console against the real server and agent:
// the page connects, renders the scene, and drives the simulated robot.
//
// Run from the repo root: node --test tests/browser/
// Needs: the built binaries (LEADTIME_BUILD_DIR, default <repo>/build),
// web/dist (cd web && npm ci && npm run build), Debian's /usr/bin/chromium,
// and tests/node_modules (cd tests && npm ci).

import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { chromium } from 'playwright-core';
import { requireExecutable } from '../lib/processes.mjs';
import { repoRoot as repo, startAgent, startServer } from '../lib/stack.mjs';

const webRoot = path.join(repo, 'web', 'dist');
const artifacts = path.join(repo, 'tests', 'browser', 'artifacts');
const chromiumPath = '/usr/bin/chromium';

const STARTUP_MS = 15000;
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

describe('operator console', { timeout: 120000 }, () => {
  const children = [];
  let tmpDir;
  let browser;
  let page;
  let baseUrl;
  const pageErrors = [];
  let setupError = null;
  let setupReported = false;

  // Appends everything the processes and the page said to a failure.
  async function withLogs(fn) {
    try {
      return await fn();
    } catch (err) {
      if (err.leadtimeLogsAttached) throw err;
      err.leadtimeLogsAttached = true;
      const logs = children.map((c) => c.report()).join('\n');
      const pageLog = pageErrors.length ? `\n--- page errors:\n${pageErrors.join('\n')}` : '';
      err.message = `${err.message}\n${logs}${pageLog}`;
      throw err;
    }
  }

  // A failed set-up fails every test (rather than cancelling them, which the
  // runner's totals would hide); the first carries the full story.
  function requireSetup() {
    if (!setupError) return;
    if (setupReported) {
      const short = new Error(`set-up failed: ${setupError.message.split('\n')[0]}`);
      short.leadtimeLogsAttached = true;
      throw short;
    }
    setupReported = true;
    throw setupError;
  }

  async function pose() {
    return page.evaluate(() => {
      const { robot } = window.leadtime.lastState;
      return { x: robot.x_m, y: robot.y_m, heading: robot.heading_rad, speed: robot.speed_mps };
    });
  }

  before(() => withLogs(async () => {
    assert.ok(fs.existsSync(path.join(webRoot, 'index.html')), `${webRoot}/index.html missing: run "npm ci && npm run build" in web/`);
    requireExecutable(chromiumPath, 'Chromium (apt-get install chromium)');

    tmpDir = fs.mkdtempSync(path.join(os.tmpdir(), 'leadtime-browser-'));
    const agent = await startAgent({ dir: tmpDir });
    children.push(agent.agent);
    const stack = await startServer({ agentAddress: agent.address, dir: tmpDir });
    children.push(stack.server);
    baseUrl = stack.baseUrl;

    browser = await chromium.launch({
      executablePath: chromiumPath,
      headless: true,
      timeout: STARTUP_MS,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    });
    page = await browser.newPage({ viewport: VIEWPORT });
    page.setDefaultTimeout(CONNECT_MS);
    page.on('pageerror', (err) => pageErrors.push(`pageerror: ${err.message}`));
    page.on('console', (msg) => {
      if (msg.type() === 'error') pageErrors.push(`console.error: ${msg.text()}`);
    });
  }).catch((err) => {
    setupError = err;
  }), { timeout: 60000 });

  after(async () => {
    if (browser) await browser.close().catch(() => {});
    await Promise.all(children.map((c) => c.stop()));
    if (tmpDir) fs.rmSync(tmpDir, { recursive: true, force: true });
  });

  test('connects to a session and receives live state', { timeout: 40000 }, () => withLogs(async () => {
    requireSetup();
    await page.goto(`${baseUrl}/`, { waitUntil: 'load', timeout: CONNECT_MS });
    await page.waitForFunction(
      () => window.leadtime && window.leadtime.status === 'connected' && window.leadtime.statesReceived > 0,
      null,
      { timeout: CONNECT_MS },
    );
    assert.equal((await page.textContent('#status')).trim(), 'connected');
    assert.match(await page.textContent('#pose'), /x [+-]\d+\.\d\d m {2}y [+-]\d+\.\d\d m/);
    assert.match(await page.textContent('#sim-badge'), /simulated robot/i);

    // State keeps flowing (SPEC: >= 60 Hz); 10 frames in 2 s is a loose floor
    // for a busy machine.
    const before = await page.evaluate(() => window.leadtime.statesReceived);
    await page.waitForFunction((n) => window.leadtime.statesReceived >= n + 10, before, { timeout: 2000 });
  }));

  test('renders the scene into the WebGL canvas', { timeout: 30000 }, () => withLogs(async () => {
    requireSetup();
    await page.waitForFunction(() => window.leadtime.framesRendered >= 10, null, { timeout: 10000 });
    const pixels = await page.evaluate(() => {
      const source = document.querySelector('#view canvas');
      const copy = document.createElement('canvas');
      copy.width = source.width;
      copy.height = source.height;
      const ctx = copy.getContext('2d', { willReadFrequently: true });
      ctx.drawImage(source, 0, 0);
      const data = ctx.getImageData(0, 0, copy.width, copy.height).data;
      const colours = new Set();
      let robot = 0;
      for (let i = 0; i < data.length; i += 4) {
        const r = data[i];
        const g = data[i + 1];
        const b = data[i + 2];
        colours.add((r << 16) | (g << 8) | b);
        if (r > 90 && r > 1.3 * g && g > 1.3 * b) robot += 1; // the body's orange, lit or shaded
      }
      return { width: copy.width, height: copy.height, distinct: colours.size, robot };
    });
    console.log(`canvas ${pixels.width}x${pixels.height}: ${pixels.distinct} distinct colours, ${pixels.robot} robot-orange pixels`);
    assert.ok(pixels.distinct > MIN_DISTINCT_COLOURS, `only ${pixels.distinct} distinct colours in the canvas`);
    assert.ok(pixels.robot > MIN_ROBOT_PIXELS, `only ${pixels.robot} robot-coloured pixels: is the robot drawn?`);
  }));

  test('holding ArrowUp drives the robot forward, releasing stops it', { timeout: 30000 }, () => withLogs(async () => {
    requireSetup();
    // Motion commands flow once the server has synchronized with the agent's clock.
    await page.waitForFunction(() => (window.leadtime.lastState?.link?.commands_sent ?? 0) > 0, null, { timeout: 10000 });
    const start = await pose();
    await page.keyboard.down('ArrowUp');
    await page.waitForTimeout(DRIVE_HOLD_MS);
    await page.keyboard.up('ArrowUp');
    // After release the robot must come to rest (1 m/s at 1 m/s² plus the
    // command delay is well under 5 s).
    await page.waitForFunction(() => Math.abs(window.leadtime.lastState.robot.speed_mps) < 0.02, null, { timeout: 5000 });
    const end = await pose();

    const dx = end.x - start.x;
    const dy = end.y - start.y;
    const forward = dx * Math.cos(start.heading) + dy * Math.sin(start.heading);
    const sideways = -dx * Math.sin(start.heading) + dy * Math.cos(start.heading);
    console.log(`drove ${forward.toFixed(3)} m forward, ${sideways.toFixed(3)} m sideways`);
    assert.ok(forward > MIN_FORWARD_M, `robot moved only ${forward.toFixed(3)} m forward (from ${JSON.stringify(start)} to ${JSON.stringify(end)})`);
    assert.ok(Math.abs(sideways) < MAX_SIDEWAYS_M, `robot drifted ${sideways.toFixed(3)} m sideways on a straight command`);
  }));

  test('saves a screenshot and shows no errors', { timeout: 20000 }, () => withLogs(async () => {
    requireSetup();
    fs.mkdirSync(artifacts, { recursive: true });
    const file = path.join(artifacts, 'console.png');
    await page.screenshot({ path: file });
    console.log(`screenshot: ${file}`);
    assert.deepEqual(pageErrors, []);
    // The HUD's error box shows rejected frames and server error replies (for
    // instance to an input frame the server found invalid).
    const hudError = await page.locator('#error');
    assert.equal(await hudError.isHidden(), true, `HUD shows an error: ${await hudError.textContent()}`);
  }));
});
