import * as THREE from 'three';

// Forward kinematics of the catching arm from the Denavit–Hartenberg table the
// server's scene carries (shared/models/arm_kinematics.hpp has the same
// convention): base_T_link(i) = base_T_link(i-1) · Rz(θi + offset) · Tz(d) ·
// Tx(a) · Rx(α). Frames are in the arm's base frame (z up, x where the arm
// faces at joint 1 = 0). Pure, so node tests check it without a browser.

export const ARM_JOINTS = 6;

const scratch = new THREE.Matrix4();

// One link's transform into `out` (a THREE.Matrix4).
export function linkTransform(link, q_rad, out = new THREE.Matrix4()) {
  const theta = q_rad + link.theta_offset_rad;
  const ct = Math.cos(theta);
  const st = Math.sin(theta);
  const ca = Math.cos(link.alpha_rad);
  const sa = Math.sin(link.alpha_rad);
  // Rz(θ)·Tz(d)·Tx(a)·Rx(α), multiplied out; set() takes rows.
  return out.set(
    ct, -st * ca, st * sa, link.a_m * ct,
    st, ct * ca, -ct * sa, link.a_m * st,
    0, sa, ca, link.d_m,
    0, 0, 0, 1,
  );
}

// base_T_link for links 0 (identity) to 6 (the can's base), written into
// `frames` (seven THREE.Matrix4, reused: nothing is allocated per call).
export function armFrames(links, q_rad, frames = Array.from({ length: ARM_JOINTS + 1 }, () => new THREE.Matrix4())) {
  frames[0].identity();
  for (let i = 0; i < ARM_JOINTS; i += 1) {
    frames[i + 1].multiplyMatrices(frames[i], linkTransform(links[i], q_rad[i], scratch));
  }
  return frames;
}
