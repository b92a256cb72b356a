// Starts the real programs for API and end-to-end tests: a leadtime-agent on a
// free UDP port and a leadtime-server on a free HTTP port with a fresh
// database in a temporary folder.

import crypto from 'node:crypto';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import WebSocket from 'ws';
import { ChildProcess, freeUdpPort, requireExecutable } from './processes.mjs';

export const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
export const buildDir = process.env.LEADTIME_BUILD_DIR || path.join(repoRoot, 'build');
export const agentBinary = path.join(buildDir, 'robot_agent', 'leadtime-agent');
export const serverBinary = path.join(buildDir, 'server', 'leadtime-server');

// The deadline of a wait that only bounds a hang. What a test waits for comes
// as an event (a line, a frame, a state field, a socket message), however
// slowly a loaded machine delivers it; a test that asserts a time or a rate
// does so over the events' own timestamps, not over how long the wait took.
export const HANG_MS = 60000;
// The same for a whole test, and for a file's suite: several waits in a row.
export const TEST_HANG_MS = 5 * HANG_MS;
export const SUITE_HANG_MS = 20 * HANG_MS;

const STARTUP_MS = HANG_MS;

// Waits for the program's ready line; if it never comes, stops the program and
// fails with everything it printed.
async function started(child, pattern) {
  try {
    return await child.waitForLine(pattern, STARTUP_MS);
  } catch (err) {
    await child.stop();
    err.message = `${err.message}\n${child.report()}`;
    throw err;
  }
}

export function tempDir() {
  return fs.mkdtempSync(path.join(os.tmpdir(), 'leadtime-test-'));
}

// A fresh 32-byte link key in `dir`, as the agents and the server share one.
export function makeKey(dir) {
  const file = path.join(dir, 'link.key');
  if (!fs.existsSync(file)) fs.writeFileSync(file, crypto.randomBytes(32), { mode: 0o600 });
  return file;
}

// port: a fixed UDP port (an agent started again takes its predecessor's); by default a free one.
export async function startAgent({ args = [], dir = tempDir(), port = null } = {}) {
  requireExecutable(agentBinary, 'leadtime-agent');
  port ??= await freeUdpPort();
  const keyFile = makeKey(dir);
  const agent = new ChildProcess('agent', agentBinary, ['--listen', `127.0.0.1:${port}`, '--link-key', keyFile, ...args]);
  await started(agent, /listening on udp 127\.0\.0\.1:(\d+)/);
  return { agent, port, address: `127.0.0.1:${port}`, keyFile, dir };
}

// port: a fixed HTTP port (a restarted server takes its predecessor's);
// 0, the default, lets the kernel choose. The database and key live in `dir`,
// so a server started again with the same dir has the same ones.
export async function startServer({ agentAddress, args = [], dir = tempDir(), port = 0 } = {}) {
  requireExecutable(serverBinary, 'leadtime-server');
  const dbPath = path.join(dir, 'test.db');
  const keyFile = makeKey(dir);
  const server = new ChildProcess('server', serverBinary, [
    '--http-port', String(port), '--db', dbPath, '--agent', agentAddress || '127.0.0.1:9', '--link-key', keyFile,
    '--web-root', path.join(repoRoot, 'web', 'dist'), ...args,
  ]);
  const match = await started(server, /listening on http:\/\/127\.0\.0\.1:(\d+)/);
  const baseUrl = `http://127.0.0.1:${match[1]}`;
  // The server made (or kept) its experimenter token beside the database.
  const token = fs.readFileSync(path.join(dir, 'experimenter.token'), 'utf8').trim();
  experimenterTokens.set(baseUrl, token);
  return { server, baseUrl, wsUrl: `ws://127.0.0.1:${match[1]}`, dbPath, tmp: dir, keyFile, token };
}

// The experimenter token of each server startServer started, by base URL:
// api() sends it, so tests act as the experimenter unless they say otherwise.
const experimenterTokens = new Map();

// The console WebSocket URL that operates `session` (a POST /api/sessions
// reply, with its join token); `suffix`: '' or '/haptics'.
export function operatorUrl(wsUrl, session, suffix = '') {
  return `${wsUrl}/ws/sessions/${session.id}${suffix}?token=${session.join_token}`;
}

// Resolves when `predicate()` returns a truthy value; polls every `everyMs`.
// `timeoutMs` bounds a hang (HANG_MS); the failure says what was awaited and
// what `seen()` (if given) showed at the last poll.
export async function waitFor(predicate, timeoutMs, what, everyMs = 50, seen = null) {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const value = await predicate();
    if (value) return value;
    if (Date.now() > deadline) {
      const last = seen ? `; last seen: ${JSON.stringify(await seen())}` : '';
      throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}${last}`);
    }
    await new Promise((r) => setTimeout(r, everyMs));
  }
}

// `token`: the Bearer token to send; by default the experimenter's (for a
// server startServer started); null sends none.
export async function api(baseUrl, method, route, body, { token = experimenterTokens.get(baseUrl) } = {}) {
  const init = { method, headers: {} };
  if (token) init.headers.authorization = `Bearer ${token}`;
  if (body !== undefined) {
    init.body = typeof body === 'string' ? body : JSON.stringify(body);
    init.headers['content-type'] = 'application/json';
  }
  const res = await fetch(baseUrl + route, init);
  // The body's bytes too, for a download (an export's zip).
  const bytes = Buffer.from(await res.arrayBuffer());
  const text = bytes.toString('utf8');
  let json = null;
  try {
    json = JSON.parse(text);
  } catch {
    // left null: the caller asserts on it
  }
  return { status: res.status, headers: res.headers, json, text, bytes };
}

// An agent and a server driving it; stop() ends both.
export async function startStack({ agentArgs = [], serverArgs = [] } = {}) {
  const dir = tempDir();
  const agent = await startAgent({ args: agentArgs, dir });
  try {
    const server = await startServer({ agentAddress: agent.address, args: serverArgs, dir });
    return {
      ...server,
      agent,
      async stop() {
        await server.server.stop();
        await agent.agent.stop();
      },
    };
  } catch (err) {
    await agent.agent.stop();
    throw err;
  }
}

// A session of `stack` (a server: baseUrl, wsUrl) with its link up, clocks
// synchronised and commands flowing, and its operator console: drive(speed,
// ms) sends operator input at 20 Hz, as a console would.
export async function openDrivingSession(stack, name) {
  const session = (await api(stack.baseUrl, 'POST', '/api/sessions', { name })).json;
  await waitFor(async () => {
    const link = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json.link;
    return link.state === 'up' && link.odometry_received > 0 && link.clock.synced && link.commands_sent > 0;
  }, HANG_MS, 'the link to come up, the clocks to synchronize and commands to flow');
  const ws = new WebSocket(operatorUrl(stack.wsUrl, session));
  await new Promise((resolve, reject) => { ws.once('open', resolve); ws.once('error', reject); });
  let seq = 0;
  // Operator input at 20 Hz, as a console would send it.
  const drive = async (speed, ms) => {
    const end = performance.now() + ms;
    while (performance.now() < end) {
      ws.send(JSON.stringify({ type: 'input', seq: ++seq, client_time_ms: performance.now(), speed_mps: speed, curvature_per_m: 0, source: 'script' }));
      await new Promise((r) => setTimeout(r, Math.min(50, Math.max(0, end - performance.now()))));
    }
  };
  return { session, ws, drive };
}
