import { advanceKeyboardOffset } from './arm_target.js';

// Arrow keys / WASD as a speed-curvature command. Forward speed ramps up while
// the key is held so a tap gives a gentle nudge; any release drops to zero at
// once because stopping must never wait for a ramp.
// In a catching room the same keys move the arm's target instead (up/down,
// left/right as the operator sees them from behind the arm; PageUp/Q away
// towards the launcher, PageDown/E back), from home each time a key goes
// down with none held, at a steady speed (arm_target.js).

const FORWARD_MAX_MPS = 1.0;
const REVERSE_MAX_MPS = 0.5;
const RAMP_MPS_PER_S = 2.0;
const TURN_CURVATURE_PER_M = 1.5;

// KeyboardEvent.code names physical keys, so WASD works on any layout.
const KEY_ROLES = new Map([
  ['ArrowUp', 'forward'], ['KeyW', 'forward'],
  ['ArrowDown', 'reverse'], ['KeyS', 'reverse'],
  ['ArrowLeft', 'left'], ['KeyA', 'left'],
  ['ArrowRight', 'right'], ['KeyD', 'right'],
  ['PageUp', 'away'], ['KeyQ', 'away'],
  ['PageDown', 'back'], ['KeyE', 'back'],
]);
const DRIVE_ROLES = ['forward', 'reverse', 'left', 'right'];
// Each role's direction for the arm target in the room frame (x towards the
// launcher, y left, z up); the operator behind the arm has +y on the left.
const ARM_DIRECTIONS = {
  forward: [0, 0, 1], reverse: [0, 0, -1],
  left: [0, 1, 0], right: [0, -1, 0],
  away: [1, 0, 0], back: [-1, 0, 0],
};

export class KeyboardInput {
  constructor(target = window) {
    this.heldSince = new Map(); // role -> performance.now() of the press
    this.armOffset_m = [0, 0, 0]; // the arm target's offset from home while keys are held
    this.armAt = 0; // when armOffset_m was last advanced
    this.direction = [0, 0, 0];
    target.addEventListener('keydown', (e) => this.onKey(e, true));
    target.addEventListener('keyup', (e) => this.onKey(e, false));
    // Keys released while the page had no focus never send keyup.
    target.addEventListener('blur', () => this.heldSince.clear());
    document.addEventListener('visibilitychange', () => {
      if (document.hidden) this.heldSince.clear();
    });
  }

  onKey(event, down, now = performance.now()) {
    const role = KEY_ROLES.get(event.code);
    if (!role || event.ctrlKey || event.metaKey || event.altKey) return;
    event.preventDefault(); // arrows would otherwise scroll the page
    // The target moves with the keys held until now, then with the new set.
    if (this.heldSince.size > 0) this.advanceArm(now);
    if (!down) this.heldSince.delete(role);
    else if (!this.heldSince.has(role)) {
      if (this.heldSince.size === 0) this.armOffset_m = [0, 0, 0];
      this.heldSince.set(role, now);
      this.armAt = now;
    }
  }

  // True while a driving key is held.
  get active() {
    return DRIVE_ROLES.some((role) => this.heldSince.has(role));
  }

  // True while any key that moves the arm is held.
  get armActive() {
    return this.heldSince.size > 0;
  }

  command(now = performance.now()) {
    const ramp = (role, max) => {
      const since = this.heldSince.get(role);
      return since === undefined ? 0 : Math.min(max, (RAMP_MPS_PER_S * (now - since)) / 1000);
    };
    const forward = ramp('forward', FORWARD_MAX_MPS);
    const reverse = ramp('reverse', REVERSE_MAX_MPS);
    // Opposite keys together cancel rather than let the first pressed win.
    const speed = forward > 0 && reverse > 0 ? 0 : forward - reverse;
    const left = this.heldSince.has('left') ? 1 : 0;
    const right = this.heldSince.has('right') ? 1 : 0;
    return { speed_mps: speed, curvature_per_m: (left - right) * TURN_CURVATURE_PER_M };
  }

  advanceArm(now) {
    this.direction.fill(0);
    for (const role of this.heldSince.keys()) {
      const d = ARM_DIRECTIONS[role];
      for (let i = 0; i < 3; i += 1) this.direction[i] += d[i]; // opposite keys cancel
    }
    advanceKeyboardOffset(this.armOffset_m, this.direction, (now - this.armAt) / 1000);
    this.armAt = Math.max(this.armAt, now);
  }

  // The arm target's offset from home [m, room frame] while keys are held, else null.
  armOffset(now = performance.now()) {
    if (!this.armActive) return null;
    this.advanceArm(now);
    return [...this.armOffset_m];
  }
}
