// The arm watchdog end to end: a real leadtime-server and leadtime-agent
// (the SIMULATED catching site) with a UDP relay between them. When the
// relay drops everything the server sends, no arm command reaches the
// agent: its watchdog stops the arm where it is, the agent's arm state says
// so, the server carries it into the state frame, and the console shows the
// banner; when the relay passes them again the flag clears.

import assert from 'node:assert/strict';
import dgram from 'node:dgram';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import WebSocket from 'ws';
import { Hud } from '../../web/src/hud.js';
import { parseServerFrame } from '../../web/src/state_frame.js';
import { fakeRoot } from '../lib/fake_dom.mjs';
import { api, operatorUrl, repoRoot, startAgent, startServer, waitFor } from '../lib/stack.mjs';

const catchingMap = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');

// Relays datagrams between the server (which sends to `port`) and the agent;
// `dropToAgent` drops what the server sends, as a cut link would.
async function startRelay(agentPort) {
  const front = dgram.createSocket('udp4');
  const back = dgram.createSocket('udp4');
  const relay = { port: 0, dropToAgent: false, dropped: 0, server: null };
  front.on('message', (msg, from) => {
    relay.server = from;
    if (relay.dropToAgent) ++relay.dropped;
    else back.send(msg, agentPort, '127.0.0.1');
  });
  back.on('message', (msg) => {
    if (relay.server) front.send(msg, relay.server.port, relay.server.address);
  });
  await new Promise((r) => front.bind(0, '127.0.0.1', r));
  await new Promise((r) => back.bind(0, '127.0.0.1', r));
  relay.port = front.address().port;
  relay.close = () => {
    front.close();
    back.close();
  };
  return relay;
}

const largestStep = (a, b) => Math.max(...a.map((q, i) => Math.abs(q - b[i])));

// A session on the relayed agent, its clocks synchronized and its arm reporting;
// its operator socket open, each state frame handed to `onState` as text.
async function openSession(server, name, onState) {
  const session = (await api(server.baseUrl, 'POST', '/api/sessions', { name })).json;
  await waitFor(async () => {
    const s = (await api(server.baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
    return s.link.clock.synced && s.catching?.link.arm_states_received > 10;
  }, 15000, 'the clocks to synchronize and the arm to report');
  const ws = new WebSocket(operatorUrl(server.wsUrl, session));
  ws.on('message', (data) => {
    const text = data.toString();
    if (JSON.parse(text).type === 'state') onState(text);
  });
  await new Promise((resolve, reject) => {
    ws.once('open', resolve);
    ws.once('error', reject);
  });
  return { session, ws };
}

describe('arm watchdog, server + agent through a relay', () => {
  let agent;
  let server;
  let relay;

  before(async () => {
    agent = await startAgent({ args: ['--map', catchingMap] });
    relay = await startRelay(agent.port);
    server = await startServer({ agentAddress: `127.0.0.1:${relay.port}`, args: ['--map', catchingMap], dir: agent.dir });
  });

  after(async () => {
    await server?.server.stop();
    await agent?.agent.stop();
    relay?.close();
  });

  test('no arm commands: the arm stops, the state frame and the console say so; commands again: it clears', async () => {
    const frames = [];
    const { session, ws } = await openSession(server, 'arm watchdog',
      (text) => frames.push({ at: performance.now(), text, state: parseServerFrame(text).state }));
    await waitFor(() => frames.length > 5, 5000, 'state frames');
    assert.equal(frames.at(-1).state.catching.arm.watchdog_stop, false);

    // Cut the way to the agent.
    const cutAt = performance.now();
    relay.dropToAgent = true;
    const stopped = await waitFor(() => frames.find((f) => f.at > cutAt && f.state.catching.arm.watchdog_stop), 10000,
      'a state frame with the arm watchdog stop');
    const flagDelayMs = stopped.at - cutAt;
    console.log(`arm watchdog flag in the stream ${flagDelayMs.toFixed(0)} ms after the cut`);
    // τv (100 ms) + the grace (150 ms) after the last command through (at most 20 ms
    // before the cut), then the next arm state (20 ms), loopback and the stream.
    assert.ok(flagDelayMs >= 200, `flagged ${flagDelayMs.toFixed(0)} ms after the cut: before the watchdog could`);
    assert.ok(flagDelayMs < 2000, `flagged ${flagDelayMs.toFixed(0)} ms after the cut`);
    assert.equal(JSON.parse(stopped.text).catching.link.arm_watchdog_stops, 1);

    // The console shows it.
    const root = fakeRoot({ hidden: ['catching', 'catching-label', 'arm-watchdog', 'watchdog'] });
    const hud = new Hud(root);
    hud.showState(stopped.state);
    assert.equal(root.elements.get('arm-watchdog').hidden, false);
    assert.match(root.elements.get('catching').textContent, /arm: STOPPED \(no commands\)/);

    // The measured arm holds still while stopped (half a second after the flag: it has braked).
    const settledAt = stopped.at + 500;
    await waitFor(() => frames.at(-1).at > settledAt + 1000, 5000, 'a second of frames while stopped');
    const still = frames.filter((f) => f.at > settledAt);
    assert.ok(still.length > 10, `${still.length} frames while stopped`);
    assert.ok(still.every((f) => f.state.catching.arm.watchdog_stop === true), 'the flag held while no command came');
    const q = still.map((f) => JSON.parse(f.text).catching.arm.measured_joints_rad);
    const drift = Math.max(...q.map((x) => largestStep(x, q[0])));
    assert.ok(drift < 1e-3, `the stopped arm moved ${drift} rad`);

    // Commands again.
    const resumedAt = performance.now();
    relay.dropToAgent = false;
    const cleared = await waitFor(() => frames.find((f) => f.at > resumedAt && f.state.catching.arm.watchdog_stop === false),
      10000, 'the flag to clear');
    console.log(`cleared ${(cleared.at - resumedAt).toFixed(0)} ms after the commands came back (${relay.dropped} dropped)`);
    hud.showState(cleared.state);
    assert.equal(root.elements.get('arm-watchdog').hidden, true);
    assert.equal(JSON.parse(cleared.text).catching.link.arm_watchdog_stops, 1);
    ws.close();
    assert.equal((await api(server.baseUrl, 'DELETE', `/api/sessions/${session.id}`)).status, 200);
  });

  // A study waits for the arm at home before each trial: an automatic catcher
  // that the watchdog stopped mid-catch must go home when commands come again,
  // or the study waits for ever.
  test('stopped while the automatic catcher is out: commands again take the arm home', async () => {
    const frames = [];
    const { session, ws } = await openSession(server, 'arm watchdog mid-catch', (text) => {
      const f = JSON.parse(text);
      if (f.catching?.arm.measured_joints_rad) frames.push({ at: performance.now(), catching: f.catching });
    });
    await waitFor(() => frames.length > 5, 5000, 'state frames');
    const home = frames.at(-1).catching.arm.measured_joints_rad;
    const offHome = (f) => largestStep(f.catching.arm.measured_joints_rad, home);

    assert.equal((await api(server.baseUrl, 'POST', `/api/sessions/${session.id}/throws`)).status, 202);
    // The catcher has the arm and has moved it: cut the way to the agent.
    await waitFor(() => frames.find((f) => f.catching.arm.measured_assisted && offHome(f) > 0.05), 8000,
      'the automatic catcher to move the arm');
    const cutAt = performance.now();
    relay.dropToAgent = true;
    const stopped = await waitFor(() => frames.find((f) => f.at > cutAt && f.catching.arm.watchdog_stop), 10000,
      'the arm watchdog stop');
    // Stopped until the throw is over (a ball still in flight would take the
    // arm on when commands come again, and home after it, with or without the
    // rule tested here), and for a second at least.
    await waitFor(() => frames.find((f) => f.at > stopped.at && f.catching.last_throw?.throw_number === 1), 10000,
      'the throw\'s outcome while the arm is stopped');
    await waitFor(() => frames.at(-1).at > stopped.at + 1000, 5000, 'a second of frames while stopped');
    const away = offHome(frames.at(-1));
    assert.ok(away > 0.05, `stopped ${away.toFixed(3)} rad from home: nothing to test`);

    const resumedAt = performance.now();
    relay.dropToAgent = false;
    const homeAgain = await waitFor(() => frames.find((f) => f.at > resumedAt && !f.catching.arm.watchdog_stop && offHome(f) < 0.005),
      10000, `the arm home again (stopped ${away.toFixed(3)} rad from it)`);
    console.log(`stopped ${away.toFixed(3)} rad from home; home again ${(homeAgain.at - resumedAt).toFixed(0)} ms after the commands came back`);
    ws.close();
    assert.equal((await api(server.baseUrl, 'DELETE', `/api/sessions/${session.id}`)).status, 200);
  });
});
