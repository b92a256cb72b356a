// Opening the operator console in Debian's Chromium for the browser tests,
// with what the page sends and receives on its WebSocket recorded in the page
// (window.__wire) and, on request, a fake gamepad the test moves
// (window.__pad), since headless Chromium has no gamepads.

import fs from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { requireExecutable } from './processes.mjs';
import { repoRoot } from './stack.mjs';

export const chromiumPath = '/usr/bin/chromium';
export const webRoot = path.join(repoRoot, 'web', 'dist');
export const artifacts = path.join(repoRoot, 'tests', 'browser', 'artifacts');
export const launchArgs = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

export async function launchBrowser() {
  if (!fs.existsSync(path.join(webRoot, 'index.html'))) throw new Error(`${webRoot}/index.html missing: run "npx vite build" in web/`);
  requireExecutable(chromiumPath, 'Chromium (apt-get install chromium)');
  return chromium.launch({ executablePath: chromiumPath, headless: true, timeout: 15000, args: launchArgs });
}

// Runs in the page before its own scripts: every input message the console
// sends, and every state frame it receives with its arrival time.
function recordWire() {
  const wire = { sent: [], frames: [], opened: 0 };
  window.__wire = wire;
  const Native = window.WebSocket;
  const send = Native.prototype.send;
  Native.prototype.send = function recordedSend(data) {
    try {
      const message = JSON.parse(data);
      if (message.type === 'input') wire.sent.push({ ...message, at: performance.now() });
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
        if (frame.type !== 'state') return;
        const { robot } = frame;
        wire.frames.push({
          at: performance.now(), seq: frame.seq, session_id: frame.session_id, server_time_ns: frame.server_time_ns,
          x_m: robot.x_m, y_m: robot.y_m, heading_rad: robot.heading_rad, speed_mps: robot.speed_mps,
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

// A page on the console that has connected and received state. The page's
// errors are collected in `errors`.
export async function openConsole(browser, baseUrl, { viewport = { width: 640, height: 360 }, gamepad = false, query = '', errors = [], label = 'page' } = {}) {
  const page = await browser.newPage({ viewport });
  page.setDefaultTimeout(20000);
  page.on('pageerror', (err) => errors.push(`${label} pageerror: ${err.message}`));
  page.on('console', (msg) => {
    if (msg.type() === 'error') errors.push(`${label} console.error: ${msg.text()}`);
  });
  await page.addInitScript(recordWire);
  if (gamepad) await page.addInitScript(fakeGamepad);
  await page.goto(`${baseUrl}/${query}`, { waitUntil: 'load' });
  await waitConnected(page);
  return page;
}

export async function waitConnected(page, timeout = 20000) {
  await page.waitForFunction(
    () => window.leadtime && window.leadtime.status === 'connected' && window.leadtime.statesReceived > 0,
    null,
    { timeout },
  );
}

// Motion commands flow once the server has synchronized with the agent's clock.
export async function waitCommandsFlow(page) {
  await page.waitForFunction(() => (window.leadtime.lastState?.link?.commands_sent ?? 0) > 0, null, { timeout: 15000 });
}

// The canvas as RGB(A) bytes.
export async function canvasPixels(page) {
  const { width, height, base64 } = await page.evaluate(() => {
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
  });
  return { width, height, data: Buffer.from(base64, 'base64') };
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

// Waits until the page has rendered n more frames.
export async function framesLater(page, n, timeout = 30000) {
  const start = await page.evaluate(() => window.leadtime.framesRendered);
  await page.waitForFunction((target) => window.leadtime.framesRendered >= target, start + n, { timeout });
}
