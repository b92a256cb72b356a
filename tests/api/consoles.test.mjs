// The session's console slots: observers (no token) have their own limit per
// session and per client address, never the operator's slot, and an observer
// that stops reading is closed within seconds and counted
// (docs/sessions.md#consoles).

import assert from 'node:assert/strict';
import { after, before, describe, test } from 'node:test';
import WebSocket from 'ws';
import { api, operatorUrl, startStack, waitFor } from '../lib/stack.mjs';

// The server's defaults (docs/cli.md, `consoles`).
const OBSERVERS_PER_SESSION = 32;
const OBSERVERS_PER_ADDRESS = 8;
const SLOW_OBSERVER_TIMEOUT_MS = 3000;

// Opens a console on `url` from `localAddress` (any of 127.0.0.0/8 reaches
// the server on loopback) and resolves once it is admitted — its first state
// frame came — or refused: { ws, admitted, role, code, reason, closed }.
// `read: false` stops reading after the first state frame, as a stalled or
// hostile observer does. `closed` resolves with the close's code when the
// socket is gone.
function openConsole(url, { localAddress = '127.0.0.1', read = true } = {}) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(url, { localAddress });
    const result = { ws, admitted: false, role: null, code: null, reason: '' };
    result.closed = new Promise((done) => ws.once('close', (code) => done(code)));
    ws.on('message', (data) => {
      const m = JSON.parse(data.toString());
      if (m.type === 'role') result.role = m.role;
      if (m.type === 'state' && !result.admitted) {
        result.admitted = true;
        if (!read) ws.pause();
        resolve(result);
      }
    });
    ws.once('close', (code, reason) => {
      result.code = code;
      result.reason = reason.toString();
      resolve(result);
    });
    ws.once('error', reject);
    ws.once('unexpected-response', (_req, res) => reject(new Error(`HTTP ${res.statusCode}`)));
  });
}

// One place that says how an observer joins a session: with the session's
// watch link from the experimenter (docs/access.md), never its join token.
// One link per session, asked for once: a new link replaces the old one.
const watchTokens = new Map();
async function openObserver(stack, session, options) {
  if (!watchTokens.has(session.id)) {
    watchTokens.set(session.id, api(stack.baseUrl, 'POST', `/api/sessions/${session.id}/watch-link`, {}).then((link) => {
      assert.equal(link.status, 201, link.text);
      return link.json.watch_token;
    }));
  }
  return openConsole(`${stack.wsUrl}/ws/sessions/${session.id}?watch=${await watchTokens.get(session.id)}`, options);
}

async function consoles(stack, session) {
  const r = await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`);
  assert.equal(r.status, 200, r.text);
  return r.json.consoles;
}

function closeAll(list) {
  for (const c of list) c.ws.terminate();
}

// One session at a time drives the agent: each test makes its own and ends it.
async function newSession(stack, name) {
  const r = await api(stack.baseUrl, 'POST', '/api/sessions', { name });
  assert.equal(r.status, 201, r.text);
  return r.json;
}

async function endSession(stack, session) {
  const r = await api(stack.baseUrl, 'DELETE', `/api/sessions/${session.id}`);
  assert.ok(r.status < 300, r.text);
}

describe('console slots', () => {
  let stack;

  before(async () => {
    stack = await startStack();
  });

  after(async () => {
    await stack?.stop();
  });

  test('32 non-reading observers leave the operator its slot', async () => {
    const session = await newSession(stack, 'crowded');
    // 32 observers from four addresses, each within its address's limit.
    const addresses = ['127.0.0.2', '127.0.0.3', '127.0.0.4', '127.0.0.5'];
    const observers = await Promise.all(
      Array.from({ length: OBSERVERS_PER_SESSION }, (_, i) =>
        openObserver(stack, session, { localAddress: addresses[i % addresses.length], read: false }),
      ),
    );
    try {
      const admitted = observers.filter((o) => o.admitted).length;
      assert.equal(admitted, OBSERVERS_PER_SESSION, `observers admitted: ${admitted}`);
      assert.ok(observers.every((o) => o.role === 'observer'));
      // The operator, with the join token, is let in all the same.
      const operator = await openConsole(operatorUrl(stack.wsUrl, session));
      try {
        assert.equal(operator.code, null, `the operator was closed: ${operator.code} ${operator.reason}`);
        assert.equal(operator.admitted, true);
        assert.equal(operator.role, 'operator');
        // The next observer, from an address with none yet, finds the session's observers full.
        const extra = await openObserver(stack, session, { localAddress: '127.0.0.6' });
        assert.equal(extra.admitted, false);
        assert.equal(extra.code, 1013);
        assert.match(extra.reason, /too many observers in session \d+ \(32\)/);
        const c = await consoles(stack, session);
        assert.equal(c.operators, 1);
        assert.ok(c.observers <= OBSERVERS_PER_SESSION, `${c.observers} observers`);
        assert.equal(c.refused_by_reason.observers_per_session, 1);
        assert.equal(c.refused_by_reason.observers_per_address, 0);
        assert.equal(c.refused_by_reason.operators, 0);
      } finally {
        operator.ws.close();
      }
    } finally {
      closeAll(observers);
      await endSession(stack, session);
    }
  });

  test('observers past the per-address limit are refused, naming it', async () => {
    const session = await newSession(stack, 'one address');
    const opened = [];
    try {
      for (let i = 0; i < OBSERVERS_PER_ADDRESS; ++i) opened.push(await openObserver(stack, session));
      assert.equal(opened.filter((o) => o.admitted).length, OBSERVERS_PER_ADDRESS);
      const refused = await openObserver(stack, session);
      assert.equal(refused.admitted, false);
      assert.equal(refused.code, 1013);
      assert.match(refused.reason, /too many observers from 127\.0\.0\.1 \(8\)/);
      // Another address still watches.
      const other = await openObserver(stack, session, { localAddress: '127.0.0.7' });
      opened.push(other);
      assert.equal(other.admitted, true);
      const c = await consoles(stack, session);
      assert.equal(c.observers, OBSERVERS_PER_ADDRESS + 1);
      assert.equal(c.operators, 0);
      assert.equal(c.refused_by_reason.observers_per_address, 1);
      assert.equal(c.refused_by_reason.observers_per_session, 0);
      assert.equal(c.limits.observers_per_address, OBSERVERS_PER_ADDRESS);
      assert.equal(c.limits.observers_per_session, OBSERVERS_PER_SESSION);
    } finally {
      closeAll(opened);
      await endSession(stack, session);
    }
  });

  test('an observer that stops reading is closed within seconds and counted', async () => {
    const session = await newSession(stack, 'slow reader');
    const reading = await openObserver(stack, session, { localAddress: '127.0.0.8' });
    const t0 = performance.now();
    const stalled = await openObserver(stack, session, { localAddress: '127.0.0.9', read: false });
    try {
      assert.equal(reading.admitted, true);
      assert.equal(stalled.admitted, true);
      // The stalled observer's queue fills once the kernel's buffers are full;
      // then it has the configured time. A generous deadline: the bound is asserted below.
      const c = await waitFor(async () => {
        const now = await consoles(stack, session);
        return now?.closed_slow >= 1 ? now : null;
      }, 60000, 'the stalled observer to be closed');
      const elapsedMs = performance.now() - t0;
      console.log(`stalled observer closed after ${(elapsedMs / 1000).toFixed(2)} s`);
      assert.ok(elapsedMs >= SLOW_OBSERVER_TIMEOUT_MS, `closed after ${elapsedMs.toFixed(0)} ms, before its time`);
      assert.ok(elapsedMs < SLOW_OBSERVER_TIMEOUT_MS + 5000, `closed after ${elapsedMs.toFixed(0)} ms`);
      assert.equal(c.closed_slow, 1);
      // The reading one stays.
      assert.equal(c.observers, 1);
      assert.equal(reading.code, null);
      // The stalled one finds its connection gone once it reads again.
      stalled.ws.resume();
      const code = await stalled.closed;
      assert.notEqual(code, 1000);
    } finally {
      closeAll([reading, stalled]);
      await endSession(stack, session);
    }
  });
});
