import * as THREE from 'three';
import { MAX_TRAJECTORY_SAMPLES } from './state_frame.js';

// What a catching session adds to the view (thesis §4.3, §4.8): the ball
// where it will be τv ahead, its projected trajectory as a dashed line, and
// a semi-transparent funnel through the 2σ ellipses of the position
// covariance across the trajectory, so the operator sees how far to trust
// the prediction. Positions arrive in the floor frame (x, y, z up) and are
// drawn in three.js's (X = x, Y = z, Z = -y). Buffers are sized once for
// the longest trajectory a frame may carry; update() allocates nothing.

export const BALL_COLOUR = 0xe629d8; // the thesis's magenta ball
export const TRAJECTORY_COLOUR = 0xffe7fb;
export const FUNNEL_COLOUR = 0xb56cff;
export const FUNNEL_OPACITY = 0.28;
const DEFAULT_BALL_RADIUS_M = 0.035;
const GRAVITY_MPS2 = 9.81;
export const RING_POINTS = 24;
const DASH_M = 0.08;
const GAP_M = 0.06;

function toThree(v, out, offset = 0) {
  out[offset] = v[0];
  out[offset + 1] = v[2];
  out[offset + 2] = -v[1];
}

// The ring of `RING_POINTS` points of a sample's 2σ ellipse, in the floor
// frame: centre + cos φ · a · axis_a + sin φ · b · axis_b. Pure, for tests.
export function ellipseRing(sample, out = new Float64Array(RING_POINTS * 3)) {
  const { centre_m: c, ellipse } = sample;
  const [a, b] = ellipse.semi_axes_m;
  const ua = ellipse.axis_a;
  const ub = ellipse.axis_b;
  for (let k = 0; k < RING_POINTS; k += 1) {
    const phi = (2 * Math.PI * k) / RING_POINTS;
    const ca = a * Math.cos(phi);
    const sb = b * Math.sin(phi);
    for (let j = 0; j < 3; j += 1) out[3 * k + j] = c[j] + ca * ua[j] + sb * ub[j];
  }
  return out;
}

export class CatchingView {
  constructor() {
    this.group = new THREE.Group();
    this.ball = new THREE.Mesh(
      new THREE.SphereGeometry(1, 24, 16),
      new THREE.MeshStandardMaterial({ color: BALL_COLOUR, roughness: 0.35, emissive: BALL_COLOUR, emissiveIntensity: 0.25 }),
    );
    this.ball.visible = false;

    this.linePositions = new Float32Array(MAX_TRAJECTORY_SAMPLES * 3);
    this.lineDistances = new Float32Array(MAX_TRAJECTORY_SAMPLES);
    const lineGeometry = new THREE.BufferGeometry();
    lineGeometry.setAttribute('position', new THREE.BufferAttribute(this.linePositions, 3).setUsage(THREE.DynamicDrawUsage));
    lineGeometry.setAttribute('lineDistance', new THREE.BufferAttribute(this.lineDistances, 1).setUsage(THREE.DynamicDrawUsage));
    this.line = new THREE.Line(lineGeometry, new THREE.LineDashedMaterial({ color: TRAJECTORY_COLOUR, dashSize: DASH_M, gapSize: GAP_M }));
    this.line.frustumCulled = false;
    this.line.visible = false;

    this.funnelPositions = new Float32Array(MAX_TRAJECTORY_SAMPLES * RING_POINTS * 3);
    const funnelGeometry = new THREE.BufferGeometry();
    funnelGeometry.setAttribute('position', new THREE.BufferAttribute(this.funnelPositions, 3).setUsage(THREE.DynamicDrawUsage));
    funnelGeometry.setIndex(funnelIndex());
    this.funnel = new THREE.Mesh(funnelGeometry, new THREE.MeshBasicMaterial({
      color: FUNNEL_COLOUR, transparent: true, opacity: FUNNEL_OPACITY, side: THREE.DoubleSide, depthWrite: false,
    }));
    this.funnel.frustumCulled = false;
    this.funnel.renderOrder = 1; // after the opaque room, so it blends over it
    this.funnel.visible = false;
    this.ring = new Float64Array(RING_POINTS * 3);
    this.group.add(this.ball, this.line, this.funnel);
    this.samplesShown = 0;
    // What a study's protocol lets its subject see (SceneView.setDisplay).
    this.allowed = { ball: true, trajectory: true, funnel: true };
  }

  // catching: a state frame's catching block (state_frame.js), or
  // undefined; carry_s: how long ago that frame came, for which a ball in
  // flight is carried on (velocity and gravity; drag is negligible so briefly).
  update(catching, carry_s = 0) {
    const ball = catching?.ball ?? null;
    this.ball.visible = ball !== null && this.allowed.ball;
    if (ball) {
      const t = ball.in_flight ? carry_s : 0;
      const [x, y, z] = ball.position_m;
      const [vx, vy, vz] = ball.velocity_mps;
      this.ball.position.set(x + vx * t, z + vz * t - 0.5 * GRAVITY_MPS2 * t * t, -(y + vy * t));
      this.ball.scale.setScalar(ball.radius_m ?? DEFAULT_BALL_RADIUS_M);
    }
    const samples = catching?.trajectory ?? null;
    const n = samples ? samples.length : 0;
    this.samplesShown = n >= 2 ? n : 0;
    this.line.visible = this.samplesShown > 0 && this.allowed.trajectory;
    this.funnel.visible = this.samplesShown > 0 && this.allowed.funnel;
    if (!this.samplesShown) return;
    let travelled = 0;
    for (let i = 0; i < n; i += 1) {
      const c = samples[i].centre_m;
      toThree(c, this.linePositions, 3 * i);
      if (i > 0) {
        const p = samples[i - 1].centre_m;
        travelled += Math.hypot(c[0] - p[0], c[1] - p[1], c[2] - p[2]);
      }
      this.lineDistances[i] = travelled;
      ellipseRing(samples[i], this.ring);
      for (let k = 0; k < RING_POINTS; k += 1) {
        const at = 3 * (i * RING_POINTS + k);
        this.funnelPositions[at] = this.ring[3 * k];
        this.funnelPositions[at + 1] = this.ring[3 * k + 2];
        this.funnelPositions[at + 2] = -this.ring[3 * k + 1];
      }
    }
    const line = this.line.geometry;
    line.attributes.position.needsUpdate = true;
    line.attributes.lineDistance.needsUpdate = true;
    line.setDrawRange(0, n);
    const funnel = this.funnel.geometry;
    funnel.attributes.position.needsUpdate = true;
    funnel.setDrawRange(0, (n - 1) * RING_POINTS * 6);
  }
}

// Two triangles between each pair of neighbouring points of consecutive rings.
function funnelIndex() {
  const index = new Uint32Array((MAX_TRAJECTORY_SAMPLES - 1) * RING_POINTS * 6);
  let o = 0;
  for (let i = 0; i + 1 < MAX_TRAJECTORY_SAMPLES; i += 1) {
    for (let k = 0; k < RING_POINTS; k += 1) {
      const a = i * RING_POINTS + k;
      const b = i * RING_POINTS + ((k + 1) % RING_POINTS);
      const c = a + RING_POINTS;
      const d = b + RING_POINTS;
      index.set([a, c, b, b, c, d], o);
      o += 6;
    }
  }
  return new THREE.BufferAttribute(index, 1);
}
