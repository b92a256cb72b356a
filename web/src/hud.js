// The heads-up panel: connection status, robot pose and speed, the command the
// server is executing and which input it comes from, the operator's own input,
// the haptic loop and device, link counters and delays, and whether the
// picture is live or stale. In a catching room: the arm's target instead of
// the drive command, and which control has the arm.

const RAD_TO_DEG = 180 / Math.PI;

function signed(value, digits) {
  const text = value.toFixed(digits);
  return value < 0 || text.startsWith('-') ? text : `+${text}`;
}

// The command the server executes, and from which input: a haptic device may
// drive while this console only sends keepalives.
function commandText(command, input) {
  const motion = command.mode === 'spin'
    ? `spin ω ${signed(command.turn_rate_radps ?? 0, 2)} rad/s`
    : `v ${signed(command.speed_mps, 2)} m/s  κ ${signed(command.curvature_per_m, 2)} 1/m`;
  if (!input) return motion;
  const live = input.live !== false && input.source !== '';
  return `${motion} · ${live ? `${input.source} input` : 'no live input'}`;
}

function hapticsText(haptics) {
  if (!haptics) return '—';
  const { loop, bridge } = haptics;
  const parts = [loop.running
    ? `haptics ${loop.rate_hz.toFixed(0)} Hz, p99 ${(loop.period_us.p99 / 1000).toFixed(2)} ms`
    : 'haptics idle'];
  parts.push(bridge ? bridge.name || bridge.device : 'no haptic device');
  if (haptics.rotate_mode) parts.push('rotate mode');
  return parts.join(' · ');
}

// The input the server executes now, as the server says (input.source).
function liveInputText(input) {
  if (!input) return '—';
  if (input.live === false || input.source === '') return 'none';
  return input.age_ms === undefined ? input.source : `${input.source} (${input.age_ms.toFixed(0)} ms ago)`;
}

function virtualDelayText(state) {
  const d = state.virtual_delay;
  if (!d) return state.virtual_delay_ms === undefined ? null : `τv ${state.virtual_delay_ms.toFixed(0)} ms`;
  const mode = d.mode === 'adaptive' && d.target_ms !== undefined ? `adaptive, target ${d.target_ms.toFixed(0)}` : d.mode;
  return mode ? `τv ${d.ms.toFixed(0)} ms (${mode})` : `τv ${d.ms.toFixed(0)} ms`;
}

function ageText(ms) {
  return ms < 1000 ? `${ms.toFixed(0)} ms` : `${(ms / 1000).toFixed(1)} s`;
}

function droppedTotal(link) {
  if (!link.datagrams_dropped) return 0;
  return Object.values(link.datagrams_dropped).reduce((sum, n) => sum + n, 0);
}

// The trial as the scheduler reports it, in the words an operator acts on.
const TRIAL_WORDS = {
  idle: 'waiting for the experimenter',
  waiting_operator: 'waiting for the operator to connect',
  waiting_ready: 'waiting for the operator\'s ready (or the experimenter\'s go)',
  home_required: 'bring the robot to the home position',
  ready: 'ready',
  go: 'GO',
  running: 'running',
  paused: 'paused',
  completed: 'completed',
  aborted: 'aborted',
};

// room: 'catching' (the can is brought to the marked home) or 'driving'.
export function trialText(trial, room = 'driving') {
  if (!trial) return '—';
  const count = trial.number === undefined ? '' : `trial ${trial.number}${trial.of === undefined ? '' : ` of ${trial.of}`} · `;
  // A driving course says where its start is instead of the arm's home position.
  if (trial.state === 'home_required' && trial.message) return `${count}${trial.message}`;
  const message = trial.message ? ` · ${trial.message}` : '';
  const words = trial.state === 'home_required' && room === 'catching' ? 'bring the can to the marked home position' : TRIAL_WORDS[trial.state];
  return `${count}${words}${message}`;
}

// Which control has the arm, from the server's arm.mode (assisted alone from
// older servers). Uninformed subjects must not learn of the takeover from
// the HUD either: for them the arm is theirs or has no target.
export function armControlText(catching) {
  const { mode, assisted } = catching.arm;
  // The site's watchdog overrides whatever the server last sent, for every operator.
  if (catching.arm.watchdog_stop) return 'arm: STOPPED (no commands)';
  if (mode === undefined) return catching.informed ? (assisted ? 'arm: AUTOMATIC' : 'arm: operator') : null;
  if (mode === 'operator_target') return 'arm: operator target';
  if (mode === 'home') return 'arm: going home';
  if (!catching.informed) return 'arm: no operator target';
  return assisted ? 'arm: AUTOMATIC' : 'arm: automatic';
}

function pointText([x, y, z]) {
  return `x ${signed(x, 2)} y ${signed(y, 2)} z ${signed(z, 2)} m`;
}

// A catching room's live input: the operator's target the server sends
// (after its walls), and from which input when known, or none.
export function liveArmText(catching, source = null) {
  if (catching.arm.mode !== 'operator_target') return 'none';
  const from = source ? `${source} target` : 'operator target';
  return catching.arm.target_m ? `${from} ${pointText(catching.arm.target_m)}` : from;
}

// The ball, who moves the arm, and the newest throw's result.
export function catchingText(catching) {
  if (!catching) return '—';
  const parts = [];
  const ball = catching.ball;
  if (ball) parts.push(ball.in_flight ? `throw ${ball.throw_number} in flight` : `ball at rest (throw ${ball.throw_number})`);
  else parts.push('no ball seen');
  const control = armControlText(catching);
  if (control) parts.push(control);
  const last = catching.last_throw;
  if (last) {
    parts.push(last.caught
      ? `throw ${last.throw_number} caught`
      : `throw ${last.throw_number} missed by ${(100 * last.closest_m).toFixed(0)} cm`);
  }
  return parts.join(' · ');
}

export class Hud {
  constructor(root) {
    const pick = (id) => root.querySelector(`#${id}`);
    this.root = root;
    this.fields = {
      session: pick('session'),
      status: pick('status'),
      dot: pick('status-dot'),
      pose: pick('pose'),
      speed: pick('speed'),
      command: pick('command'),
      input: pick('input'),
      haptics: pick('haptics'),
      live: pick('live-input'),
      picture: pick('picture'),
      link: pick('link'),
      delay: pick('delay'),
      watchdog: pick('watchdog'),
      armWatchdog: pick('arm-watchdog'),
      trial: pick('trial'),
      catching: pick('catching'),
      catchingLabel: pick('catching-label'),
      error: pick('error'),
    };
    this.status = 'connecting';
    this.room = 'driving'; // until a scene with an arm says otherwise
    root.dataset.room = this.room;
    this.problemListener = null; // also told every problem (the subject's panel)
    this.armSource = null; // the input that last placed the arm's target from this console
  }

  setSession(session) {
    const label = `session ${session.id}`;
    const name = session.name && session.name !== label ? ` · ${session.name}` : '';
    this.sessionLabel = `${label}${name}`;
    this.role = null;
    this.write('session', this.sessionLabel);
  }

  // operator, or observer: watching read-only (joined without the join token).
  setRole(role) {
    this.role = role;
    this.write('session', role === 'observer' ? `${this.sessionLabel} · observing (read-only)` : this.sessionLabel);
    this.root.dataset.role = role;
  }

  setStatus(status) {
    this.status = status;
    this.write('status', status);
    this.fields.dot.dataset.status = status;
    this.root.dataset.status = status;
  }

  // An observing console (?observe=1) has no input of its own.
  setObserving() {
    this.root.dataset.observing = 'true';
    this.write('input', 'observing');
  }

  setProblem(message) {
    const el = this.fields.error;
    el.hidden = !message;
    el.textContent = message ?? '';
    if (this.problemListener) this.problemListener(message);
  }

  // 'catching' or 'driving': each room's rows only (a catching room has no pose, speed or drive command).
  setRoom(room) {
    this.room = room;
    this.root.dataset.room = room;
  }

  // The details folded away (key H): the title, the status and the trial row stay.
  setCollapsed(collapsed) {
    this.root.dataset.collapsed = String(collapsed);
  }

  showState(state) {
    const { robot, command, link } = state;
    this.write('pose', `x ${signed(robot.x_m, 2)} m  y ${signed(robot.y_m, 2)} m  θ ${signed(robot.heading_rad * RAD_TO_DEG, 1)}°`);
    this.write('speed', `${signed(robot.speed_mps, 2)} m/s  ω ${signed(robot.turn_rate_radps, 2)} rad/s`);
    this.write('command', commandText(command, state.input));
    if (this.fields.live && state.catching) {
      // Drive input is refused in a catching room; the arm's target is the input.
      this.write('live', liveArmText(state.catching, this.armSource));
      this.fields.live.dataset.source = state.catching.arm.mode === 'operator_target' ? this.armSource ?? 'operator' : '';
    } else if (this.fields.live) {
      this.write('live', liveInputText(state.input));
      this.fields.live.dataset.source = state.input && state.input.live !== false ? state.input.source : '';
    }
    this.write('haptics', hapticsText(state.haptics));
    const parts = [link.state === 'down' && link.reason ? `down (${link.reason})` : link.state];
    if (link.commands_sent !== undefined) parts.push(`cmd ${link.commands_sent}`);
    if (link.odometry_received !== undefined) parts.push(`odo ${link.odometry_received}`);
    if (link.last_odometry_age_ms !== undefined) parts.push(`age ${link.last_odometry_age_ms.toFixed(0)} ms`);
    parts.push(`dropped ${droppedTotal(link)}`);
    if (link.loss_rate !== undefined) parts.push(`loss ${(100 * link.loss_rate).toFixed(1)} %`);
    if (link.late_command_rate !== undefined) parts.push(`late ${(100 * link.late_command_rate).toFixed(1)} %`);
    // The agent started again under this session: the link came back by a new handshake.
    if (link.agent_restarts) parts.push(`agent restarts ${link.agent_restarts}`);
    this.write('link', parts.join(' · '));
    const delay = [];
    const tau = virtualDelayText(state);
    if (tau) delay.push(tau);
    if (link.rtt_ms) {
      const p99 = link.rtt_ms.p99 === undefined ? '' : `, p99 ${link.rtt_ms.p99.toFixed(0)}`;
      delay.push(`rtt ${link.rtt_ms.p50.toFixed(0)} ms (p95 ${link.rtt_ms.p95.toFixed(0)}, jitter ${link.rtt_ms.jitter.toFixed(1)}${p99})`);
    }
    if (state.state_source) delay.push(state.state_source === 'predicted' ? 'showing the robot τv ahead' : 'showing the last measurement');
    this.write('delay', delay.length ? delay.join(' · ') : '—');
    this.fields.watchdog.hidden = !link.watchdog_stop;
    if (this.fields.armWatchdog) this.fields.armWatchdog.hidden = !state.catching?.arm.watchdog_stop;
    this.write('trial', trialText(state.trial, this.room));
    if (this.fields.trial) this.fields.trial.dataset.state = state.trial ? state.trial.state : '';
    this.write('catching', catchingText(state.catching));
    if (this.fields.catching) this.fields.catching.dataset.armMode = state.catching?.arm.mode ?? '';
    // The catching row only where there is a catching block.
    for (const el of [this.fields.catching, this.fields.catchingLabel]) if (el) el.hidden = !state.catching;
  }

  // gamepad: GamepadInput.status(), when the page reads one; xr:
  // XrControllerInput.status() while a headset presents.
  // In a catching room input is {base_m, source}: the arm's target, or null.
  showInput(input, gamepad = null, xr = null) {
    const arm = 'base_m' in input;
    const verb = arm ? 'move the arm' : 'drive';
    let pad = '';
    if (gamepad && gamepad.connected) pad = gamepad.deadMan ? ' · gamepad: A held' : ` · gamepad: hold A to ${verb}`;
    if (xr) pad += xr.driving ? ' · VR: trigger held' : ` · VR: ${xr.connected ? `hold the trigger to ${verb}` : 'no controller'}`;
    if (!arm) {
      this.write('input', `v ${signed(input.speed_mps, 2)} m/s  κ ${signed(input.curvature_per_m, 2)} 1/m  (${input.source})${pad}`);
      return;
    }
    // The source stays named for the live row while this console's target may still be live there.
    if (input.base_m) this.armSource = input.source;
    const target = input.base_m ? `target ${pointText(input.base_m)}  (${input.source})` : 'no arm target';
    this.write('input', `${target}${pad}`);
  }

  // How old the drawn state is: ageMs since the newest state frame arrived
  // (null before any); stale once it is older than the view trusts. `word`
  // says what a fresh picture is: 'live', or 'replay' for a recording.
  showPicture(ageMs, stale, word = 'live') {
    if (!this.fields.picture) return;
    this.root.dataset.stale = String(stale);
    if (ageMs === null) {
      this.write('picture', 'no state yet');
      return;
    }
    this.write('picture', stale ? `STALE: last state frame ${ageText(ageMs)} ago` : `${word} (frame ${ageText(ageMs)} old)`);
  }

  // Writing only changed text keeps layout work off frames where nothing moved.
  write(field, text) {
    const el = this.fields[field];
    if (el && el.textContent !== text) el.textContent = text;
  }
}
