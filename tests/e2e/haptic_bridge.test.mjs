// End to end with the haptic bridge: a real leadtime-bridge (sim device, its
// scripted hand driving a square) on a real server and agent in the office
// map. The bridge's device loop runs at 1 kHz against the server's haptic
// loop, the handle drives the robot, and when the server dies the bridge
// stops rendering and says it is disconnected.

import assert from 'node:assert/strict';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { ChildProcess, requireExecutable } from '../lib/processes.mjs';
import { api, buildDir, HANG_MS, repoRoot, startStack, waitFor } from '../lib/stack.mjs';
import { query } from '../lib/sqlite.mjs';

const bridgeBinary = path.join(buildDir, 'web', 'bridge', 'leadtime-bridge');
const officeMap = path.join(repoRoot, 'shared', 'data', 'maps', 'office.map');

function jsonLines(text) {
  return text.split('\n').filter((l) => l.startsWith('{')).map((l) => JSON.parse(l));
}

describe('haptic bridge end to end', () => {
  let stack;

  before(async () => {
    requireExecutable(bridgeBinary, 'leadtime-bridge');
    stack = await startStack({ agentArgs: ['--map', officeMap], serverArgs: ['--map', officeMap] });
  });

  after(async () => {
    await stack?.stop();
  });

  test('the sim device drives the robot through the server at 1 kHz; a dead server leaves no force', async () => {
    const session = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'bridge e2e' })).json;
    await waitFor(async () => (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json.link.clock.synced,
      HANG_MS, 'the clocks to synchronize');
    const port = new URL(stack.baseUrl).port;
    const bridge = new ChildProcess('bridge', bridgeBinary, [
      '--server', `127.0.0.1:${port}`, '--session', String(session.id), '--join-token', session.join_token, '--device', 'sim', '--script', 'drive-square',
      '--status-interval-s', '0.5',
    ]);
    try {
      await bridge.waitForLine(/"type":"status"/, HANG_MS).catch(async (err) => {
        err.message += `\n${bridge.stderr}`;
        throw err;
      });
      const driven = await waitFor(async () => {
        const s = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json;
        return s.input.source === 'haptic' && Math.hypot(s.robot.x_m, s.robot.y_m) > 0.5 ? s : null;
      }, HANG_MS, 'the handle to drive the robot half a metre');
      assert.equal(driven.haptics.bridge.device, 'sim');
      // The session's provenance has the bridge's device from its hello.
      const provenance = await waitFor(async () => {
        const p = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json.provenance;
        return p.input_device === 'sim' ? p : null;
      }, 3000, "the provenance to name the bridge's device");
      assert.match(provenance.config_sha256, /^[0-9a-f]{64}$/);
      const changes = query(stack.dbPath, `SELECT detail FROM events WHERE session_id = ${session.id} AND kind = 'provenance' ORDER BY rowid`)
        .map((e) => JSON.parse(e.detail)).filter((d) => d.change === 'input_device');
      assert.deepEqual(changes.map((d) => [d.input_device, d.via]), [['sim', 'bridge']]);
      assert.ok(driven.haptics.loop.rate_hz >= 500, `server haptic loop at ${driven.haptics.loop.rate_hz} Hz`);
      await waitFor(() => jsonLines(bridge.stdout).filter((l) => l.type === 'status').length >= 3, HANG_MS, 'status lines');
      const status = jsonLines(bridge.stdout).filter((l) => l.type === 'status').at(-1);
      console.log(`bridge: ${status.rate_hz.toFixed(0)} Hz, round trip p50 ${status.round_trip_us.p50} µs, ` +
        `p99 ${status.round_trip_us.p99} µs; ${status.frames_received} of ${status.frames_sent} frames answered`);
      assert.equal(status.state, 'rendering');
      assert.ok(status.rate_hz >= 500, `device loop at ${status.rate_hz} Hz`);
      // The server answers on its io thread, which is not real-time: on a loaded
      // machine a stall there costs answers (the bridge renders zero meanwhile).
      assert.ok(status.frames_received >= 0.8 * status.frames_sent, JSON.stringify(status));
      assert.ok(status.round_trip_us.p50 < 5000, `round trip p50 ${status.round_trip_us.p50} µs`);

      // Every haptic cycle with the device is recorded, at the loop's rate.
      const rows = await waitFor(() => {
        const r = query(stack.dbPath, `SELECT COUNT(*) AS n, MIN(at_ns) AS t0, MAX(at_ns) AS t1 FROM haptic_samples WHERE session_id = ${session.id}`)[0];
        return r && r.n >= 1000 ? r : null;
      }, HANG_MS, 'haptic samples in the database');
      const seconds = (Number(rows.t1) - Number(rows.t0)) / 1e9;
      const rate = (rows.n - 1) / seconds;
      console.log(`recorded ${rows.n} haptic samples over ${seconds.toFixed(2)} s: ${rate.toFixed(0)} per second`);
      assert.ok(rate > 900 && rate < 1100, `haptic samples recorded at ${rate.toFixed(0)} per second`);

      // The server goes away without a word: the bridge must drop the force and say why.
      stack.server.child.kill('SIGKILL');
      await stack.server.exited;
      const gone = await waitFor(() => {
        const l = jsonLines(bridge.stdout).filter((x) => x.type === 'status').at(-1);
        return l && !l.connected ? l : null;
      }, HANG_MS, 'the bridge to notice the server has gone');
      assert.equal(gone.force_n, 0, JSON.stringify(gone));
      assert.notEqual(gone.state, 'rendering');
      assert.ok(bridge.exit === null, 'the bridge keeps running, to reconnect');
    } finally {
      await bridge.stop();
    }
  });
});
