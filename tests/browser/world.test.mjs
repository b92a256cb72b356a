// Browser test of the console's world and haptics display against the real
// server and agent: with --map the console draws the room and every entity
// the server lists; without one it draws none; a haptic bridge shows in the HUD.
//
// Run from the repo root: node --test tests/browser/
// Needs what console.test.mjs needs (built binaries, web/dist, /usr/bin/chromium,
// tests/node_modules).

import assert from 'node:assert/strict';
import path from 'node:path';
import { describe, test } from 'node:test';
import WebSocket from 'ws';
import { deviceFrame } from '../lib/bridge_wire.mjs';
import { browserFixture, canvasPixels, changedFraction, distinctColours, framesLater, isRobotOrange, saveScreenshot } from '../lib/console_page.mjs';
import { api, repoRoot as repo, SUITE_HANG_MS, TEST_HANG_MS } from '../lib/stack.mjs';

const officeMap = path.join(repo, 'shared', 'data', 'maps', 'office.map');

// Two pages render at once in software (SwiftShader): a smaller canvas keeps a
// loaded machine responsive; the thresholds below hold at this size.
const VIEWPORT = { width: 960, height: 540 };
// No noise and no drift: the robot rests exactly at the origin, so the two
// consoles' chase cameras stand at the same place and the renders compare.
const STILL_ROBOT = ['--perfect-robot', '--laser-noise', '0', '--laser-heading-noise', '0'];

// A pixel counts as changed when its RGB channels differ by more than this in
// sum; antialiasing noise between identical renders stays far below.
const PIXEL_CHANGE = 48;
// The chase camera starts 3.2 m behind the robot, outside the office's back
// wall, so the whole view is seen through that wall, and the room's floor,
// the furniture and the far walls fill most of the rest: about 85 % of the
// 1280x720 canvas changes (the test prints it). The server's predicted
// heading wanders by a few mrad while the robot rests, so two renders of the
// same scene differ too, at the grid lines: 0.5-1.5 %. 25 % and 10 % sit far
// from both.
const MIN_WORLD_CHANGED = 0.25;
const MAX_STILL_CHANGED = 0.1;
// The walls and furniture bring colours the empty floor does not have.
const MIN_EXTRA_COLOURS = 200;
// The office chairs are the only saturated blue (hue 210-235°) in the scene;
// the robot's cyan arrow and lens lie near 196°. Three chairs are in view
// (thousands of pixels, printed); an empty floor has next to none.
const MIN_CHAIR_PIXELS = 1000;
const MAX_CHAIR_PIXELS_WITHOUT = 100;
// The robot, seen through the semi-transparent back wall, must still show
// (console.test.mjs's orange test and bound).
const MIN_ROBOT_PIXELS = 500;

const bridgeHello = { type: 'hello', device: 'sim', name: 'browser test bridge', force_limit_n: 8, rate_hz: 1000 };
const ROTATE_BUTTON = 1 << 1; // the server's rotate-mode button (docs/haptic-bridge.md)

// Two pages are open at once: neither may be throttled as a background tab.
const NO_THROTTLING = ['--disable-background-timer-throttling', '--disable-renderer-backgrounding', '--disable-backgrounding-occluded-windows'];

// Pixels of the office chairs' blue and of the robot's orange.
function colourCounts(pixels) {
  let chair = 0;
  let robot = 0;
  const d = pixels.data;
  for (let i = 0; i < d.length; i += 4) {
    const r = d[i];
    const g = d[i + 1];
    const b = d[i + 2];
    if (isRobotOrange(r, g, b)) robot += 1;
    const max = Math.max(r, g, b);
    const min = Math.min(r, g, b);
    if (max !== b || max < 80 || (max - min) / max < 0.4) continue;
    const hue = 60 * (4 + (r - g) / (max - min)); // blue sector of the hue circle [°]
    if (hue >= 210 && hue <= 235) chair += 1;
  }
  return { chair, robot };
}

// Plays a haptic bridge (as tests/api/haptics.test.mjs does): each handle
// frame is answered with the next device frame, the handle held at the centre.
function playBridge(url, buttons) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(url, { perMessageDeflate: false });
    let seq = 0;
    let stopped = false;
    const send = () => { if (!stopped && ws.readyState === WebSocket.OPEN) ws.send(deviceFrame({ seq: ++seq, buttons })); };
    ws.on('message', (data, isBinary) => {
      if (isBinary) send();
      else if (JSON.parse(data.toString()).type === 'welcome') send();
      else reject(new Error(`bridge refused: ${data}`));
    });
    ws.once('open', () => {
      ws.send(JSON.stringify(bridgeHello));
      resolve({ close() { stopped = true; ws.close(); } });
    });
    ws.once('error', reject);
  });
}

describe('console world and haptics', { timeout: SUITE_HANG_MS }, () => {
  let withMap; // { stack, page, world }
  let withoutMap;
  const { withLogs, requireSetup, errors } = browserFixture(async (fixture) => {
    const mapStack = await fixture.startStack({ serverArgs: ['--map', officeMap], agentArgs: ['--map', officeMap, ...STILL_ROBOT] });
    const plainStack = await fixture.startStack({ agentArgs: STILL_ROBOT });
    const world = await api(mapStack.baseUrl, 'GET', '/api/world');
    assert.equal(world.status, 200, `GET /api/world: ${world.text}`);
    withMap = { stack: mapStack, page: await fixture.openConsole(mapStack.baseUrl, { viewport: VIEWPORT, label: 'office' }), world: world.json };
    withoutMap = { stack: plainStack, page: await fixture.openConsole(plainStack.baseUrl, { viewport: VIEWPORT, label: 'no map' }) };
  }, { setupTimeout: 90000, browserArgs: NO_THROTTLING });

  async function hudText(page, id) {
    return (await page.textContent(`#${id}`)).trim();
  }

  test('draws the room and every entity of the server\'s map', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const { page, world } = withMap;
    assert.ok(world.entities.length >= 10, `office.map has only ${world.entities.length} entities`);
    await page.waitForFunction(() => window.leadtime.worldObjects > 0);
    const drawn = await page.evaluate(() => ({ objects: window.leadtime.worldObjects, source: window.leadtime.worldSource }));
    console.log(`office: ${drawn.objects} world objects drawn for ${world.entities.length} entities and the room`);
    assert.equal(drawn.objects, world.entities.length + 1);
    assert.equal(drawn.source, world.source);
    // The scene frame, which older consoles refused, is taken without complaint.
    const error = page.locator('#error');
    assert.equal(await error.isHidden(), true, `HUD shows a problem: ${await error.textContent()}`);
    assert.doesNotMatch(await error.textContent(), /bad \w+ frame/);
  }));

  test('draws no world when the server has no map', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const { page, stack } = withoutMap;
    assert.equal((await api(stack.baseUrl, 'GET', '/api/world')).status, 404);
    const drawn = await page.evaluate(() => ({ objects: window.leadtime.worldObjects, source: window.leadtime.worldSource }));
    assert.deepEqual(drawn, { objects: 0, source: null });
  }));

  test('the world changes what the canvas shows', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const pages = [withMap.page, withoutMap.page];
    // Enough frames for the camera to settle behind the resting robot, on
    // both pages: they render at once, so their frames are counted at once.
    const frames = await Promise.all(pages.map((page) => page.evaluate(() => window.leadtime.framesRendered)));
    await Promise.all(pages.map((page, i) => page.waitForFunction((n) => window.leadtime.framesRendered >= n + 30, frames[i])));
    for (const page of pages) {
      const robot = await page.evaluate(() => window.leadtime.lastState.robot);
      assert.ok(Math.hypot(robot.x_m, robot.y_m) < 0.01 && Math.abs(robot.heading_rad) < 0.01, `robot not at rest at the origin: ${JSON.stringify(robot)}`);
    }
    const office = await canvasPixels(withMap.page);
    const plain = await canvasPixels(withoutMap.page);
    await framesLater(withoutMap.page, 3);
    const plainAgain = await canvasPixels(withoutMap.page);

    const worldChanged = changedFraction(office, plain, PIXEL_CHANGE);
    const stillChanged = changedFraction(plain, plainAgain, PIXEL_CHANGE);
    const colours = { office: distinctColours(office), plain: distinctColours(plain) };
    const counts = { office: colourCounts(office), plain: colourCounts(plain) };
    console.log(`canvas ${office.width}x${office.height}: ${(100 * worldChanged).toFixed(1)} % of pixels changed by the world `
      + `(${(100 * stillChanged).toFixed(2)} % between two renders without it); distinct colours ${colours.office} with, ${colours.plain} without; `
      + `chair-blue pixels ${counts.office.chair} with, ${counts.plain.chair} without; robot-orange ${counts.office.robot} with, ${counts.plain.robot} without`);
    await saveScreenshot(withMap.page, 'console-office');

    assert.ok(stillChanged < MAX_STILL_CHANGED, `${(100 * stillChanged).toFixed(2)} % of pixels changed between two renders of a still scene`);
    assert.ok(worldChanged > MIN_WORLD_CHANGED, `the world changed only ${(100 * worldChanged).toFixed(1)} % of the pixels`);
    assert.ok(colours.office > colours.plain + MIN_EXTRA_COLOURS, `distinct colours ${colours.office} with the world, ${colours.plain} without`);
    assert.ok(counts.office.chair > MIN_CHAIR_PIXELS, `only ${counts.office.chair} chair-blue pixels: are the office chairs drawn?`);
    assert.ok(counts.plain.chair < MAX_CHAIR_PIXELS_WITHOUT, `${counts.plain.chair} chair-blue pixels without a world`);
    assert.ok(counts.office.robot > MIN_ROBOT_PIXELS, `only ${counts.office.robot} robot-orange pixels: does the back wall hide the robot?`);
  }));

  test('the HUD says there is no haptic device, then shows the one that attaches', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    for (const { page } of [withMap, withoutMap]) {
      await page.waitForFunction(() => document.querySelector('#haptics').textContent.includes('no haptic device'));
    }
    const { page, stack } = withoutMap;
    const sessionId = await page.evaluate(() => window.leadtime.lastState.session_id);
    // Holding the rotate button with the robot at rest asks for rotate mode.
    const bridge = await playBridge(`${stack.wsUrl}/ws/sessions/${sessionId}/haptics`, ROTATE_BUTTON);
    try {
      await page.waitForFunction(() => {
        const text = document.querySelector('#haptics').textContent;
        const rate = /^haptics (\d+) Hz, p99 (\d+\.\d\d) ms/.exec(text);
        return rate && Number(rate[1]) >= 500 && text.includes('browser test bridge') && text.includes('rotate mode');
      });
      await page.waitForFunction(() => document.querySelector('#command').textContent.endsWith('haptic input'));
      console.log(`HUD: haptics "${await hudText(page, 'haptics')}", command "${await hudText(page, 'command')}"`);
    } finally {
      bridge.close();
    }
    await page.waitForFunction(() => document.querySelector('#haptics').textContent.includes('no haptic device'));
  }));

  test('shows no errors', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    assert.deepEqual(errors, []);
    for (const { page } of [withMap, withoutMap]) {
      const error = page.locator('#error');
      assert.equal(await error.isHidden(), true, `HUD shows a problem: ${await error.textContent()}`);
    }
  }));
});
