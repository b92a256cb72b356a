// The console's heads-up display, driven with state frames as the server
// sends them: the watchdog stop and the link's delay figures must show.

import assert from 'node:assert/strict';
import { test } from 'node:test';
import { Hud } from '../../web/src/hud.js';
import { parseServerFrame } from '../../web/src/state_frame.js';

// Just enough of the DOM for the HUD: elements with text, hidden and dataset.
function fakeRoot() {
  const elements = new Map();
  return {
    elements,
    dataset: {},
    querySelector(selector) {
      const id = selector.slice(1);
      if (!elements.has(id)) elements.set(id, { textContent: '', hidden: id === 'watchdog' || id === 'error', dataset: {} });
      return elements.get(id);
    },
  };
}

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
