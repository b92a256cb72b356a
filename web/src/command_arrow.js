import * as THREE from 'three';

// The command the server is executing, drawn on the floor in the robot's
// frame as an arrow: for an arc command a ribbon along the constant-curvature
// path, as long as the robot gets in LOOKAHEAD_S at the commanded speed
// (so its length is proportional to the speed, backwards when reversing), with
// a head at the end; for a spin (turning on the spot) a curved arrow around
// the robot whose sweep is proportional to the turn rate, head in the turning
// direction. Robot floor coordinates: x forward, y left (local -Z).

const SEGMENTS = 48;
const LOOKAHEAD_S = 2.0;
const WIDTH_M = 0.07;
const HEAD_LENGTH_M = 0.2;
const HEAD_WIDTH_M = 0.22;
const HEIGHT_M = 0.006; // just above the grid so the ribbon never flickers into it
const MIN_LENGTH_M = 0.02;
const SPIN_RADIUS_M = 0.42;
const MAX_SPIN_SWEEP_RAD = 1.75 * Math.PI;
const MIN_SPIN_RATE_RADPS = 0.02;

export class CommandArrow {
  constructor() {
    const vertices = (SEGMENTS + 1) * 2 + 3;
    this.positions = new Float32Array(vertices * 3);
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(this.positions, 3));
    const index = [];
    for (let i = 0; i < SEGMENTS; i += 1) {
      const a = 2 * i;
      index.push(a, a + 1, a + 2, a + 1, a + 3, a + 2);
    }
    const head = (SEGMENTS + 1) * 2;
    index.push(head, head + 1, head + 2);
    geometry.setIndex(index);
    this.mesh = new THREE.Mesh(
      geometry,
      new THREE.MeshBasicMaterial({ color: 0x35c8ff, transparent: true, opacity: 0.6, side: THREE.DoubleSide, depthWrite: false }),
    );
    this.mesh.name = 'command-arrow';
    this.mesh.frustumCulled = false; // the bounds change every frame
    this.mesh.visible = false;
    // What is drawn, in robot floor coordinates, for tests and debugging.
    this.shown = { kind: 'none', length_m: 0, tip: [0, 0], direction_rad: 0 };
    this.point = { x: 0, y: 0, angle: 0 };
    this.base = { x: 0, y: 0, angle: 0 };
    this.length = 0;
    this.curvature = 0;
    this.sweep = 0;
  }

  // command: {mode?, speed_mps, curvature_per_m, turn_rate_radps?}. Rewrites
  // the arrow in place (no allocation per frame).
  update(command) {
    if (command.mode === 'spin') {
      const rate = command.turn_rate_radps ?? 0;
      if (Math.abs(rate) < MIN_SPIN_RATE_RADPS) return this.hide();
      this.sweep = Math.sign(rate) * Math.min(MAX_SPIN_SWEEP_RAD, Math.abs(rate) * LOOKAHEAD_S);
      return this.draw('spin', Math.abs(this.sweep) * SPIN_RADIUS_M);
    }
    this.length = command.speed_mps * LOOKAHEAD_S; // negative when reversing
    if (Math.abs(this.length) < MIN_LENGTH_M) return this.hide();
    this.curvature = command.curvature_per_m;
    return this.draw('arc', Math.abs(this.length));
  }

  hide() {
    this.mesh.visible = false;
    this.shown.kind = 'none';
    this.shown.length_m = 0;
  }

  // Point at arc length s (signed) along a path of curvature k from the
  // robot, and the direction of travel there (backwards for s < 0).
  arcPoint(s, k, p) {
    const turn = k * s;
    p.x = Math.abs(k) < 1e-6 ? s : Math.sin(turn) / k;
    p.y = Math.abs(k) < 1e-6 ? 0 : (1 - Math.cos(turn)) / k;
    p.angle = turn + (s < 0 ? Math.PI : 0);
  }

  // Point on the circle around the robot, starting behind it, after the
  // fraction u of the sweep (positive: counter-clockwise, a left turn).
  spinPoint(u, sweep, p) {
    const a = Math.PI + u * sweep;
    p.x = SPIN_RADIUS_M * Math.cos(a);
    p.y = SPIN_RADIUS_M * Math.sin(a);
    p.angle = a + Math.sign(sweep) * (Math.PI / 2);
  }

  // The point at the fraction u in [0, 1] of the path being drawn.
  pointAt(kind, u, p) {
    if (kind === 'spin') this.spinPoint(u, this.sweep, p);
    else this.arcPoint(u * this.length, this.curvature, p);
  }

  // The ribbon along a path of length totalLength stops where the head begins.
  draw(kind, totalLength) {
    const p = this.point;
    const base = this.base;
    const head = Math.min(HEAD_LENGTH_M, totalLength * 0.6);
    const bodyEnd = (totalLength - head) / totalLength;
    for (let i = 0; i <= SEGMENTS; i += 1) {
      this.pointAt(kind, (bodyEnd * i) / SEGMENTS, p);
      // The ribbon's left normal in robot floor coordinates, from the direction of travel.
      const nx = -Math.sin(p.angle);
      const ny = Math.cos(p.angle);
      this.put(2 * i, p.x + (nx * WIDTH_M) / 2, p.y + (ny * WIDTH_M) / 2);
      this.put(2 * i + 1, p.x - (nx * WIDTH_M) / 2, p.y - (ny * WIDTH_M) / 2);
    }
    // The head: a triangle from the end of the ribbon to the tip.
    this.pointAt(kind, bodyEnd, base);
    this.pointAt(kind, 1, p);
    const width = HEAD_WIDTH_M * (head / HEAD_LENGTH_M);
    const nx = -Math.sin(base.angle);
    const ny = Math.cos(base.angle);
    const h = (SEGMENTS + 1) * 2;
    this.put(h, base.x + (nx * width) / 2, base.y + (ny * width) / 2);
    this.put(h + 1, base.x - (nx * width) / 2, base.y - (ny * width) / 2);
    this.put(h + 2, p.x, p.y);
    this.mesh.geometry.attributes.position.needsUpdate = true;
    this.mesh.visible = true;
    this.shown.kind = kind;
    this.shown.length_m = totalLength;
    this.shown.tip[0] = p.x;
    this.shown.tip[1] = p.y;
    this.shown.direction_rad = Math.atan2(p.y - base.y, p.x - base.x);
  }

  // Vertex i at robot floor (x, y): local X = x, Z = -y.
  put(i, x, y) {
    const o = i * 3;
    this.positions[o] = x;
    this.positions[o + 1] = HEIGHT_M;
    this.positions[o + 2] = -y;
  }
}
