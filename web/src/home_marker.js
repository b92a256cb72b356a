import * as THREE from 'three';

// Where the can is brought before each throw (thesis §4.6: "a home position
// that the end-effector must be brought to before each throw"): a yellow
// ring about the can's base at the arm's home pose, level with the floor, so
// the can at home sits inside it. Yellow: no other thing in the room is, and
// it is none of the can's blue, the takeover green or the ball's magenta.

export const HOME_MARKER_COLOUR = 0xffd24a;
const RING_GAP_M = 0.025; // between the can's wall and the ring
const TUBE_M = 0.008;

export class HomeMarker {
  constructor() {
    this.group = new THREE.Group();
    this.material = new THREE.MeshBasicMaterial({ color: HOME_MARKER_COLOUR });
    this.ring = new THREE.Mesh(new THREE.TorusGeometry(0.07, TUBE_M, 10, 48), this.material);
    this.ring.rotation.x = Math.PI / 2; // three's torus lies in XY; the floor is XZ
    this.group.add(this.ring);
    this.group.visible = false;
    this.placed = false;
    this.allowed = true;
  }

  // home_m: the can's base at home, floor frame (x, y, z up) [m], or null;
  // canRadius_m: the can's, for the ring's size.
  place(home_m, canRadius_m = 0.045) {
    this.placed = home_m !== null;
    if (this.placed) {
      this.group.position.set(home_m[0], home_m[2], -home_m[1]);
      // A new scene only (not per frame): the ring sized to this arm's can.
      this.ring.geometry.dispose();
      this.ring.geometry = new THREE.TorusGeometry(canRadius_m + RING_GAP_M, TUBE_M, 10, 48);
    }
    this.group.visible = this.placed && this.allowed;
  }

  setAllowed(allowed) {
    this.allowed = allowed;
    this.group.visible = this.placed && allowed;
  }

  dispose() {
    this.ring.geometry.dispose();
    this.material.dispose();
  }
}
