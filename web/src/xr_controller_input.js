// A WebXR controller as a hand input, driven like the haptic handle (thesis
// eq. 3.1, server/haptics/handle_mapping.hpp): while the trigger is held, the
// controller's displacement from where it was when the trigger went down is
// the handle's displacement, y = kv v and x = kκ κ. Forward is the reference
// space's −Z and left its −X; the view turns that space to the chase camera's
// heading (scene_view.js), so pushing towards the robot's heading drives
// forward. Height is ignored, as the handle's z is locked for driving.
// The trigger is the dead-man: no trigger, no command. A controller that
// loses tracking while held stops the command until the trigger is pressed
// again, and so does a session that stops being visible (headset taken off,
// system menu) or a frame loop that stops, since nothing else would say the
// trigger was let go; resuming from the old start would make the robot jump
// to wherever the hand is now. In a catching room the same held trigger
// moves the arm's target 1:1 with the hand instead (displacement()).

export const XR_MAPPING = Object.freeze({
  speedScale_m_per_mps: 0.05, // kv: controller metres forward per m/s
  curvatureScale_m_per_inv_m: 0.01, // kκ: controller metres left per 1/m
  // The pad's and the gamepad's limits, so the VR operator commands no more
  // than the operator at the screen.
  maxSpeed_mps: 1.0,
  maxCurvature_per_m: 2.0,
});

// Older than this, the last XR frame's trigger is not believed: the frame
// loop has stopped. A headset draws at 72-120 Hz; this is the picture's own
// staleness limit (scene_view.js), which also spares a slow software-rendered
// test page.
export const XR_STALE_MS = 500;

const ZERO = Object.freeze({ speed_mps: 0, curvature_per_m: 0 });

function clamp(value, limit) {
  return Math.max(-limit, Math.min(limit, value));
}

// The drive command of a controller at `current` that was at `start` when the
// trigger went down; poses are {position: [x, y, z], orientation: [x, y, z, w]}
// in the session's reference space. Pure, for the tests.
export function xrCommand(start, current, trigger, mapping = XR_MAPPING) {
  if (!trigger || !start || !current) return { ...ZERO };
  const forward_m = start.position[2] - current.position[2];
  const left_m = start.position[0] - current.position[0];
  const speed = clamp(forward_m / mapping.speedScale_m_per_mps, mapping.maxSpeed_mps);
  const curvature = clamp(left_m / mapping.curvatureScale_m_per_inv_m, mapping.maxCurvature_per_m);
  if (!Number.isFinite(speed) || !Number.isFinite(curvature)) return { ...ZERO };
  // 0 + x: no negative zero on the wire.
  return { speed_mps: 0 + speed, curvature_per_m: 0 + curvature };
}

// An XRRigidTransform as plain arrays.
function poseOf(transform) {
  const p = transform.position;
  const q = transform.orientation;
  return { position: [p.x, p.y, p.z], orientation: [q.x, q.y, q.z, q.w] };
}

function copyPose(pose) {
  return pose && { position: [...pose.position], orientation: [...pose.orientation] };
}

export class XrControllerInput {
  constructor({ mapping = XR_MAPPING, staleMs = XR_STALE_MS } = {}) {
    this.mapping = mapping;
    this.staleMs = staleMs;
    this.selecting = new Set(); // sources between selectstart and selectend (no gamepad)
    this.session = null;
    this.reset();
  }

  reset() {
    this.source = null;
    this.pose = null; // the controller's 6-DOF pose, reference space
    this.start = null; // its pose when the trigger went down; null: not driving
    this.trigger = false;
    this.fedAt = -Infinity;
    this.selecting.clear();
  }

  // A session's select events stand in for the trigger of a source without a
  // gamepad (a tracked hand's pinch). A session that stops being visible
  // (headset off, system menu over it) stops the command at once, until the
  // trigger is pressed again.
  attach(session) {
    this.detach();
    this.session = session;
    this.onSelectStart = (e) => this.selecting.add(e.inputSource);
    this.onSelectEnd = (e) => this.selecting.delete(e.inputSource);
    this.onVisibility = () => {
      if (session.visibilityState !== 'visible') this.start = null;
    };
    session.addEventListener('selectstart', this.onSelectStart);
    session.addEventListener('selectend', this.onSelectEnd);
    session.addEventListener('visibilitychange', this.onVisibility);
  }

  detach() {
    if (this.session) {
      this.session.removeEventListener('selectstart', this.onSelectStart);
      this.session.removeEventListener('selectend', this.onSelectEnd);
      this.session.removeEventListener('visibilitychange', this.onVisibility);
    }
    this.session = null;
    this.reset();
  }

  triggerHeld(source) {
    const button = source.gamepad?.buttons?.[0]; // 'xr-standard': the primary trigger
    return button ? button.pressed === true : this.selecting.has(source);
  }

  // The source that drives: the one already driving, else one whose trigger
  // is down, else the right hand, else any.
  pick(sources) {
    const list = Array.from(sources ?? []).filter((s) => s && (s.gripSpace || s.targetRaySpace));
    if (this.start !== null && list.includes(this.source)) return this.source;
    return list.find((s) => this.triggerHeld(s)) ?? list.find((s) => s.handedness === 'right') ?? list[0] ?? null;
  }

  // One XR frame: the controller's pose in referenceSpace and its trigger.
  update(frame, referenceSpace, now = performance.now()) {
    const source = this.pick(frame.session?.inputSources);
    let pose = null;
    if (source) {
      const xrPose = frame.getPose(source.gripSpace ?? source.targetRaySpace, referenceSpace);
      if (xrPose) pose = poseOf(xrPose.transform);
    }
    this.source = source;
    this.feed(pose, source !== null && this.triggerHeld(source), now);
  }

  // pose: null when the controller is not tracked this frame.
  feed(pose, trigger, now = performance.now()) {
    if (!trigger || !pose) this.start = null;
    else if (!this.trigger) this.start = copyPose(pose); // pressed just now
    else if (now - this.fedAt > this.staleMs) this.start = null; // the loop stalled while held: press again
    this.trigger = trigger;
    this.pose = copyPose(pose);
    this.fedAt = now;
  }

  active(now = performance.now()) {
    return this.start !== null && this.pose !== null && now - this.fedAt <= this.staleMs;
  }

  command(now = performance.now()) {
    return this.active(now) ? xrCommand(this.start, this.pose, true, this.mapping) : { ...ZERO };
  }

  // The controller's displacement [m] since the trigger went down, in the
  // reference space, while it commands; else null. A catching room places
  // the arm's target with it (arm_target.js, xrArmTarget).
  displacement(now = performance.now()) {
    if (!this.active(now)) return null;
    return this.pose.position.map((v, i) => v - this.start.position[i]);
  }

  // For the HUD and window.leadtime.xr; `pose` is the controller's full pose
  // (the view's xrRig carries it into the world).
  status(now = performance.now()) {
    return {
      connected: this.pose !== null,
      handedness: this.source?.handedness ?? null,
      trigger: this.trigger,
      driving: this.active(now),
      pose: copyPose(this.pose),
      start: copyPose(this.start),
      command: this.command(now),
    };
  }
}
