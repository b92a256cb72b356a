import * as THREE from 'three';

// The path the robot has driven, as reported by the server, kept as a fixed
// ring of floor points so a long session never grows memory.

const CAPACITY = 4000;
const MIN_STEP_M = 0.04;
const HEIGHT_M = 0.004;

export class PathTrail {
  constructor() {
    this.positions = new Float32Array(CAPACITY * 3);
    this.count = 0;
    this.last = new THREE.Vector3(Infinity, 0, Infinity);
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(this.positions, 3));
    geometry.setDrawRange(0, 0);
    this.line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0x8fe3ff, transparent: true, opacity: 0.7 }));
    this.line.frustumCulled = false;
  }

  // Forgets the path (another session's robot starts elsewhere).
  clear() {
    this.count = 0;
    this.last.set(Infinity, 0, Infinity);
    this.line.geometry.setDrawRange(0, 0);
  }

  add(world) {
    if (world.distanceTo(this.last) < MIN_STEP_M) return;
    this.last.copy(world);
    if (this.count === CAPACITY) {
      // Drop the oldest half at once, so shifting happens rarely.
      this.positions.copyWithin(0, (CAPACITY / 2) * 3);
      this.count = CAPACITY / 2;
    }
    const o = this.count * 3;
    this.positions[o] = world.x;
    this.positions[o + 1] = HEIGHT_M;
    this.positions[o + 2] = world.z;
    this.count += 1;
    const geometry = this.line.geometry;
    geometry.setDrawRange(0, this.count);
    geometry.attributes.position.needsUpdate = true;
  }
}
