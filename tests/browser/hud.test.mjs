// The console's heads-up display, driven with state frames as the server
// sends them: the watchdog stop and the link's delay figures must show.

import assert from 'node:assert/strict';
import { test } from 'node:test';
import { Hud } from '../../web/src/hud.js';
import { parseServerFrame } from '../../web/src/state_frame.js';
import { fakeRoot as fakeRootOf } from '../lib/fake_dom.mjs';

const fakeRoot = () => fakeRootOf({ hidden: ['watchdog', 'error'] });

function frame(overrides = {}) {
  return JSON.stringify({
    type: 'state', session_id: 1, seq: 5, server_time_ns: 1,
    state_source: 'predicted', virtual_delay_ms: 250,
    robot: { x_m: 1, y_m: 2, heading_rad: 0, speed_mps: 0.5, turn_rate_radps: 0 },
    command: { speed_mps: 0.5, curvature_per_m: 0 },
    link: {
      state: 'up', commands_sent: 10, odometry_received: 9, last_odometry_age_ms: 40, loss_rate: 0.02, late_command_rate: 0.005,
      watchdog_stop: false, rtt_ms: { p50: 301, p95: 350, jitter: 12.5 }, datagrams_dropped: { forged: 2 },
      ...overrides,
    },
  });
}

test('the HUD shows τv, round trip, loss and late commands', () => {
  const root = fakeRoot();
  const hud = new Hud(root);
  hud.showState(parseServerFrame(frame()).state);
  assert.match(root.elements.get('delay').textContent, /τv 250 ms · rtt 301 ms \(p95 350, jitter 12\.5\) · showing the robot τv ahead/);
  assert.match(root.elements.get('link').textContent, /dropped 2 · loss 2\.0 % · late 0\.5 %/);
  assert.equal(root.elements.get('watchdog').hidden, true);
});

test('agent restarts are shown once there are any, with the refusals in the dropped count', () => {
  const root = fakeRoot();
  const hud = new Hud(root);
  hud.showState(parseServerFrame(frame()).state);
  assert.doesNotMatch(root.elements.get('link').textContent, /restarts/);
  hud.showState(parseServerFrame(frame({ agent_restarts: 2, datagrams_dropped: { forged: 2, unbound: 40, no_handshake: 3 } })).state);
  assert.match(root.elements.get('link').textContent, /dropped 45 · loss 2\.0 % · late 0\.5 % · agent restarts 2/);
});

test('a watchdog stop is shown, and cleared when commands flow again', () => {
  const root = fakeRoot();
  const hud = new Hud(root);
  hud.showState(parseServerFrame(frame({ watchdog_stop: true })).state);
  assert.equal(root.elements.get('watchdog').hidden, false);
  hud.showState(parseServerFrame(frame({ watchdog_stop: false })).state);
  assert.equal(root.elements.get('watchdog').hidden, true);
});

test('a frame with a malformed watchdog flag is refused naming the field', () => {
  assert.throws(() => parseServerFrame(frame({ watchdog_stop: 'yes' })), /link\.watchdog_stop/);
});

// A state frame with the haptics block, the input and the command mode that
// came with the haptic bridge.
function hapticFrame({ bridge = null, rotate_mode = false, running = true, source = 'haptic', live = true, command = {} } = {}) {
  const raw = JSON.parse(frame());
  raw.haptics = {
    loop: {
      running, realtime: true, target_rate_hz: 1000, rate_hz: running ? 999.6 : 0, cycles: 12000, overruns: 0,
      period_us: { p50: 1000, p99: running ? 1048 : 0, max: 1500 }, cycle_us: { p50: 4, p99: 9, max: 15 },
    },
    bridge, bridges_attached: bridge ? 1 : 0, rotate_mode, handle_m: [0, 0, 0], environment_force_n: [0, 0, 0],
  };
  raw.input = { live, source, age_ms: live ? 1 : null };
  raw.command = { mode: 'arc', speed_mps: 0.5, curvature_per_m: 0, turn_rate_radps: 0, ...command };
  return parseServerFrame(JSON.stringify(raw)).state;
}

const simBridge = { device: 'sim', name: 'Leadtime simulated handle', force_limit_n: 8, rate_hz: 1000, connected_at: '2026-01-01T00:00:00Z', device_frames: 9 };

test('the HUD shows the haptic loop, the device and which input drives', () => {
  const root = fakeRoot();
  const hud = new Hud(root);
  hud.showState(hapticFrame({ bridge: simBridge }));
  assert.equal(root.elements.get('haptics').textContent, 'haptics 1000 Hz, p99 1.05 ms · Leadtime simulated handle');
  assert.equal(root.elements.get('command').textContent, 'v +0.50 m/s  κ +0.00 1/m · haptic input');
});

test('the HUD says when there is no haptic device, and rotate mode', () => {
  const root = fakeRoot();
  const hud = new Hud(root);
  hud.showState(hapticFrame({ running: false, source: 'keyboard' }));
  assert.equal(root.elements.get('haptics').textContent, 'haptics idle · no haptic device');
  assert.match(root.elements.get('command').textContent, / · keyboard input$/);
  hud.showState(hapticFrame({ bridge: simBridge, rotate_mode: true, command: { mode: 'spin', speed_mps: 0, turn_rate_radps: -0.4 } }));
  assert.match(root.elements.get('haptics').textContent, / · rotate mode$/);
  assert.equal(root.elements.get('command').textContent, 'spin ω -0.40 rad/s · haptic input');
});

test('the HUD says when no input is live, and shows a dash for a server without haptics', () => {
  const root = fakeRoot();
  const hud = new Hud(root);
  hud.showState(hapticFrame({ live: false, source: '' }));
  assert.match(root.elements.get('command').textContent, / · no live input$/);
  hud.showState(parseServerFrame(frame()).state);
  assert.equal(root.elements.get('haptics').textContent, '—');
  assert.equal(root.elements.get('command').textContent, 'v +0.50 m/s  κ +0.00 1/m');
});
