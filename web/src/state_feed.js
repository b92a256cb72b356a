// What the page does with each state frame, shared by the console and the
// benchmark page: keep it, hand it to the view (with its arrival time, for
// interpolation), play the cues — a collision when the simulated robot's
// collision count rises; "go" when a throw starts (the drawn ball, τv
// ahead, begins to fly) or, where there is no ball, when a trial turns to
// "go"; a bell when a throw is reported caught — and refresh the HUD at a
// readable rate. Each cue sounds once per event, however many frames repeat it.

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
    this.cueKeys = { go: null, catch: null }; // the event each cue last sounded for
    this.cues = { go: 0, catch: 0 };
  }

  accept(state, arrivalMs = performance.now()) {
    this.lastState = state;
    this.statesReceived += 1;
    this.lastArrivalMs = arrivalMs;
    this.view.setState(state, arrivalMs);
    this.watchCollisions(state);
    this.watchTrial(state);
    if (arrivalMs - this.lastHudAt >= this.hudPeriodMs) {
      this.lastHudAt = arrivalMs;
      this.hud.showState(state);
    }
  }

  watchTrial(state) {
    const { catching, trial } = state;
    const session = state.session_id;
    if (catching) {
      const ball = catching.ball;
      if (ball && ball.in_flight) this.cue('go', `${session}/throw/${ball.throw_number}`);
      const last = catching.last_throw;
      if (last && last.caught) this.cue('catch', `${session}/throw/${last.throw_number}`);
    } else if (trial && trial.state === 'go') {
      this.cue('go', `${session}/trial/${trial.number ?? ''}`);
    }
  }

  // The first frame of a session shows what already happened: it sets the
  // keys without a sound, so a page opened mid-throw does not cheer late.
  cue(name, key) {
    const previous = this.cueKeys[name];
    if (previous === key) return;
    this.cueKeys[name] = key;
    if (previous === null && this.statesReceived === 1) return;
    this.cues[name] += 1;
    if (!this.audio) return;
    if (name === 'go') this.audio.go();
    else this.audio.caught();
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
