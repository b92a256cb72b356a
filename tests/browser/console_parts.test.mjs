// The console's new parts in node, without a browser: the display-rate pose
// interpolation, the command arrow, the gamepad's dead-man rule, the audio
// cues' gesture and mute rules, the collision watch, the HUD's new rows and
// the state frame's new optional blocks.

import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import { AudioCues, MUTE_STORAGE_KEY } from '../../web/src/audio_cues.js';
import { CommandArrow } from '../../web/src/command_arrow.js';
import { GamepadInput } from '../../web/src/gamepad_input.js';
import { Hud } from '../../web/src/hud.js';
import { PoseInterpolator } from '../../web/src/pose_interpolator.js';
import { StateFeed } from '../../web/src/state_feed.js';
import { parseServerFrame } from '../../web/src/state_frame.js';
import { fakeRoot } from '../lib/fake_dom.mjs';

const PERIOD_MS = 1000 / 60;
const BASE_NS = 1797064867631235000;

// A deterministic pseudo-random sequence.
function random(seed) {
  let s = seed >>> 0;
  return () => {
    s = (s * 1664525 + 1013904223) >>> 0;
    return s / 2 ** 32;
  };
}

// The robot at time t [ms] of the stream, driving +x at 1 m/s.
function straightState(seq, t_ms, { session = 1, speed = 1 } = {}) {
  return {
    session_id: session,
    seq,
    server_time_ns: BASE_NS + Math.round(t_ms * 1e6),
    robot: { x_m: speed * t_ms / 1000, y_m: 0, heading_rad: 0, speed_mps: speed, turn_rate_radps: 0, predicted_for_ns: BASE_NS + Math.round((t_ms + 100) * 1e6) },
  };
}

describe('pose interpolation at display rate', () => {
  test('60 Hz frames with 0-8 ms arrival jitter, drawn at 120 Hz: smooth, between frames, never held', () => {
    const interp = new PoseInterpolator();
    const jitter = random(3);
    const latency = 5; // ms, the stream's fastest delivery
    const frames = [];
    for (let i = 0; i < 240; i += 1) frames.push({ state: straightState(i + 1, i * PERIOD_MS), arrival: i * PERIOD_MS + latency + 8 * jitter() });
    // WebSocket frames come in order: a jittered arrival never precedes the one before.
    for (let i = 1; i < frames.length; i += 1) frames[i].arrival = Math.max(frames[i].arrival, frames[i - 1].arrival);
    const samples = [];
    let next = 0;
    const out = {};
    for (let now = latency; now < 240 * PERIOD_MS; now += 1000 / 120) {
      while (next < frames.length && frames[next].arrival <= now) interp.push(frames[next].state, frames[next++].arrival);
      if (next === 0) continue;
      interp.sample(now, out);
      samples.push({ now, x: out.x_m, mode: out.mode, from: out.fromSeq, to: out.toSeq, f: out.fraction, at: out.stampMs });
    }
    const settled = samples.slice(60); // the first half second finds the clock
    const modes = {};
    for (const s of settled) modes[s.mode] = (modes[s.mode] ?? 0) + 1;
    console.log(`120 Hz display of a jittered 60 Hz stream: ${JSON.stringify(modes)}, playout ${interp.playoutMs.toFixed(1)} ms`);
    assert.equal(modes.held ?? 0, 0, 'a drawn pose was held although every frame came within 8 ms');
    assert.ok((modes.interpolated ?? 0) > 0.8 * settled.length, `only ${modes.interpolated} of ${settled.length} drawn poses interpolated`);
    for (let i = 1; i < settled.length; i += 1) {
      const step = settled[i].x - settled[i - 1].x;
      // 1 m/s for 8.33 ms is 8.3 mm; the display clock may run 0.9-1.1x while it re-aligns.
      assert.ok(step > 0.0065 && step < 0.0102, `step ${(1000 * step).toFixed(2)} mm at ${settled[i].now.toFixed(1)} ms is not smooth`);
    }
    for (const s of settled.filter((x) => x.mode === 'interpolated')) {
      const a = frames[s.from - 1].state.robot.x_m;
      const b = frames[s.to - 1].state.robot.x_m;
      assert.equal(s.to, s.from + 1);
      assert.ok(s.x >= a - 1e-12 && s.x <= b + 1e-12, `drawn x ${s.x} outside frames ${s.from} (${a}) and ${s.to} (${b})`);
    }
  });

  test('without new frames it extrapolates one frame period along the motion, then holds', () => {
    const interp = new PoseInterpolator();
    const out = {};
    for (let i = 0; i < 60; i += 1) interp.push(straightState(i + 1, i * PERIOD_MS), i * PERIOD_MS + 2);
    const lastX = 59 * PERIOD_MS / 1000;
    const arrivedAt = 59 * PERIOD_MS + 2;
    const xs = [];
    for (let now = arrivedAt; now < arrivedAt + 300; now += 4) xs.push({ now, ...interp.sample(now, out) });
    const held = xs.filter((s) => s.mode === 'held');
    assert.ok(held.length > 0, 'never held');
    const maxX = Math.max(...xs.map((s) => s.x_m));
    // At most one period (16.7 ms at 1 m/s = 16.7 mm) past the newest frame.
    assert.ok(maxX <= lastX + PERIOD_MS / 1000 + 1e-6, `drawn ${maxX} m, newest frame ${lastX} m: extrapolated more than one period`);
    assert.ok(maxX > lastX + 0.5 * PERIOD_MS / 1000, `drawn at most ${maxX} m: did not extrapolate along the motion`);
    for (const s of held) assert.equal(s.x_m, maxX, 'a held pose moved');
    assert.ok(xs.findIndex((s) => s.mode === 'held') > xs.findIndex((s) => s.mode === 'extrapolated'), 'held before extrapolating');
  });

  test('extrapolation follows the turn rate, and heading interpolates the short way across ±π', () => {
    const interp = new PoseInterpolator();
    const out = {};
    const spin = (seq, t_ms, heading) => ({
      session_id: 1, seq, server_time_ns: BASE_NS + Math.round(t_ms * 1e6),
      robot: { x_m: 0, y_m: 0, heading_rad: heading, speed_mps: 0, turn_rate_radps: 1, predicted_for_ns: 0 },
    });
    interp.push(spin(1, 0, Math.PI - 0.01), 0);
    interp.push(spin(2, PERIOD_MS, -Math.PI + 0.01), PERIOD_MS);
    // Half way between the two on the display clock (which runs playoutMs behind).
    interp.sample(PERIOD_MS / 2 + interp.playoutMs, out);
    assert.equal(out.mode, 'interpolated');
    assert.ok(Math.abs(out.fraction - 0.5) < 1e-4, `fraction ${out.fraction}`);
    assert.ok(Math.abs(Math.abs(out.heading_rad) - Math.PI) < 1e-5, `heading ${out.heading_rad} went the long way round, not through ±π`);
    interp.sample(PERIOD_MS + interp.playoutMs + 40, out); // past the newest: spins on at 1 rad/s, one period at most
    const turned = out.heading_rad - (-Math.PI + 0.01);
    assert.ok(turned > 0 && turned <= PERIOD_MS / 1000 + 1e-9, `extrapolated heading turned ${turned} rad`);
  });

  test('a restarted stream (another session, or its sequence back) starts afresh', () => {
    const interp = new PoseInterpolator();
    const out = {};
    for (let i = 0; i < 10; i += 1) interp.push(straightState(100 + i, 5000 + i * PERIOD_MS), i * PERIOD_MS);
    interp.push(straightState(1, 0, { session: 2, speed: 0 }), 10 * PERIOD_MS);
    assert.equal(interp.frames.length, 1);
    interp.sample(10 * PERIOD_MS, out);
    assert.equal(out.x_m, 0, 'the new session drew the old one\'s pose');
    interp.push(straightState(2, PERIOD_MS, { session: 2, speed: 0 }), 11 * PERIOD_MS);
    interp.push(straightState(1, 2 * PERIOD_MS, { session: 2, speed: 0 }), 12 * PERIOD_MS); // sequence back
    assert.equal(interp.frames.length, 1);
  });
});

describe('command arrow', () => {
  const arrow = new CommandArrow();
  const close = (a, b, what) => assert.ok(Math.abs(a - b) < 1e-6, `${what}: ${a} != ${b}`);

  test('a straight command: length proportional to speed, pointing ahead (behind when reversing)', () => {
    arrow.update({ mode: 'arc', speed_mps: 1, curvature_per_m: 0 });
    assert.equal(arrow.shown.kind, 'arc');
    assert.equal(arrow.mesh.visible, true);
    close(arrow.shown.length_m, 2, 'length at 1 m/s');
    close(arrow.shown.tip[0], 2, 'tip x');
    close(arrow.shown.tip[1], 0, 'tip y');
    close(arrow.shown.direction_rad, 0, 'direction');
    arrow.update({ mode: 'arc', speed_mps: 0.5, curvature_per_m: 0 });
    close(arrow.shown.length_m, 1, 'length at 0.5 m/s');
    arrow.update({ speed_mps: -0.5, curvature_per_m: 0 });
    close(arrow.shown.tip[0], -1, 'reverse tip x');
    close(Math.abs(arrow.shown.direction_rad), Math.PI, 'reverse direction');
  });

  test('curvature bends it: a left arc ends left, heading along the arc', () => {
    arrow.update({ mode: 'arc', speed_mps: 0.5, curvature_per_m: 1 });
    // 1 m of a 1 m radius circle to the left.
    close(arrow.shown.tip[0], Math.sin(1), 'tip x');
    close(arrow.shown.tip[1], 1 - Math.cos(1), 'tip y');
    // The head follows the arc over its last 0.2 m, where the arc turns from 0.8 to 1 rad.
    assert.ok(arrow.shown.direction_rad > 0.8 && arrow.shown.direction_rad < 1, `head direction ${arrow.shown.direction_rad} rad, the arc's is 0.8-1 rad there`);
    // The geometry is in three.js local coordinates: robot left (+y) is -Z.
    const p = arrow.positions;
    const tip = (2 * 49) * 3 + 2 * 3;
    close(p[tip], Math.sin(1), 'mesh tip X');
    close(p[tip + 2], -(1 - Math.cos(1)), 'mesh tip Z');
  });

  test('a spin command is a turn arrow about the robot, in the turning direction; no command, no arrow', () => {
    arrow.update({ mode: 'spin', speed_mps: 0, curvature_per_m: 0, turn_rate_radps: 0.8 });
    assert.equal(arrow.shown.kind, 'spin');
    const r = Math.hypot(...arrow.shown.tip);
    close(r, 0.42, 'tip radius');
    // Counter-clockwise: the head's direction turns left of the tip's radius
    // (positive cross product of radius and direction); clockwise, right.
    const turning = () => {
      const [x, y] = arrow.shown.tip;
      return x * Math.sin(arrow.shown.direction_rad) - y * Math.cos(arrow.shown.direction_rad);
    };
    assert.ok(turning() > 0.3, `a left spin's head is not counter-clockwise (${turning()})`);
    // A left spin starts behind the robot and sweeps towards its right side first.
    const sweep = 0.8 * 2;
    close(Math.atan2(arrow.shown.tip[1], arrow.shown.tip[0]), Math.atan2(Math.sin(Math.PI + sweep), Math.cos(Math.PI + sweep)), 'tip angle');
    const left = arrow.shown.length_m;
    arrow.update({ mode: 'spin', speed_mps: 0, curvature_per_m: 0, turn_rate_radps: -0.4 });
    assert.ok(turning() < -0.3, `a right spin's head is not clockwise (${turning()})`);
    close(arrow.shown.length_m, left / 2, 'sweep proportional to the turn rate');
    arrow.update({ mode: 'arc', speed_mps: 0, curvature_per_m: 1.5 });
    assert.equal(arrow.mesh.visible, false);
    assert.equal(arrow.shown.kind, 'none');
  });
});

describe('gamepad dead-man rule', () => {
  function fakePad({ axes = [0, 0], pressed = false } = {}) {
    const pad = { id: 'fake pad', index: 0, connected: true, mapping: 'standard', axes, buttons: [{ pressed, value: pressed ? 1 : 0 }] };
    return { pad, nav: { getGamepads: () => [pad, null, null, null] } };
  }

  test('stick forward without the button: no command, not active', () => {
    const { nav } = fakePad({ axes: [0.5, -1], pressed: false });
    const input = new GamepadInput(nav);
    assert.equal(input.active, false);
    assert.deepEqual(input.command(), { speed_mps: 0, curvature_per_m: 0 });
  });

  test('with the button: up is forward, right is negative curvature, small deflections are zero', () => {
    const { pad, nav } = fakePad({ axes: [0, -1], pressed: true });
    const input = new GamepadInput(nav);
    assert.equal(input.active, true);
    assert.deepEqual(input.command(), { speed_mps: 1, curvature_per_m: 0 });
    pad.axes = [1, 0.05];
    const c = input.command();
    assert.equal(c.speed_mps, 0);
    assert.equal(c.curvature_per_m, -2);
    pad.axes = [0, 1];
    assert.equal(input.command().speed_mps, -0.5);
    pad.buttons[0] = { pressed: false, value: 0 };
    assert.deepEqual(input.command(), { speed_mps: 0, curvature_per_m: 0 });
  });

  test('no pad, or no Gamepad API: nothing', () => {
    assert.equal(new GamepadInput({ getGamepads: () => [null, null] }).active, false);
    assert.equal(new GamepadInput({}).active, false);
    assert.deepEqual(new GamepadInput({}).command(), { speed_mps: 0, curvature_per_m: 0 });
  });
});

describe('audio cues', () => {
  function memoryStorage(initial = {}) {
    const map = new Map(Object.entries(initial));
    return { map, getItem: (k) => (map.has(k) ? map.get(k) : null), setItem: (k, v) => map.set(k, String(v)) };
  }
  function fakeWindow() {
    const listeners = new Map();
    return {
      addEventListener: (type, fn) => listeners.set(type, fn),
      removeEventListener: (type) => listeners.delete(type),
      fire: (type) => listeners.get(type)?.(),
      listeners,
    };
  }
  // Enough of an AudioContext to count what would sound.
  function fakeContext(log) {
    const node = () => ({ connect: (n) => n ?? node(), start: () => log.push('start'), stop: () => {}, frequency: param(), gain: param(), type: '' });
    function param() { return { setValueAtTime: () => {}, exponentialRampToValueAtTime: () => {} }; }
    return {
      state: 'running', currentTime: 0, sampleRate: 8000, destination: {},
      createOscillator: node, createGain: node, createBufferSource: node,
      createBuffer: (c, n) => ({ getChannelData: () => new Float32Array(n) }),
      resume: async () => {},
    };
  }

  test('no AudioContext before a user gesture; cues then are counted as unplayable', () => {
    const win = fakeWindow();
    let made = 0;
    const log = [];
    const audio = new AudioCues({ storage: memoryStorage(), gestureTarget: win, createContext: () => { made += 1; return fakeContext(log); } });
    assert.equal(made, 0);
    assert.equal(audio.collision(), false);
    assert.equal(audio.counts.collision.unplayable, 1);
    win.fire('pointerdown');
    assert.equal(made, 1);
    assert.equal(audio.collision(), true);
    assert.equal(audio.go(), true);
    assert.equal(audio.counts.collision.played, 1);
    assert.equal(audio.counts.go.played, 1);
    assert.ok(log.length >= 3, 'no sound sources were started');
    assert.equal(win.listeners.size, 0, 'gesture listeners left behind');
  });

  test('mute is remembered and silences every cue', () => {
    const storage = memoryStorage();
    const win = fakeWindow();
    const audio = new AudioCues({ storage, gestureTarget: win, createContext: () => fakeContext([]) });
    win.fire('keydown');
    audio.toggleMuted();
    assert.equal(storage.map.get(MUTE_STORAGE_KEY), 'true');
    assert.equal(audio.collision(), false);
    assert.equal(audio.counts.collision.muted, 1);
    const again = new AudioCues({ storage, gestureTarget: fakeWindow(), createContext: () => fakeContext([]) });
    assert.equal(again.muted, true, 'mute not restored from storage');
  });

  test('the collision cue sounds when the count rises within a session, not at the first count or a new session', () => {
    const played = [];
    const feed = new StateFeed({ view: { setState() {} }, hud: { showState() {} }, audio: { collision: () => played.push(1) } });
    const frame = (session, collisions) => ({ session_id: session, debug_ground_truth: { collisions } });
    feed.accept(frame(1, 3), 0);
    feed.accept(frame(1, 3), 1);
    assert.equal(played.length, 0);
    feed.accept(frame(1, 4), 2);
    assert.equal(played.length, 1);
    feed.accept(frame(2, 9), 3);
    feed.accept(frame(2, 9), 4);
    assert.equal(played.length, 1);
    feed.accept({ session_id: 2 }, 5); // a real robot: no ground truth, no cue
    assert.equal(played.length, 1);
  });
});

describe('state frame and HUD additions', () => {
  const raw = () => ({
    type: 'state', session_id: 1, seq: 9, server_time_ns: BASE_NS,
    robot: { x_m: 1, y_m: 0, heading_rad: 0, speed_mps: 0.4, turn_rate_radps: 0, predicted_for_ns: BASE_NS + 100e6 },
    measured: { x_m: 0.96, y_m: 0, heading_rad: 0, speed_mps: 0.4, turn_rate_radps: 0, measured_at_ns: BASE_NS - 40e6 },
    virtual_delay: { mode: 'adaptive', ms: 120, target_ms: 118, one_way_p99_ms: 60 },
    virtual_delay_ms: 120,
    command: { mode: 'arc', speed_mps: 0.4, curvature_per_m: 0, turn_rate_radps: 0 },
    input: { live: true, source: 'gamepad', age_ms: 12 },
    link: { state: 'up', loss_rate: 0.01, late_command_rate: 0.002, watchdog_stop: false, rtt_ms: { p50: 20, p95: 31, p99: 44, jitter: 2.5 } },
    debug_ground_truth: { x_m: 1, y_m: 0, heading_rad: 0, collisions: 2, measured_at_ns: BASE_NS },
  });

  test('measured, virtual_delay, predicted_for_ns and the collision count are parsed; a bad count is refused', () => {
    const { state } = parseServerFrame(JSON.stringify(raw()));
    assert.equal(state.measured.x_m, 0.96);
    assert.equal(state.virtual_delay.mode, 'adaptive');
    assert.equal(state.robot.predicted_for_ns, BASE_NS + 100e6);
    assert.equal(state.debug_ground_truth.collisions, 2);
    assert.equal(state.link.rtt_ms.p99, 44);
    const bad = raw();
    bad.debug_ground_truth.collisions = -1;
    assert.throws(() => parseServerFrame(JSON.stringify(bad)), /debug_ground_truth\.collisions/);
    const old = raw();
    delete old.measured;
    delete old.debug_ground_truth;
    delete old.virtual_delay;
    assert.equal(parseServerFrame(JSON.stringify(old)).state.measured, undefined);
  });

  test('the HUD shows the live input, τv mode, p99 and jitter, and a stale picture with its age', () => {
    const root = fakeRoot();
    const hud = new Hud(root);
    hud.showState(parseServerFrame(JSON.stringify(raw())).state);
    assert.equal(root.elements.get('live-input').textContent, 'gamepad (12 ms ago)');
    assert.equal(root.elements.get('live-input').dataset.source, 'gamepad');
    assert.equal(root.elements.get('delay').textContent,
      'τv 120 ms (adaptive, target 118) · rtt 20 ms (p95 31, jitter 2.5, p99 44)');
    assert.match(root.elements.get('link').textContent, /loss 1\.0 % · late 0\.2 %/);
    hud.showPicture(12, false);
    assert.equal(root.elements.get('picture').textContent, 'live (frame 12 ms old)');
    assert.equal(root.dataset.stale, 'false');
    hud.showPicture(1530, true);
    assert.equal(root.elements.get('picture').textContent, 'STALE: last state frame 1.5 s ago');
    assert.equal(root.dataset.stale, 'true');
    const off = raw();
    off.input = { live: false, source: '', age_ms: null };
    hud.showState(parseServerFrame(JSON.stringify(off)).state);
    assert.equal(root.elements.get('live-input').textContent, 'none');
  });
});
