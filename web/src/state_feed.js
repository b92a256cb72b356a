// What the page does with each state frame, shared by the console and the
// benchmark page: keep it, hand it to the view (with its arrival time, for
// interpolation), play the collision cue when the simulated robot's
// collision count rises, and refresh the HUD at a readable rate.

export class StateFeed {
  constructor({ view, hud, audio = null, hudPeriodMs = 100 }) {
    this.view = view;
    this.hud = hud;
    this.audio = audio;
    this.hudPeriodMs = hudPeriodMs;
    this.lastState = null;
    this.statesReceived = 0;
    this.lastArrivalMs = null;
    this.lastHudAt = -Infinity;
    this.collisions = null; // the count of the session below, as last seen
    this.collisionSession = null;
    this.collisionCues = 0;
  }

  accept(state, arrivalMs = performance.now()) {
    this.lastState = state;
    this.statesReceived += 1;
    this.lastArrivalMs = arrivalMs;
    this.view.setState(state, arrivalMs);
    this.watchCollisions(state);
    if (arrivalMs - this.lastHudAt >= this.hudPeriodMs) {
      this.lastHudAt = arrivalMs;
      this.hud.showState(state);
    }
  }

  // Only a rise within one session is a new collision: the first count seen,
  // and a count from another session, are where counting starts.
  watchCollisions(state) {
    const count = state.debug_ground_truth?.collisions;
    if (count === undefined) return;
    if (this.collisionSession === state.session_id && this.collisions !== null && count > this.collisions) {
      this.collisionCues += 1;
      if (this.audio) this.audio.collision();
    }
    this.collisionSession = state.session_id;
    this.collisions = count;
  }
}
