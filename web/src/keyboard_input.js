// Arrow keys / WASD as a speed-curvature command. Forward speed ramps up while
// the key is held so a tap gives a gentle nudge; any release drops to zero at
// once because stopping must never wait for a ramp.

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
]);

export class KeyboardInput {
  constructor(target = window) {
    this.heldSince = new Map(); // role -> performance.now() of the press
    target.addEventListener('keydown', (e) => this.onKey(e, true));
    target.addEventListener('keyup', (e) => this.onKey(e, false));
    // Keys released while the page had no focus never send keyup.
    target.addEventListener('blur', () => this.heldSince.clear());
    document.addEventListener('visibilitychange', () => {
      if (document.hidden) this.heldSince.clear();
    });
  }

  onKey(event, down) {
    const role = KEY_ROLES.get(event.code);
    if (!role || event.ctrlKey || event.metaKey || event.altKey) return;
    event.preventDefault(); // arrows would otherwise scroll the page
    if (!down) this.heldSince.delete(role);
    else if (!this.heldSince.has(role)) this.heldSince.set(role, performance.now());
  }

  get active() {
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
}
