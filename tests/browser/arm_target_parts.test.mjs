// The console's arm-target mapping in node, without a browser: the home
// target against the drawn arm's can (ArmModel, through three.js's own scene
// graph), the pad, gamepad, keyboard and VR controller mappings with their
// numbers, and the HUD's and the state frame's catching additions (arm.mode,
// the bounded target).

import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import * as THREE from '../../web/node_modules/three/build/three.module.js';
import { ArmModel } from '../../web/src/arm_model.js';
import {
  advanceKeyboardOffset, ARM_TARGET_MAPPING, gamepadArmTarget, homeTarget, padArmTarget, xrArmTarget,
} from '../../web/src/arm_target.js';
import { GamepadInput } from '../../web/src/gamepad_input.js';
import { armControlText, catchingText, Hud, liveArmText } from '../../web/src/hud.js';
import { KeyboardInput } from '../../web/src/keyboard_input.js';
import { parseServerFrame } from '../../web/src/state_frame.js';
import { catchingBlock, HOME_RAD } from '../../web/src/synthetic_throw.js';
import { fakeRoot } from '../lib/fake_dom.mjs';

const DEG = Math.PI / 180;
// The puma-like table and mount of shared/data/maps/catching.map, as the server sends them.
const LINKS = [
  { a_m: 0, alpha_rad: Math.PI / 2, d_m: 0.3, theta_offset_rad: 0, min_rad: -160 * DEG, max_rad: 160 * DEG },
  { a_m: 0.35, alpha_rad: 0, d_m: 0, theta_offset_rad: 0, min_rad: -10 * DEG, max_rad: 190 * DEG },
  { a_m: 0, alpha_rad: -Math.PI / 2, d_m: 0.1, theta_offset_rad: 0, min_rad: 100 * DEG, max_rad: 270 * DEG },
  { a_m: 0, alpha_rad: Math.PI / 2, d_m: 0.33, theta_offset_rad: 0, min_rad: -170 * DEG, max_rad: 170 * DEG },
  { a_m: 0, alpha_rad: -Math.PI / 2, d_m: 0, theta_offset_rad: 0, min_rad: -120 * DEG, max_rad: 120 * DEG },
  { a_m: 0, alpha_rad: 0, d_m: 0.12, theta_offset_rad: 0, min_rad: -266 * DEG, max_rad: 266 * DEG },
];
const ARM = {
  name: 'catcher', model: 'puma-like',
  base: { x_m: 0, y_m: 0, z_m: 0.75, heading_rad: 0 },
  links: LINKS,
  can: { radius_m: 0.045, depth_m: 0.12 },
  home_rad: HOME_RAD,
};
const HOME = [0.45, -0.1, 1.4];

function assertClose(actual, expected, tolerance, what) {
  assert.equal(actual.length, expected.length, what);
  actual.forEach((v, i) => assert.ok(Math.abs(v - expected[i]) <= tolerance, `${what}[${i}]: ${v} vs ${expected[i]}`));
}

// three.js world (X, Y up, Z) to the room (x, y left, z up).
const room = ([X, Y, Z]) => [X, -Z, Y];

describe('home target', () => {
  test('the catching room: the can\'s base 0.45 m ahead, 0.10 m right, 1.40 m up', () => {
    assertClose(homeTarget(ARM), HOME, 1e-12, 'home');
  });

  test('a turned and moved mount: the same point as the drawn can, seeded sweep', () => {
    let seed = 7;
    const random = () => {
      seed = (seed * 16807) % 2147483647;
      return seed / 2147483647;
    };
    for (let k = 0; k < 50; k += 1) {
      const arm = {
        ...ARM,
        base: { x_m: 4 * random() - 2, y_m: 4 * random() - 2, z_m: random(), heading_rad: 2 * Math.PI * random() - Math.PI },
        home_rad: HOME_RAD.map((q) => q + 0.6 * random() - 0.3),
      };
      const drawn = new ArmModel(arm);
      assertClose(homeTarget(arm), room(drawn.canWorldPosition().toArray()), 1e-9, `mount ${JSON.stringify(arm.base)}`);
      drawn.dispose();
    }
  });
});

describe('pad', () => {
  test('right edge: y − 0.30 m (the operator\'s right seen from behind the arm); top: z + 0.30 m; x stays home', () => {
    assertClose(padArmTarget(HOME, { x: 1, y: 0 }), [0.45, -0.4, 1.4], 1e-12, 'right edge');
    assertClose(padArmTarget(HOME, { x: -1, y: 0 }), [0.45, 0.2, 1.4], 1e-12, 'left edge');
    assertClose(padArmTarget(HOME, { x: 0, y: 1 }), [0.45, -0.1, 1.7], 1e-12, 'top edge');
    assertClose(padArmTarget(HOME, { x: 0.5, y: -0.5 }), [0.45, -0.25, 1.25], 1e-12, 'half down-right');
    assertClose(padArmTarget(HOME, { x: 0, y: 0 }), HOME, 0, 'centre');
    assertClose(padArmTarget(HOME, { x: 3, y: -3 }), [0.45, -0.4, 1.1], 1e-12, 'beyond the edge');
  });
});

describe('gamepad', () => {
  const padWith = (axes, pressed) => ({
    getGamepads: () => [{ id: 'test', connected: true, axes, buttons: [{ pressed }] }],
  });

  test('without the dead-man button: no target', () => {
    assert.equal(new GamepadInput(padWith([1, -1, 0, -1], false)).armTarget(HOME), null);
    assert.equal(new GamepadInput({ getGamepads: () => [] }).armTarget(HOME), null);
  });

  test('with it: left stick right/up → y − 0.30, z + 0.30; right stick up → x + 0.15; small deflections are home', () => {
    assertClose(new GamepadInput(padWith([1, -1, 0, -1], true)).armTarget(HOME), [0.6, -0.4, 1.7], 1e-12, 'full');
    assertClose(new GamepadInput(padWith([-1, 1, 0, 1], true)).armTarget(HOME), [0.3, 0.2, 1.1], 1e-12, 'full, other way');
    assertClose(new GamepadInput(padWith([0.05, -0.1, 0, 0.08], true)).armTarget(HOME), HOME, 0, 'dead zone');
    assert.equal(new GamepadInput(padWith([Number.NaN, 0, 0, 0], true)).armTarget(HOME), null);
    assertClose(gamepadArmTarget(HOME, { leftX: 0.5, leftY: 0, rightY: 0.5 }), [0.375, -0.25, 1.4], 1e-12, 'pure');
  });
});

describe('keyboard', () => {
  test('the offset moves at 0.5 m/s per axis and stops at the reach', () => {
    const offset = [0, 0, 0];
    advanceKeyboardOffset(offset, [0, -1, 1], 0.2);
    assertClose(offset, [0, -0.1, 0.1], 1e-12, 'after 0.2 s');
    advanceKeyboardOffset(offset, [1, -1, 1], 2);
    assertClose(offset, ARM_TARGET_MAPPING.keyboardReach_m.map((r, i) => [r, -r, r][i]), 1e-12, 'at the reach');
    advanceKeyboardOffset(offset, [0, 1, 0], -1);
    assertClose(offset, [0.15, -0.3, 0.3], 1e-12, 'time never runs back');
  });

  test('held keys: from home, 0.5 m/s, a second key joins, all released → no target; the next press starts from home again', () => {
    globalThis.document ??= new EventTarget();
    const keys = new KeyboardInput(new EventTarget());
    const key = (code, down, at) => keys.onKey({ code, preventDefault() {} }, down, at);
    assert.equal(keys.armOffset(0), null);
    key('ArrowRight', true, 1000);
    assertClose(keys.armOffset(1200), [0, -0.1, 0], 1e-12, 'right for 0.2 s');
    key('KeyW', true, 1300);
    assertClose(keys.armOffset(1400), [0, -0.2, 0.05], 1e-12, 'then up as well');
    key('ArrowRight', false, 1500);
    key('PageUp', true, 1500);
    assertClose(keys.armOffset(1600), [0.05, -0.25, 0.15], 1e-12, 'right let go, away');
    assert.equal(keys.active, true, 'W drives in a driving room');
    key('KeyW', false, 1700);
    assert.equal(keys.active, false, 'PageUp alone does not drive');
    assert.equal(keys.armActive, true);
    key('PageUp', false, 1700);
    assert.equal(keys.armOffset(1800), null);
    key('KeyE', true, 2000);
    assertClose(keys.armOffset(2100), [-0.05, 0, 0], 1e-12, 'from home again');
    assert.deepEqual(keys.command(2100), { speed_mps: 0, curvature_per_m: 0 }, 'E does not drive');
  });

  test('driving keys: forward ramps at 2 m/s² to 1 m/s, reverse to 0.5 m/s, a release stops at once', () => {
    globalThis.document ??= new EventTarget();
    const keys = new KeyboardInput(new EventTarget());
    const key = (code, down, at) => keys.onKey({ code, preventDefault() {} }, down, at);
    key('ArrowUp', true, 1000);
    key('ArrowLeft', true, 1000);
    const speeds = [1000, 1100, 1250, 1499, 1500, 2000].map((t) => keys.command(t).speed_mps);
    assertClose(speeds, [0, 0.2, 0.5, 0.998, 1, 1], 1e-12, 'forward ramp');
    assert.equal(keys.command(1100).curvature_per_m, 1.5, 'ArrowLeft is +1.5 1/m');
    key('ArrowUp', false, 2000);
    assert.equal(keys.command(2000).speed_mps, 0, 'released: 0 at once');
    key('ArrowDown', true, 3000);
    assertClose([3100, 3250, 4000].map((t) => keys.command(t).speed_mps), [-0.2, -0.5, -0.5], 1e-12, 'reverse ramp');
  });
});

describe('VR controller', () => {
  // The view's yaw in the catching room: the chase camera looks along +x.
  const YAW_ALONG_X = -Math.PI / 2;

  test('1:1 in the room: forward (−Z) → +x, right (+X) → −y, up → +z', () => {
    assertClose(xrArmTarget(HOME, [0, 0, -0.1], YAW_ALONG_X), [0.55, -0.1, 1.4], 1e-12, 'forward');
    assertClose(xrArmTarget(HOME, [0.1, 0, 0], YAW_ALONG_X), [0.45, -0.2, 1.4], 1e-12, 'right');
    assertClose(xrArmTarget(HOME, [0, 0.1, 0], YAW_ALONG_X), [0.45, -0.1, 1.5], 1e-12, 'up');
  });

  test('the same as three.js carrying the displacement through the view\'s xrRig, any yaw', () => {
    const rig = new THREE.Group();
    for (let k = 0; k < 24; k += 1) {
      const yaw = -Math.PI + (k * Math.PI) / 12;
      rig.rotation.set(0, yaw, 0);
      rig.updateMatrixWorld(true);
      const d = [0.1 * Math.cos(k), 0.05 * Math.sin(3 * k), -0.2 + 0.01 * k];
      const world = new THREE.Vector3(...d).transformDirection(rig.matrixWorld).multiplyScalar(Math.hypot(...d));
      assertClose(xrArmTarget(HOME, d, yaw), room(world.toArray()).map((v, i) => v + HOME[i]), 1e-12, `yaw ${yaw}`);
    }
  });
});

function stateFrame(extra) {
  return JSON.stringify({
    type: 'state', session_id: 1, seq: 1,
    robot: { x_m: 0, y_m: 0, heading_rad: 0, speed_mps: 0, turn_rate_radps: 0 },
    command: { speed_mps: 0, curvature_per_m: 0 },
    input: { live: false, source: '', age_ms: null },
    link: { state: 'up' },
    ...extra,
  });
}

function withArm(arm, options = {}) {
  const block = JSON.parse(JSON.stringify(catchingBlock(-1, options)));
  Object.assign(block.arm, arm);
  return parseServerFrame(stateFrame({ catching: block })).state;
}

describe('catching HUD and frame', () => {
  test('arm.mode and the bounded target are parsed; a mode the server does not send is refused', () => {
    const state = withArm({ mode: 'operator_target', target_m: [0.45, -0.35, 1.4] });
    assert.equal(state.catching.arm.mode, 'operator_target');
    assert.deepEqual(state.catching.arm.target_m, [0.45, -0.35, 1.4]);
    assert.equal(withArm({ mode: 'automatic', target_m: null }).catching.arm.target_m, null);
    assert.throws(() => withArm({ mode: 'manual' }), /field 'catching.arm.mode' must be "automatic" or "operator_target" or "home"/);
    assert.throws(() => withArm({ mode: 'automatic', target_m: [1, 2] }), /field 'catching.arm.target_m' must be an \[x, y, z\]/);
  });

  test('which control has the arm, in words; an uninformed operator is not told of automatic catching', () => {
    const at = (arm, options) => withArm(arm, options).catching;
    assert.equal(armControlText(at({ mode: 'operator_target' })), 'arm: operator target');
    assert.equal(armControlText(at({ mode: 'automatic', assisted: false })), 'arm: automatic');
    assert.equal(armControlText(at({ mode: 'automatic', assisted: true })), 'arm: AUTOMATIC');
    assert.equal(armControlText(at({ mode: 'automatic', assisted: true }, { informed: false })), 'arm: no operator target');
    assert.equal(armControlText(at({ mode: 'home' })), 'arm: going home');
    assert.equal(catchingText(at({ mode: 'operator_target' })), 'ball at rest (throw 0) · arm: operator target');
    assert.equal(liveArmText(at({ mode: 'operator_target', target_m: [0.45, -0.35, 1.4] }), 'pad'), 'pad target x +0.45 y -0.35 z +1.40 m');
    assert.equal(liveArmText(at({ mode: 'automatic', target_m: null }), 'pad'), 'none');
  });

  test('the HUD: the console\'s target and its source, the live row from the server\'s mode and bounded target', () => {
    const root = fakeRoot({ hidden: ['catching', 'catching-label'] });
    const hud = new Hud(root);
    hud.showInput({ base_m: [0.45, -0.4, 1.4], source: 'pad' });
    assert.equal(root.elements.get('input').textContent, 'target x +0.45 y -0.40 z +1.40 m  (pad)');
    hud.showState(withArm({ mode: 'operator_target', target_m: [0.45, -0.35, 1.4] }));
    assert.equal(root.elements.get('live-input').textContent, 'pad target x +0.45 y -0.35 z +1.40 m');
    assert.equal(root.elements.get('live-input').dataset.source, 'pad');
    assert.equal(root.elements.get('catching').dataset.armMode, 'operator_target');
    assert.equal(root.elements.get('catching').hidden, false);
    hud.showInput({ base_m: null, source: 'pad' }, { connected: true, deadMan: false });
    assert.equal(root.elements.get('input').textContent, 'no arm target · gamepad: hold A to move the arm');
    hud.showState(withArm({ mode: 'automatic', target_m: null }));
    assert.equal(root.elements.get('live-input').textContent, 'none');
    assert.equal(root.elements.get('live-input').dataset.source, '');
  });

  test('the arm watchdog\'s stop: parsed, told in the catching row and shown as a banner until it clears', () => {
    const root = fakeRoot({ hidden: ['catching', 'catching-label', 'arm-watchdog'] });
    const hud = new Hud(root);
    const stopped = withArm({ mode: 'automatic', assisted: false, watchdog_stop: true });
    assert.equal(stopped.catching.arm.watchdog_stop, true);
    assert.throws(() => withArm({ watchdog_stop: 1 }), /field 'catching.arm.watchdog_stop' must be/);
    hud.showState(stopped);
    assert.equal(root.elements.get('arm-watchdog').hidden, false);
    assert.equal(root.elements.get('catching').textContent, 'ball at rest (throw 0) · arm: STOPPED (no commands)');
    // An uninformed operator is told too: the stop is the site's, not a takeover.
    assert.equal(armControlText(withArm({ mode: 'automatic', watchdog_stop: true }, { informed: false }).catching),
      'arm: STOPPED (no commands)');
    hud.showState(withArm({ mode: 'automatic', assisted: false, watchdog_stop: false }));
    assert.equal(root.elements.get('arm-watchdog').hidden, true);
    assert.equal(root.elements.get('catching').textContent, 'ball at rest (throw 0) · arm: automatic');
  });
});
