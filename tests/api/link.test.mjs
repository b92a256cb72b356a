// The server's side of the UDP link, against a stand-in agent written here
// from the documented datagram layout: commands arrive at the robot rate with
// their execution time, garbage is dropped and counted, a dead agent reads as
// "link down" while the server keeps serving.

import assert from 'node:assert/strict';
import dgram from 'node:dgram';
import { after, before, describe, test } from 'node:test';
import { api, startServer, waitFor } from '../lib/stack.mjs';
import { decodeDriveCommand, encodeOdometry, MAGIC, nowNs, TYPE_DRIVE_COMMAND } from '../lib/wire.mjs';
import { freeUdpPort } from '../lib/processes.mjs';

describe('UDP link', () => {
  let stack;
  let fake;
  const received = [];
  let peer = null;

  before(async () => {
    fake = dgram.createSocket('udp4');
    fake.on('message', (msg, rinfo) => {
      received.push({ at: performance.now(), msg });
      peer = rinfo;
    });
    await new Promise((r) => fake.bind(0, '127.0.0.1', r));
    stack = await startServer({ agentAddress: `127.0.0.1:${fake.address().port}` });
  });

  after(async () => {
    await stack?.server.stop();
    fake?.close();
  });

  test('commands at 20 Hz carrying t_exec = t_issue + virtual delay; garbage dropped and counted', async () => {
    const session = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'fake agent' })).json;
    await new Promise((r) => setTimeout(r, 1600));
    const commands = received.map((r) => ({ at: r.at, ...decodeDriveCommand(r.msg) }));
    assert.ok(commands.length >= 25, `${commands.length} commands in 1.6 s`);
    const span = (commands.at(-1).at - commands[0].at) / 1000;
    const rate = (commands.length - 1) / span;
    assert.ok(rate > 17 && rate < 23, `command rate ${rate.toFixed(1)} Hz`);
    for (let i = 0; i < commands.length; ++i) {
      const c = commands[i];
      assert.equal(c.header.magic, MAGIC);
      assert.equal(c.header.version, 1);
      assert.equal(c.header.type, TYPE_DRIVE_COMMAND);
      assert.equal(c.header.sessionId, session.id);
      if (i > 0) assert.equal(c.header.sequence, commands[i - 1].header.sequence + 1n);
      const delayMs = Number(c.execTimeNs - c.header.sendTimeNs) / 1e6;
      assert.equal(delayMs, session.virtual_delay_ms);
    }

    const send = (buf) => new Promise((r) => fake.send(buf, peer.port, peer.address, r));
    const good = (sequence, x) => encodeOdometry({ sessionId: session.id, sequence, sendTimeNs: nowNs(), measuredAtNs: nowNs(), x, speed: 0.5 });
    await send(good(1, 0.25));
    const second = good(2, 0.5);
    await send(second);
    await send(second);                                       // duplicated by the network: recorded, not shown
    await send(good(3, 0.75).subarray(0, 40));                // truncated
    const badMagic = good(4, 1.0); badMagic.writeUInt16BE(0xdead, 0);
    await send(badMagic);
    await send(Buffer.alloc(1300, 0x4c));                     // oversized
    const nan = good(5, 1.0); nan.writeDoubleBE(NaN, 28 + 16);
    await send(nan);                                          // non-finite y
    await send(encodeOdometry({ sessionId: session.id + 1000, sequence: 6, sendTimeNs: nowNs(), measuredAtNs: nowNs(), x: 5 }));
    await send(Buffer.from('hello robot'));                   // short garbage

    const s = await waitFor(async () => {
      const r = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
      return r.link.odometry_received >= 3 && r.link.wrong_session >= 1 && r.link.datagrams_dropped.truncated >= 2 ? r : null;
    }, 3000, 'the server to count the datagrams');
    assert.equal(s.link.odometry_received, 3);
    assert.equal(s.link.odometry_out_of_order, 1);
    assert.equal(s.link.datagrams_dropped.truncated, 2);
    assert.equal(s.link.datagrams_dropped.bad_magic, 1);
    assert.equal(s.link.datagrams_dropped.oversized, 1);
    assert.equal(s.link.datagrams_dropped.non_finite_value, 1);
    assert.equal(s.link.wrong_session, 1);
    assert.equal(s.robot.x_m, 0.5);
    assert.equal(s.link.state, 'up');

    // The agent restarts: its numbering starts again, its samples are newer.
    await new Promise((r) => setTimeout(r, 5));
    await send(encodeOdometry({ sessionId: session.id, sequence: 1, sendTimeNs: nowNs() + 1000000n, measuredAtNs: nowNs() + 1000000n, x: 0.125 }));
    const restarted = await waitFor(async () => {
      const r = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
      return r.link.agent_restarts === 1 ? r : null;
    }, 3000, 'the server to notice the restart');
    assert.equal(restarted.robot.x_m, 0.125);
    assert.equal(restarted.link.odometry_out_of_order, 1);

    // Silence from the agent: the link goes down after the timeout (500 ms).
    const down = await waitFor(async () => {
      const r = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
      return r.link.state === 'down' ? r : null;
    }, 3000, 'the link to go down');
    assert.match(down.link.reason, /no odometry for over 500 ms/);
    await api(stack.baseUrl, 'DELETE', `/api/sessions/${session.id}`);
  });

  test('an agent that is not there: link down, server keeps serving', async () => {
    const port = await freeUdpPort();
    const created = await api(stack.baseUrl, 'POST', '/api/sessions', { agent: `127.0.0.1:${port}` });
    assert.equal(created.status, 201);
    await new Promise((r) => setTimeout(r, 800));
    const s = (await api(stack.baseUrl, 'GET', `/api/sessions/${created.json.id}`)).json;
    assert.equal(s.link.state, 'down');
    assert.equal(s.link.reason, 'no odometry received from the agent yet');
    assert.ok(s.link.agent_unreachable > 0, 'ICMP port-unreachable noticed');
    const health = await api(stack.baseUrl, 'GET', '/api/health');
    assert.equal(health.status, 200);
    assert.equal(health.json.status, 'ok');
    await api(stack.baseUrl, 'DELETE', `/api/sessions/${created.json.id}`);
  });
});
