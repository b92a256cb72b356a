// The console's catching parts in node, without a browser: the arm's forward
// kinematics against the pose worked out by hand (the same as the C++ test
// of shared/models/arm_kinematics.cpp), the funnel's 2σ rings, the catching
// and trial blocks of a state frame (every bad field named), the HUD's
// words for them, and the go/catch cues sounding once per event.

import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import * as THREE from '../../web/node_modules/three/build/three.module.js';
import { armFrames } from '../../web/src/arm_kinematics.js';
import { ellipseRing, RING_POINTS } from '../../web/src/catching_view.js';
import { catchingText, trialText } from '../../web/src/hud.js';
import { StateFeed } from '../../web/src/state_feed.js';
import { parseServerFrame } from '../../web/src/state_frame.js';
import { catchingBlock, FLIGHT_S, HOME_RAD, trajectoryFrom } from '../../web/src/synthetic_throw.js';

const DEG = Math.PI / 180;
// The puma-like table as the server sends it (shared/models/arm_kinematics.cpp).
const LINKS = [
  { a_m: 0, alpha_rad: Math.PI / 2, d_m: 0.3, theta_offset_rad: 0, min_rad: -160 * DEG, max_rad: 160 * DEG },
  { a_m: 0.35, alpha_rad: 0, d_m: 0, theta_offset_rad: 0, min_rad: -10 * DEG, max_rad: 190 * DEG },
  { a_m: 0, alpha_rad: -Math.PI / 2, d_m: 0.1, theta_offset_rad: 0, min_rad: 100 * DEG, max_rad: 270 * DEG },
  { a_m: 0, alpha_rad: Math.PI / 2, d_m: 0.33, theta_offset_rad: 0, min_rad: -170 * DEG, max_rad: 170 * DEG },
  { a_m: 0, alpha_rad: -Math.PI / 2, d_m: 0, theta_offset_rad: 0, min_rad: -120 * DEG, max_rad: 120 * DEG },
  { a_m: 0, alpha_rad: 0, d_m: 0.12, theta_offset_rad: 0, min_rad: -266 * DEG, max_rad: 266 * DEG },
];

const position = (m) => new THREE.Vector3().setFromMatrixPosition(m).toArray();
const column = (m, k) => new THREE.Vector3().setFromMatrixColumn(m, k).toArray();

function assertClose(actual, expected, tolerance, what) {
  assert.equal(actual.length, expected.length, what);
  actual.forEach((v, i) => assert.ok(Math.abs(v - expected[i]) <= tolerance, `${what}[${i}]: ${v} vs ${expected[i]}`));
}

function stateFrame(extra, seq = 1) {
  return JSON.stringify({
    type: 'state', session_id: 1, seq,
    robot: { x_m: 0, y_m: 0, heading_rad: 0, speed_mps: 0, turn_rate_radps: 0 },
    command: { speed_mps: 0, curvature_per_m: 0 },
    link: { state: 'up' },
    ...extra,
  });
}

describe('arm forward kinematics', () => {
  test('home: shoulder 0.30 m up, elbow 0.65 m, wrist at (0.33, -0.10, 0.65), can base at (0.45, -0.10, 0.65) facing +x', () => {
    const f = armFrames(LINKS, HOME_RAD);
    assertClose(position(f[1]), [0, 0, 0.3], 1e-12, 'shoulder');
    assertClose(position(f[2]), [0, 0, 0.65], 1e-12, 'elbow');
    assertClose(position(f[4]), [0.33, -0.1, 0.65], 1e-12, 'wrist centre');
    assertClose(position(f[6]), [0.45, -0.1, 0.65], 1e-12, 'can base');
    assertClose(column(f[6], 2), [1, 0, 0], 1e-12, 'can axis');
  });

  test('the waist turns the arm about the vertical; a straight elbow reaches 0.80 m beside a 0.10 m offset', () => {
    const turned = armFrames(LINKS, [30 * DEG, ...HOME_RAD.slice(1)]);
    const [x, y, z] = position(turned[6]);
    const c = Math.cos(30 * DEG);
    const s = Math.sin(30 * DEG);
    assertClose([x, y, z], [0.45 * c + 0.1 * s, 0.45 * s - 0.1 * c, 0.65], 1e-12, 'turned can base');
    const straight = armFrames(LINKS, [0, 90 * DEG, 270 * DEG, 0, 0, 0]);
    const [sx, sy, sz] = position(straight[6]);
    assert.ok(Math.abs(Math.hypot(sx, sy, sz - 0.3) - Math.hypot(0.8, 0.1)) < 1e-12);
  });

  test('the frames are reused, not made anew, on every call', () => {
    const frames = armFrames(LINKS, HOME_RAD);
    assert.equal(armFrames(LINKS, [0.1, 1, 3, 0.2, 0.3, 0.4], frames), frames);
  });
});

describe('uncertainty funnel', () => {
  test('every ring point lies on its 2σ ellipse, square to the flight direction', () => {
    for (const sample of trajectoryFrom(0.1)) {
      const ring = ellipseRing(sample);
      const [a, b] = sample.ellipse.semi_axes_m;
      for (let k = 0; k < RING_POINTS; k += 1) {
        const d = [0, 1, 2].map((j) => ring[3 * k + j] - sample.centre_m[j]);
        const along = d.reduce((sum, v, j) => sum + v * sample.direction[j], 0);
        const u = d.reduce((sum, v, j) => sum + v * sample.ellipse.axis_a[j], 0);
        const w = d.reduce((sum, v, j) => sum + v * sample.ellipse.axis_b[j], 0);
        assert.ok(Math.abs(along) < 1e-12, 'ring point off the cross-section');
        assert.ok(Math.abs((u / a) ** 2 + (w / b) ** 2 - 1) < 1e-9, 'ring point off the ellipse');
      }
    }
  });

  test('the synthetic funnel widens with the look-ahead and ends at the arm', () => {
    const samples = trajectoryFrom(0);
    assert.ok(samples.length > 30 && samples.length <= 200, `${samples.length} samples`);
    for (let i = 1; i < samples.length; i += 1) assert.ok(samples[i].ellipse.semi_axes_m[0] > samples[i - 1].ellipse.semi_axes_m[0]);
    const last = samples.at(-1).centre_m;
    assert.ok(last[0] > 0.44 && last[0] < 0.56, `ends at x ${last[0]}`);
    assert.ok(last[2] > 1.3 && last[2] < 1.5, `ends at z ${last[2]}`);
  });
});

describe('catching and trial blocks of a state frame', () => {
  test('a valid block parses whole', () => {
    const { state } = parseServerFrame(stateFrame({ catching: catchingBlock(0.2, { assisted: true }), trial: { state: 'go', number: 3, of: 36 } }));
    assert.equal(state.catching.arm.assisted, true);
    assert.equal(state.catching.ball.in_flight, true);
    assert.ok(state.catching.trajectory.length > 20);
    assert.deepEqual(state.trial, { state: 'go', number: 3, of: 36 });
    assert.equal(parseServerFrame(stateFrame({ catching: catchingBlock(-1) })).state.catching.trajectory, null);
  });

  const bad = [
    [(c) => { c.arm.joints_rad = [0, 1, 2]; }, "field 'catching.arm.joints_rad' must be an array of 6 finite joint angles"],
    [(c) => { c.arm.joints_rad[2] = null; }, "field 'catching.arm.joints_rad' must be an array of 6 finite joint angles"],
    [(c) => { c.arm.assisted = 'yes'; }, "field 'catching.arm.assisted' must be true or false"],
    [(c) => { delete c.ball; }, "field 'catching.ball' must be present (null when there is none)"],
    [(c) => { c.ball.position_m = [1, 2]; }, "field 'catching.ball.position_m' must be an [x, y, z] array of finite numbers"],
    [(c) => { c.ball.throw_number = -1; }, "field 'catching.ball.throw_number' must be a count"],
    [(c) => { c.trajectory[3].direction = [1, 1, 0]; }, "field 'catching.trajectory[3].direction' must be a unit vector"],
    [(c) => { c.trajectory[2].t_s = c.trajectory[1].t_s; }, "field 'catching.trajectory[2].t_s' must be later than the sample before"],
    [(c) => { c.trajectory[0].ellipse.semi_axes_m = [0.1, -0.1]; }, "field 'catching.trajectory[0].ellipse.semi_axes_m' must be two non-negative numbers"],
    [(c) => { c.trajectory = Array.from({ length: 201 }, () => c.trajectory[0]); }, "field 'catching.trajectory' has 201 samples, at most 200"],
    [(c) => { c.trajectory = {}; }, "field 'catching.trajectory' must be an array of samples or null"],
  ];
  for (const [spoil, message] of bad) {
    test(`refused: ${message}`, () => {
      const block = JSON.parse(JSON.stringify(catchingBlock(0.2)));
      spoil(block);
      assert.throws(() => parseServerFrame(stateFrame({ catching: block })), (err) => err.message === message && err.frameType === 'state');
    });
  }

  test('a trial state outside the scheduler\'s list is refused, naming it', () => {
    assert.throws(() => parseServerFrame(stateFrame({ trial: { state: 'started' } })), /field 'trial.state' must be "idle" or "waiting_operator" or "waiting_ready" or "home_required"/);
    assert.throws(() => parseServerFrame(stateFrame({ trial: { state: 'go', number: 1.5 } })), /field 'trial.number' must be a count/);
  });

  test('the HUD words', () => {
    assert.equal(trialText({ state: 'home_required', number: 4, of: 36 }), 'trial 4 of 36 · bring the robot to the home position');
    assert.equal(trialText({ state: 'paused', message: 'pause between sets' }), 'paused · pause between sets');
    assert.equal(trialText({ state: 'home_required', number: 2, of: 6, message: 'drive to the start and stop there' }),
      'trial 2 of 6 · drive to the start and stop there');
    assert.equal(trialText(undefined), '—');
    const flying = parseServerFrame(stateFrame({ catching: catchingBlock(0.2, { throwNumber: 5, assisted: true }) })).state.catching;
    assert.equal(catchingText(flying), 'throw 5 in flight · arm: AUTOMATIC');
    const uninformed = parseServerFrame(stateFrame({ catching: catchingBlock(0.2, { assisted: true, informed: false }) })).state.catching;
    assert.equal(catchingText(uninformed), 'throw 1 in flight', 'an uninformed operator is not told of the takeover');
    const missed = parseServerFrame(stateFrame({ catching: catchingBlock(FLIGHT_S + 0.1, { throwNumber: 2, caught: false }) })).state.catching;
    assert.equal(catchingText(missed), 'no ball seen · arm: operator · throw 2 missed by 12 cm');
  });
});

describe('go and catch cues', () => {
  function feedWith() {
    const played = [];
    const feed = new StateFeed({
      view: { setState() {} },
      hud: { showState() {} },
      audio: { collision() {}, go: () => played.push('go'), caught: () => played.push('catch') },
    });
    let seq = 0;
    const push = (extra) => {
      seq += 1;
      feed.accept(parseServerFrame(stateFrame(extra, seq)).state, seq * 16.7);
    };
    return { feed, played, push };
  }

  test('one "go" per throw as the ball starts to fly, one bell per caught throw, none for a miss', () => {
    const { feed, played, push } = feedWith();
    for (let t = -0.2; t < FLIGHT_S + 0.3; t += 1 / 60) push({ catching: catchingBlock(t, { throwNumber: 1 }) });
    for (let t = -0.2; t < FLIGHT_S + 0.3; t += 1 / 60) push({ catching: catchingBlock(t, { throwNumber: 2, caught: false }) });
    for (let t = -0.2; t < FLIGHT_S + 0.3; t += 1 / 60) push({ catching: catchingBlock(t, { throwNumber: 3 }) });
    assert.deepEqual(played, ['go', 'catch', 'go', 'go', 'catch']);
    assert.deepEqual(feed.cues, { go: 3, catch: 2 });
  });

  test('a page opened mid-throw does not sound what already happened', () => {
    const { played, push } = feedWith();
    push({ catching: catchingBlock(0.3, { throwNumber: 7 }) });
    push({ catching: catchingBlock(0.32, { throwNumber: 7 }) });
    assert.deepEqual(played, []);
    push({ catching: catchingBlock(FLIGHT_S + 0.05, { throwNumber: 7 }) });
    assert.deepEqual(played, ['catch']);
  });

  test('without a ball, a trial turning to "go" sounds once per trial', () => {
    const { played, push } = feedWith();
    push({ trial: { state: 'home_required', number: 1 } });
    for (let i = 0; i < 5; i += 1) push({ trial: { state: 'go', number: 1 } });
    push({ trial: { state: 'running', number: 1 } });
    for (let i = 0; i < 5; i += 1) push({ trial: { state: 'go', number: 2 } });
    assert.deepEqual(played, ['go', 'go']);
  });
});
