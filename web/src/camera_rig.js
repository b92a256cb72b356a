import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { angleDifference } from './frames.js';

// Moves the console's one camera. 'chase' (the default): behind and above the
// robot, the position following it rigidly and the heading easing towards
// the robot's, so turns read as turns rather than a spinning world. 'orbit':
// three's OrbitControls on the canvas (drag to turn about the robot, wheel to
// zoom, right-drag to pan), and the whole view travels with the robot.

export const CameraModes = Object.freeze({ chase: 'chase', orbit: 'orbit' });

// Behind and above a driving robot, looking a little ahead of it.
const DRIVE_VIEW = Object.freeze({ back_m: 3.2, up_m: 1.9, lookAhead_m: 1.4, lookHeight_m: 0.2 });
const CAMERA_TURN_RATE_PER_S = 3.0; // how fast the chase camera swings behind a turning robot

export class CameraRig {
  constructor(camera, domElement) {
    this.camera = camera;
    this.domElement = domElement;
    this.mode = CameraModes.chase;
    this.view = DRIVE_VIEW;
    this.heading = 0;
    this.started = false;
    this.forward = new THREE.Vector3();
    this.lookTarget = new THREE.Vector3();
    this.followed = new THREE.Vector3(); // where the robot was at the last orbit update
    this.shift = new THREE.Vector3();
    this.controls = null; // made on first use: it takes over the canvas's pointer events
  }

  // Where the chase camera sits relative to what it follows:
  // {back_m, up_m, lookAhead_m, lookHeight_m}; null for the driving view.
  setProfile(view) {
    this.view = view ?? DRIVE_VIEW;
  }

  // Starts the chase camera straight behind the robot.
  aim(heading_rad) {
    this.heading = heading_rad;
    this.started = true;
  }

  setMode(mode, robotWorld) {
    if (!Object.values(CameraModes).includes(mode) || mode === this.mode) return;
    this.mode = mode;
    if (mode === CameraModes.orbit) {
      if (!this.controls) {
        this.controls = new OrbitControls(this.camera, this.domElement);
        this.controls.enableDamping = true;
        this.controls.dampingFactor = 0.15;
        this.controls.minDistance = 0.6;
        this.controls.maxDistance = 25;
        this.controls.maxPolarAngle = Math.PI * 0.49; // stays above the floor
      }
      // Start orbiting from where the chase camera is, about the robot.
      this.controls.target.copy(robotWorld);
      this.controls.target.y = this.view.lookHeight_m;
      this.followed.copy(robotWorld);
      this.controls.enabled = true;
      this.controls.update();
    } else if (this.controls) {
      this.controls.enabled = false;
    }
  }

  // robotWorld: the drawn robot's position (THREE.Vector3); heading_rad its heading.
  update(robotWorld, heading_rad, dt_s) {
    if (this.mode === CameraModes.orbit) this.orbit(robotWorld);
    else this.chase(robotWorld, heading_rad, dt_s);
    return this.lookTarget;
  }

  chase(robotWorld, heading_rad, dt_s) {
    const blend = 1 - Math.exp(-CAMERA_TURN_RATE_PER_S * dt_s);
    this.heading += angleDifference(heading_rad, this.heading) * blend;
    this.forward.set(Math.cos(this.heading), 0, -Math.sin(this.heading));
    this.camera.position.copy(robotWorld).addScaledVector(this.forward, -this.view.back_m);
    this.camera.position.y = this.view.up_m;
    this.lookTarget.copy(robotWorld).addScaledVector(this.forward, this.view.lookAhead_m);
    this.lookTarget.y = this.view.lookHeight_m;
    this.camera.lookAt(this.lookTarget);
  }

  // The operator's view about the robot is kept; robot motion carries it along.
  orbit(robotWorld) {
    this.shift.subVectors(robotWorld, this.followed);
    this.shift.y = 0;
    this.followed.copy(robotWorld);
    this.camera.position.add(this.shift);
    this.controls.target.add(this.shift);
    this.controls.update();
    this.lookTarget.copy(this.controls.target);
    // Chase resumes behind the robot's current heading when orbit ends.
  }
}
