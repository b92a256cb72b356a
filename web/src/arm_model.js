import * as THREE from 'three';
import { ARM_JOINTS, armFrames } from './arm_kinematics.js';
import { worldFromRobot } from './frames.js';

// The catching arm drawn link by link from its joint angles: the scene's
// Denavit–Hartenberg table (arm_kinematics.js) gives every link's frame, a
// cylinder joins consecutive joint origins (a link with both a d and an a
// offset gets one for each), a sphere marks each joint, and an open can sits
// on the tool frame. The can turns green while automatic catching moves the
// arm and the operator has been told it will (informed mode, thesis §4.6).
// update() allocates nothing.

const LINK_RADIUS_M = 0.035;
const JOINT_RADIUS_M = 0.05;
const BASE_RADIUS_M = 0.09;
const LINK_COLOUR = 0xc9d2dc;
const JOINT_COLOUR = 0x56606c;
export const CAN_COLOUR = 0x4f8fd6;
export const CAN_ASSISTED_COLOUR = 0x5ee05a;
const SEGMENTS = 2 * ARM_JOINTS; // at most two per link: along d, then along a

const UP = new THREE.Vector3(0, 1, 0);

export class ArmModel {
  constructor(arm) {
    this.arm = arm;
    this.group = new THREE.Group();
    // Floor frame (x, y, z up) to three.js (X, Y up, Z = -y): mount position
    // and heading, then the base frame's z up as three's Y.
    worldFromRobot(arm.base.x_m, arm.base.y_m, this.group.position);
    this.group.position.y = arm.base.z_m;
    this.group.rotation.y = arm.base.heading_rad;
    this.base = new THREE.Group();
    this.base.rotation.x = -Math.PI / 2;
    this.group.add(this.base);

    const linkMaterial = new THREE.MeshStandardMaterial({ color: LINK_COLOUR, roughness: 0.45, metalness: 0.3 });
    const jointMaterial = new THREE.MeshStandardMaterial({ color: JOINT_COLOUR, roughness: 0.6 });
    this.canMaterial = new THREE.MeshStandardMaterial({ color: CAN_COLOUR, roughness: 0.5, side: THREE.DoubleSide });
    const unitCylinder = new THREE.CylinderGeometry(LINK_RADIUS_M, LINK_RADIUS_M, 1, 20);
    unitCylinder.translate(0, 0.5, 0); // from its base along +Y, so scale.y is its length
    this.segments = Array.from({ length: SEGMENTS }, () => {
      const mesh = new THREE.Mesh(unitCylinder, linkMaterial);
      this.base.add(mesh);
      return mesh;
    });
    const sphere = new THREE.SphereGeometry(JOINT_RADIUS_M, 20, 12);
    this.joints = Array.from({ length: ARM_JOINTS }, () => {
      const mesh = new THREE.Mesh(sphere, jointMaterial);
      this.base.add(mesh);
      return mesh;
    });
    const pedestal = new THREE.Mesh(new THREE.CylinderGeometry(BASE_RADIUS_M, BASE_RADIUS_M * 1.2, 0.06, 28), jointMaterial);
    pedestal.rotation.x = Math.PI / 2; // its axis along the base frame's z
    pedestal.position.z = 0.03;
    this.base.add(pedestal);

    // The can: a tube from the tool frame's origin along its z, closed at the bottom.
    const { radius_m, depth_m } = arm.can;
    this.can = new THREE.Group();
    const tube = new THREE.Mesh(new THREE.CylinderGeometry(radius_m, radius_m, depth_m, 28, 1, true), this.canMaterial);
    tube.rotation.x = Math.PI / 2;
    tube.position.z = depth_m / 2;
    const bottom = new THREE.Mesh(new THREE.CircleGeometry(radius_m, 28), this.canMaterial);
    this.can.add(tube, bottom);
    this.can.matrixAutoUpdate = false;
    this.base.add(this.can);

    this.frames = Array.from({ length: ARM_JOINTS + 1 }, () => new THREE.Matrix4());
    this.from = new THREE.Vector3();
    this.corner = new THREE.Vector3();
    this.to = new THREE.Vector3();
    this.axis = new THREE.Vector3();
    this.step = new THREE.Vector3();
    this.assistedShown = false;
    this.dimmed = false;
    this.joints_rad = [...arm.home_rad];
    this.update(arm.home_rad, false);
  }

  // Joint angles [rad] and whether the can shows automatic control.
  update(joints_rad, assistedShown) {
    for (let i = 0; i < ARM_JOINTS; i += 1) this.joints_rad[i] = joints_rad[i];
    const frames = armFrames(this.arm.links, joints_rad, this.frames);
    let used = 0;
    for (let i = 0; i < ARM_JOINTS; i += 1) {
      this.from.setFromMatrixPosition(frames[i]);
      this.axis.setFromMatrixColumn(frames[i], 2);
      this.corner.copy(this.from).addScaledVector(this.axis, this.arm.links[i].d_m);
      this.to.setFromMatrixPosition(frames[i + 1]);
      used = this.placeSegment(used, this.from, this.corner);
      used = this.placeSegment(used, this.corner, this.to);
      this.joints[i].position.copy(this.from);
    }
    for (let k = used; k < SEGMENTS; k += 1) this.segments[k].visible = false;
    this.can.matrix.copy(frames[ARM_JOINTS]);
    this.can.matrixWorldNeedsUpdate = true;
    if (assistedShown !== this.assistedShown) {
      this.assistedShown = assistedShown;
      this.canMaterial.color.setHex(assistedShown ? CAN_ASSISTED_COLOUR : CAN_COLOUR);
    }
  }

  placeSegment(used, a, b) {
    this.step.subVectors(b, a);
    const length = this.step.length();
    if (length < 1e-6) return used;
    const mesh = this.segments[used];
    mesh.visible = true;
    mesh.position.copy(a);
    mesh.quaternion.setFromUnitVectors(UP, this.step.divideScalar(length));
    mesh.scale.set(1, length, 1);
    return used + 1;
  }

  // A stale picture: the whole arm faint, so it is not read as current.
  setDimmed(dimmed) {
    if (dimmed === this.dimmed) return;
    this.dimmed = dimmed;
    this.group.traverse((o) => {
      if (!o.material) return;
      o.material.transparent = dimmed;
      o.material.opacity = dimmed ? 0.3 : 1;
    });
  }

  // Where the can's base is, in three.js world coordinates.
  canWorldPosition(out = new THREE.Vector3()) {
    this.group.updateMatrixWorld(true);
    return out.setFromMatrixPosition(this.can.matrixWorld);
  }

  dispose() {
    this.group.removeFromParent();
    this.group.traverse((o) => {
      if (o.geometry) o.geometry.dispose();
      if (o.material) o.material.dispose();
    });
  }
}
