import * as THREE from 'three';

// The floor: a plane with a fine 1 m grid and brighter 5 m lines. Lines are
// built from 1 m pieces rather than one segment per line (as THREE.GridHelper
// does) because software WebGL (SwiftShader, used headless) drops a whole line
// segment when one end lies behind the camera, which a chase camera always has.

const FLOOR_COLOUR = 0x2a3646;
const FINE_COLOUR = 0x4b5b70;
const MAJOR_COLOUR = 0x8fa3bb;

function gridLines(size_m, spacing_m, piece_m, height_m, colour) {
  const half = size_m / 2;
  const lines = Math.round(size_m / spacing_m) + 1;
  const pieces = Math.round(size_m / piece_m);
  const positions = new Float32Array(lines * pieces * 2 * 2 * 3);
  let o = 0;
  const put = (x, z) => {
    positions[o] = x;
    positions[o + 1] = height_m;
    positions[o + 2] = z;
    o += 3;
  };
  for (let i = 0; i < lines; i += 1) {
    const across = -half + i * spacing_m;
    for (let j = 0; j < pieces; j += 1) {
      const a = -half + j * piece_m;
      const b = a + piece_m;
      put(across, a); put(across, b); // line along Z
      put(a, across); put(b, across); // line along X
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: colour }));
}

export class FloorGrid {
  constructor({ size_m = 60, cell_m = 1, major_m = 5 } = {}) {
    this.major_m = major_m;
    this.group = new THREE.Group();
    const plane = new THREE.Mesh(
      new THREE.PlaneGeometry(size_m, size_m),
      // Pushed back in depth so a room's floor 1 mm above it never flickers through.
      new THREE.MeshStandardMaterial({ color: FLOOR_COLOUR, roughness: 0.95, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 4 }),
    );
    plane.rotation.x = -Math.PI / 2;
    plane.position.y = -0.002;
    this.group.add(plane);
    this.group.add(gridLines(size_m, cell_m, cell_m, 0.001, FINE_COLOUR));
    this.group.add(gridLines(size_m, major_m, cell_m, 0.002, MAJOR_COLOUR));
  }

  // The floor follows the robot in whole major cells, so it never runs out
  // and its lines never appear to slide.
  centreOn(world) {
    const m = this.major_m;
    this.group.position.set(Math.round(world.x / m) * m, 0, Math.round(world.z / m) * m);
  }
}
