// Server and agent through the real Linux network stack with tc netem
// delaying every datagram: the agent in a network namespace of its own,
// joined to this one by a veth pair that this test makes and removes. Needs
// root and a kernel with the netem qdisc; without either it skips and says so.

import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { test } from 'node:test';
import { agentBinary, api, HANG_MS, makeKey, openDrivingSession, startServer, tempDir, TEST_HANG_MS, waitFor } from '../lib/stack.mjs';
import { ChildProcess } from '../lib/processes.mjs';

const ns = `lt-agent-${process.pid}`;
const hostSide = `lth${process.pid % 100000}`;
const agentSide = `lta${process.pid % 100000}`;
// A /30 of the test's own two hosts, inside the namespace it creates.
const hostAddress = '10.231.7.1';
const agentAddress = '10.231.7.2';
const delayMs = 50;

function run(cmd, args) {
  const r = spawnSync(cmd, args, { encoding: 'utf8' });
  return { ok: r.status === 0, out: `${r.stdout}${r.stderr}`.trim() };
}

function cleanUp() {
  run('ip', ['link', 'del', hostSide]);
  run('ip', ['netns', 'del', ns]);
}

// Builds the namespace and the link; returns why it cannot, or null.
function setUp() {
  if (process.getuid && process.getuid() !== 0) return `needs root for ip netns and tc (running as uid ${process.getuid()})`;
  const steps = [
    ['ip', ['netns', 'add', ns]],
    ['ip', ['link', 'add', hostSide, 'type', 'veth', 'peer', 'name', agentSide]],
    ['ip', ['link', 'set', agentSide, 'netns', ns]],
    ['ip', ['addr', 'add', `${hostAddress}/30`, 'dev', hostSide]],
    ['ip', ['link', 'set', hostSide, 'up']],
    ['ip', ['netns', 'exec', ns, 'ip', 'addr', 'add', `${agentAddress}/30`, 'dev', agentSide]],
    ['ip', ['netns', 'exec', ns, 'ip', 'link', 'set', agentSide, 'up']],
    ['ip', ['netns', 'exec', ns, 'ip', 'link', 'set', 'lo', 'up']],
  ];
  for (const [cmd, args] of steps) {
    const r = run(cmd, args);
    if (!r.ok) return `cannot build the test network (${cmd} ${args.join(' ')}: ${r.out})`;
  }
  if (process.env.LEADTIME_NETEM_PLUMBING_ONLY === '1') return null;  // checks the namespaces without netem
  for (const [where, dev] of [[[], hostSide], [['netns', 'exec', ns, 'tc'], agentSide]]) {
    const cmd = where.length ? 'ip' : 'tc';
    const r = run(cmd, [...where, 'qdisc', 'add', 'dev', dev, 'root', 'netem', 'delay', `${delayMs}ms`, '5ms']);
    if (!r.ok) {
      return /Specified qdisc kind is unknown/.test(r.out)
        ? `this kernel has no netem qdisc ("${r.out}"); the in-process link emulator covers the same cases in the other tests`
        : `tc netem refused: ${r.out}`;
    }
  }
  return null;
}

test('through tc netem (50 ms each way): clock sync sees the delay and the robot drives as commanded', { timeout: TEST_HANG_MS }, async (t) => {
  const why = setUp();
  if (why) {
    cleanUp();
    t.skip(why);
    return;
  }
  const dir = tempDir();
  const key = makeKey(dir);
  const agent = new ChildProcess('agent', 'ip', ['netns', 'exec', ns, agentBinary, '--listen', `${agentAddress}:7100`, '--link-key', key, '--perfect-robot']);
  let stack;
  try {
    await agent.waitForLine(/listening on udp/, HANG_MS);
    stack = await startServer({ agentAddress: `${agentAddress}:7100`, dir, args: ['--virtual-delay', '150'] });
    const { session, ws, drive } = await openDrivingSession(stack, 'netem');
    await waitFor(async () => (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json.link.odometry_received > 20,
      HANG_MS, 'odometry through netem');
    await drive(1.0, 2000);
    await drive(0, 2500);
    ws.close();
    const s = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
    const expectedRtt = process.env.LEADTIME_NETEM_PLUMBING_ONLY === '1' ? 0 : 2 * delayMs;
    assert.ok(Math.abs(s.link.rtt_ms.p50 - expectedRtt) < 15, `round trip ${s.link.rtt_ms.p50} ms through netem`);
    assert.equal(s.link.late_command_rate, 0);
    assert.ok(Math.abs(s.measured.x_m - 2.0) < 0.2, `drove ${s.measured.x_m} m`);
  } finally {
    await stack?.server.stop();
    await agent.stop();
    cleanUp();
  }
});
