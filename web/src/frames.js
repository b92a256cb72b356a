import * as THREE from 'three';

// Robot floor frame (x forward, y left, heading counter-clockwise about z-up) to
// three.js world (X = x, Y up, Z = -y). A rotation of `heading` about +Y then
// turns local +X into the robot's forward direction.
export function worldFromRobot(x_m, y_m, out = new THREE.Vector3()) {
  return out.set(x_m, 0, -y_m);
}

// A THREE.Shape drawn in robot floor coordinates (shape x = x, shape y = y)
// and extruded along its +z becomes, turned -90° about X, X = x, Y = z (up),
// Z = -y: the same mapping as worldFromRobot, with the extrusion as height.
export function layOnFloor(object3d) {
  object3d.rotation.set(-Math.PI / 2, 0, 0);
  return object3d;
}

// Smallest signed difference a - b of two angles [rad], in (-pi, pi].
export function angleDifference(a, b) {
  const d = (a - b) % (2 * Math.PI);
  if (d > Math.PI) return d - 2 * Math.PI;
  if (d <= -Math.PI) return d + 2 * Math.PI;
  return d;
}
