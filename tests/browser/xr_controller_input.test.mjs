// The VR controller's drive mapping in node, without a browser or a headset
// (web/src/xr_controller_input.js): the haptic handle's eq. 3.1 with
// kv = 0.05 m per m/s and kκ = 0.01 m per 1/m, measured from where the
// controller was when the trigger went down, clamped to the pad's limits,
// and nothing without the trigger.

import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import { XR_MAPPING, XR_STALE_MS, XrControllerInput, xrCommand } from '../../web/src/xr_controller_input.js';

// Reference space: x right, y up, −z forward. A controller held at chest
// height, a little to the right, turned (the orientation plays no part).
const TURNED = [0.1, 0.3, -0.05, 0.948];
function at(x, y, z) {
  return { position: [x, y, z], orientation: TURNED };
}
const START = at(0.2, 1.1, -0.3);
// START moved `forward` metres forward, `left` metres left, `up` metres up.
function moved({ forward = 0, left = 0, up = 0 }) {
  return at(START.position[0] - left, START.position[1] + up, START.position[2] - forward);
}

function near(actual, expected, what, tolerance = 1e-9) {
  assert.ok(Math.abs(actual - expected) <= tolerance, `${what}: ${actual}, expected ${expected}`);
}

describe('the VR controller mapping (eq. 3.1)', () => {
  test('the mapping is the haptic handle\'s, with the pad\'s limits', () => {
    assert.equal(XR_MAPPING.speedScale_m_per_mps, 0.05);
    assert.equal(XR_MAPPING.curvatureScale_m_per_inv_m, 0.01);
    assert.equal(XR_MAPPING.maxSpeed_mps, 1.0);
    assert.equal(XR_MAPPING.maxCurvature_per_m, 2.0);
  });

  test('5 cm forward is 1.0 m/s; 2 cm is 0.4 m/s; 2 cm back is −0.4 m/s', () => {
    const c = xrCommand(START, moved({ forward: 0.05 }), true);
    near(c.speed_mps, 1.0, '5 cm forward [m/s]');
    assert.equal(c.curvature_per_m, 0);
    near(xrCommand(START, moved({ forward: 0.02 }), true).speed_mps, 0.4, '2 cm forward [m/s]');
    near(xrCommand(START, moved({ forward: -0.02 }), true).speed_mps, -0.4, '2 cm back [m/s]');
  });

  test('1 cm left is +1 1/m (a left turn); 1.5 cm right is −1.5 1/m', () => {
    const c = xrCommand(START, moved({ left: 0.01 }), true);
    near(c.curvature_per_m, 1.0, '1 cm left [1/m]');
    assert.equal(c.speed_mps, 0);
    near(xrCommand(START, moved({ left: -0.015 }), true).curvature_per_m, -1.5, '1.5 cm right [1/m]');
  });

  test('forward and sideways together, height ignored', () => {
    const c = xrCommand(START, moved({ forward: 0.03, left: 0.005, up: 0.2 }), true);
    near(c.speed_mps, 0.6, 'speed [m/s]');
    near(c.curvature_per_m, 0.5, 'curvature [1/m]');
  });

  test('no trigger, no command, wherever the controller is', () => {
    for (const current of [moved({ forward: 0.05 }), moved({ left: 0.01 }), moved({ forward: -1, left: 1 })]) {
      assert.deepEqual(xrCommand(START, current, false), { speed_mps: 0, curvature_per_m: 0 });
    }
    assert.deepEqual(xrCommand(null, moved({ forward: 0.05 }), true), { speed_mps: 0, curvature_per_m: 0 }, 'no start pose');
    assert.deepEqual(xrCommand(START, null, true), { speed_mps: 0, curvature_per_m: 0 }, 'not tracked');
  });

  test('clamped to ±1 m/s and ±2 1/m', () => {
    assert.deepEqual(xrCommand(START, moved({ forward: 0.1, left: 0.05 }), true), { speed_mps: 1, curvature_per_m: 2 });
    assert.deepEqual(xrCommand(START, moved({ forward: -0.3, left: -0.3 }), true), { speed_mps: -1, curvature_per_m: -2 });
  });

  test('no negative zero at rest, and nothing for a non-finite pose', () => {
    const c = xrCommand(START, START, true);
    assert.ok(Object.is(c.speed_mps, 0) && Object.is(c.curvature_per_m, 0), JSON.stringify(c));
    assert.deepEqual(xrCommand(START, at(NaN, 1, -0.3), true), { speed_mps: 0, curvature_per_m: 0 });
  });
});

describe('the VR controller input', () => {
  test('measures from where the trigger went down, and releasing gives zero at once', () => {
    const input = new XrControllerInput();
    input.feed(moved({ forward: 0.3 }), false, 0); // moved before the press: counts for nothing
    assert.equal(input.active(0), false);
    input.feed(START, true, 10);
    assert.equal(input.active(10), true);
    assert.deepEqual(input.command(10), { speed_mps: 0, curvature_per_m: 0 });
    input.feed(moved({ forward: 0.02, left: 0.01 }), true, 20);
    const c = input.command(20);
    near(c.speed_mps, 0.4, 'speed [m/s]');
    near(c.curvature_per_m, 1.0, 'curvature [1/m]');
    input.feed(moved({ forward: 0.02, left: 0.01 }), false, 30);
    assert.equal(input.active(30), false);
    assert.deepEqual(input.command(30), { speed_mps: 0, curvature_per_m: 0 });
    // Pressed again somewhere else: a new start.
    input.feed(moved({ forward: 0.5 }), true, 40);
    input.feed(moved({ forward: 0.51 }), true, 50);
    near(input.command(50).speed_mps, 0.2, 'speed from the new start [m/s]');
  });

  test('exposes the full 6-DOF pose', () => {
    const input = new XrControllerInput();
    input.feed(START, false, 0);
    const status = input.status(0);
    assert.deepEqual(status.pose, { position: [0.2, 1.1, -0.3], orientation: TURNED });
    assert.equal(status.connected, true);
    assert.equal(status.driving, false);
  });

  test('lost tracking while held stops the command until the trigger is pressed again', () => {
    const input = new XrControllerInput();
    input.feed(START, true, 0);
    input.feed(moved({ forward: 0.02 }), true, 10);
    assert.equal(input.active(10), true);
    input.feed(null, true, 20);
    assert.deepEqual(input.command(20), { speed_mps: 0, curvature_per_m: 0 });
    input.feed(moved({ forward: 0.04 }), true, 30); // tracked again, trigger still down
    assert.equal(input.active(30), false, 'drove again without a new press');
    input.feed(moved({ forward: 0.04 }), false, 40);
    input.feed(moved({ forward: 0.04 }), true, 50);
    assert.equal(input.active(50), true);
  });

  test(`a frame loop silent for more than ${XR_STALE_MS} ms stops the command, and needs a new press`, () => {
    const input = new XrControllerInput();
    input.feed(START, true, 1000);
    input.feed(moved({ forward: 0.02 }), true, 1010);
    assert.equal(input.active(1010 + XR_STALE_MS), true);
    assert.equal(input.active(1011 + XR_STALE_MS), false);
    assert.deepEqual(input.command(1011 + XR_STALE_MS), { speed_mps: 0, curvature_per_m: 0 });
    input.feed(moved({ forward: 0.02 }), true, 2000); // the loop resumes, trigger still down
    assert.equal(input.active(2000), false);
  });

  test('a session that stops being visible stops the command until the trigger is pressed again', () => {
    const session = new EventTarget();
    const visibility = (state) => {
      session.visibilityState = state;
      session.dispatchEvent(new Event('visibilitychange'));
    };
    const input = new XrControllerInput();
    input.attach(session);
    visibility('visible');
    input.feed(START, true, 0);
    input.feed(moved({ forward: 0.02 }), true, 10);
    assert.equal(input.active(10), true);
    visibility('visible-blurred'); // the system menu over the session
    assert.equal(input.active(10), false);
    visibility('visible');
    input.feed(moved({ forward: 0.02 }), true, 20);
    assert.equal(input.active(20), false, 'drove again without a new press');
    input.feed(moved({ forward: 0.02 }), false, 30);
    input.feed(moved({ forward: 0.02 }), true, 40);
    assert.equal(input.active(40), true);
    input.detach();
    assert.equal(input.active(40), false);
    assert.equal(input.status(40).connected, false);
  });

  test('reads an XR frame: the right hand\'s grip pose, the trigger from button 0', () => {
    const pose = (x, y, z) => ({ transform: { position: { x, y, z }, orientation: { x: 0, y: 0, z: 0, w: 1 } } });
    const buttons = [{ pressed: false }];
    const left = { handedness: 'left', gripSpace: 'left-grip', targetRaySpace: 'left-ray', gamepad: { buttons: [{ pressed: false }] } };
    const right = { handedness: 'right', gripSpace: 'right-grip', targetRaySpace: 'right-ray', gamepad: { buttons } };
    let at_m = [0.3, 1, -0.2];
    const frame = {
      session: { inputSources: [left, right] },
      getPose: (space, ref) => {
        assert.equal(ref, 'ref');
        return space === 'right-grip' ? pose(...at_m) : pose(-0.3, 1, -0.2);
      },
    };
    const input = new XrControllerInput();
    input.update(frame, 'ref', 0);
    assert.equal(input.status(0).handedness, 'right');
    assert.deepEqual(input.status(0).pose.position, [0.3, 1, -0.2]);
    buttons[0] = { pressed: true };
    input.update(frame, 'ref', 10);
    at_m = [0.29, 1, -0.25];
    input.update(frame, 'ref', 20);
    const c = input.command(20);
    near(c.speed_mps, 1.0, 'speed [m/s]');
    near(c.curvature_per_m, 1.0, 'curvature [1/m]');
  });
});
