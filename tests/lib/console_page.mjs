// Opening the operator console in Debian's Chromium for the browser tests,
// with what the page sends and receives on its WebSocket recorded in the page
// (window.__wire) and, on request, a fake gamepad the test moves
// (window.__pad), since headless Chromium has no gamepads, and a fake WebXR
// headset (window.__xr), since it has no XR runtime either; the canvas read
// back as pixels; and browserFixture(), the set-up and tear-down every
// browser test shares.

import fs from 'node:fs';
import path from 'node:path';
import { after, before } from 'node:test';
import { chromium } from 'playwright-core';
import { requireExecutable } from './processes.mjs';
import * as stack from './stack.mjs';

const { repoRoot, HANG_MS } = stack;

export const chromiumPath = '/usr/bin/chromium';
export const webRoot = path.join(repoRoot, 'web', 'dist');
export const artifacts = path.join(repoRoot, 'tests', 'browser', 'artifacts');
export const launchArgs = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

// `args`: more Chromium switches, after launchArgs.
export async function launchBrowser({ args = [] } = {}) {
  if (!fs.existsSync(path.join(webRoot, 'index.html'))) throw new Error(`${webRoot}/index.html missing: run "npx vite build" in web/`);
  requireExecutable(chromiumPath, 'Chromium (apt-get install chromium)');
  return chromium.launch({ executablePath: chromiumPath, headless: true, timeout: HANG_MS, args: [...launchArgs, ...args] });
}

// Runs in the page before its own scripts: every input message the console
// sends (drive `input` and `arm_target`; a subject's `ready` apart), every state frame it receives with
// its arrival time, and the server's error frames' messages.
function recordWire() {
  const wire = { sent: [], frames: [], errors: [], opened: 0, ready: [] };
  window.__wire = wire;
  const Native = window.WebSocket;
  const send = Native.prototype.send;
  Native.prototype.send = function recordedSend(data) {
    try {
      const message = JSON.parse(data);
      if (message.type === 'input' || message.type === 'arm_target') wire.sent.push({ ...message, at: performance.now() });
      if (message.type === 'ready') wire.ready.push({ ...message, at: performance.now() });
    } catch {
      // not JSON: the server will say so
    }
    return send.call(this, data);
  };
  window.WebSocket = class RecordedWebSocket extends Native {
    constructor(...args) {
      super(...args);
      wire.opened += 1;
      this.addEventListener('message', (event) => {
        if (typeof event.data !== 'string' || !event.data.startsWith('{"')) return;
        const frame = JSON.parse(event.data);
        if (frame.type === 'error') wire.errors.push(frame.message);
        if (frame.type !== 'state') return;
        const { robot } = frame;
        wire.frames.push({
          at: performance.now(), seq: frame.seq, session_id: frame.session_id, server_time_ns: frame.server_time_ns,
          x_m: robot.x_m, y_m: robot.y_m, heading_rad: robot.heading_rad, speed_mps: robot.speed_mps,
          command_speed_mps: frame.command?.speed_mps,
        });
        if (wire.frames.length > 20000) wire.frames.splice(0, 10000);
      });
    }
  };
}

// A gamepad the test drives through window.__pad = {connected, axes, pressed}.
function fakeGamepad() {
  const state = { connected: false, axes: [0, 0, 0, 0], pressed: false };
  window.__pad = state;
  const read = () => {
    if (!state.connected) return [null, null, null, null];
    const buttons = Array.from({ length: 17 }, (_, i) => {
      const down = i === 0 && state.pressed;
      return { pressed: down, touched: down, value: down ? 1 : 0 };
    });
    return [{ id: 'Leadtime test pad (STANDARD GAMEPAD)', index: 0, connected: true, mapping: 'standard', timestamp: performance.now(), axes: [...state.axes], buttons }, null, null, null];
  };
  Object.defineProperty(Navigator.prototype, 'getGamepads', { value: read, configurable: true, writable: true });
}

// No WebXR at all, as in a browser without it or a page on plain http.
function noXr() {
  delete Navigator.prototype.xr;
}

// A WebXR immersive-vr headset the test moves through window.__xr: the head
// pose, one right-hand controller (pose, trigger on button 0, tracking), a
// start that fails once (failNext), whether 'local-floor' is granted
// (grantFloor), and what the page asked for (requests).
// Enough of XRSystem, XRSession, XRFrame and XRWebGLLayer for three.js's
// WebXRManager: the layer's framebuffer is null, which WebXR defines as the
// canvas's own, so the eyes are drawn side by side onto the page's canvas.
// The session's frames come from the window's requestAnimationFrame. No real
// headset, compositor or lens projection is involved.
// `eye`: each eye's viewport [px], small: software rendering on a loaded machine.
function fakeXr(eye) {
  const EYE = eye;
  const IPD_M = 0.064;
  const state = {
    supported: true,
    grantFloor: true,
    failNext: null,
    requests: [],
    session: null,
    sessions: 0,
    frames: 0,
    lastFrameAt: null,
    maxFrameGapMs: 0,
    head: { position: [0.1, 1.6, 0.2], orientation: [0, 0, 0, 1] },
    controller: { connected: false, tracked: true, trigger: false, position: [0.2, 1.1, -0.3], orientation: [0, 0, 0, 1] },
  };
  window.__xr = state;

  // v turned by the unit quaternion q.
  const rotate = ([vx, vy, vz], [x, y, z, w]) => {
    const t = [2 * (y * vz - z * vy), 2 * (z * vx - x * vz), 2 * (x * vy - y * vx)];
    return [vx + w * t[0] + (y * t[2] - z * t[1]), vy + w * t[1] + (z * t[0] - x * t[2]), vz + w * t[2] + (x * t[1] - y * t[0])];
  };
  // A rigid transform as WebXR gives it, the matrix column-major.
  const rigid = (p, q) => {
    const [x, y, z, w] = q;
    const m = new Float32Array([
      1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y), 0,
      2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x), 0,
      2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y), 0,
      p[0], p[1], p[2], 1,
    ]);
    return { position: { x: p[0], y: p[1], z: p[2], w: 1 }, orientation: { x, y, z, w }, matrix: m };
  };
  // A symmetric perspective, 90° vertical field of view.
  const projection = (near = 0.05, far = 80) => {
    const f = 1 / Math.tan(Math.PI / 4);
    return new Float32Array([f * EYE.height / EYE.width, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / (near - far), -1, 0, 0, (2 * far * near) / (near - far), 0]);
  };

  class FakeSpace {
    constructor(type) {
      this.type = type;
    }
  }
  const grip = new FakeSpace('grip');
  const targetRay = new FakeSpace('target-ray');
  const button = () => ({ pressed: state.controller.trigger, touched: state.controller.trigger, value: state.controller.trigger ? 1 : 0 });
  const controller = {
    handedness: 'right',
    targetRayMode: 'tracked-pointer',
    profiles: ['generic-trigger'],
    gripSpace: grip,
    targetRaySpace: targetRay,
    gamepad: { mapping: 'xr-standard', axes: [0, 0, 0, 0], get buttons() { return [button(), { pressed: false, touched: false, value: 0 }]; } },
  };

  class FakeFrame {
    constructor(session) {
      this.session = session;
    }

    getViewerPose() {
      const { position, orientation } = state.head;
      const eye = (name, sign) => {
        const offset = rotate([(sign * IPD_M) / 2, 0, 0], orientation);
        return { eye: name, transform: rigid(position.map((v, i) => v + offset[i]), orientation), projectionMatrix: projection() };
      };
      return { transform: rigid(position, orientation), views: [eye('left', -1), eye('right', 1)], emulatedPosition: false };
    }

    getPose(space) {
      const c = state.controller;
      if ((space !== grip && space !== targetRay) || !c.connected || !c.tracked) return null;
      return { transform: rigid(c.position, c.orientation), emulatedPosition: false };
    }
  }

  class FakeSession extends EventTarget {
    constructor(features) {
      super();
      this.enabledFeatures = features;
      this.renderState = { baseLayer: null, depthNear: 0.1, depthFar: 1000 };
      this.environmentBlendMode = 'opaque';
      this.visibilityState = 'visible';
      this.ended = false;
    }

    get inputSources() {
      return state.controller.connected && !this.ended ? [controller] : [];
    }

    updateRenderState(changes) {
      Object.assign(this.renderState, changes);
    }

    async requestReferenceSpace(type) {
      if (!this.enabledFeatures.includes(type)) throw new DOMException(`${type} was not granted`, 'NotSupportedError');
      return new FakeSpace(type);
    }

    requestAnimationFrame(callback) {
      const id = window.requestAnimationFrame((time) => {
        if (this.ended) return;
        state.frames += 1;
        if (state.lastFrameAt !== null) state.maxFrameGapMs = Math.max(state.maxFrameGapMs, time - state.lastFrameAt);
        state.lastFrameAt = time;
        callback(time, new FakeFrame(this));
      });
      return id;
    }

    cancelAnimationFrame(id) {
      window.cancelAnimationFrame(id);
    }

    async end() {
      if (this.ended) return;
      this.ended = true;
      state.session = null;
      const event = new Event('end');
      event.session = this;
      this.dispatchEvent(event);
    }
  }

  class FakeXRSystem extends EventTarget {
    async isSessionSupported(mode) {
      return mode === 'immersive-vr' && state.supported;
    }

    async requestSession(mode, init = {}) {
      state.requests.push({ mode, init: JSON.parse(JSON.stringify(init)), userActivation: navigator.userActivation.isActive });
      if (!navigator.userActivation.isActive) throw new DOMException('an immersive session needs a user gesture', 'SecurityError');
      if (state.failNext) {
        const message = state.failNext;
        state.failNext = null;
        throw new DOMException(message, 'NotAllowedError');
      }
      if (state.session) throw new DOMException('a session is already active', 'InvalidStateError');
      const wanted = [...(init.requiredFeatures ?? []), ...(init.optionalFeatures ?? [])];
      const features = ['viewer', 'local', ...(state.grantFloor && wanted.includes('local-floor') ? ['local-floor'] : [])];
      state.session = new FakeSession(features);
      state.sessions += 1;
      return state.session;
    }
  }

  class FakeXRWebGLLayer {
    constructor(session, gl, init = {}) {
      this.framebuffer = null;
      this.framebufferWidth = 2 * EYE.width;
      this.framebufferHeight = EYE.height;
      this.antialias = init.antialias ?? true;
      this.ignoreDepthValues = false;
    }

    getViewport(view) {
      return { x: view.eye === 'left' ? 0 : EYE.width, y: 0, width: EYE.width, height: EYE.height };
    }
  }

  const xr = new FakeXRSystem();
  Object.defineProperty(Navigator.prototype, 'xr', { get: () => xr, configurable: true });
  window.XRWebGLLayer = FakeXRWebGLLayer;
  // Without XRWebGLBinding three.js takes the XRWebGLLayer path.
  delete window.XRWebGLBinding;
  for (const Context of [window.WebGLRenderingContext, window.WebGL2RenderingContext]) {
    if (Context) Context.prototype.makeXRCompatible = () => Promise.resolve();
  }
}

// Runs in the page before its own scripts: window.__canvasPixels() reads the
// console's canvas back as base64 RGBA, so that a test can take it together
// with other page state in one evaluate, with no frame drawn in between.
function canvasReader() {
  window.__canvasPixels = () => {
    const source = document.querySelector('#view canvas');
    const copy = document.createElement('canvas');
    copy.width = source.width;
    copy.height = source.height;
    const ctx = copy.getContext('2d', { willReadFrequently: true });
    ctx.drawImage(source, 0, 0);
    const data = ctx.getImageData(0, 0, copy.width, copy.height).data;
    let binary = '';
    for (let i = 0; i < data.length; i += 0x8000) binary += String.fromCharCode(...data.subarray(i, i + 0x8000));
    return { width: copy.width, height: copy.height, base64: btoa(binary) };
  };
}

// What a page showed when a wait on it timed out: its connection, counters
// and last input and state, for the failure message.
function pageSnapshot() {
  const lt = window.leadtime;
  const state = lt?.lastState;
  const wire = window.__wire;
  return {
    url: location.pathname + location.search,
    status: lt?.status,
    statesReceived: lt?.statesReceived,
    framesRendered: lt?.framesRendered,
    state: state && { seq: state.seq, link: state.link?.state, command: state.command, input: state.input, arm: state.catching?.arm?.mode, replay: state.replay },
    sent: wire && { count: wire.sent.length, last: wire.sent.at(-1) },
    errors: wire?.errors,
    xr: window.__xr && { frames: window.__xr.frames, presenting: lt?.xr?.presenting, controller: lt?.xr?.controller },
    hudError: document.querySelector('#error')?.textContent,
  };
}

// page.waitForFunction, whose timeout (a hang, HANG_MS by default) fails
// saying what was awaited and what the page showed last.
function explainTimeouts(page) {
  const waitForFunction = page.waitForFunction.bind(page);
  page.waitForFunction = async (fn, arg, options) => {
    try {
      return await waitForFunction(fn, arg, options);
    } catch (err) {
      if (err.name !== 'TimeoutError') throw err;
      const seen = await page.evaluate(pageSnapshot).catch((e) => `the page could not be read: ${e.message}`);
      err.message = `${err.message}\n  waiting for: ${String(fn)}${arg === undefined ? '' : ` with ${JSON.stringify(arg)}`}\n  last seen: ${JSON.stringify(seen)}`;
      throw err;
    }
  };
  return page;
}

// A new page, in a browser context of its own (so its own localStorage),
// that records its WebSocket; the page's errors are collected in `errors`.
// `timeout`: the page's default for actions and waits [ms], a bound on a
// hang. xr: 'absent' (no navigator.xr), 'fake' (window.__xr), or null for the
// browser's own (headless Chromium: WebXR without a headset). initScripts:
// more scripts' text to run in the page before its own. deviceScaleFactor:
// canvas pixels per CSS pixel (below 1, a page whose pixels no test reads
// renders fewer, leaving a loaded machine's page more time for its timers);
// xrEye: the fake headset's eye viewport [px] (the same reason);
// timezoneId: the page's time zone ('America/New_York'), the machine's when null.
export async function newConsolePage(browser, { viewport = { width: 640, height: 360 }, deviceScaleFactor = 1, xrEye = { width: 200, height: 200 }, gamepad = false, xr = null, initScripts = [], errors = [], label = 'page', timeout = HANG_MS, timezoneId = null } = {}) {
  const page = explainTimeouts(await browser.newPage({ viewport, deviceScaleFactor, ...(timezoneId ? { timezoneId } : {}) }));
  page.setDefaultTimeout(timeout);
  page.on('pageerror', (err) => errors.push(`${label} pageerror: ${err.message}`));
  page.on('console', (msg) => {
    if (msg.type() === 'error') errors.push(`${label} console.error: ${msg.text()}`);
  });
  await page.addInitScript(recordWire);
  await page.addInitScript(canvasReader);
  if (gamepad) await page.addInitScript(fakeGamepad);
  if (xr === 'absent') await page.addInitScript(noXr);
  else if (xr === 'fake') await page.addInitScript(fakeXr, xrEye);
  for (const content of initScripts) await page.addInitScript({ content });
  return page;
}

// Loads the console (`query`: '?stereo=…' and the like) and waits until it has
// connected and received state.
export async function loadConsole(page, baseUrl, { query = '', world = false, timeout = HANG_MS } = {}) {
  await page.goto(`${baseUrl}/${query}`, { waitUntil: 'load', timeout });
  await waitConnected(page, { world, timeout });
}

// A page on the console that has connected and received state.
export async function openConsole(browser, baseUrl, options = {}) {
  const page = await newConsolePage(browser, options);
  await loadConsole(page, baseUrl, options);
  return page;
}

// Resolves once the page has connected and received state (`world`: and
// built the server's map).
export async function waitConnected(page, { world = false, timeout = HANG_MS } = {}) {
  await page.waitForFunction(
    (needWorld) => window.leadtime && window.leadtime.status === 'connected' && window.leadtime.statesReceived > 0
      && (!needWorld || window.leadtime.worldObjects > 0),
    world,
    { timeout },
  );
}

// While an input is held: at least `minMs`, and on until the page has sent
// `minMotion` motion messages (speed or curvature not zero) since message
// `mark` of window.__wire.sent — a loaded machine's software rendering can
// hold the page's timers to a few ticks a second (`timeout` bounds a hang).
export async function holdUntilSent(page, mark, { minMs = 1500, minMotion = 5, timeout = HANG_MS } = {}) {
  await page.waitForTimeout(minMs);
  await page.waitForFunction(
    ({ from, n }) => window.__wire.sent.slice(from).filter((m) => m.speed_mps !== 0 || m.curvature_per_m !== 0).length >= n,
    { from: mark, n: minMotion },
    { timeout },
  );
}

// Waits until the page, since message `mark`, sent motion and then, as its
// last message, the zero that a release sends at once.
export async function waitReleased(page, mark) {
  await page.waitForFunction((n) => {
    const mine = window.__wire.sent.slice(n);
    const last = mine.at(-1);
    return last && last.speed_mps === 0 && last.curvature_per_m === 0 && mine.some((m) => m.speed_mps !== 0 || m.curvature_per_m !== 0);
  }, mark);
}

// After the operator let go at page time `releasedAt`: waits until the
// server's command is zero, and returns how long that took on the server's
// own clock (serverMs: from the first state frame the page took after it sent
// its zero to the first frame commanding zero; a page held back by a loaded
// machine delays both alike) and on the page's (pageMs, for the log).
export async function serverStopMs(page, releasedAt) {
  const handle = await page.waitForFunction((t) => {
    const { sent, frames } = window.__wire;
    const zero = sent.find((m) => m.at >= t && m.speed_mps === 0 && m.curvature_per_m === 0);
    if (!zero) return false;
    const after = frames.filter((f) => f.at >= zero.at);
    const stopped = after.find((f) => f.command_speed_mps === 0);
    if (!stopped) return false;
    return { serverMs: (Number(stopped.server_time_ns) - Number(after[0].server_time_ns)) / 1e6, pageMs: stopped.at - t };
  }, releasedAt);
  return handle.jsonValue();
}

// Motion commands flow once the server has synchronized with the agent's clock.
export async function waitCommandsFlow(page, timeout = HANG_MS) {
  await page.waitForFunction(() => (window.leadtime.lastState?.link?.commands_sent ?? 0) > 0, null, { timeout });
}

// The canvas as read back in the page (window.__canvasPixels()), as RGBA bytes.
export function decodePixels({ width, height, base64 }) {
  return { width, height, data: Buffer.from(base64, 'base64') };
}

// The canvas as RGBA bytes.
export async function canvasPixels(page) {
  return decodePixels(await page.evaluate(() => window.__canvasPixels()));
}

// Fraction of pixels whose RGB differ by more than `threshold` in sum.
export function changedFraction(a, b, threshold = 48) {
  if (a.data.length !== b.data.length) throw new Error('canvases of different sizes');
  let changed = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    const d = Math.abs(a.data[i] - b.data[i]) + Math.abs(a.data[i + 1] - b.data[i + 1]) + Math.abs(a.data[i + 2] - b.data[i + 2]);
    if (d > threshold) changed += 1;
  }
  return changed / (a.data.length / 4);
}

// The robot body's orange, lit or shaded: the only orange thing in the scene.
export function isRobotOrange(r, g, b) {
  return r > 90 && r > 1.3 * g && g > 1.3 * b;
}

export function robotOrangePixels(pixels) {
  let n = 0;
  const d = pixels.data;
  for (let i = 0; i < d.length; i += 4) if (isRobotOrange(d[i], d[i + 1], d[i + 2])) n += 1;
  return n;
}

export function distinctColours(pixels) {
  const colours = new Set();
  const d = pixels.data;
  for (let i = 0; i < d.length; i += 4) colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
  return colours.size;
}

// Waits until the page has rendered n more frames.
export async function framesLater(page, n, timeout = HANG_MS) {
  const start = await page.evaluate(() => window.leadtime.framesRendered);
  await page.waitForFunction((target) => window.leadtime.framesRendered >= target, start + n, { timeout });
}

// Waits until the page has taken n more state frames from the server.
export async function statesLater(page, n, timeout = HANG_MS) {
  const start = await page.evaluate(() => window.leadtime.statesReceived);
  await page.waitForFunction((target) => window.leadtime.statesReceived >= target, start + n, { timeout });
}

// A window in which a test checks that something does NOT happen: at least
// `ms` of the page's clock, and on until the page has rendered `frames` more
// frames (each render reads the inputs) and taken `states` more state frames,
// so that a page a loaded machine holds back still had its chances to act.
export async function quietWindow(page, ms, { frames = 10, states = 10, timeout = HANG_MS } = {}) {
  const start = await page.evaluate(() => ({ at: performance.now(), frames: window.leadtime.framesRendered, states: window.leadtime.statesReceived }));
  await page.waitForFunction(
    (s) => performance.now() - s.at >= s.ms && window.leadtime.framesRendered >= s.frames && window.leadtime.statesReceived >= s.states,
    { at: start.at, ms, frames: start.frames + frames, states: start.states + states },
    { timeout, polling: 50 },
  );
}

// Saves a screenshot of the page as artifacts/<name>.png (CI keeps them: see
// .ci/run) and returns the file's path.
export async function saveScreenshot(page, name) {
  fs.mkdirSync(artifacts, { recursive: true });
  const file = path.join(artifacts, `${name}.png`);
  await page.screenshot({ path: file });
  return file;
}

// The set-up and tear-down every browser test shares; call it inside
// describe(). It registers a `before` that launches Chromium (`browserArgs`:
// more switches) and runs `setup(fixture)`, and an `after` that closes the
// browser and then undoes, newest first, everything the fixture started.
// Programs started through the fixture, in set-up or in a test, are tracked,
// so withLogs() can add what they printed, and the pages' errors, to a
// failure. Returns the fixture:
//   withLogs(fn)      runs fn, adding the logs to its failure;
//   requireSetup()    fails a test whose set-up failed;
//   browser, errors   the browser, and the errors of the pages opened here;
//   startStack, startAgent, startServer   as in stack.mjs, tracked;
//   tempDir()         a temporary folder, removed after the tests;
//   newPage, openConsole   as newConsolePage/openConsole, on this browser,
//                     collecting into `errors`;
//   track(child), onCleanup(fn)   for anything else started.
export function browserFixture(setup, { setupTimeout = stack.TEST_HANG_MS, browserArgs = [] } = {}) {
  const processes = [];
  const cleanups = [];
  let setupError = null;
  let setupReported = false;

  // Appends everything the programs and the pages said to a failure.
  async function withLogs(fn) {
    try {
      return await fn();
    } catch (err) {
      if (err.leadtimeLogsAttached) throw err;
      err.leadtimeLogsAttached = true;
      const logs = processes.map((p) => p.report()).join('\n');
      const pageLog = fixture.errors.length ? `\n--- page errors:\n${fixture.errors.join('\n')}` : '';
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

  const fixture = {
    withLogs,
    requireSetup,
    browser: null,
    errors: [],
    track(child) {
      processes.push(child);
      cleanups.push(() => child.stop());
      return child;
    },
    onCleanup(fn) {
      cleanups.push(fn);
    },
    tempDir() {
      const dir = stack.tempDir();
      cleanups.push(() => fs.rmSync(dir, { recursive: true, force: true }));
      return dir;
    },
    async startAgent(options) {
      const agent = await stack.startAgent(options);
      fixture.track(agent.agent);
      return agent;
    },
    // The console's tests run an open practice room (docs/access.md): the
    // console makes and operates its sessions itself, as in the demo.
    async startServer(options = {}) {
      const server = await stack.startServer({ ...options, args: ['--open-practice', ...(options.args ?? [])] });
      fixture.track(server.server);
      return server;
    },
    // Undone newest first: the server stops, then the agent, then their folder goes.
    async startStack(options = {}) {
      const started = await stack.startStack({ ...options, serverArgs: ['--open-practice', ...(options.serverArgs ?? [])] });
      cleanups.push(() => fs.rmSync(started.tmp, { recursive: true, force: true }));
      fixture.track(started.agent.agent);
      fixture.track(started.server);
      return started;
    },
    newPage(options = {}) {
      return newConsolePage(fixture.browser, { errors: fixture.errors, ...options });
    },
    openConsole(baseUrl, options = {}) {
      return openConsole(fixture.browser, baseUrl, { errors: fixture.errors, ...options });
    },
  };

  before(() => withLogs(async () => {
    fixture.browser = await launchBrowser({ args: browserArgs });
    await setup(fixture);
  }).catch((err) => {
    setupError = err;
  }), { timeout: setupTimeout });

  after(async () => {
    if (fixture.browser) await fixture.browser.close().catch(() => {});
    let failure = null;
    for (const cleanup of cleanups.reverse()) {
      try {
        await cleanup();
      } catch (err) {
        failure ??= err;
      }
    }
    if (failure) throw failure;
  });

  return fixture;
}
