// Validation of the server's text frames (docs/console-frames.md): one
// "scene" frame first when the server has a world map, then "state" frames.
// The page draws what the server says, so a frame that does not match
// docs/console-frames.schema.json is rejected whole rather than drawn
// half-right; what passes is copied into the shape the page reads.

import { frameProblem, frameSchema } from './frame_schema.js';

const defs = frameSchema.$defs;
const ROBOT_FIELDS = ['x_m', 'y_m', 'heading_rad', 'speed_mps', 'turn_rate_radps'];
const PERCENTILES = ['p50', 'p99', 'max'];
// Which control the server sends the arm (docs/console-frames.md).
export const ARM_MODES = Object.freeze([...defs.arm_mode.enum]);
// Trial states the scheduler reports (docs/console-frames.md).
export const TRIAL_STATES = Object.freeze([...defs.trial_state.enum]);
// Longest projected trajectory accepted: 4 s at the 50 Hz the server samples it.
export const MAX_TRAJECTORY_SAMPLES = defs.trajectory.maxItems;
// How far from length 1 a unit vector may be (the schema cannot say it).
const UNIT_TOLERANCE = 1e-3;

// frameType is the kind of frame refused ("state", "scene"), once known.
export class FrameError extends Error {
  constructor(message, frameType = null) {
    super(message);
    this.name = 'FrameError';
    this.frameType = frameType;
  }
}

// The named fields of `source` that it has (undefined ones left out; null
// ones too when `withNull` is false).
function pick(source, fields, withNull = true) {
  const out = {};
  for (const name of fields) {
    const v = source[name];
    if (v !== undefined && (withNull || v !== null)) out[name] = v;
  }
  return out;
}

const pair = (p) => [p[0], p[1]];
const vector3 = (v) => [v[0], v[1], v[2]];

function parseLink(link) {
  const out = { state: link.state };
  if (link.reason !== undefined) out.reason = link.reason; // why the link is down, when the server says
  Object.assign(out, pick(link, ['commands_sent', 'odometry_received', 'last_odometry_age_ms', 'loss_rate', 'late_command_rate', 'agent_restarts'], false));
  if (link.watchdog_stop !== undefined) out.watchdog_stop = link.watchdog_stop;
  if (link.rtt_ms !== undefined) out.rtt_ms = pick(link.rtt_ms, ['p50', 'p95', 'jitter', 'p99', 'min', 'latest']);
  if (link.datagrams_dropped !== undefined) out.datagrams_dropped = { ...link.datagrams_dropped };
  return out;
}

// mode and turn_rate_radps came with the haptic input (a spin turns on the
// spot at turn_rate_radps); older servers send only speed and curvature.
function parseCommand(command) {
  return pick(command, ['speed_mps', 'curvature_per_m', 'mode', 'turn_rate_radps']);
}

// Which operator input the server is executing. source is "" before any input.
function parseInput(input) {
  const out = { source: input.source };
  if (input.live !== undefined) out.live = input.live;
  if (input.age_ms !== undefined && input.age_ms !== null) out.age_ms = input.age_ms;
  return out;
}

function parseBridge(bridge) {
  if (bridge === null) return null;
  return pick(bridge, ['device', 'name', 'force_limit_n', 'rate_hz', 'connected_at', 'device_frames']);
}

// The haptic thread's own report. What the HUD shows is required; the
// counters it does not show are checked when present.
function parseHaptics(haptics) {
  const loopRaw = haptics.loop;
  const loop = {
    ...pick(loopRaw, ['running', 'realtime', 'target_rate_hz', 'rate_hz', 'overruns']),
    period_us: pick(loopRaw.period_us, PERCENTILES),
  };
  if (loopRaw.cycles !== undefined) loop.cycles = loopRaw.cycles;
  if (loopRaw.cycle_us !== undefined) loop.cycle_us = pick(loopRaw.cycle_us, PERCENTILES);
  const out = { loop, bridge: parseBridge(haptics.bridge), rotate_mode: haptics.rotate_mode };
  Object.assign(out, pick(haptics, ['bridges_attached']));
  for (const name of ['handle_m', 'environment_force_n']) {
    if (haptics[name] !== undefined) out[name] = vector3(haptics[name]);
  }
  return out;
}

// The newest measurement as it arrived (the console's ghost): the robot's
// fields and when it was measured (0 before any odometry came).
function parseMeasured(measured) {
  return pick(measured, [...ROBOT_FIELDS, 'measured_at_ns']);
}

// τv as the server chooses it; `virtual_delay_ms` alone comes from older servers.
function parseVirtualDelay(delay) {
  return pick(delay, ['ms', 'mode', 'target_ms', 'one_way_p99_ms']);
}

// A simulated robot's true pose and its contacts with the map (evaluation
// only; the console uses the collision count for a sound).
function parseGroundTruth(truth) {
  return pick(truth, ['x_m', 'y_m', 'heading_rad', 'collisions', 'measured_at_ns']);
}

function requireUnit(v, path) {
  if (Math.abs(Math.hypot(...v) - 1) > UNIT_TOLERANCE) throw new FrameError(`field '${path}' must be a unit vector`);
  return vector3(v);
}

// One sample of the projected ball trajectory: where the ball is expected at
// t_s ahead of the drawn ball, its direction of flight, and the 2σ ellipse of
// the position covariance across that direction (semi-axes along axis_a and
// axis_b, both unit and square to the direction).
function parseTrajectorySample(sample, path) {
  const { ellipse } = sample;
  return {
    t_s: sample.t_s,
    centre_m: vector3(sample.centre_m),
    direction: requireUnit(sample.direction, `${path}.direction`),
    ellipse: {
      semi_axes_m: pair(ellipse.semi_axes_m),
      axis_a: requireUnit(ellipse.axis_a, `${path}.ellipse.axis_a`),
      axis_b: requireUnit(ellipse.axis_b, `${path}.ellipse.axis_b`),
    },
  };
}

function parseBall(ball) {
  if (ball === null) return null;
  const out = {
    position_m: vector3(ball.position_m),
    velocity_mps: vector3(ball.velocity_mps),
    in_flight: ball.in_flight,
    throw_number: ball.throw_number,
  };
  if (ball.radius_m !== undefined) out.radius_m = ball.radius_m;
  return out;
}

function parseTrajectory(raw) {
  if (raw === null) return null;
  const samples = raw.map((s, i) => parseTrajectorySample(s, `catching.trajectory[${i}]`));
  for (let i = 1; i < samples.length; i += 1) {
    if (!(samples[i].t_s > samples[i - 1].t_s)) throw new FrameError(`field 'catching.trajectory[${i}].t_s' must be later than the sample before`);
  }
  return samples;
}

function parseThrowResult(result) {
  return result === null ? null : pick(result, ['throw_number', 'caught', 'closest_m']);
}

// A catching session's part of a state frame (docs/console-frames.md): the
// arm τv ahead, the ball τv ahead with its projected trajectory and funnel,
// who moves the arm, and the newest throw's result.
function parseCatching(catching) {
  const { arm } = catching;
  const out = {
    arm: { joints_rad: [...arm.joints_rad], assisted: arm.assisted },
    informed: catching.informed,
    ball: parseBall(catching.ball),
    trajectory: parseTrajectory(catching.trajectory),
    last_throw: parseThrowResult(catching.last_throw),
  };
  // Which control the server sends the arm, and the operator's target after
  // the virtual walls (null when none is live); older servers send neither.
  if (arm.mode !== undefined) out.arm.mode = arm.mode;
  if (arm.target_m !== undefined) out.arm.target_m = arm.target_m === null ? null : vector3(arm.target_m);
  // The agent's arm watchdog stopped the arm: no command reached it.
  if (arm.watchdog_stop !== undefined) out.arm.watchdog_stop = arm.watchdog_stop;
  return out;
}

// Where the session's experiment stands (the scheduler's word).
function parseTrial(trial) {
  const out = { state: trial.state, ...pick(trial, ['number', 'of', 'message'], false) };
  if (trial.subject !== undefined) out.subject = parseSubject(trial.subject);
  // What the protocol lets its subject see, and the words shown before the first trial.
  if (trial.display !== undefined) out.display = pick(trial.display, ['scene', 'cues', 'ball', 'trajectory', 'funnel', 'home_marker']);
  if (trial.instructions !== undefined) out.instructions = trial.instructions;
  return out;
}

// The study's subject at this console: their code and personal stereo
// settings (each optional: the console keeps its own for those left out).
function parseSubject(subject) {
  return { code: subject.code, stereo: pick(subject.stereo, ['eye_separation_mm', 'zero_parallax_m', 'screen_width_m', 'mode']) };
}

// A replayed frame's place in its recording (the replay socket's).
function parseReplay(replay) {
  return pick(replay, ['position_s', 'duration_s', 'speed', 'paused', 'trial_id']);
}

function parseState(raw) {
  const state = {
    session_id: raw.session_id,
    seq: raw.seq,
    server_time_ns: raw.server_time_ns,
    // predicted_for_ns: the instant the predicted pose is for (now + τv, server clock).
    robot: pick(raw.robot, [...ROBOT_FIELDS, 'measured_at_ns', 'predicted_for_ns']),
    command: parseCommand(raw.command),
    link: parseLink(raw.link),
  };
  // τv: how far ahead of the measurements the shown robot is.
  Object.assign(state, pick(raw, ['virtual_delay_ms', 'state_source']));
  if (raw.input !== undefined) state.input = parseInput(raw.input);
  if (raw.haptics !== undefined) state.haptics = parseHaptics(raw.haptics);
  if (raw.measured !== undefined) state.measured = parseMeasured(raw.measured);
  if (raw.virtual_delay !== undefined) state.virtual_delay = parseVirtualDelay(raw.virtual_delay);
  if (raw.debug_ground_truth !== undefined) state.debug_ground_truth = parseGroundTruth(raw.debug_ground_truth);
  if (raw.catching !== undefined) state.catching = parseCatching(raw.catching);
  if (raw.trial !== undefined) state.trial = parseTrial(raw.trial);
  if (raw.replay !== undefined) state.replay = parseReplay(raw.replay);
  return state;
}

function parseFootprint(footprint) {
  if (footprint === null) return null; // a marker: occupies nothing
  if (footprint.kind === 'circle') return { kind: 'circle', centre: pair(footprint.centre), radius_m: footprint.radius_m };
  return { kind: 'polygon', vertices: footprint.vertices.map(pair) };
}

// A height the map may leave out: null (or absent) means "the console's default".
const height = (value) => value ?? null;

function parseEntity(entity) {
  const out = {
    name: entity.name,
    kind: entity.kind,
    pose: pick(entity.pose, ['x_m', 'y_m', 'heading_rad']),
    obstacle: entity.obstacle,
    footprint: parseFootprint(entity.footprint),
    height_m: height(entity.height_m),
  };
  if (out.kind === 'object') out.model = entity.model;
  Object.assign(out, pick(entity, ['length_m', 'width_m']));
  return out;
}

// A catching room's arm: its mount and Denavit–Hartenberg table
// (shared/models/arm_kinematics.hpp).
function parseArm(arm) {
  if (arm === undefined || arm === null) return null;
  return {
    name: arm.name,
    model: arm.model,
    base: pick(arm.base, ['x_m', 'y_m', 'z_m', 'heading_rad']),
    links: arm.links.map((link) => pick(link, ['a_m', 'alpha_rad', 'd_m', 'theta_offset_rad', 'min_rad', 'max_rad'])),
    can: pick(arm.can, ['radius_m', 'depth_m']),
    home_rad: [...arm.home_rad],
  };
}

function sceneOf(raw) {
  return {
    source: raw.source,
    robot_radius_m: raw.robot_radius_m,
    room: { name: raw.room.name, outline: raw.room.outline.map(pair), height_m: height(raw.room.height_m) },
    entities: raw.entities.map(parseEntity),
    arm: parseArm(raw.arm),
  };
}

function checked(def, raw, frameType = null) {
  const problem = frameProblem(def, raw);
  if (problem) throw new FrameError(problem, frameType);
  return raw;
}

// The room and the things in it, in the robot's floor frame (GET /api/world, a scene frame).
export function parseScene(raw) {
  if (raw === null || typeof raw !== 'object' || Array.isArray(raw)) throw new FrameError("field 'scene' must be an object");
  return sceneOf(checked('scene_frame', raw));
}

function deepFreeze(value) {
  if (value && typeof value === 'object') {
    for (const child of Object.values(value)) deepFreeze(child);
    Object.freeze(value);
  }
  return value;
}

// Parses one server text frame. Returns {kind:'state', state} for a valid state
// frame, {kind:'scene', scene} for the world map, {kind:'error', message} for
// the server's error reply, {kind:'role', role} (operator or observer: did
// this console join with the session's join token), and throws FrameError naming the offending field
// otherwise.
export function parseServerFrame(text) {
  let raw;
  try {
    raw = JSON.parse(text);
  } catch {
    throw new FrameError('frame is not valid JSON');
  }
  if (raw === null || typeof raw !== 'object' || Array.isArray(raw)) throw new FrameError("field 'frame' must be an object");
  if (raw.type === 'error') {
    return { kind: 'error', message: typeof raw.message === 'string' ? raw.message : 'unspecified server error' };
  }
  if (raw.type === 'role') {
    if (frameProblem('role_frame', raw)) throw new FrameError(`role: must be "operator" or "observer", not ${JSON.stringify(raw.role)}`);
    return { kind: 'role', role: raw.role };
  }
  const readers = { state: ['state_frame', parseState], scene: ['scene_frame', sceneOf] };
  if (!Object.hasOwn(readers, raw.type)) throw new FrameError(`unknown frame type ${JSON.stringify(raw.type)}`);
  const [def, read] = readers[raw.type];
  try {
    return { kind: raw.type, [raw.type]: deepFreeze(read(checked(def, raw, raw.type))) };
  } catch (err) {
    if (err instanceof FrameError) err.frameType = raw.type;
    throw err;
  }
}
