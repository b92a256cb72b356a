// Validation of the server's "state" frames (SPEC: WebSocket /ws/sessions/{id}).
// The page draws what the server says, so a frame that does not match the
// interface is rejected whole rather than drawn half-right.

const ROBOT_FIELDS = ['x_m', 'y_m', 'heading_rad', 'speed_mps', 'turn_rate_radps'];
const COMMAND_FIELDS = ['speed_mps', 'curvature_per_m'];
const LINK_STATES = new Set(['up', 'down']);

export class FrameError extends Error {}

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

function pickNumbers(source, fields, prefix) {
  const out = {};
  for (const name of fields) out[name] = requireNumber(source[name], `${prefix}.${name}`);
  return out;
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
  if (!LINK_STATES.has(link.state)) throw new FrameError("field 'link.state' must be \"up\" or \"down\"");
  const out = { state: link.state };
  if (typeof link.reason === 'string') out.reason = link.reason; // why the link is down, when the server says
  for (const name of ['commands_sent', 'odometry_received', 'last_odometry_age_ms', 'loss_rate', 'late_command_rate']) {
    if (link[name] !== undefined && link[name] !== null) out[name] = requireNumber(link[name], `link.${name}`);
  }
  if (link.watchdog_stop !== undefined) {
    if (typeof link.watchdog_stop !== 'boolean') throw new FrameError("field 'link.watchdog_stop' must be true or false");
    out.watchdog_stop = link.watchdog_stop;
  }
  if (link.rtt_ms !== undefined) {
    const rtt = requireObject(link.rtt_ms, 'link.rtt_ms');
    out.rtt_ms = pickNumbers(rtt, ['p50', 'p95', 'jitter'], 'link.rtt_ms');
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

function deepFreeze(value) {
  if (value && typeof value === 'object') {
    for (const child of Object.values(value)) deepFreeze(child);
    Object.freeze(value);
  }
  return value;
}

// Parses one server text frame. Returns {kind:'state', state} for a valid state
// frame, {kind:'error', message} for the server's error reply, and throws
// FrameError naming the offending field otherwise.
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
  if (raw.type !== 'state') throw new FrameError(`unknown frame type ${JSON.stringify(raw.type)}`);

  const robotRaw = requireObject(raw.robot, 'robot');
  const robot = pickNumbers(robotRaw, ROBOT_FIELDS, 'robot');
  const measuredAt = optionalStamp(robotRaw.measured_at_ns, 'robot.measured_at_ns');
  if (measuredAt !== undefined) robot.measured_at_ns = measuredAt;

  const state = {
    session_id: requireNumber(raw.session_id, 'session_id'),
    seq: requireNumber(raw.seq, 'seq'),
    server_time_ns: optionalStamp(raw.server_time_ns, 'server_time_ns'),
    robot,
    command: pickNumbers(requireObject(raw.command, 'command'), COMMAND_FIELDS, 'command'),
    link: parseLink(raw.link),
  };
  // τv: how far ahead of the measurements the shown robot is.
  if (raw.virtual_delay_ms !== undefined) state.virtual_delay_ms = requireNumber(raw.virtual_delay_ms, 'virtual_delay_ms');
  if (raw.state_source !== undefined) {
    if (raw.state_source !== 'predicted' && raw.state_source !== 'measured') {
      throw new FrameError("field 'state_source' must be \"predicted\" or \"measured\"");
    }
    state.state_source = raw.state_source;
  }
  return { kind: 'state', state: deepFreeze(state) };
}
