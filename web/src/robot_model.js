import * as THREE from 'three';

// A simple differential-drive robot built in its own frame: local +X forward,
// -Z to the robot's left, Y up; dimensions in metres.

const BODY_RADIUS_M = 0.22;
const WHEEL_RADIUS_M = 0.08;
const WHEEL_WIDTH_M = 0.045;
const TRACK_M = 0.5; // distance between the wheel centres

export class RobotModel {
  constructor() {
    this.group = new THREE.Group();
    this.wheels = [];
    this.buildBody();
    this.buildWheels();
    this.buildHeadingMarker();
    this.dimmed = false;
  }

  // A stale picture (no state frame for a while) shows the robot faded and
  // grey, so an old pose is never taken for the current one.
  setDimmed(dimmed) {
    if (dimmed === this.dimmed) return;
    this.dimmed = dimmed;
    this.group.traverse((object) => {
      const material = object.material;
      if (!material) return;
      if (!material.userData.normal) {
        material.userData.normal = {
          transparent: material.transparent,
          opacity: material.opacity,
          color: material.color ? material.color.getHex() : null,
        };
      }
      const normal = material.userData.normal;
      material.transparent = dimmed || normal.transparent;
      material.opacity = dimmed ? normal.opacity * 0.35 : normal.opacity;
      if (material.color && normal.color !== null) {
        if (dimmed) {
          const grey = material.color.setHex(normal.color).getHSL({ h: 0, s: 0, l: 0 }).l;
          material.color.setHSL(0, 0, grey);
        } else {
          material.color.setHex(normal.color);
        }
      }
      material.needsUpdate = true;
    });
  }

  buildBody() {
    const bodyMaterial = new THREE.MeshStandardMaterial({ color: 0xf28a2e, roughness: 0.55, metalness: 0.1 });
    const body = new THREE.Mesh(new THREE.CylinderGeometry(BODY_RADIUS_M, BODY_RADIUS_M, 0.16, 40), bodyMaterial);
    body.position.y = 0.04 + 0.08;
    this.group.add(body);

    const deck = new THREE.Mesh(
      new THREE.CylinderGeometry(BODY_RADIUS_M * 0.92, BODY_RADIUS_M * 0.92, 0.02, 40),
      new THREE.MeshStandardMaterial({ color: 0x2b313b, roughness: 0.8 }),
    );
    deck.position.y = 0.21;
    this.group.add(deck);

    // A sensor mast at the front makes the robot's facing readable from afar.
    const mast = new THREE.Mesh(
      new THREE.BoxGeometry(0.06, 0.16, 0.1),
      new THREE.MeshStandardMaterial({ color: 0x56606e, roughness: 0.6 }),
    );
    mast.position.set(0.16, 0.3, 0);
    this.group.add(mast);
    const lens = new THREE.Mesh(
      new THREE.BoxGeometry(0.012, 0.05, 0.08),
      new THREE.MeshStandardMaterial({ color: 0x35c8ff, emissive: 0x1a7fa8, roughness: 0.3 }),
    );
    lens.position.set(0.196, 0.33, 0);
    this.group.add(lens);

    const caster = new THREE.Mesh(
      new THREE.SphereGeometry(0.035, 16, 12),
      new THREE.MeshStandardMaterial({ color: 0x1d2127, roughness: 0.7 }),
    );
    caster.position.set(-0.16, 0.035, 0);
    this.group.add(caster);

    // A dark disc stands in for a shadow: real shadow maps are costly on
    // software WebGL, and the disc is enough to sit the robot on the floor.
    const shadow = new THREE.Mesh(
      new THREE.CircleGeometry(BODY_RADIUS_M * 1.35, 40),
      new THREE.MeshBasicMaterial({ color: 0x000000, transparent: true, opacity: 0.35, depthWrite: false }),
    );
    shadow.rotation.x = -Math.PI / 2;
    shadow.position.y = 0.003;
    this.group.add(shadow);
  }

  buildWheels() {
    const tyre = new THREE.MeshStandardMaterial({ color: 0x181b20, roughness: 0.9 });
    const hub = new THREE.MeshStandardMaterial({ color: 0xd7dde5, roughness: 0.4, metalness: 0.3 });
    for (const side of [-1, 1]) {
      const wheel = new THREE.Group();
      const tyreMesh = new THREE.Mesh(new THREE.CylinderGeometry(WHEEL_RADIUS_M, WHEEL_RADIUS_M, WHEEL_WIDTH_M, 28), tyre);
      tyreMesh.rotation.x = Math.PI / 2; // cylinder axis from Y to the axle (Z)
      wheel.add(tyreMesh);
      // An off-centre spoke on the outer face shows the wheel turning.
      const spoke = new THREE.Mesh(new THREE.BoxGeometry(WHEEL_RADIUS_M * 1.5, 0.018, 0.004), hub);
      spoke.position.z = side * (WHEEL_WIDTH_M / 2 + 0.002);
      wheel.add(spoke);
      wheel.position.set(0, WHEEL_RADIUS_M, side * (TRACK_M / 2));
      this.group.add(wheel);
      // Local -Z is the robot's left, so side -1 is the left wheel.
      this.wheels.push({ mesh: wheel, lateral_m: -side * (TRACK_M / 2) });
    }
  }

  // A flat arrow on the deck, pointing forward, readable from the chase camera.
  buildHeadingMarker() {
    const shape = new THREE.Shape();
    shape.moveTo(0.17, 0);
    shape.lineTo(0.02, 0.1);
    shape.lineTo(0.02, 0.04);
    shape.lineTo(-0.13, 0.04);
    shape.lineTo(-0.13, -0.04);
    shape.lineTo(0.02, -0.04);
    shape.lineTo(0.02, -0.1);
    shape.closePath();
    const arrow = new THREE.Mesh(
      new THREE.ShapeGeometry(shape),
      new THREE.MeshStandardMaterial({ color: 0x35c8ff, emissive: 0x145e7d, roughness: 0.4 }),
    );
    arrow.rotation.x = -Math.PI / 2; // shape's XY plane onto the floor plane, +Y of the shape to -Z (left)
    arrow.position.y = 0.222;
    this.group.add(arrow);
  }

  // Places the model at a robot pose and spins the wheels for the motion over
  // dt [s] at speed v [m/s] and turn rate omega [rad/s].
  update(world, heading_rad, speed_mps, turn_rate_radps, dt_s) {
    this.group.position.copy(world);
    this.group.rotation.y = heading_rad;
    for (const wheel of this.wheels) {
      const rim_mps = speed_mps - turn_rate_radps * wheel.lateral_m;
      // Rolling without slip towards +X turns the wheel negatively about +Z.
      wheel.mesh.rotation.z -= (rim_mps * dt_s) / WHEEL_RADIUS_M;
    }
  }
}
