import * as THREE from 'three';

// The arc the robot would drive under the command the server is executing,
// drawn on the floor in the robot's frame: a constant-curvature path whose
// length grows with speed (how far the robot gets in LOOKAHEAD_S).

const SEGMENTS = 48;
const LOOKAHEAD_S = 2.0;
const WIDTH_M = 0.07;
const HEIGHT_M = 0.006; // just above the grid so the ribbon never flickers into it

export class CommandArc {
  constructor() {
    this.positions = new Float32Array((SEGMENTS + 1) * 2 * 3);
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(this.positions, 3));
    const index = [];
    for (let i = 0; i < SEGMENTS; i += 1) {
      const a = 2 * i;
      index.push(a, a + 1, a + 2, a + 1, a + 3, a + 2);
    }
    geometry.setIndex(index);
    this.mesh = new THREE.Mesh(
      geometry,
      new THREE.MeshBasicMaterial({ color: 0x35c8ff, transparent: true, opacity: 0.55, side: THREE.DoubleSide, depthWrite: false }),
    );
    this.mesh.frustumCulled = false; // the bounds change every frame
    this.mesh.visible = false;
  }

  // Rewrites the ribbon in place (no allocation per frame).
  update(speed_mps, curvature_per_m) {
    const length = speed_mps * LOOKAHEAD_S; // negative when reversing
    this.mesh.visible = Math.abs(length) > 0.02;
    if (!this.mesh.visible) return;
    const k = curvature_per_m;
    for (let i = 0; i <= SEGMENTS; i += 1) {
      const s = (length * i) / SEGMENTS;
      const turn = k * s;
      // Point on the arc in robot floor coordinates, and its left normal.
      const x = Math.abs(k) < 1e-6 ? s : Math.sin(turn) / k;
      const y = Math.abs(k) < 1e-6 ? 0 : (1 - Math.cos(turn)) / k;
      const nx = -Math.sin(turn);
      const ny = Math.cos(turn);
      for (const [j, side] of [[0, 1], [1, -1]]) {
        const o = (2 * i + j) * 3;
        this.positions[o] = x + (side * nx * WIDTH_M) / 2;
        this.positions[o + 1] = HEIGHT_M;
        this.positions[o + 2] = -(y + (side * ny * WIDTH_M) / 2); // robot y left -> local -Z
      }
    }
    this.mesh.geometry.attributes.position.needsUpdate = true;
  }
}
