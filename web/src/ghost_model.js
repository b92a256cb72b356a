import * as THREE from 'three';

// The ghost: the robot where the newest measurement put it, as it arrived
// (delayed by the link), drawn as a pale outline beside the predicted robot:
// a ring on the floor, the body's edges and a heading line. Same frame as
// RobotModel (local +X forward, -Z left, Y up). Pale grey, so it is never
// mistaken for the orange robot or the furniture.

const RADIUS_M = 0.235; // just outside the robot body, so a ghost on the robot shows as an outline
const HEIGHT_M = 0.18;
const COLOUR = 0xdde4ec;

export class GhostModel {
  constructor() {
    this.group = new THREE.Group();
    this.group.name = 'ghost';
    const line = new THREE.LineBasicMaterial({ color: COLOUR, transparent: true, opacity: 0.75, depthWrite: false });
    const fill = new THREE.MeshBasicMaterial({ color: COLOUR, transparent: true, opacity: 0.28, depthWrite: false, side: THREE.DoubleSide });
    this.materials = [line, fill];

    const ring = new THREE.Mesh(new THREE.RingGeometry(RADIUS_M * 0.86, RADIUS_M * 1.06, 40), fill);
    ring.rotation.x = -Math.PI / 2;
    ring.position.y = 0.008;
    this.group.add(ring);

    const body = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.CylinderGeometry(RADIUS_M, RADIUS_M, HEIGHT_M, 32), 20), line);
    body.position.y = 0.04 + HEIGHT_M / 2;
    this.group.add(body);

    const heading = new THREE.BufferGeometry().setFromPoints([
      new THREE.Vector3(0, 0.235, 0), new THREE.Vector3(RADIUS_M + 0.14, 0.235, 0),
      new THREE.Vector3(RADIUS_M + 0.14, 0.235, 0), new THREE.Vector3(RADIUS_M + 0.04, 0.235, -0.07),
      new THREE.Vector3(RADIUS_M + 0.14, 0.235, 0), new THREE.Vector3(RADIUS_M + 0.04, 0.235, 0.07),
    ]);
    this.group.add(new THREE.LineSegments(heading, line));
    this.group.visible = false;
    this.enabled = true; // the operator's choice; shown only with a measurement too
    this.hasPose = false;
  }

  setEnabled(enabled) {
    this.enabled = enabled;
    this.group.visible = this.enabled && this.hasPose;
  }

  // world: THREE.Vector3 of the measured position; null when there is no measurement yet.
  update(world, heading_rad) {
    this.hasPose = world !== null;
    this.group.visible = this.enabled && this.hasPose;
    if (!this.hasPose) return;
    this.group.position.copy(world);
    this.group.rotation.y = heading_rad;
  }
}
