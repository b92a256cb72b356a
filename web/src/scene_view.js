import * as THREE from 'three';
import { CommandArc } from './command_arc.js';
import { FloorGrid } from './floor_grid.js';
import { angleDifference, worldFromRobot } from './frames.js';
import { PathTrail } from './path_trail.js';
import { RobotModel } from './robot_model.js';
import { WorldModel } from './world_model.js';

// The 3D view: floor grid, the room and its things when the server has a map,
// the robot at the pose the server reports, the arc of the executing command,
// the driven path, and a chase camera behind the robot.

const BACKGROUND = 0x16202c;
const CAMERA_BACK_M = 3.2;
const CAMERA_UP_M = 1.9;
const LOOK_AHEAD_M = 1.4;
const CAMERA_TURN_RATE_PER_S = 3.0; // how fast the camera swings behind a turning robot

// Marks the world origin (where a session starts) with short x (red) and
// y (green) arrows in robot-frame directions.
function makeOriginMarker() {
  const marker = new THREE.Group();
  const arrows = [
    [new THREE.Vector3(1, 0, 0), 0xff5a5a],
    [new THREE.Vector3(0, 0, -1), 0x3ddc84], // robot +y (left) is world -Z
  ];
  for (const [dir, color] of arrows) {
    marker.add(new THREE.ArrowHelper(dir, new THREE.Vector3(0, 0.01, 0), 0.8, color, 0.18, 0.1));
  }
  return marker;
}

export class SceneView {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    container.appendChild(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(BACKGROUND);
    this.scene.fog = new THREE.Fog(BACKGROUND, 14, 30); // hides the grid's edge
    this.camera = new THREE.PerspectiveCamera(55, 1, 0.05, 80);

    this.scene.add(new THREE.HemisphereLight(0xdfe9ff, 0x2a3340, 1.5));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(2, 10, 3);
    this.scene.add(sun);
    // A fill light from the camera keeps the side of the robot that the
    // operator sees lit, whichever way it faces under the fixed sun.
    this.fill = new THREE.DirectionalLight(0xffffff, 1.1);
    this.scene.add(this.fill, this.fill.target);

    this.floor = new FloorGrid();
    this.scene.add(this.floor.group, makeOriginMarker());
    this.robot = new RobotModel();
    this.arc = new CommandArc();
    this.robot.group.add(this.arc.mesh);
    this.trail = new PathTrail();
    this.scene.add(this.robot.group, this.trail.line);

    this.world = null;
    this.state = null;
    this.robotWorld = new THREE.Vector3();
    this.cameraHeading = 0;
    this.lookTarget = new THREE.Vector3();
    this.forward = new THREE.Vector3();
    this.lastTime = null;
    this.framesRendered = 0;

    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  // Draws the server's scene in place of any earlier one; null removes it.
  setWorld(scene) {
    if (this.world) this.world.dispose();
    this.world = scene ? new WorldModel(scene) : null;
    if (this.world) this.scene.add(this.world.group);
  }

  get worldObjects() {
    return this.world ? this.world.objectCount : 0;
  }

  get worldSource() {
    return this.world ? this.world.source : null;
  }

  setState(state) {
    if (this.state === null) this.cameraHeading = state.robot.heading_rad; // start behind the robot
    this.state = state;
  }

  // onFrame runs after each render (the page uses it for per-frame bookkeeping).
  start(onFrame = () => {}) {
    this.renderer.setAnimationLoop((time) => {
      this.frame(time);
      onFrame(this.framesRendered);
    });
  }

  frame(time_ms) {
    const dt_s = this.lastTime === null ? 0 : Math.min(0.1, (time_ms - this.lastTime) / 1000);
    this.lastTime = time_ms;
    if (this.state) this.placeRobot(dt_s);
    this.placeCamera(dt_s);
    this.renderer.render(this.scene, this.camera);
    this.framesRendered += 1;
  }

  placeRobot(dt_s) {
    const { robot, command } = this.state;
    worldFromRobot(robot.x_m, robot.y_m, this.robotWorld);
    this.robot.update(this.robotWorld, robot.heading_rad, robot.speed_mps, robot.turn_rate_radps, dt_s);
    this.arc.update(command.speed_mps, command.curvature_per_m);
    this.trail.add(this.robotWorld);
    this.floor.centreOn(this.robotWorld);
  }

  // A chase camera: the position follows the robot rigidly, the heading eases
  // towards the robot's so turns read as turns rather than a spinning world.
  placeCamera(dt_s) {
    const heading = this.state ? this.state.robot.heading_rad : 0;
    const blend = 1 - Math.exp(-CAMERA_TURN_RATE_PER_S * dt_s);
    this.cameraHeading += angleDifference(heading, this.cameraHeading) * blend;
    this.forward.set(Math.cos(this.cameraHeading), 0, -Math.sin(this.cameraHeading));
    this.camera.position.copy(this.robotWorld).addScaledVector(this.forward, -CAMERA_BACK_M);
    this.camera.position.y = CAMERA_UP_M;
    this.lookTarget.copy(this.robotWorld).addScaledVector(this.forward, LOOK_AHEAD_M);
    this.lookTarget.y = 0.2;
    this.camera.lookAt(this.lookTarget);
    this.fill.position.copy(this.camera.position);
    this.fill.target.position.copy(this.lookTarget);
  }

  resize() {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }
}
