import * as THREE from 'three';
import { ARM_JOINTS, armFrames } from './arm_kinematics.js';

// The operator's inputs as a target for the catching can's base, in the
// room frame of the scene (x from the arm towards the launcher, y left, z
// up; metres), which the console sends as `arm_target` frames in a catching
// room. Every input is an offset from the home target, the can's base at the
// arm's home pose. Seen from the chase camera behind the arm, which looks
// along +x, the operator's right is −y. Pure functions, for node tests; the
// server bounds whatever comes by its virtual walls.

export const ARM_TARGET_MAPPING = Object.freeze({
  padReach_m: 0.3, // y and z at the pad's edge
  keyboardSpeed_mps: 0.5, // per axis while a key is held
  keyboardReach_m: [0.15, 0.3, 0.3], // x, y, z: held keys stop there, as far as the sticks reach
  stickReach_m: 0.3, // left stick: y and z
  stickDepth_m: 0.15, // right stick vertical: x
});

const frames = Array.from({ length: ARM_JOINTS + 1 }, () => new THREE.Matrix4());
const canBase = new THREE.Vector3();

// The can's base at the arm's home pose, in the room frame: the drawn arm's
// forward kinematics (arm_kinematics.js), then the mount's heading and place.
export function homeTarget(arm) {
  canBase.setFromMatrixPosition(armFrames(arm.links, arm.home_rad, frames)[ARM_JOINTS]);
  const c = Math.cos(arm.base.heading_rad);
  const s = Math.sin(arm.base.heading_rad);
  return [
    arm.base.x_m + c * canBase.x - s * canBase.y,
    arm.base.y_m + s * canBase.x + c * canBase.y,
    arm.base.z_m + canBase.z,
  ];
}

// home + offset; 0 + v: no negative zero on the wire.
export function offsetTarget(home, offset) {
  return [0 + home[0] + offset[0], 0 + home[1] + offset[1], 0 + home[2] + offset[2]];
}

function clamp(value, limit) {
  return Math.max(-limit, Math.min(limit, value));
}

// The pad's knob offset ({x, y}: −1..1, +x right, +y up) as a target:
// right → −y, up → +z, the pad's edge ±padReach_m, x stays at home.
export function padArmTarget(home, offset, mapping = ARM_TARGET_MAPPING) {
  const r = mapping.padReach_m;
  return offsetTarget(home, [0, -clamp(offset.x, 1) * r, clamp(offset.y, 1) * r]);
}

// A gamepad's shaped sticks (−1..1, up negative, as the Gamepad API reads
// them): left stick right → −y, up → +z; right stick up → +x (away from the
// operator, towards the launcher).
export function gamepadArmTarget(home, { leftX, leftY, rightY }, mapping = ARM_TARGET_MAPPING) {
  return offsetTarget(home, [
    -clamp(rightY, 1) * mapping.stickDepth_m,
    -clamp(leftX, 1) * mapping.stickReach_m,
    -clamp(leftY, 1) * mapping.stickReach_m,
  ]);
}

// The keyboard's offset after dt_s more with `direction` held (each axis −1,
// 0 or 1, room frame), moving at keyboardSpeed_mps per axis and stopping at
// keyboardReach_m. Writes into and returns `offset`.
export function advanceKeyboardOffset(offset, direction, dt_s, mapping = ARM_TARGET_MAPPING) {
  const step = mapping.keyboardSpeed_mps * Math.max(0, dt_s);
  for (let i = 0; i < 3; i += 1) offset[i] = clamp(offset[i] + direction[i] * step, mapping.keyboardReach_m[i]);
  return offset;
}

// A VR controller's displacement since its trigger went down, [dx, dy, dz]
// in the session's reference space (three.js axes: X right, Y up, Z back),
// carried 1:1 into the room: the view turns that space by `yaw_rad` about
// its Y into the world (scene_view.js, xrRig), and the world's (X, Y, Z)
// is the room's (x, z, −y).
export function xrArmTarget(home, displacement, yaw_rad) {
  const [dx, dy, dz] = displacement;
  const c = Math.cos(yaw_rad);
  const s = Math.sin(yaw_rad);
  const worldX = c * dx + s * dz;
  const worldZ = -s * dx + c * dz;
  return offsetTarget(home, [worldX, -worldZ, dy]);
}
