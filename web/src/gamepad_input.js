import { gamepadArmTarget } from './arm_target.js';

// A game controller through the Gamepad API as a speed-curvature command:
// left stick up = forward speed, sideways = curvature (positive to the LEFT),
// with a dead-man button. Only while button 0 (A / cross on a "standard"
// pad) is held does the stick command anything; let go and the command is
// zero at once, whatever the stick says, and the pad is not the live input.
// The API has no events for axes, so the pad is read each time a command
// is asked for. In a catching room the sticks place the arm's target
// instead (arm_target.js), with the same dead-man rule.

const FORWARD_MAX_MPS = 1.0;
const REVERSE_MAX_MPS = 0.5;
const CURVATURE_MAX_PER_M = 2.0;
const DEAD_ZONE = 0.12; // sticks rarely rest at exactly zero
const DEAD_MAN_BUTTON = 0;

function shape(value) {
  const magnitude = Math.min(1, Math.abs(value));
  if (magnitude < DEAD_ZONE) return 0;
  return (Math.sign(value) * (magnitude - DEAD_ZONE)) / (1 - DEAD_ZONE);
}

function pressed(button) {
  if (button === undefined || button === null) return false;
  return typeof button === 'object' ? button.pressed === true : button === 1.0;
}

export class GamepadInput {
  // nav: the object with getGamepads() (navigator; a fake one in tests).
  constructor(nav = globalThis.navigator) {
    this.nav = nav;
    this.supported = typeof nav?.getGamepads === 'function';
  }

  // The first connected pad, or null.
  read() {
    if (!this.supported) return null;
    let pads;
    try {
      pads = this.nav.getGamepads();
    } catch {
      return null; // a browser may refuse outside a secure context
    }
    for (const pad of pads ?? []) {
      if (pad && pad.connected !== false) return pad;
    }
    return null;
  }

  // { connected, name, deadMan, stick: [x, y] } for the HUD.
  status() {
    const pad = this.read();
    if (!pad) return { connected: false, name: null, deadMan: false, stick: [0, 0] };
    return {
      connected: true,
      name: pad.id,
      deadMan: pressed(pad.buttons?.[DEAD_MAN_BUTTON]),
      stick: [Number(pad.axes?.[0] ?? 0), Number(pad.axes?.[1] ?? 0)],
    };
  }

  // True while a pad is connected and its dead-man button is held.
  get active() {
    const pad = this.read();
    return pad !== null && pressed(pad.buttons?.[DEAD_MAN_BUTTON]);
  }

  command() {
    const pad = this.read();
    if (!pad || !pressed(pad.buttons?.[DEAD_MAN_BUTTON])) return { speed_mps: 0, curvature_per_m: 0 };
    const x = Number(pad.axes?.[0] ?? 0);
    const y = Number(pad.axes?.[1] ?? 0);
    if (!Number.isFinite(x) || !Number.isFinite(y)) return { speed_mps: 0, curvature_per_m: 0 };
    // Stick up reads negative on every mapping browsers use.
    const forward = 0 - shape(y); // 0 - x, not -x: no negative zero
    return {
      speed_mps: forward >= 0 ? forward * FORWARD_MAX_MPS : forward * REVERSE_MAX_MPS,
      // Stick right turns right: negative curvature in the robot frame.
      curvature_per_m: 0 - shape(x) * CURVATURE_MAX_PER_M,
    };
  }

  // The arm target [m, room frame] from `home`: left stick y/z, right stick
  // vertical x; null without a pad or without the dead-man button.
  armTarget(home) {
    const pad = this.read();
    if (!pad || !pressed(pad.buttons?.[DEAD_MAN_BUTTON])) return null;
    const axis = (i) => Number(pad.axes?.[i] ?? 0);
    const sticks = { leftX: shape(axis(0)), leftY: shape(axis(1)), rightY: shape(axis(3)) };
    if (!Object.values(sticks).every(Number.isFinite)) return null;
    return gamepadArmTarget(home, sticks);
  }
}
