// Validation of the server's text frames (SPEC: WebSocket /ws/sessions/{id}):
// one "scene" frame first when the server has a world map, then "state" frames.
// The page draws what the server says, so a frame that does not match the
// interface is rejected whole rather than drawn half-right.

const ROBOT_FIELDS = ['x_m', 'y_m', 'heading_rad', 'speed_mps', 'turn_rate_radps'];
const COMMAND_FIELDS = ['speed_mps', 'curvature_per_m'];
const COMMAND_MODES = ['arc', 'spin'];
const LINK_STATES = ['up', 'down'];
const ENTITY_KINDS = ['rect', 'circle', 'polygon', 'object'];
const FOOTPRINT_KINDS = ['circle', 'polygon'];
const PERCENTILES = ['p50', 'p99', 'max'];
const ARM_JOINTS = 6;
// Which control the server sends the arm (docs/console-frames.md).
export const ARM_MODES = ['automatic', 'operator_target', 'home'];
const DH_FIELDS = ['a_m', 'alpha_rad', 'd_m', 'theta_offset_rad', 'min_rad', 'max_rad'];
// Trial states the scheduler reports (docs/console-frames.md).
export const TRIAL_STATES = ['idle', 'home_required', 'ready', 'go', 'running', 'paused', 'completed', 'aborted'];
// Longest projected trajectory accepted: 4 s at the 50 Hz the server samples it.
export const MAX_TRAJECTORY_SAMPLES = 200;

// frameType is the kind of frame refused ("state", "scene"), once known.
export class FrameError extends Error {
  constructor(message, frameType = null) {
    super(message);
    this.name = 'FrameError';
    this.frameType = frameType;
  }
}

function requireObject(value, path) {
  if (value === null || typeof value !== 'object' || Array.isArray(value)) {
    throw new FrameError(`field '${path}' must be an object`);
  }
  return value;
}

function requireNumber(value, path) {
  if (typeof value !== 'number' || !Number.isFinite(value)) {
    throw new FrameError(`field '${path}' must be a finite number`);
  }
  return value;
}

function requirePositive(value, path) {
  if (typeof value !== 'number' || !Number.isFinite(value) || value <= 0) {
    throw new FrameError(`field '${path}' must be a positive number`);
  }
  return value;
}

function requireBoolean(value, path) {
  if (typeof value !== 'boolean') throw new FrameError(`field '${path}' must be true or false`);
  return value;
}

function requireString(value, path) {
  if (typeof value !== 'string') throw new FrameError(`field '${path}' must be a string`);
  return value;
}

function requireOneOf(value, allowed, path) {
  if (!allowed.includes(value)) {
    throw new FrameError(`field '${path}' must be ${allowed.map((a) => JSON.stringify(a)).join(' or ')}`);
  }
  return value;
}

function pickNumbers(source, fields, prefix) {
  const out = {};
  for (const name of fields) out[name] = requireNumber(source[name], `${prefix}.${name}`);
  return out;
}

function isPair(p) {
  return Array.isArray(p) && p.length === 2 && p.every((v) => typeof v === 'number' && Number.isFinite(v));
}

function requirePair(value, path) {
  if (!isPair(value)) throw new FrameError(`field '${path}' must be an [x, y] pair of finite numbers`);
  return [value[0], value[1]];
}

function requirePolygon(value, path) {
  if (!Array.isArray(value) || !value.every(isPair)) {
    throw new FrameError(`field '${path}' must be an array of [x, y] pairs`);
  }
  if (value.length < 3) throw new FrameError(`field '${path}' must have at least 3 vertices, has ${value.length}`);
  return value.map((p) => [p[0], p[1]]);
}

function requireVector3(value, path) {
  if (!Array.isArray(value) || value.length !== 3 || !value.every((v) => typeof v === 'number' && Number.isFinite(v))) {
    throw new FrameError(`field '${path}' must be an [x, y, z] array of finite numbers`);
  }
  return [value[0], value[1], value[2]];
}

// A height the map may leave out: null (or absent) means "the console's default".
function optionalHeight(value, path) {
  return value === undefined || value === null ? null : requirePositive(value, path);
}

// Nanosecond stamps exceed 2^53 and may arrive as numbers or decimal strings;
// the console only displays them, so either is kept as it came.
function optionalStamp(value, path) {
  if (value === undefined) return undefined;
  if (typeof value === 'number' && Number.isFinite(value)) return value;
  if (typeof value === 'string' && /^-?\d+$/.test(value)) return value;
  throw new FrameError(`field '${path}' must be an integer`);
}

function parseLink(raw) {
  const link = requireObject(raw, 'link');
  requireOneOf(link.state, LINK_STATES, 'link.state');
  const out = { state: link.state };
  if (typeof link.reason === 'string') out.reason = link.reason; // why the link is down, when the server says
  for (const name of ['commands_sent', 'odometry_received', 'last_odometry_age_ms', 'loss_rate', 'late_command_rate']) {
    if (link[name] !== undefined && link[name] !== null) out[name] = requireNumber(link[name], `link.${name}`);
  }
  if (link.watchdog_stop !== undefined) out.watchdog_stop = requireBoolean(link.watchdog_stop, 'link.watchdog_stop');
  if (link.rtt_ms !== undefined) {
    const rtt = requireObject(link.rtt_ms, 'link.rtt_ms');
    out.rtt_ms = pickNumbers(rtt, ['p50', 'p95', 'jitter'], 'link.rtt_ms');
    for (const name of ['p99', 'min', 'latest']) {
      if (rtt[name] !== undefined) out.rtt_ms[name] = requireNumber(rtt[name], `link.rtt_ms.${name}`);
    }
  }
  if (link.datagrams_dropped !== undefined) {
    const dropped = requireObject(link.datagrams_dropped, 'link.datagrams_dropped');
    out.datagrams_dropped = {};
    for (const [reason, count] of Object.entries(dropped)) {
      out.datagrams_dropped[reason] = requireNumber(count, `link.datagrams_dropped.${reason}`);
    }
  }
  return out;
}

// mode and turn_rate_radps came with the haptic input (a spin turns on the
// spot at turn_rate_radps); older servers send only speed and curvature.
function parseCommand(raw) {
  const command = requireObject(raw, 'command');
  const out = pickNumbers(command, COMMAND_FIELDS, 'command');
  if (command.mode !== undefined) out.mode = requireOneOf(command.mode, COMMAND_MODES, 'command.mode');
  if (command.turn_rate_radps !== undefined) out.turn_rate_radps = requireNumber(command.turn_rate_radps, 'command.turn_rate_radps');
  return out;
}

// Which operator input the server is executing. source is "" before any input.
function parseInput(raw) {
  const input = requireObject(raw, 'input');
  const out = { source: requireString(input.source, 'input.source') };
  if (input.live !== undefined) out.live = requireBoolean(input.live, 'input.live');
  if (input.age_ms !== undefined && input.age_ms !== null) out.age_ms = requireNumber(input.age_ms, 'input.age_ms');
  return out;
}

function parsePercentiles(raw, path) {
  return pickNumbers(requireObject(raw, path), PERCENTILES, path);
}

function parseBridge(raw) {
  if (raw === null) return null;
  const bridge = requireObject(raw, 'haptics.bridge');
  const out = {
    device: requireString(bridge.device, 'haptics.bridge.device'),
    name: requireString(bridge.name, 'haptics.bridge.name'),
    force_limit_n: requireNumber(bridge.force_limit_n, 'haptics.bridge.force_limit_n'),
    rate_hz: requireNumber(bridge.rate_hz, 'haptics.bridge.rate_hz'),
  };
  if (bridge.connected_at !== undefined) out.connected_at = requireString(bridge.connected_at, 'haptics.bridge.connected_at');
  if (bridge.device_frames !== undefined) out.device_frames = requireNumber(bridge.device_frames, 'haptics.bridge.device_frames');
  return out;
}

// The haptic thread's own report. What the HUD shows is required; the
// counters it does not show are checked when present.
function parseHaptics(raw) {
  const haptics = requireObject(raw, 'haptics');
  const loopRaw = requireObject(haptics.loop, 'haptics.loop');
  const loop = {
    running: requireBoolean(loopRaw.running, 'haptics.loop.running'),
    realtime: requireBoolean(loopRaw.realtime, 'haptics.loop.realtime'),
    ...pickNumbers(loopRaw, ['target_rate_hz', 'rate_hz', 'overruns'], 'haptics.loop'),
    period_us: parsePercentiles(loopRaw.period_us, 'haptics.loop.period_us'),
  };
  if (loopRaw.cycles !== undefined) loop.cycles = requireNumber(loopRaw.cycles, 'haptics.loop.cycles');
  if (loopRaw.cycle_us !== undefined) loop.cycle_us = parsePercentiles(loopRaw.cycle_us, 'haptics.loop.cycle_us');
  if (!('bridge' in haptics)) throw new FrameError("field 'haptics.bridge' must be an object or null");
  const out = {
    loop,
    bridge: parseBridge(haptics.bridge),
    rotate_mode: requireBoolean(haptics.rotate_mode, 'haptics.rotate_mode'),
  };
  for (const name of ['bridges_attached', 'predictor_events_dropped']) {
    if (haptics[name] !== undefined) out[name] = requireNumber(haptics[name], `haptics.${name}`);
  }
  for (const name of ['handle_m', 'environment_force_n']) {
    if (haptics[name] !== undefined) out[name] = requireVector3(haptics[name], `haptics.${name}`);
  }
  return out;
}

// The newest measurement as it arrived (the console's ghost): the robot's
// fields and when it was measured (0 before any odometry came).
function parseMeasured(raw) {
  const measured = pickNumbers(requireObject(raw, 'measured'), ROBOT_FIELDS, 'measured');
  const at = optionalStamp(raw.measured_at_ns, 'measured.measured_at_ns');
  if (at !== undefined) measured.measured_at_ns = at;
  return measured;
}

// τv as the server chooses it; `virtual_delay_ms` alone comes from older servers.
function parseVirtualDelay(raw) {
  const delay = requireObject(raw, 'virtual_delay');
  const out = { ms: requireNumber(delay.ms, 'virtual_delay.ms') };
  if (delay.mode !== undefined) out.mode = requireOneOf(delay.mode, ['fixed', 'adaptive'], 'virtual_delay.mode');
  for (const name of ['target_ms', 'one_way_p99_ms']) {
    if (delay[name] !== undefined) out[name] = requireNumber(delay[name], `virtual_delay.${name}`);
  }
  return out;
}

// A simulated robot's true pose and its contacts with the map (evaluation
// only; the console uses the collision count for a sound).
function parseGroundTruth(raw) {
  const truth = requireObject(raw, 'debug_ground_truth');
  const out = pickNumbers(truth, ['x_m', 'y_m', 'heading_rad'], 'debug_ground_truth');
  if (truth.collisions !== undefined) {
    const n = requireNumber(truth.collisions, 'debug_ground_truth.collisions');
    if (n < 0 || !Number.isInteger(n)) throw new FrameError("field 'debug_ground_truth.collisions' must be a count");
    out.collisions = n;
  }
  const at = optionalStamp(truth.measured_at_ns, 'debug_ground_truth.measured_at_ns');
  if (at !== undefined) out.measured_at_ns = at;
  return out;
}

function requireJoints(value, path) {
  if (!Array.isArray(value) || value.length !== ARM_JOINTS || !value.every((v) => typeof v === 'number' && Number.isFinite(v))) {
    throw new FrameError(`field '${path}' must be an array of ${ARM_JOINTS} finite joint angles`);
  }
  return [...value];
}

function requireCount(value, path) {
  if (typeof value !== 'number' || !Number.isInteger(value) || value < 0) throw new FrameError(`field '${path}' must be a count`);
  return value;
}

function requireUnit(value, path) {
  const v = requireVector3(value, path);
  if (Math.abs(Math.hypot(...v) - 1) > 1e-3) throw new FrameError(`field '${path}' must be a unit vector`);
  return v;
}

// One sample of the projected ball trajectory: where the ball is expected at
// t_s ahead of the drawn ball, its direction of flight, and the 2σ ellipse of
// the position covariance across that direction (semi-axes along axis_a and
// axis_b, both unit and square to the direction).
function parseTrajectorySample(raw, path) {
  const sample = requireObject(raw, path);
  const ellipse = requireObject(sample.ellipse, `${path}.ellipse`);
  const semi = ellipse.semi_axes_m;
  if (!Array.isArray(semi) || semi.length !== 2 || !semi.every((v) => typeof v === 'number' && Number.isFinite(v) && v >= 0)) {
    throw new FrameError(`field '${path}.ellipse.semi_axes_m' must be two non-negative numbers`);
  }
  return {
    t_s: requireNumber(sample.t_s, `${path}.t_s`),
    centre_m: requireVector3(sample.centre_m, `${path}.centre_m`),
    direction: requireUnit(sample.direction, `${path}.direction`),
    ellipse: {
      semi_axes_m: [semi[0], semi[1]],
      axis_a: requireUnit(ellipse.axis_a, `${path}.ellipse.axis_a`),
      axis_b: requireUnit(ellipse.axis_b, `${path}.ellipse.axis_b`),
    },
  };
}

function parseBall(raw) {
  if (raw === null) return null;
  const ball = requireObject(raw, 'catching.ball');
  const out = {
    position_m: requireVector3(ball.position_m, 'catching.ball.position_m'),
    velocity_mps: requireVector3(ball.velocity_mps, 'catching.ball.velocity_mps'),
    in_flight: requireBoolean(ball.in_flight, 'catching.ball.in_flight'),
    throw_number: requireCount(ball.throw_number, 'catching.ball.throw_number'),
  };
  if (ball.radius_m !== undefined) out.radius_m = requirePositive(ball.radius_m, 'catching.ball.radius_m');
  return out;
}

function parseTrajectory(raw) {
  if (raw === null) return null;
  if (!Array.isArray(raw)) throw new FrameError("field 'catching.trajectory' must be an array of samples or null");
  if (raw.length > MAX_TRAJECTORY_SAMPLES) {
    throw new FrameError(`field 'catching.trajectory' has ${raw.length} samples, at most ${MAX_TRAJECTORY_SAMPLES}`);
  }
  const samples = raw.map((s, i) => parseTrajectorySample(s, `catching.trajectory[${i}]`));
  for (let i = 1; i < samples.length; i += 1) {
    if (!(samples[i].t_s > samples[i - 1].t_s)) throw new FrameError(`field 'catching.trajectory[${i}].t_s' must be later than the sample before`);
  }
  return samples;
}

function parseThrowResult(raw) {
  if (raw === null) return null;
  const result = requireObject(raw, 'catching.last_throw');
  return {
    throw_number: requireCount(result.throw_number, 'catching.last_throw.throw_number'),
    caught: requireBoolean(result.caught, 'catching.last_throw.caught'),
    closest_m: requireNumber(result.closest_m, 'catching.last_throw.closest_m'),
  };
}

// A catching session's part of a state frame (docs/console-frames.md): the
// arm τv ahead, the ball τv ahead with its projected trajectory and funnel,
// who moves the arm, and the newest throw's result.
function parseCatching(raw) {
  const catching = requireObject(raw, 'catching');
  const arm = requireObject(catching.arm, 'catching.arm');
  for (const name of ['ball', 'trajectory', 'last_throw']) {
    if (!(name in catching)) throw new FrameError(`field 'catching.${name}' must be present (null when there is none)`);
  }
  const out = {
    arm: {
      joints_rad: requireJoints(arm.joints_rad, 'catching.arm.joints_rad'),
      assisted: requireBoolean(arm.assisted, 'catching.arm.assisted'),
    },
    informed: requireBoolean(catching.informed, 'catching.informed'),
    ball: parseBall(catching.ball),
    trajectory: parseTrajectory(catching.trajectory),
    last_throw: parseThrowResult(catching.last_throw),
  };
  // Which control the server sends the arm, and the operator's target after
  // the virtual walls (null when none is live); older servers send neither.
  if (arm.mode !== undefined) out.arm.mode = requireOneOf(arm.mode, ARM_MODES, 'catching.arm.mode');
  if (arm.target_m !== undefined) out.arm.target_m = arm.target_m === null ? null : requireVector3(arm.target_m, 'catching.arm.target_m');
  return out;
}

// Where the session's experiment stands (the scheduler's word).
function parseTrial(raw) {
  const trial = requireObject(raw, 'trial');
  const out = { state: requireOneOf(trial.state, TRIAL_STATES, 'trial.state') };
  for (const name of ['number', 'of']) {
    if (trial[name] !== undefined && trial[name] !== null) out[name] = requireCount(trial[name], `trial.${name}`);
  }
  if (trial.message !== undefined && trial.message !== null) out.message = requireString(trial.message, 'trial.message');
  if (trial.subject !== undefined) out.subject = parseSubject(trial.subject);
  return out;
}

// The study's subject at this console: their code and personal stereo
// settings (each optional: the console keeps its own for those left out).
function parseSubject(raw) {
  const subject = requireObject(raw, 'trial.subject');
  const stereo = requireObject(subject.stereo, 'trial.subject.stereo');
  const out = { code: requireString(subject.code, 'trial.subject.code'), stereo: {} };
  for (const name of ['eye_separation_mm', 'zero_parallax_m', 'screen_width_m']) {
    if (stereo[name] !== undefined) out.stereo[name] = requirePositive(stereo[name], `trial.subject.stereo.${name}`);
  }
  if (stereo.mode !== undefined) out.stereo.mode = requireString(stereo.mode, 'trial.subject.stereo.mode');
  return out;
}

// A replayed frame's place in its recording (the replay socket's).
function parseReplay(raw) {
  const replay = requireObject(raw, 'replay');
  const out = {
    position_s: requireNumber(replay.position_s, 'replay.position_s'),
    duration_s: requireNumber(replay.duration_s, 'replay.duration_s'),
    speed: requireNumber(replay.speed, 'replay.speed'),
    paused: requireBoolean(replay.paused, 'replay.paused'),
  };
  if (replay.trial_id !== undefined) out.trial_id = requireCount(replay.trial_id, 'replay.trial_id');
  return out;
}

function parseState(raw) {
  const robotRaw = requireObject(raw.robot, 'robot');
  const robot = pickNumbers(robotRaw, ROBOT_FIELDS, 'robot');
  const measuredAt = optionalStamp(robotRaw.measured_at_ns, 'robot.measured_at_ns');
  if (measuredAt !== undefined) robot.measured_at_ns = measuredAt;
  // The instant the predicted pose is for (now + τv, server clock).
  const predictedFor = optionalStamp(robotRaw.predicted_for_ns, 'robot.predicted_for_ns');
  if (predictedFor !== undefined) robot.predicted_for_ns = predictedFor;

  const state = {
    session_id: requireNumber(raw.session_id, 'session_id'),
    seq: requireNumber(raw.seq, 'seq'),
    server_time_ns: optionalStamp(raw.server_time_ns, 'server_time_ns'),
    robot,
    command: parseCommand(raw.command),
    link: parseLink(raw.link),
  };
  // τv: how far ahead of the measurements the shown robot is.
  if (raw.virtual_delay_ms !== undefined) state.virtual_delay_ms = requireNumber(raw.virtual_delay_ms, 'virtual_delay_ms');
  if (raw.state_source !== undefined) state.state_source = requireOneOf(raw.state_source, ['predicted', 'measured'], 'state_source');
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

function parseFootprint(raw, path) {
  if (raw === null) return null; // a marker: occupies nothing
  const footprint = requireObject(raw, path);
  requireOneOf(footprint.kind, FOOTPRINT_KINDS, `${path}.kind`);
  if (footprint.kind === 'circle') {
    return {
      kind: 'circle',
      centre: requirePair(footprint.centre, `${path}.centre`),
      radius_m: requirePositive(footprint.radius_m, `${path}.radius_m`),
    };
  }
  return { kind: 'polygon', vertices: requirePolygon(footprint.vertices, `${path}.vertices`) };
}

function parseEntity(raw, index) {
  const at = `entities[${index}]`;
  const entity = requireObject(raw, at);
  const out = {
    name: requireString(entity.name, `${at}.name`),
    kind: requireOneOf(entity.kind, ENTITY_KINDS, `${at}.kind`),
    pose: pickNumbers(requireObject(entity.pose, `${at}.pose`), ['x_m', 'y_m', 'heading_rad'], `${at}.pose`),
    obstacle: requireBoolean(entity.obstacle, `${at}.obstacle`),
    footprint: parseFootprint(entity.footprint, `${at}.footprint`),
    height_m: optionalHeight(entity.height_m, `${at}.height_m`),
  };
  if (out.kind !== 'object' && out.footprint === null) {
    throw new FrameError(`field '${at}.footprint' must not be null for a ${out.kind}`);
  }
  if (out.kind === 'object') out.model = requireString(entity.model, `${at}.model`);
  for (const name of ['length_m', 'width_m']) {
    if (entity[name] !== undefined) out[name] = requirePositive(entity[name], `${at}.${name}`);
  }
  return out;
}

// A catching room's arm: its mount and Denavit–Hartenberg table
// (shared/models/arm_kinematics.hpp).
function parseArm(raw) {
  if (raw === undefined || raw === null) return null;
  const arm = requireObject(raw, 'arm');
  const base = requireObject(arm.base, 'arm.base');
  if (!Array.isArray(arm.links) || arm.links.length !== ARM_JOINTS) throw new FrameError(`field 'arm.links' must be an array of ${ARM_JOINTS} links`);
  const can = requireObject(arm.can, 'arm.can');
  return {
    name: requireString(arm.name, 'arm.name'),
    model: requireString(arm.model, 'arm.model'),
    base: pickNumbers(base, ['x_m', 'y_m', 'z_m', 'heading_rad'], 'arm.base'),
    links: arm.links.map((link, i) => pickNumbers(requireObject(link, `arm.links[${i}]`), DH_FIELDS, `arm.links[${i}]`)),
    can: { radius_m: requirePositive(can.radius_m, 'arm.can.radius_m'), depth_m: requirePositive(can.depth_m, 'arm.can.depth_m') },
    home_rad: requireJoints(arm.home_rad, 'arm.home_rad'),
  };
}

// The room and the things in it, in the robot's floor frame (SPEC: GET /api/world).
export function parseScene(raw) {
  requireObject(raw, 'scene');
  const room = requireObject(raw.room, 'room');
  if (!Array.isArray(raw.entities)) throw new FrameError("field 'entities' must be an array");
  return {
    source: requireString(raw.source, 'source'),
    robot_radius_m: requirePositive(raw.robot_radius_m, 'robot_radius_m'),
    room: {
      name: requireString(room.name, 'room.name'),
      outline: requirePolygon(room.outline, 'room.outline'),
      height_m: optionalHeight(room.height_m, 'room.height_m'),
    },
    entities: raw.entities.map(parseEntity),
    arm: parseArm(raw.arm),
  };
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
  requireObject(raw, 'frame');
  if (raw.type === 'error') {
    return { kind: 'error', message: typeof raw.message === 'string' ? raw.message : 'unspecified server error' };
  }
  if (raw.type === 'role') {
    if (raw.role !== 'operator' && raw.role !== 'observer') {
      throw new FrameError(`role: must be "operator" or "observer", not ${JSON.stringify(raw.role)}`);
    }
    return { kind: 'role', role: raw.role };
  }
  const parsers = { state: parseState, scene: parseScene };
  if (!Object.hasOwn(parsers, raw.type)) throw new FrameError(`unknown frame type ${JSON.stringify(raw.type)}`);
  try {
    return { kind: raw.type, [raw.type]: deepFreeze(parsers[raw.type](raw)) };
  } catch (err) {
    if (err instanceof FrameError) err.frameType = raw.type;
    throw err;
  }
}
