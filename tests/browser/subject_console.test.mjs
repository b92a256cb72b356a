// Browser test of the console a study's subject sees, at 1024 × 640 in the
// server's catching room, with the trial block a study session sends added
// to the real state frames inside the page (tests/lib/catching_page.mjs):
// nothing the protocol's display block does not allow, no technical HUD, no
// experimenter link, no large badge, a compact panel (its area and its
// distance from the can's projected workspace measured), the instructions
// with a Ready button that sends {"type":"ready"}, the home marker, and an
// uninformed subject who never sees automatic catching, before or after an
// abort. The technical HUD stays for a practice room and an observer, fits
// the room, and folds away with H. Screenshots: tests/browser/artifacts/subject-*.png.

import assert from 'node:assert/strict';
import path from 'node:path';
import { describe, test } from 'node:test';
import { ARM_TARGET_MAPPING } from '../../web/src/arm_target.js';
import { catchingInPage, project, three } from '../lib/catching_page.mjs';
import { browserFixture, canvasPixels, framesLater, loadConsole, saveScreenshot, statesLater } from '../lib/console_page.mjs';
import { repoRoot, SUITE_HANG_MS, TEST_HANG_MS } from '../lib/stack.mjs';

const catchingMap = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');
const VIEWPORT = { width: 1024, height: 640 };
const SCREEN_PX = VIEWPORT.width * VIEWPORT.height;
const MAX_SUBJECT_HUD_SHARE = 0.03; // of the screen
const INSTRUCTIONS = 'Balls will be thrown towards you. Bring the can to the marked home position before each throw. Press Ready when you are ready to begin.';
const ALL_SHOWN = { scene: true, cues: true, ball: true, trajectory: true, funnel: true, home_marker: true };
const NOTHING_SHOWN = { scene: false, cues: false, ball: false, trajectory: false, funnel: false, home_marker: false };

const isMagenta = (r, g, b) => r > 140 && b > 120 && g < 0.6 * Math.min(r, b);
const isCanGreen = (r, g, b) => g > 120 && g > r + 50 && g > b + 50;
// The home marker's yellow (web/src/home_marker.js).
const isMarkerYellow = (r, g, b) => r > 200 && g > 160 && b < 120 && r - b > 110;

function count(pixels, predicate, box = null) {
  const { width, height, data } = pixels;
  const x0 = box ? Math.max(0, Math.floor(box.left)) : 0;
  const x1 = box ? Math.min(width, Math.ceil(box.right)) : width;
  const y0 = box ? Math.max(0, Math.floor(box.top)) : 0;
  const y1 = box ? Math.min(height, Math.ceil(box.bottom)) : height;
  let n = 0;
  for (let y = y0; y < y1; y += 1) {
    for (let x = x0; x < x1; x += 1) {
      const i = 4 * (y * width + x);
      if (predicate(data[i], data[i + 1], data[i + 2])) n += 1;
    }
  }
  return n;
}

const overlaps = (a, b) => a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom;

// The trial block of a study session in its `state`, for subject S01.
function studyTrial(state, extra = {}) {
  return { state, subject: { code: 'S01', stereo: {} }, display: ALL_SHOWN, instructions: INSTRUCTIONS, ...extra };
}

describe('the subject\'s console', { timeout: SUITE_HANG_MS }, () => {
  let stack;
  let page;
  const fixture = browserFixture(async (f) => {
    stack = await f.startStack({ serverArgs: ['--map', catchingMap] });
    page = await f.openConsole(stack.baseUrl, { viewport: VIEWPORT, initScripts: [catchingInPage()] });
  });
  const { withLogs, requireSetup } = fixture;

  const setScript = (changes, target = page) => target.evaluate((c) => {
    const script = window.__catching.script;
    if (c.live) c.liveFrom = performance.now();
    Object.assign(script, c);
  }, changes);
  const lt = (target = page) => target.evaluate(() => ({
    subject: window.leadtime.subject, catching: window.leadtime.catching, homeMarker: window.leadtime.homeMarker, trial: window.leadtime.lastState?.trial,
  }));
  // An element's box on screen, or null when it is not shown.
  const box = (selector, target = page) => target.evaluate((s) => {
    const el = document.querySelector(s);
    if (!el) return null;
    const r = el.getBoundingClientRect();
    return r.width > 0 && r.height > 0 ? { left: r.left, top: r.top, right: r.right, bottom: r.bottom, width: r.width, height: r.height } : null;
  }, selector);
  const visibleText = (target = page) => target.evaluate(() => document.body.innerText);
  const goCues = () => page.evaluate(() => {
    const c = window.leadtime.audio.counts.go;
    return c.played + c.muted + c.unplayable;
  });

  // The can's workspace as the operator's inputs reach it (arm_target.js:
  // home ± the keys' and sticks' reach), projected: its box on screen [px].
  async function workspaceBox() {
    const { home, debug } = await page.evaluate(() => ({ home: window.leadtime.armHome, debug: window.leadtime.stereoDebug() }));
    const [rx, ry, rz] = ARM_TARGET_MAPPING.keyboardReach_m;
    const points = [];
    for (const dx of [-rx, rx]) for (const dy of [-ry, ry]) for (const dz of [-rz, rz]) points.push(project(debug, three([home[0] + dx, home[1] + dy, home[2] + dz]), VIEWPORT.width, VIEWPORT.height));
    const xs = points.map((p) => p.x);
    const ys = points.map((p) => p.y);
    return { left: Math.min(...xs), right: Math.max(...xs), top: Math.min(...ys), bottom: Math.max(...ys) };
  }

  test('a practice room shows the technical HUD with the catching room\'s rows, folded away with H', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    await framesLater(page, 5);
    const now = await lt();
    assert.equal(now.subject.active, false);
    assert.ok(await box('#hud'), 'the technical HUD is not shown in a practice room');
    assert.ok(await box('#sim-badge'), 'the simulated-robot badge is not shown in a practice room');
    // A catching room has no pose, speed or drive command.
    for (const id of ['#pose', '#speed', '#command']) assert.equal(await box(id), null, `${id} is shown in a catching room`);
    assert.ok(await box('#catching'), 'the catching row is not shown in a catching room');
    assert.match(await page.textContent('#hud-toggle'), /H/);
    const open = await box('#hud');
    await page.keyboard.press('KeyH');
    await page.waitForFunction(() => window.leadtime.hudCollapsed);
    const folded = await box('#hud');
    console.log(`technical HUD ${open.width.toFixed(0)}×${open.height.toFixed(0)} px open, ${folded.width.toFixed(0)}×${folded.height.toFixed(0)} px folded`);
    assert.ok(folded.height < open.height / 2, `folded HUD ${folded.height} px high, open ${open.height} px`);
    assert.ok(await box('#trial'), 'the trial row went with the details');
    assert.equal(await box('#link'), null, 'the link row stayed');
    await saveScreenshot(page, 'subject-practice-hud-folded');
    await page.keyboard.press('KeyH');
    await page.waitForFunction(() => !window.leadtime.hudCollapsed);
    assert.ok(await box('#link'));
    await saveScreenshot(page, 'subject-practice-hud');
  }));

  test('before the first trial: only the instructions and Ready, which sends {"type":"ready"}', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    await setScript({ trial: studyTrial('waiting_ready'), options: { informed: false } });
    await page.waitForFunction(() => window.leadtime.subject.instructionsShown);
    for (const hidden of ['#hud', '#sim-badge', '#experimenter-link', '#stereo-panel', '#camera-toggle', '#ghost-toggle']) {
      assert.equal(await box(hidden), null, `${hidden} is shown to the subject`);
    }
    assert.equal(await page.textContent('#instructions-text'), INSTRUCTIONS);
    assert.ok(await box('#ready-button'), 'no Ready button');
    assert.ok(await box('#sim-note'), 'the subject is not told the robot is simulated');
    assert.match(await page.textContent('#subject-now'), /Read the instructions, then press Ready/);
    await saveScreenshot(page, 'subject-instructions');
    assert.equal(await page.evaluate(() => window.__wire.ready.length), 0);
    await page.click('#ready-button');
    await page.waitForFunction(() => window.__wire.ready.length === 1);
    assert.deepEqual(await page.evaluate(() => window.__wire.ready.map(({ type }) => ({ type }))), [{ type: 'ready' }]);
    assert.equal(await page.isDisabled('#ready-button'), true, 'Ready can be pressed again');
    // While nobody operates the session, the words say to wait and there is no Ready.
    await setScript({ trial: studyTrial('waiting_operator') });
    await page.waitForFunction(() => window.leadtime.subject.now.startsWith('Please wait'));
    assert.equal((await lt()).subject.readyShown, false);
  }));

  test('a trial: a compact panel clear of the can\'s workspace, the home marker, one counter, nothing technical', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    await setScript({ trial: studyTrial('home_required', { number: 3, of: 20 }), options: { informed: false } });
    await page.waitForFunction(() => window.leadtime.subject.count === 'Trial 3 of 20' && !window.leadtime.subject.instructionsShown);
    assert.equal(await page.textContent('#subject-now'), 'Bring the can to the marked home position');
    await framesLater(page, 4);
    await saveScreenshot(page, 'subject-trial');
    const hud = await box('#subject-hud');
    const share = (hud.width * hud.height) / SCREEN_PX;
    const workspace = await workspaceBox();
    console.log(`subject panel ${hud.width.toFixed(0)}×${hud.height.toFixed(0)} px at (${hud.left.toFixed(0)}, ${hud.top.toFixed(0)}): ${(100 * share).toFixed(1)} % of 1024×640; `
      + `can workspace on screen x ${workspace.left.toFixed(0)}–${workspace.right.toFixed(0)}, y ${workspace.top.toFixed(0)}–${workspace.bottom.toFixed(0)} px`);
    assert.ok(share < MAX_SUBJECT_HUD_SHARE, `the subject's panel covers ${(100 * share).toFixed(1)} % of the screen`);
    assert.ok(!overlaps(hud, workspace), `the subject's panel ${JSON.stringify(hud)} covers the can's workspace ${JSON.stringify(workspace)}`);
    // The marker where the can is brought, drawn yellow about its home.
    const { homeMarker } = await lt();
    assert.equal(homeMarker.visible, true);
    const home = await page.evaluate(() => window.leadtime.armHome);
    three(home).forEach((v, i) => assert.ok(Math.abs(homeMarker.world[i] - v) < 1e-9, `marker at ${homeMarker.world}, home at ${three(home)}`));
    const debug = await page.evaluate(() => window.leadtime.stereoDebug());
    const at = project(debug, three(home), VIEWPORT.width, VIEWPORT.height);
    const pixels = await canvasPixels(page);
    const yellow = count(pixels, isMarkerYellow, { left: at.x - 40, right: at.x + 40, top: at.y - 40, bottom: at.y + 40 });
    console.log(`home marker at pixel (${at.x.toFixed(0)}, ${at.y.toFixed(0)}): ${yellow} yellow pixels within 40 px`);
    assert.ok(yellow > 30, `only ${yellow} marker-yellow pixels about the home position`);
    const text = await visibleText();
    assert.doesNotMatch(text, /throw \d|pose|speed|τv|haptics|link|rtt|dropped|experimenter|arm:|session \d|automatic/i);
    assert.equal((text.match(/Trial \d+ of \d+/g) ?? []).length, 1, `not one trial counter: ${text}`);
    await setScript({ trial: studyTrial('paused', { number: 13, of: 20, message: 'Pause: the balls are being collected' }) });
    await page.waitForFunction(() => window.leadtime.subject.now === 'Pause: the balls are being collected');
    assert.equal(await page.textContent('#subject-count'), 'Trial 13 of 20');
  }));

  test('the protocol\'s display decides what is drawn and sounded', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    // The same throw, frozen in flight: everything allowed, then nothing.
    await setScript({ trial: studyTrial('running', { number: 4, of: 20 }), throwNumber: 7, t_s: 0.3, live: false, options: { informed: false } });
    await page.waitForFunction(() => window.leadtime.catching.ballVisible && window.leadtime.catching.funnelVisible);
    await framesLater(page, 4);
    const shownMagenta = count(await canvasPixels(page), isMagenta);
    assert.ok(shownMagenta > 20, `only ${shownMagenta} magenta pixels with the ball allowed`);
    const worldShown = await page.evaluate(() => window.leadtime.worldObjects);
    assert.ok(worldShown > 0);

    const before = await goCues();
    await setScript({ trial: studyTrial('running', { number: 5, of: 20, display: NOTHING_SHOWN }), throwNumber: 8, t_s: 0.3 });
    await page.waitForFunction(() => window.leadtime.lastState?.catching?.ball?.throw_number === 8 && window.leadtime.subject.display.ball === false);
    await framesLater(page, 4);
    const now = await lt();
    assert.deepEqual(
      { ball: now.catching.ballVisible, trajectory: now.catching.trajectoryVisible, funnel: now.catching.funnelVisible, marker: now.homeMarker.visible },
      { ball: false, trajectory: false, funnel: false, marker: false },
    );
    const pixels = await canvasPixels(page);
    assert.equal(count(pixels, isMagenta), 0, 'magenta pixels with the ball, trajectory and funnel not allowed');
    assert.equal(count(pixels, isMarkerYellow), 0, 'the home marker is drawn though not allowed');
    assert.equal(await page.evaluate(() => window.leadtime.sceneShown), false, 'the room is drawn though not allowed');
    assert.equal(await goCues(), before, 'a "go" sounded though cues are not allowed');
    await saveScreenshot(page, 'subject-display-nothing');
    // Allowed again: the next throw is drawn and sounds.
    await setScript({ trial: studyTrial('running', { number: 6, of: 20 }), throwNumber: 9, t_s: 0.3 });
    await page.waitForFunction(() => window.leadtime.catching.ballVisible && window.leadtime.sceneShown);
    assert.equal(await goCues(), before + 1);
  }));

  test('an uninformed subject never sees automatic catching, before or after an abort', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    // Automatic catching has the arm during a trial, uninformed.
    await setScript({ trial: studyTrial('running', { number: 7, of: 20 }), throwNumber: 10, t_s: 0.3, options: { informed: false, assisted: true } });
    await page.waitForFunction(() => window.leadtime.lastState?.catching?.ball?.throw_number === 10);
    await framesLater(page, 4);
    const checkUninformed = async (when) => {
      const { catching, subject } = await lt();
      assert.equal(subject.informed, false, when);
      assert.equal(catching.arm.assistedShown, false, `the can shows the takeover ${when}`);
      const green = count(await canvasPixels(page), isCanGreen);
      assert.equal(green, 0, `${green} takeover-green pixels ${when}`);
      assert.doesNotMatch(await visibleText(), /automatic|assist/i, when);
    };
    await checkUninformed('during a trial');
    // The run aborted: its last frame names no subject, and the session's arm
    // is left to automatic catching, now "informed" for whoever operates next.
    await setScript({ trial: { state: 'aborted' }, options: { informed: true, assisted: true } });
    await page.waitForFunction(() => window.leadtime.lastState?.trial?.state === 'aborted');
    await statesLater(page, 5); // (the page hands its view the frame as the subject may see it: not "informed")
    await framesLater(page, 4);
    assert.equal((await lt()).subject.active, true, 'the page left the subject\'s view after the abort');
    assert.equal(await page.textContent('#subject-now'), 'Stopped: please wait for the experimenter');
    await checkUninformed('after the abort');
    assert.equal(await box('#hud'), null, 'the technical HUD came back after the abort');
    await saveScreenshot(page, 'subject-aborted');
  }));

  test('an observer of the same session sees the technical HUD, not the subject\'s', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const sessionId = await page.evaluate(() => window.leadtime.sessionId);
    const watcher = await fixture.newPage({ viewport: VIEWPORT, initScripts: [catchingInPage()], label: 'observer' });
    await loadConsole(watcher, stack.baseUrl, { query: `?session=${sessionId}&observe=1` });
    await setScript({ trial: studyTrial('running', { number: 8, of: 20 }), options: { informed: true, assisted: true } }, watcher);
    await watcher.waitForFunction(() => window.leadtime.lastState?.trial?.subject?.code === 'S01');
    await framesLater(watcher, 4);
    assert.equal((await lt(watcher)).subject.active, false);
    assert.ok(await box('#hud', watcher), 'the observer has no technical HUD');
    assert.equal(await box('#subject-hud', watcher), null);
    assert.match(await watcher.textContent('#catching'), /AUTOMATIC/);
    await watcher.close();
  }));
});
