// End to end: a real leadtime-server drives a real (simulated) leadtime-agent
// over loopback UDP, and what the robot did is found in the recorded data.

import assert from 'node:assert/strict';
import dgram from 'node:dgram';
import { after, before, describe, test } from 'node:test';
import { api, HANG_MS, openDrivingSession as openSession, startStack, waitFor } from '../lib/stack.mjs';
import { query } from '../lib/sqlite.mjs';

// Ends a session and waits until its last record, the session_ended event, is
// in the database: the recorder writes in order, so everything before it is too.
async function endSession(stack, id) {
  assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${id}`)).status, 200);
  await waitFor(() => query(stack.dbPath, `SELECT 1 FROM events WHERE session_id = ${id} AND kind = 'session_ended'`).length === 1,
    HANG_MS, `session ${id}'s records to be committed`);
}


describe('server + agent over loopback', () => {
  let stack;

  before(async () => {
    stack = await startStack();
  });

  after(async () => {
    await stack?.stop();
  });

  test('a second session, after the first ended, drives the same agent', async () => {
    const first = await openSession(stack, 'first');
    await first.drive(0.5, 1000);
    await first.drive(0, 1200);  // at rest before the hand-over
    first.ws.close();
    await endSession(stack, first.session.id);
    const second = await openSession(stack, 'second');
    const startX = (await api(stack.baseUrl, 'GET', `/api/sessions/${second.session.id}`)).json.measured.x_m;
    await second.drive(0.5, 1000);
    await second.drive(0, 1200);
    second.ws.close();
    await endSession(stack, second.session.id);
    const rows = query(stack.dbPath, `SELECT x_m FROM odometry WHERE session_id = ${second.session.id} ORDER BY seq DESC LIMIT 1`);
    // 0.5 m/s for 1 s then stop: 0.5 m more than where the first left it.
    assert.ok(Math.abs(rows[0].x_m - startX - 0.5) < 0.05, `second session moved the robot ${(rows[0].x_m - startX).toFixed(3)} m`);
  });

  test('1 m/s straight for 2 s: the recorded odometry shows about 2 m', async () => {
    const { session, ws, drive } = await openSession(stack, 'e2e drive');
    // Garbage at the agent while it drives must change nothing.
    const junk = dgram.createSocket('udp4');
    for (const bytes of [Buffer.from('not a datagram'), Buffer.alloc(1500, 7), Buffer.alloc(27, 0x4c)]) {
      await new Promise((r) => junk.send(bytes, stack.agent.port, '127.0.0.1', r));
    }
    junk.close();

    await drive(1.0, 2000);
    // Equal acceleration and braking limits: after the stop the ramps cancel.
    await drive(0.0, 2500);
    ws.close();
    await endSession(stack, session.id);

    const odometry = query(stack.dbPath,
      `SELECT x_m, y_m, heading_rad, speed_mps, measured_at_ns FROM odometry WHERE session_id = ${session.id} ORDER BY seq`);
    assert.ok(odometry.length > 60, `${odometry.length} odometry rows`);
    // The robot is at rest when the session starts, wherever an earlier one left it.
    const first = odometry[0];
    const last = odometry.at(-1);
    const forward = last.x_m - first.x_m;
    const sideways = last.y_m - first.y_m;
    console.log(`recorded odometry: ${forward.toFixed(3)} m forward, ${sideways.toFixed(4)} m sideways, ${odometry.length} samples`);
    assert.equal(first.speed_mps, 0);
    assert.ok(Math.abs(forward - 2.0) <= 0.2, `travelled ${forward.toFixed(3)} m, expected 2 m ± 10 %`);
    // The simulated odometry drifts and is noisy (the default noise model): a few centimetres at most.
    assert.ok(Math.abs(sideways) < 0.05, `strayed ${sideways} m sideways`);
    assert.ok(Math.abs(last.speed_mps) < 1e-6, 'stopped at the end');
    const peak = Math.max(...odometry.map((o) => o.speed_mps));
    assert.ok(Math.abs(peak - 1.0) < 0.01, `peak speed ${peak}`);

    // Odometry at 20 Hz: measurement times 50 ms apart on average.
    const spanS = (odometry.at(-1).measured_at_ns - odometry[0].measured_at_ns) / 1e9;
    const odoRate = (odometry.length - 1) / spanS;
    assert.ok(odoRate > 18 && odoRate < 22, `odometry at ${odoRate.toFixed(1)} Hz`);

    const commands = query(stack.dbPath,
      `SELECT COUNT(*) AS n, SUM(speed_mps > 0.99) AS moving FROM commands WHERE session_id = ${session.id}`)[0];
    // About 2 s of 1 m/s commands at 20 Hz.
    assert.ok(commands.moving >= 38 && commands.moving <= 42, `${commands.moving} forward commands`);
    // Laser fixes at 5 Hz, the simulation's truth with every odometry report, clock sync at 4 Hz or faster.
    const count = (table) => query(stack.dbPath, `SELECT COUNT(*) AS n FROM ${table} WHERE session_id = ${session.id}`)[0].n;
    assert.ok(count('localizations') >= 18, `${count('localizations')} localizations`);
    assert.ok(Math.abs(count('ground_truth') - odometry.length) <= 2, `${count('ground_truth')} true poses for ${odometry.length} odometry`);
    assert.ok(count('time_exchanges') >= 18, `${count('time_exchanges')} clock exchanges`);
    const inputs = query(stack.dbPath, `SELECT COUNT(*) AS n FROM operator_inputs WHERE session_id = ${session.id}`)[0];
    assert.ok(inputs.n >= 80, `${inputs.n} operator inputs recorded`);
    const events = query(stack.dbPath, `SELECT kind FROM events WHERE session_id = ${session.id} ORDER BY at_ns`).map((e) => e.kind);
    assert.deepEqual(events.slice(0, 1), ['session_started']);
    assert.ok(events.includes('link_up'));
    assert.equal(events.at(-1), 'session_ended');

    // The agent dropped the garbage and says so when it stops.
    await stack.agent.agent.stop();
    const refused = stack.agent.agent.stderr.match(/datagrams accepted \d+, refused (\d+)/);
    assert.ok(refused, stack.agent.agent.stderr);
    assert.equal(Number(refused[1]), 3);
  });
});
