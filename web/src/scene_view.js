import * as THREE from 'three';
import { ArmModel } from './arm_model.js';
import { homeTarget } from './arm_target.js';
import { CameraModes, CameraRig } from './camera_rig.js';
import { CatchingView } from './catching_view.js';
import { CommandArrow } from './command_arrow.js';
import { FloorGrid } from './floor_grid.js';
import { worldFromRobot } from './frames.js';
import { GhostModel } from './ghost_model.js';
import { HomeMarker } from './home_marker.js';
import { PathTrail } from './path_trail.js';
import { PoseInterpolator } from './pose_interpolator.js';
import { RobotModel } from './robot_model.js';
import { StereoOutput } from './stereo_output.js';
import { WorldModel } from './world_model.js';

// The 3D view: floor grid, the room and its things when the server has a map,
// the robot at the server's predicted pose interpolated to the display rate,
// a ghost at the newest (delayed) measurement, the executing command as an
// arrow, the driven path, and a chase or orbit camera (camera_rig.js), or in
// a VR headset the head-tracked XR camera placed where that camera is.
// A scene with an arm is a catching room: the arm takes the robot's place,
// drawn from the predicted joint angles, with the ball, its projected
// trajectory and uncertainty funnel (catching_view.js), and the camera
// stands behind the arm looking towards the launcher.
// update() does the per-frame JavaScript work, frame() renders after it.

const BACKGROUND = 0x16202c;
export const STALE_AFTER_MS = 500; // no state frame for this long: the picture is stale
const RENDER_LOG = 512; // renders kept for window.leadtime.recentRenders()
const LOG_FIELDS = 10;
const MODE_CODES = ['none', 'interpolated', 'extrapolated', 'held'];
// Behind and above the arm, looking down the room over its shoulder at the
// launcher, so the ball's whole flight and the can are in view.
const ARM_VIEW = { back_m: 1.6, up_m: 2.0, lookAhead_m: 2.4, lookHeight_m: 1.0 };
// The ball is drawn where its newest state says, carried on ballistically
// for the time since that frame arrived (up to this long: then it is held).
const BALL_CARRY_MAX_S = 0.05;
const UP = new THREE.Vector3(0, 1, 0);

// The measurement's stamp is 0 before any odometry arrived.
function hasMeasurement(measured) {
  return measured !== undefined && Number(measured.measured_at_ns ?? 1) !== 0;
}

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
    // Mono, or the two off-axis eyes of a stereo mode (stereo_output.js).
    this.output = new StereoOutput(this.renderer);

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
    this.arrow = new CommandArrow();
    this.robot.group.add(this.arrow.mesh);
    this.ghost = new GhostModel();
    this.trail = new PathTrail();
    this.scene.add(this.robot.group, this.ghost.group, this.trail.line);
    this.rig = new CameraRig(this.camera, this.renderer.domElement);
    this.arm = null; // an ArmModel in a catching room
    this.catching = new CatchingView();
    this.scene.add(this.catching.group);
    this.homeMarker = new HomeMarker();
    this.scene.add(this.homeMarker.group);
    this.sceneAllowed = true;
    this.armWorld = new THREE.Vector3();

    // In a headset three.js draws from the viewer's pose in the session's
    // reference space, carried into the world by the XR camera's parent. That
    // parent, xrRig, is moved each frame to the console camera's position and
    // heading, so the head looks around from the chase camera's place behind
    // and above the robot. A parent group rather than an offset reference
    // space: the rig moves every frame with the robot, which as a reference
    // space would be a new XRReferenceSpace per frame, and the controller's
    // pose read in the session's own, fixed space stays the hand's motion
    // alone; in a moving space the robot's motion would show up as controller
    // displacement and feed back into the drive command
    // (xr_controller_input.js).
    this.xrRig = new THREE.Group();
    this.xrCamera = new THREE.PerspectiveCamera(55, 1, 0.05, 80);
    this.xrRig.add(this.xrCamera);
    this.scene.add(this.xrRig);
    this.xrAnchor = null; // the head's reference-space position when the session began
    this.lookDirection = new THREE.Vector3();
    this.xrYaw = 0;

    this.world = null;
    this.state = null;
    this.stateArrivedAt = null;
    this.stale = false;
    this.interpolator = new PoseInterpolator();
    this.drawn = { mode: 'none' }; // the pose drawn in the last frame (PoseInterpolator.sample)
    this.robotWorld = new THREE.Vector3();
    this.ghostWorld = new THREE.Vector3();
    this.lastTime = null;
    this.framesRendered = 0;
    this.renderLog = new Float64Array(RENDER_LOG * LOG_FIELDS);

    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  // Draws the server's scene in place of any earlier one; null removes it.
  setWorld(scene) {
    if (this.world) this.world.dispose();
    this.world = scene ? new WorldModel(scene) : null;
    if (this.world) {
      this.world.group.visible = this.sceneAllowed;
      this.scene.add(this.world.group);
    }
    if (this.arm) this.arm.dispose();
    this.arm = scene?.arm ? new ArmModel(scene.arm) : null;
    const driving = this.arm === null;
    for (const o of [this.robot.group, this.ghost.group, this.trail.line]) o.visible = driving;
    if (this.arm) {
      this.scene.add(this.arm.group);
      this.armWorld.copy(this.arm.group.position).setY(0);
      this.rig.setProfile(ARM_VIEW);
      this.rig.aim(scene.arm.base.heading_rad);
      this.homeMarker.place(homeTarget(scene.arm), scene.arm.can.radius_m);
    } else {
      this.homeMarker.place(null);
      this.rig.setProfile(null);
    }
  }

  // What may be drawn (a study's protocol for its subject, docs/protocols.md#display):
  // {scene, ball, trajectory, funnel, homeMarker}, each true by default.
  setDisplay({ scene = true, ball = true, trajectory = true, funnel = true, homeMarker = true }) {
    this.sceneAllowed = scene;
    if (this.world) this.world.group.visible = scene;
    this.catching.allowed = { ball, trajectory, funnel };
    this.homeMarker.setAllowed(homeMarker);
  }

  get worldObjects() {
    return this.world ? this.world.objectCount : 0;
  }

  get worldSource() {
    return this.world ? this.world.source : null;
  }

  // A state frame that arrived at arrivalMs (performance.now()).
  setState(state, arrivalMs = performance.now()) {
    if (this.state === null) this.rig.aim(state.robot.heading_rad); // start behind the robot
    if (this.state !== null && state.session_id !== this.state.session_id) this.trail.clear();
    this.state = state;
    this.stateArrivedAt = arrivalMs;
    this.interpolator.push(state, arrivalMs);
  }

  get cameraMode() {
    return this.rig.mode;
  }

  setCameraMode(mode) {
    this.rig.setMode(mode, this.robotWorld);
  }

  toggleCamera() {
    this.setCameraMode(this.rig.mode === CameraModes.chase ? CameraModes.orbit : CameraModes.chase);
    return this.rig.mode;
  }

  setGhostVisible(visible) {
    this.ghost.setEnabled(visible);
  }

  // Milliseconds since the newest state frame arrived (null before any).
  frameAge(now = performance.now()) {
    return this.stateArrivedAt === null ? null : now - this.stateArrivedAt;
  }

  // The last n renders, oldest first: the drawn pose and how it was found.
  recentRenders(n = RENDER_LOG) {
    const count = Math.min(n, RENDER_LOG, this.framesRendered);
    const out = [];
    for (let k = this.framesRendered - count; k < this.framesRendered; k += 1) {
      const o = (k % RENDER_LOG) * LOG_FIELDS;
      const log = this.renderLog;
      out.push({
        frame: log[o], time_ms: log[o + 1], x_m: log[o + 2], y_m: log[o + 3], heading_rad: log[o + 4],
        mode: MODE_CODES[log[o + 5]], display_ns: log[o + 6], from_seq: log[o + 7], to_seq: log[o + 8], fraction: log[o + 9],
      });
    }
    return out;
  }

  // onFrame runs after each render (the page uses it for per-frame
  // bookkeeping), with the XRFrame while a headset presents. In a session
  // three.js runs this same loop on the session's frames.
  start(onFrame = () => {}) {
    this.renderer.setAnimationLoop((time, xrFrame) => {
      this.frame(time);
      onFrame(this.framesRendered, xrFrame ?? null);
    });
  }

  get presenting() {
    return this.renderer.xr.isPresenting;
  }

  frame(time_ms) {
    this.update(time_ms);
    this.output.render(this.scene, this.presenting ? this.xrCamera : this.camera);
    this.framesRendered += 1;
  }

  // A new session: its head's starting pose is anchored at the next frame.
  enterXr() {
    this.xrAnchor = null;
  }

  // three.js restores the canvas as it was when the session began; the
  // container may have changed size since.
  leaveXr() {
    this.xrAnchor = null;
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.resize();
  }

  // The JavaScript work of one frame, before the render: robot, ghost, arrow,
  // trail, floor and camera.
  update(time_ms) {
    const dt_s = this.lastTime === null ? 0 : Math.min(0.1, (time_ms - this.lastTime) / 1000);
    this.lastTime = time_ms;
    if (this.state) {
      this.stale = time_ms - this.stateArrivedAt > STALE_AFTER_MS;
      if (this.arm) this.placeArm(time_ms);
      else this.placeRobot(time_ms, dt_s);
    }
    this.placeCamera(dt_s);
    if (this.presenting) this.placeXrRig();
    this.logRender(time_ms);
  }

  placeRobot(time_ms, dt_s) {
    const { command, measured } = this.state;
    const pose = this.interpolator.sample(time_ms, this.drawn);
    worldFromRobot(pose.x_m, pose.y_m, this.robotWorld);
    this.robot.update(this.robotWorld, pose.heading_rad, pose.speed_mps, pose.turn_rate_radps, dt_s);
    this.robot.setDimmed(this.stale);
    this.arrow.update(command);
    if (hasMeasurement(measured)) this.ghost.update(worldFromRobot(measured.x_m, measured.y_m, this.ghostWorld), measured.heading_rad);
    else this.ghost.update(null, 0);
    this.trail.add(this.robotWorld);
    this.floor.centreOn(this.robotWorld);
  }

  // The arm at the predicted joint angles (home until a catching frame
  // comes); the ball and its funnel only while the picture is live, since a
  // stale ball would be drawn as if it were there now.
  placeArm(time_ms) {
    const catching = this.state.catching;
    const arm = this.arm;
    if (catching) arm.update(catching.arm.joints_rad, catching.arm.assisted && catching.informed);
    arm.setDimmed(this.stale);
    const sinceFrame_s = Math.min(BALL_CARRY_MAX_S, Math.max(0, (time_ms - this.stateArrivedAt) / 1000));
    this.catching.update(this.stale ? undefined : catching, sinceFrame_s);
  }

  placeCamera(dt_s) {
    const target = this.arm ? this.armWorld : this.robotWorld;
    let heading = this.drawn.mode === 'none' ? 0 : this.drawn.heading_rad;
    if (this.arm) heading = this.arm.arm.base.heading_rad;
    const lookTarget = this.rig.update(target, heading, dt_s);
    this.fill.position.copy(this.camera.position);
    this.fill.target.position.copy(lookTarget);
  }

  // The head as it was at the session's first frame is put at the console
  // camera, turned to its heading; the head's motion since moves the view from
  // there. Only the heading is taken: the head gives pitch and roll, and a
  // tilted rig would tilt the horizon. The same anchoring serves 'local-floor'
  // (the head starts about 1.6 m up) and 'local' (it starts at the origin).
  placeXrRig() {
    const { xr } = this.renderer;
    if (this.xrAnchor === null) {
      const viewer = xr.getFrame()?.getViewerPose(xr.getReferenceSpace());
      if (!viewer) return;
      const { x, y, z } = viewer.transform.position;
      this.xrAnchor = new THREE.Vector3(x, y, z);
    }
    const look = this.lookDirection.set(0, 0, -1).applyQuaternion(this.camera.quaternion);
    if (Math.hypot(look.x, look.z) > 1e-3) this.xrYaw = Math.atan2(-look.x, -look.z); // the rig's −Z along the camera's view
    this.xrRig.rotation.set(0, this.xrYaw, 0);
    this.xrRig.position.copy(this.xrAnchor).applyAxisAngle(UP, this.xrYaw).negate().add(this.camera.position);
  }

  logRender(time_ms) {
    const o = (this.framesRendered % RENDER_LOG) * LOG_FIELDS;
    const log = this.renderLog;
    const d = this.drawn;
    const none = d.mode === 'none';
    log[o] = this.framesRendered;
    log[o + 1] = time_ms;
    log[o + 2] = none ? NaN : d.x_m;
    log[o + 3] = none ? NaN : d.y_m;
    log[o + 4] = none ? NaN : d.heading_rad;
    log[o + 5] = MODE_CODES.indexOf(d.mode);
    log[o + 6] = none ? NaN : d.displayNs;
    log[o + 7] = none ? NaN : d.fromSeq;
    log[o + 8] = none ? NaN : d.toSeq;
    log[o + 9] = none ? NaN : d.fraction;
  }

  resize() {
    if (this.presenting) return; // the headset's size, until leaveXr()
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }
}
