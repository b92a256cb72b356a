// The "Enter VR" control: an immersive-vr WebXR session through three.js's
// WebXRManager. The control shows only when the browser has WebXR and says a
// headset can present (WebXR needs a secure context: https, or localhost);
// otherwise it stays hidden and the console is unchanged. While presenting,
// the renderer's animation loop runs on the session's frames and the headset
// draws both eyes; ending the session gives the page its own loop and stereo
// mode back. A session that fails to start is reported, not thrown.

export const XrStates = Object.freeze({
  absent: 'absent', // no navigator.xr
  unsupported: 'unsupported', // WebXR, but no immersive-vr device
  ready: 'ready',
  starting: 'starting',
  presenting: 'presenting',
});

const LABELS = { ready: 'Enter VR', starting: 'starting VR…', presenting: 'Exit VR' };

export class XrSessionControl {
  // onStart(session) and onEnd() bracket a session; onProblem(message|null).
  constructor({ xr = globalThis.navigator?.xr, renderer, button, onStart = () => {}, onEnd = () => {}, onProblem = () => {} }) {
    this.xr = xr ?? null;
    this.renderer = renderer;
    this.button = button;
    this.onStart = onStart;
    this.onEnd = onEnd;
    this.onProblem = onProblem;
    this.session = null;
    this.referenceSpaceType = null;
    this.reason = null; // why there is no VR, for window.leadtime.xr
    this.showedProblem = false;
    this.show(this.xr ? XrStates.unsupported : XrStates.absent);
    if (!this.xr) {
      this.reason = 'this browser has no WebXR (or the page is not on https or localhost)';
      return;
    }
    button.addEventListener('click', () => this.toggle());
    renderer.xr.addEventListener('sessionend', () => this.ended());
    // A headset plugged in or taken away later.
    this.xr.addEventListener?.('devicechange', () => this.detect());
    this.detect();
  }

  async detect() {
    if (this.state === XrStates.starting || this.state === XrStates.presenting) return;
    let supported = false;
    try {
      supported = await this.xr.isSessionSupported('immersive-vr');
    } catch (err) {
      this.reason = `immersive VR refused: ${err.message}`;
    }
    if (this.state === XrStates.starting || this.state === XrStates.presenting) return;
    if (supported) this.reason = null;
    else if (!this.reason) this.reason = 'no VR headset available to this browser';
    this.show(supported ? XrStates.ready : XrStates.unsupported);
  }

  show(state) {
    this.state = state;
    const usable = state === XrStates.ready || state === XrStates.starting || state === XrStates.presenting;
    this.button.hidden = !usable;
    this.button.disabled = state === XrStates.starting;
    this.button.dataset.xr = state;
    this.button.setAttribute('aria-pressed', String(state === XrStates.presenting));
    if (LABELS[state]) this.button.textContent = LABELS[state];
  }

  toggle() {
    if (this.state === XrStates.ready) this.enter();
    else if (this.state === XrStates.presenting) this.exit();
  }

  // Called from the click: requestSession needs the operator's gesture.
  async enter() {
    this.show(XrStates.starting);
    let session = null;
    try {
      session = await this.xr.requestSession('immersive-vr', { optionalFeatures: ['local-floor'] });
      this.referenceSpaceType = await floorOrLocal(session);
      const { xr } = this.renderer;
      xr.enabled = true;
      xr.setReferenceSpaceType(this.referenceSpaceType);
      await xr.setSession(session);
      this.session = session;
      this.show(XrStates.presenting);
      if (this.showedProblem) this.onProblem(null);
      this.showedProblem = false;
      this.onStart(session);
    } catch (err) {
      this.renderer.xr.enabled = false;
      this.session = null;
      this.show(XrStates.ready);
      this.showedProblem = true;
      this.onProblem(`VR did not start: ${err.message}`);
      if (session) session.end().catch(() => {});
    }
  }

  exit() {
    if (this.session) this.session.end().catch(() => this.ended());
  }

  // three.js has given the page back its animation loop and canvas size; also
  // after a session that failed half-way through setSession.
  ended() {
    this.session = null;
    this.renderer.xr.enabled = false;
    if (this.state === XrStates.presenting) this.show(XrStates.ready);
    this.onEnd();
  }

  status() {
    return { state: this.state, reason: this.reason, presenting: this.state === XrStates.presenting, referenceSpace: this.referenceSpaceType };
  }
}

// 'local-floor' is asked for, not required: a headset that does not grant it
// gets 'local', whose origin is the head's starting pose. The view puts the
// starting head at the chase camera either way (scene_view.js).
async function floorOrLocal(session) {
  try {
    await session.requestReferenceSpace('local-floor');
    return 'local-floor';
  } catch {
    return 'local';
  }
}
