// The server's side of the UDP link, against a stand-in agent written here
// from the documented datagram layout: it answers the handshake and clock sync, receives signed
// commands at 20 Hz with their execution time, and sends odometry; garbage,
// unsigned, forged and replayed datagrams are dropped and counted; a dead
// agent reads as "link down" while the server keeps serving.

import assert from 'node:assert/strict';
import dgram from 'node:dgram';
import fs from 'node:fs';
import { after, before, describe, test } from 'node:test';
import { api, HANG_MS, makeKey, startServer, tempDir, waitFor } from '../lib/stack.mjs';
import { freeUdpPort } from '../lib/processes.mjs';
import {
  AgentLinkEnd, datagram, decodeDriveCommand, decodeHeader, HEADER_SIZE, MAGIC, PROTOCOL_VERSION, nowNs, odometryPayload,
  timeReplyPayload, TYPE_DRIVE_COMMAND, TYPE_HELLO, TYPE_ODOMETRY, TYPE_TIME_REPLY, TYPE_TIME_REQUEST,
} from '../lib/wire.mjs';

describe('UDP link', () => {
  let stack;
  let fake;
  let key;
  const commands = [];
  let peer = null;
  let sequence = 1000n;
  let unverified = 0;
  let silent = false;
  let end;

  before(async () => {
    const dir = tempDir();
    key = fs.readFileSync(makeKey(dir));
    end = new AgentLinkEnd(key);
    fake = dgram.createSocket('udp4');
    fake.on('message', (msg, rinfo) => {
      const at = performance.now();
      if (decodeHeader(msg).type === TYPE_HELLO) {
        if (silent) return; // a silent agent answers nothing, hellos included
        const welcome = end.answer(msg, nowNs());
        if (welcome) fake.send(welcome, rinfo.port, rinfo.address);
        else unverified += 1;
        return;
      }
      if (!end.verify(msg)) {
        unverified += 1;
        return;
      }
      peer = rinfo;
      const h = decodeHeader(msg);
      if (h.type === TYPE_TIME_REQUEST && !silent) {
        const t = nowNs();
        fake.send(end.datagram({ type: TYPE_TIME_REPLY, sequence: ++sequence, sendTimeNs: t, payload: timeReplyPayload(h.sendTimeNs, t) }), rinfo.port, rinfo.address);
      } else if (h.type === TYPE_DRIVE_COMMAND) {
        commands.push({ at, ...decodeDriveCommand(msg) });
      }
    });
    await new Promise((r) => fake.bind(0, '127.0.0.1', r));
    stack = await startServer({ agentAddress: `127.0.0.1:${fake.address().port}`, dir });
  });

  after(async () => {
    await stack?.server.stop();
    fake?.close();
  });

  test('signed commands at 20 Hz carry t_exec = t_issue + τv in the agent clock; bad datagrams are counted', async () => {
    const session = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'fake agent' })).json;
    // Commands start once 16 clock exchanges are in (20 Hz at first).
    await waitFor(async () => (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json.link.clock.synced, HANG_MS, 'clock sync');
    // 1.6 s of commands at 20 Hz, the rate counted on the server's clock (the
    // datagrams' send times), which a loaded test machine does not blur.
    await waitFor(() => commands.length >= 33, HANG_MS, '33 drive commands', 50, () => commands.length);
    assert.equal(unverified, 0, 'every datagram from the server is signed: hellos with the link key, the rest with the session key');
    assert.ok(commands.length >= 25, `${commands.length} commands in 1.6 s`);
    const span = Number(commands.at(-1).header.sendTimeNs - commands[0].header.sendTimeNs) / 1e9;
    const rate = (commands.length - 1) / span;
    assert.ok(rate > 17 && rate < 23, `command rate ${rate.toFixed(1)} Hz`);
    for (let i = 0; i < commands.length; ++i) {
      const c = commands[i];
      assert.equal(c.header.magic, MAGIC);
      assert.equal(c.header.version, PROTOCOL_VERSION);
      assert.equal(c.header.type, TYPE_DRIVE_COMMAND);
      assert.equal(c.header.sessionId, session.id);
      if (i > 0) {
        assert.ok(c.header.sequence > commands[i - 1].header.sequence);
        // Commands count one by one and each datagram repeats the ones before.
        assert.equal(c.sequence, commands[i - 1].sequence + 1n);
        assert.equal(c.earlier[0].sequence, commands[i - 1].sequence);
        assert.equal(c.earlier[0].execTimeNs, commands[i - 1].execTimeNs);
      }
    }
    // t_exec is the send time plus τv, moved into the agent's clock by the
    // measured offset (this stand-in's clock is node's, a few ms off the server's).
    const offsetMs = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json.link.clock.offset_ms;
    assert.ok(Math.abs(offsetMs) < 20, `clock offset ${offsetMs} ms on one host`);
    const last = commands.at(-1);
    const delayMs = Number(last.execTimeNs - last.header.sendTimeNs) / 1e6;
    // The offset may have slewed (≤ 2 ms/s) between that command and this reading.
    assert.ok(Math.abs(delayMs - session.virtual_delay_ms - offsetMs) < 2, `exec − send = ${delayMs} ms, offset ${offsetMs} ms`);

    const send = (buf) => new Promise((r) => fake.send(buf, peer.port, peer.address, r));
    const odometry = (x, withKey = end.key) => datagram({
      type: TYPE_ODOMETRY, sessionId: session.id, binding: end.binding, sequence: ++sequence, sendTimeNs: nowNs(),
      payload: odometryPayload({ measuredAtNs: nowNs(), x, speed: 0.5 }), key: withKey,
    });
    await send(odometry(0.25));
    const second = odometry(0.5);
    await send(second);
    await send(second);                                            // replayed
    await send(odometry(0.75, null));                              // unsigned
    await send(odometry(0.75, Buffer.alloc(32, 7)));               // signed with another key: forged
    const altered = odometry(0.75); altered.writeDoubleBE(9.0, HEADER_SIZE + 8);
    await send(altered);                                           // changed after signing: forged
    await send(odometry(0.75).subarray(0, 40));                    // truncated
    const badMagic = odometry(1.0); badMagic.writeUInt16BE(0xdead, 0);
    await send(badMagic);
    await send(Buffer.alloc(1300, 0x4c));                          // oversized
    await send(Buffer.from('hello robot'));                        // short garbage
    await send(datagram({ type: TYPE_ODOMETRY, sessionId: session.id + 1000, binding: end.binding, sequence: ++sequence,
      sendTimeNs: nowNs(), payload: odometryPayload({ measuredAtNs: nowNs(), x: 5 }), key: end.key }));  // another session's

    const s = await waitFor(async () => {
      const r = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
      return r.link.datagrams_dropped.wrong_session >= 1 ? r : null;
    }, HANG_MS, 'the server to count the datagrams');
    const d = s.link.datagrams_dropped;
    assert.equal(s.link.odometry_received, 2);
    assert.equal(d.replayed, 1);
    assert.equal(d.unsigned, 1);
    assert.equal(d.forged, 2);
    assert.equal(d.truncated, 2);
    assert.equal(d.bad_magic, 1);
    assert.equal(d.oversized, 1);
    assert.equal(d.wrong_session, 1);
    assert.equal(s.measured.x_m, 0.5);
    assert.equal(s.link.state, 'up');
    assert.equal(s.link.clock.synced, true);
    assert.ok(s.link.rtt_ms.samples > 0 && s.link.rtt_ms.p50 < 50);

    // Silence from the agent: the link goes down after the timeout (500 ms).
    silent = true;
    const down = await waitFor(async () => {
      const r = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
      return r.link.state === 'down' ? r : null;
    }, HANG_MS, 'the link to go down');
    assert.match(down.link.reason, /nothing from the agent for over 500 ms/);
    await api(stack.baseUrl, 'DELETE', `/api/sessions/${session.id}`);
  });

  test('an agent that is not there: link down, server keeps serving', async () => {
    const port = await freeUdpPort();
    const created = await api(stack.baseUrl, 'POST', '/api/sessions', { agent: `127.0.0.1:${port}` });
    assert.equal(created.status, 201);
    const s = await waitFor(async () => {
      const r = (await api(stack.baseUrl, 'GET', `/api/sessions/${created.json.id}`)).json;
      return r.link.agent_unreachable > 0 && r;
    }, HANG_MS, 'the ICMP port-unreachable to be noticed');
    assert.equal(s.link.state, 'down');
    assert.equal(s.link.reason, 'nothing received from the agent yet');
    assert.equal(s.link.commands_sent, 0, 'no motion command before the clocks are synchronized');
    assert.ok(s.link.agent_unreachable > 0, 'ICMP port-unreachable noticed');
    const health = await api(stack.baseUrl, 'GET', '/api/health');
    assert.equal(health.status, 200);
    assert.equal(health.json.status, 'ok');
    await api(stack.baseUrl, 'DELETE', `/api/sessions/${created.json.id}`);
  });
});
