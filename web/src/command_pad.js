// A drag pad for speed and curvature (the handle mapping of thesis
// eq. 3.1; docs/console.md, on a screen): up = forward speed, sideways = curvature, positive to
// the LEFT. Releasing the pointer returns the command to zero. In a catching
// room the knob's offset places the arm's target instead (arm_target.js).

const SPEED_MAX_MPS = 1.0;
const CURVATURE_MAX_PER_M = 2.0;
const DEAD_ZONE = 0.06; // fraction of the half-width that reads as exactly zero

function shape(value) {
  const magnitude = Math.min(1, Math.abs(value));
  if (magnitude < DEAD_ZONE) return 0;
  return (Math.sign(value) * (magnitude - DEAD_ZONE)) / (1 - DEAD_ZONE);
}

export class CommandPad {
  constructor(element) {
    this.element = element;
    this.knob = element.querySelector('.pad-knob');
    this.pointerId = null;
    this.offset = { x: 0, y: 0 }; // -1..1, +y up
    element.addEventListener('pointerdown', (e) => this.onDown(e));
    element.addEventListener('pointermove', (e) => this.onMove(e));
    for (const type of ['pointerup', 'pointercancel', 'lostpointercapture']) {
      element.addEventListener(type, (e) => this.onRelease(e));
    }
  }

  // The words at the pad's edges and its accessible name: driving (the
  // default) or, in a catching room, where the arm's target goes.
  setLabels({ top, bottom, left, right, name }) {
    const words = { top, bottom, left, right };
    for (const [edge, text] of Object.entries(words)) {
      const label = this.element.querySelector(`.pad-${edge}`);
      if (label) label.textContent = text;
    }
    this.element.setAttribute('aria-label', name);
  }

  // The knob's offset, −1..1 each, +x right, +y up; zero when released.
  get offsetNow() {
    return { ...this.offset };
  }

  get active() {
    return this.pointerId !== null;
  }

  command() {
    if (!this.active) return { speed_mps: 0, curvature_per_m: 0 };
    return {
      speed_mps: shape(this.offset.y) * SPEED_MAX_MPS,
      // Dragging right turns right, which is negative curvature in the robot frame.
      curvature_per_m: -shape(this.offset.x) * CURVATURE_MAX_PER_M,
    };
  }

  onDown(event) {
    if (this.active) return; // a second finger does not take over the pad
    this.pointerId = event.pointerId;
    this.element.setPointerCapture(event.pointerId);
    this.element.classList.add('active');
    this.onMove(event);
  }

  onMove(event) {
    if (event.pointerId !== this.pointerId) return;
    const box = this.element.getBoundingClientRect();
    const half = Math.min(box.width, box.height) / 2;
    const x = (event.clientX - (box.left + box.width / 2)) / half;
    const y = -(event.clientY - (box.top + box.height / 2)) / half;
    this.offset = { x: Math.max(-1, Math.min(1, x)), y: Math.max(-1, Math.min(1, y)) };
    this.drawKnob();
    event.preventDefault();
  }

  onRelease(event) {
    if (event.pointerId !== this.pointerId) return;
    this.pointerId = null;
    this.offset = { x: 0, y: 0 };
    this.element.classList.remove('active');
    this.drawKnob();
  }

  drawKnob() {
    const half = Math.min(this.element.clientWidth, this.element.clientHeight) / 2 - 19;
    this.knob.style.transform = `translate(${this.offset.x * half}px, ${-this.offset.y * half}px)`;
  }
}
