// A running leadtime-agent under attack: 10,000 unsigned, forged, replayed and
// misdirected commands must not move the robot, and the agent must count each by reason.

import assert from 'node:assert/strict';
import dgram from 'node:dgram';
import fs from 'node:fs';
import { after, before, describe, test } from 'node:test';
import { startAgent, waitFor } from '../lib/stack.mjs';
import {
  decodeHeader, driveCommandPayload, HEADER_SIZE, nowNs, ServerLinkEnd, TYPE_DRIVE_COMMAND, TYPE_ODOMETRY,
  TYPE_TIME_REQUEST, TYPE_WELCOME,
} from '../lib/wire.mjs';

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function socket() {
  const s = dgram.createSocket('udp4');
  return new Promise((resolve) => s.bind(0, '127.0.0.1', () => resolve(s)));
}

describe('forged traffic at a running agent', () => {
  let agent;

  before(async () => {
    agent = await startAgent();
  });

  after(async () => {
    await agent?.agent.stop();
  });

  test('10,000 unsigned, forged, replayed and misdirected commands: the robot stays put, every one counted', async () => {
    const key = fs.readFileSync(agent.keyFile);
    const operator = await socket();  // the legitimate server's role
    const attacker = await socket();
    const odometry = [];
    const session = 42;
    const end = new ServerLinkEnd(key, session);
    let welcomed = false;
    operator.on('message', (msg) => {
      const type = decodeHeader(msg).type;
      if (type === TYPE_WELCOME) {
        welcomed = welcomed || end.accept(msg);
      } else if (end.key && end.verify(msg) && type === TYPE_ODOMETRY) {
        odometry.push({ x: msg.readDoubleBE(HEADER_SIZE + 8), y: msg.readDoubleBE(HEADER_SIZE + 16), speed: msg.readDoubleBE(HEADER_SIZE + 32) });
      }
    });
    const to = (s, buf) => new Promise((r) => s.send(buf, agent.port, '127.0.0.1', r));
    let seq = nowNs();

    // The operator makes the handshake, opens the session and commands a stop.
    await to(operator, end.hello({ sequence: ++seq, sendTimeNs: nowNs() }));
    await waitFor(() => welcomed, 3000, 'the agent\'s welcome');
    await to(operator, end.datagram({ type: TYPE_TIME_REQUEST, sequence: ++seq, sendTimeNs: nowNs() }));
    const stop = end.datagram({ type: TYPE_DRIVE_COMMAND, sequence: ++seq, sendTimeNs: nowNs(),
      payload: driveCommandPayload({ execTimeNs: nowNs() + 50_000_000n, speed: 0, sequence: 1n }) });
    await to(operator, stop);
    await sleep(200);

    const wrongKey = Buffer.alloc(32, 0x5a);
    const counts = { unsigned: 0, forged: 0, replayed: 0, wrong_peer: 0 };
    for (let i = 0; i < 10000; ++i) {
      const go = driveCommandPayload({ execTimeNs: nowNs() + 50_000_000n, speed: 1.5, curvature: 0.5, sequence: BigInt(i + 2) });
      let buf;
      // Most from the operator's own address, as an attacker who forges the source address would send them.
      let from = operator;
      if (i % 4 === 0) {
        buf = end.datagram({ type: TYPE_DRIVE_COMMAND, sequence: ++seq, sendTimeNs: nowNs(), payload: go, key: null });
        counts.unsigned += 1;
      } else if (i % 4 === 1) {
        buf = end.datagram({ type: TYPE_DRIVE_COMMAND, sequence: ++seq, sendTimeNs: nowNs(), payload: go, key: wrongKey });
        counts.forged += 1;
      } else if (i % 4 === 2) {
        buf = stop;  // a recording of the operator's own command
        counts.replayed += 1;
      } else {
        buf = stop;  // the same recording, from the attacker's own address
        from = attacker;
        counts.wrong_peer += 1;
      }
      await to(from, buf);
      // Paced so the kernel's socket buffer never overflows: every datagram must reach the agent.
      if (i % 50 === 49) await sleep(2);
    }
    await sleep(300);
    // Keep the session alive and collect odometry for a while.
    for (let i = 0; i < 10; ++i) {
      await to(operator, end.datagram({ type: TYPE_TIME_REQUEST, sequence: ++seq, sendTimeNs: nowNs() }));
      await sleep(50);
    }
    operator.close();
    attacker.close();

    assert.ok(odometry.length > 10, `${odometry.length} odometry reports`);
    for (const o of odometry) {
      assert.equal(o.x, 0);
      assert.equal(o.y, 0);
      assert.equal(o.speed, 0);
    }
    await agent.agent.stop();
    const err = agent.agent.stderr;
    const line = err.match(/datagrams accepted (\d+), refused (\d+): (.*)/);
    assert.ok(line, err);
    assert.equal(Number(line[2]), 10000);
    const reasons = Object.fromEntries(line[3].split(',').map((p) => p.trim().split(' ')).map(([k, v]) => [k, Number(v)]));
    assert.deepEqual(reasons, counts);
    assert.match(err, /commands received 1, executed 1/);
  });
});
