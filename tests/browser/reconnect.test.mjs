// Browser test of the console when its server dies and comes back: the page
// says it is disconnected and retrying, shows the robot dimmed and the
// picture stale (with its age) once no state frame has come for 0.5 s, and
// when a new server starts on the same port with the same database and key
// it reconnects by itself, picks a session again (the restarted server ended
// the old one), and shows live state that drives. A session ended on purpose
// (DELETE) is not replaced.

import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import { browserFixture, canvasPixels, framesLater, quietWindow, robotOrangePixels, saveScreenshot, waitCommandsFlow } from '../lib/console_page.mjs';
import { freeTcpPort } from '../lib/processes.mjs';
import { api, SUITE_HANG_MS, TEST_HANG_MS } from '../lib/stack.mjs';

const STALE_AFTER_MS = 500;

describe('console reconnect', { timeout: SUITE_HANG_MS }, () => {
  let dir;
  let port;
  let agent;
  const servers = [];
  let page;
  // The servers, one after the other, share the folder (database and key) and the port.
  const fixture = browserFixture(async () => {
    dir = fixture.tempDir();
    agent = await fixture.startAgent({ dir });
    port = await freeTcpPort();
    servers.push(await fixture.startServer({ agentAddress: agent.address, dir, port }));
    page = await fixture.openConsole(servers[0].baseUrl);
    await waitCommandsFlow(page);
  });
  const { withLogs, requireSetup, errors } = fixture;

  const hud = (id) => page.textContent(`#${id}`).then((t) => t.trim());

  test('a killed server: disconnected, retrying, and a stale picture with a dimmed robot', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    assert.equal(await page.evaluate(() => window.leadtime.stale), false);
    const liveOrange = robotOrangePixels(await canvasPixels(page));
    servers[0].server.child.kill('SIGKILL');
    await servers[0].server.exited;
    const killedAt = Date.now();

    await page.waitForFunction(() => window.leadtime.status !== 'connected');
    const noticedMs = Date.now() - killedAt;
    const before = await page.evaluate(() => window.leadtime.statesReceived);
    // The status alternates between disconnected and reconnecting while the
    // link retries; it must never claim to be connected. Watched for 2.5 s
    // and 50 looks at least.
    const seen = await page.evaluate(async () => {
      const texts = new Set();
      const until = performance.now() + 2500;
      for (let looks = 0; performance.now() < until || looks < 50; looks += 1) {
        texts.add(document.querySelector('#status').textContent.trim());
        await new Promise((r) => setTimeout(r, 20));
      }
      return [...texts];
    });
    console.log(`drop noticed ${noticedMs} ms after the kill; status shown during the outage: ${JSON.stringify(seen)}`);
    assert.ok(seen.includes('disconnected'), `never said disconnected: ${seen}`);
    assert.ok(seen.every((t) => t === 'disconnected' || t === 'reconnecting'), `said ${seen} while the server was dead`);
    await page.waitForFunction(() => /retrying/.test(document.querySelector('#error').textContent));
    assert.match(await hud('error'), /connection lost.*retrying in \d+\.\d s|unreachable.*retrying/);

    await page.waitForFunction(() => window.leadtime.stale && window.leadtime.robotDimmed);
    const stale = await page.evaluate(() => ({ age: window.leadtime.frameAgeMs, states: window.leadtime.statesReceived, drawn: window.leadtime.drawnPose }));
    assert.ok(stale.age >= STALE_AFTER_MS, `stale after only ${stale.age} ms`);
    assert.equal(stale.states, before, 'state frames counted after the connection dropped');
    assert.equal(stale.drawn.mode, 'held', 'a stale picture still moves the robot');
    await framesLater(page, 2);
    // A dimmed robot is grey and faint: next to none of the body's orange.
    const staleOrange = robotOrangePixels(await canvasPixels(page));
    console.log(`robot-orange pixels: ${liveOrange} live, ${staleOrange} stale`);
    assert.ok(liveOrange > 200, `only ${liveOrange} robot pixels in the live picture`);
    assert.ok(staleOrange < 0.1 * liveOrange, `the stale robot still shows ${staleOrange} orange pixels (${liveOrange} live)`);
    // The HUD says so, with the age, and keeps counting it.
    await page.waitForFunction(() => /^STALE: last state frame (\d+ ms|\d+\.\d s) ago$/.test(document.querySelector('#picture').textContent));
    const first = await hud('picture');
    await page.waitForFunction((shown) => document.querySelector('#picture').textContent.trim() !== shown, first);
    const later = await hud('picture');
    console.log(`after SIGKILL: "${await hud('status')}", "${await hud('error')}", "${first}" then "${later}" (${Date.now() - killedAt} ms after the kill)`);
    assert.notEqual(first, later, 'the stale picture\'s age does not grow');
    assert.equal(await page.getAttribute('#hud', 'data-stale'), 'true');
    await saveScreenshot(page, 'console-stale');
  }));

  test('a new server on the same port: the page reconnects by itself and shows live state that drives', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const old = await page.evaluate(() => ({ session: window.leadtime.sessionId, states: window.leadtime.statesReceived }));
    const startedAt = Date.now();
    servers.push(await fixture.startServer({ agentAddress: agent.address, dir, port }));
    assert.equal(servers[1].baseUrl, servers[0].baseUrl);
    // Backoff is at most 5 s; choosing a session again takes one more round trip.
    await page.waitForFunction(
      (n) => window.leadtime.status === 'connected' && window.leadtime.statesReceived > n + 10 && !window.leadtime.stale,
      old.states,
    );
    const live = await page.evaluate(() => ({ session: window.leadtime.sessionId, dimmed: window.leadtime.robotDimmed }));
    console.log(`live again ${Date.now() - startedAt} ms after the new server started: session ${old.session} -> ${live.session}`);
    assert.equal(await hud('status'), 'connected');
    assert.equal(live.dimmed, false);
    assert.notEqual(live.session, old.session, 'still on the session the restarted server ended');
    assert.match(await hud('session'), new RegExp(`session ${live.session}\\b`));
    await page.waitForFunction(() => document.querySelector('#picture').textContent.startsWith('live'));
    assert.equal(await page.locator('#error').isHidden(), true, `HUD still shows: ${await hud('error')}`);
    const ended = await api(servers[1].baseUrl, 'GET', `/api/sessions/${old.session}`);
    assert.equal(ended.json.status, 'ended');

    // It drives: the new session executes the keyboard.
    await waitCommandsFlow(page);
    await page.keyboard.down('ArrowUp');
    try {
      await page.waitForFunction(() => window.leadtime.lastState.command.speed_mps > 0.2 && window.leadtime.lastState.input?.source === 'keyboard');
    } finally {
      await page.keyboard.up('ArrowUp');
    }
    await page.waitForFunction(() => window.leadtime.lastState.command.speed_mps === 0);
  }));

  test('a session ended on purpose is not replaced', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const id = await page.evaluate(() => window.leadtime.sessionId);
    const del = await api(servers[1].baseUrl, 'DELETE', `/api/sessions/${id}`);
    assert.ok(del.status < 300, `DELETE: ${del.status} ${del.text}`);
    await page.waitForFunction(() => /has ended; reload the page/.test(document.querySelector('#error').textContent));
    // Long enough for a reconnect or a new session (backoff from 0.25 s), had the page tried one.
    await quietWindow(page, 3000, { states: 0 });
    const list = await api(servers[1].baseUrl, 'GET', '/api/sessions');
    const active = list.json.sessions.filter((s) => s.status === 'active');
    console.log(`after DELETE: "${await hud('error')}"; active sessions ${JSON.stringify(active.map((s) => s.id))}`);
    assert.deepEqual(active, [], 'the console started a session nobody asked for');
    assert.equal(await page.evaluate(() => window.leadtime.status), 'disconnected');
  }));

  test('shows no errors', () => {
    requireSetup();
    // Chromium logs the refused WebSocket connections while the server is down.
    const unexpected = errors.filter((e) => !/WebSocket connection to .* failed|Failed to load resource/.test(e));
    assert.deepEqual(unexpected, []);
  });
});
