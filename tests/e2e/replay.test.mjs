// A recording of a real session, captured by a UDP proxy on the path between
// leadtime-server and leadtime-agent, replayed at the agent after it restarted,
// from another socket: none of it is acted on (the robot stays put, no command
// is taken), every replayed datagram is counted by its reason, and nothing the
// agent measures is sent to the replaying socket.

import assert from 'node:assert/strict';
import dgram from 'node:dgram';
import { after, describe, test } from 'node:test';
import { api, openDrivingSession, startAgent, startServer, tempDir, waitFor } from '../lib/stack.mjs';
import { startUdpProxy } from '../lib/udp_proxy.mjs';
import { decodeHeader, HEADER_SIZE, TYPE_DRIVE_COMMAND, TYPE_HELLO, TYPE_ODOMETRY, TYPE_WELCOME } from '../lib/wire.mjs';

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// The agent's counters as it logs them when it stops.
function agentCounts(stderr) {
  const commands = stderr.match(/commands received (\d+), executed (\d+)/);
  const datagrams = stderr.match(/datagrams accepted (\d+), refused (\d+):?(.*)/);
  assert.ok(commands && datagrams, stderr);
  const reasons = Object.fromEntries(datagrams[3].split(',').map((p) => p.trim()).filter(Boolean)
    .map((p) => p.split(' ')).map(([k, v]) => [k, Number(v)]));
  return { received: Number(commands[1]), executed: Number(commands[2]), accepted: Number(datagrams[1]),
    refused: Number(datagrams[2]), reasons };
}

describe('a captured session replayed at a restarted agent', () => {
  const stops = [];
  after(async () => {
    for (const stop of stops.reverse()) await stop();
  });

  test('the fresh agent acts on none of it, counts each by reason and reports nothing to the replayer', async () => {
    const dir = tempDir();
    const first = await startAgent({ dir });
    stops.push(() => first.agent.stop());
    const proxy = await startUdpProxy(first.port);
    stops.push(async () => proxy.close());
    const server = await startServer({ agentAddress: `127.0.0.1:${proxy.port}`, dir });
    stops.push(() => server.server.stop());

    // A real session through the proxy: 1 m/s for 2 s, then a stop.
    const { session, ws, drive } = await openDrivingSession(server, 'captured');
    await drive(1.0, 2000);
    await drive(0.0, 500);
    ws.close();
    assert.equal((await api(server.baseUrl, 'DELETE', `/api/sessions/${session.id}`)).status, 200);
    await server.server.stop();
    await first.agent.stop();
    const original = agentCounts(first.agent.stderr);
    assert.ok(original.executed >= 40, `the captured session drove the robot: ${JSON.stringify(original)}`);

    const capture = proxy.captured.slice();
    const types = capture.map((c) => decodeHeader(c.bytes).type);
    const drives = types.filter((t) => t === TYPE_DRIVE_COMMAND).length;
    assert.ok(drives >= 40, `${drives} drive commands captured`);

    // The agent restarts on its port; the capture comes back from a socket of the attacker's.
    const fresh = await startAgent({ dir, port: first.port });
    stops.push(() => fresh.agent.stop());
    const replayer = dgram.createSocket('udp4');
    await new Promise((r) => replayer.bind(0, '127.0.0.1', r));
    stops.push(async () => replayer.close());
    const back = { welcomes: 0, reports: 0, furthest_m: 0 };
    replayer.on('message', (msg) => {
      const h = decodeHeader(msg);
      if (h.type === TYPE_WELCOME) {
        back.welcomes += 1;
        return;
      }
      back.reports += 1;
      if (h.type === TYPE_ODOMETRY) back.furthest_m = Math.max(back.furthest_m, msg.readDoubleBE(HEADER_SIZE + 8));
    });
    // At the capture's own pace, then its first datagram once more: when the
    // agent has answered that, it has read everything before it.
    const start = performance.now();
    const replay = [...capture, { at: capture.at(-1).at, bytes: capture[0].bytes }];
    for (const c of replay) {
      const wait = c.at - capture[0].at - (performance.now() - start);
      if (wait > 0) await sleep(wait);
      await new Promise((r) => replayer.send(c.bytes, fresh.port, '127.0.0.1', r));
    }
    const hellos = replay.filter((c) => decodeHeader(c.bytes).type === TYPE_HELLO).length;
    await waitFor(() => (hellos > 0 && back.welcomes === hellos) || back.furthest_m > 0.5, 10000,
      'the agent to answer the last hello (or to drive the replayed path)');
    await fresh.agent.stop();
    const counts = agentCounts(fresh.agent.stderr);
    console.log(`replayed ${replay.length} datagrams (${drives} drive commands, ${hellos} hellos): agent took ${counts.received} commands, `
      + `executed ${counts.executed}, reported ${back.reports} times to the replayer (robot at x ${back.furthest_m.toFixed(2)} m); `
      + `refused ${JSON.stringify(counts.reasons)}`);

    assert.equal(back.reports, 0, `the agent reported to the replaying socket ${back.reports} times, the robot ${back.furthest_m.toFixed(2)} m out`);
    assert.equal(counts.received, 0, 'no replayed command taken');
    assert.equal(counts.executed, 0, 'no replayed command executed');
    // Only the hellos are authentic as they stand (each answered, with nothing of the robot's);
    // everything else was bound to the handshake of the agent's earlier run.
    assert.equal(counts.accepted, hellos);
    assert.equal(counts.refused, replay.length - hellos);
    assert.deepEqual(counts.reasons, { unbound: replay.length - hellos });
    assert.match(fresh.agent.stderr, /sessions 0/);
  });
});
