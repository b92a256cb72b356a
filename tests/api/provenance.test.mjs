// Every session's provenance: the server's version, the configuration's
// hash, τv and the link settings written when the session is made; the
// input device and the console's stereo mode (client_info) as they change,
// each change also an `events` row of kind 'provenance'.

import assert from 'node:assert/strict';
import { after, before, describe, test } from 'node:test';
import WebSocket from 'ws';
import { api, HANG_MS, operatorUrl, startStack, waitFor } from '../lib/stack.mjs';
import { query } from '../lib/sqlite.mjs';

function open(url) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(url);
    ws.once('open', () => resolve(ws));
    ws.once('error', reject);
  });
}

describe('session provenance', () => {
  let stack;

  before(async () => {
    stack = await startStack({ serverArgs: ['--virtual-delay', '150', '--link-emulation', 'delay=5ms,seed=4'] });
  });

  after(async () => {
    await stack?.stop();
  });

  test('a new session has its set-up recorded; input device and stereo mode follow the console', async () => {
    const version = (await api(stack.baseUrl, 'GET', '/api/version')).json.version;
    const created = await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'provenance' });
    assert.equal(created.status, 201, created.text);
    const id = created.json.id;

    const first = (await api(stack.baseUrl, 'GET', `/api/sessions/${id}`)).json.provenance;
    assert.equal(first.server_version, version);
    assert.match(first.config_sha256, /^[0-9a-f]{64}$/);
    assert.equal(first.tau_v_ms, 150);
    assert.equal(first.link.agent, stack.agent.address);
    assert.equal(first.link.command_rate_hz, 20);
    assert.equal(first.link.input_timeout_ms, 1000);
    assert.equal(first.link.link_timeout_ms, 500);
    assert.equal(first.link.adaptive_virtual_delay, false);
    assert.match(first.link.emulated_to_agent, /delay=5ms/);
    assert.equal(first.link.emulated_from_agent, null);
    assert.equal(first.input_device, null);
    assert.equal(first.stereo_mode, null);
    assert.match(first.recorded_at, /^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z$/);

    const ws = await open(operatorUrl(stack.wsUrl, created.json));
    const errors = [];
    ws.on('message', (data) => {
      const m = JSON.parse(data.toString());
      if (m.type === 'error') errors.push(m.message);
    });
    const send = (m) => ws.send(JSON.stringify(m));
    const input = (seq, source) => send({ type: 'input', seq, speed_mps: 0, curvature_per_m: 0, source });
    send({ type: 'client_info', stereo_mode: 'anaglyph', client: 'console', version: '0.1.0' });
    for (let seq = 1; seq <= 5; ++seq) input(seq, 'keyboard'); // the same device again: one change
    input(6, 'pad');
    send({ type: 'client_info', stereo_mode: 'anaglyph', client: 'console', version: '0.1.0' }); // unchanged
    send({ type: 'client_info', stereo_mode: 'side-by-side', client: 'console', version: '0.1.0' });
    send({ type: 'client_info', stereo_mode: 'hologram', client: 'console', version: '0.1.0' });
    send({ type: 'client_info', stereo_mode: 'mono', version: '0.1.0' });

    await waitFor(() => errors.length >= 2, HANG_MS, 'the two bad client_info frames answered');
    assert.ok(errors.some((e) => /field 'stereo_mode' must be one of mono, anaglyph, side-by-side, cross-eyed, top-bottom, xr/.test(e)), errors.join(' | '));
    assert.ok(errors.some((e) => /field 'client' is required/.test(e)), errors.join(' | '));
    assert.equal(errors.length, 2, errors.join(' | '));

    const row = await waitFor(() => {
      const rows = query(stack.dbPath, `SELECT * FROM session_provenance WHERE session_id = ${id}`);
      return rows.length === 1 && rows[0].stereo_mode === 'side-by-side' ? rows[0] : null;
    }, HANG_MS, 'the provenance row with the newest stereo mode');
    assert.equal(row.input_device, 'pad');
    assert.equal(row.tau_v_ms, 150);
    assert.equal(row.config_sha256, first.config_sha256);
    assert.equal(row.server_version, version);
    assert.ok(row.recorded_at >= first.recorded_at, `${row.recorded_at} after ${first.recorded_at}`);

    const events = query(stack.dbPath, `SELECT at_ns, detail FROM events WHERE session_id = ${id} AND kind = 'provenance' ORDER BY rowid`);
    const details = events.map((e) => JSON.parse(e.detail));
    assert.deepEqual(details.map((d) => d.change), ['start', 'stereo_mode', 'input_device', 'input_device', 'stereo_mode']);
    assert.deepEqual(details.map((d) => d.stereo_mode), [null, 'anaglyph', 'anaglyph', 'anaglyph', 'side-by-side']);
    assert.deepEqual(details.map((d) => d.input_device), [null, null, 'keyboard', 'pad', 'pad']);
    assert.equal(details[0].link.agent, stack.agent.address);
    assert.equal(details[3].previous, 'keyboard');
    assert.equal(details[3].via, 'console');
    assert.equal(details[4].previous, 'anaglyph');
    assert.equal(details[4].client_version, '0.1.0');
    for (const d of details) {
      assert.equal(d.tau_v_ms, 150);
      assert.equal(d.config_sha256, first.config_sha256);
    }
    for (let i = 1; i < events.length; ++i) assert.ok(BigInt(events[i].at_ns) >= BigInt(events[i - 1].at_ns));

    const later = (await api(stack.baseUrl, 'GET', `/api/sessions/${id}`)).json.provenance;
    assert.equal(later.input_device, 'pad');
    assert.equal(later.stereo_mode, 'side-by-side');
    ws.close();

    // Another session on the same server: the same configuration, the same hash.
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${id}`)).status, 200);
    const second = await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'provenance 2' });
    assert.equal(second.status, 201, second.text);
    const again = (await api(stack.baseUrl, 'GET', `/api/sessions/${second.json.id}`)).json.provenance;
    assert.equal(again.config_sha256, first.config_sha256);
    assert.equal(again.input_device, null);
  });
});
