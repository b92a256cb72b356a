// A study's subject at the console (state.trial carries a subject and this
// console operates the session with its join token): the subject sees only
// what the protocol's display block allows (docs/protocols.md#display), a
// compact panel with the trial count and what to do now in plain words, the
// protocol's instructions with a Ready button before the first trial, and a
// small note that the robot is simulated — none of the technical HUD, the
// view options or the link to the experimenter pages. Once a page has shown
// a subject's view it stays one (an aborted or finished run's last frames
// name no subject), and once it saw the subject uninformed it never shows
// the automatic catching's colour (thesis §4.6: uninformed subjects were not
// told of it).

// What the thesis's subjects saw (thesis §4.3, §4.6), for a server that sends no display block.
export const DEFAULT_DISPLAY = Object.freeze({ scene: true, cues: true, ball: true, trajectory: true, funnel: true, home_marker: true });

// The trial's state in words a subject acts on; `room` is 'catching' or 'driving'.
const SUBJECT_WORDS = {
  idle: () => 'Please wait for the experimenter',
  waiting_operator: () => 'Please wait: the experiment is being set up',
  waiting_ready: () => 'Read the instructions, then press Ready',
  home_required: (room) => (room === 'catching' ? 'Bring the can to the marked home position' : 'Drive to the start and stop there'),
  ready: (room) => (room === 'catching' ? 'Hold the can at home: the throw is coming' : 'Wait at the start for the signal'),
  go: (room) => (room === 'catching' ? 'Catch the ball!' : 'Go! Drive to the finish'),
  running: (room) => (room === 'catching' ? 'Catch the ball!' : 'Drive to the finish'),
  paused: () => 'Pause',
  completed: () => 'Finished: thank you!',
  aborted: () => 'Stopped: please wait for the experimenter',
};

// {count, now}: "Trial n of N" (empty before the first), and what to do now.
// A pause shows the protocol's pause message; nothing else the server says is shown.
export function subjectTrialText(trial, room) {
  if (!trial) return { count: '', now: SUBJECT_WORDS.idle(room) };
  const count = trial.number ? `Trial ${trial.number}${trial.of ? ` of ${trial.of}` : ''}` : '';
  const words = SUBJECT_WORDS[trial.state] ?? SUBJECT_WORDS.idle;
  let now = words(room);
  if (trial.state === 'paused' && trial.message) now = trial.message;
  return { count, now };
}

// Whether this console shows the subject's view: a study's subject at a console that operates the session.
export function isSubjectConsole(trial, role, observing) {
  return Boolean(trial?.subject) && role === 'operator' && !observing;
}

export class SubjectDisplay {
  // doc: the page's document; onReady(): the subject pressed Ready (send {"type":"ready"}).
  constructor(doc, { onReady }) {
    const pick = (id) => doc.getElementById(id);
    this.doc = doc;
    this.onReady = onReady;
    this.el = {
      hud: pick('subject-hud'),
      count: pick('subject-count'),
      now: pick('subject-now'),
      problem: pick('subject-problem'),
      simNote: pick('sim-note'),
      panel: pick('instructions'),
      text: pick('instructions-text'),
      ready: pick('ready-button'),
      readyNote: pick('ready-note'),
      reread: pick('instructions-button'),
    };
    this.active = false;
    this.informed = true; // until a frame of the study says the subject is not
    this.display = DEFAULT_DISPLAY;
    this.instructions = '';
    this.trial = null;
    this.readySent = 0; // Ready presses sent
    this.readyPressedFor = null; // the wait (state/number) Ready was pressed in
    this.rereading = false;
    this.el.ready.addEventListener('click', () => this.pressReady());
    this.el.reread.addEventListener('click', () => {
      this.rereading = !this.rereading;
      this.showPanel();
    });
  }

  // One state frame; returns the state the view and HUD should draw: an
  // uninformed subject's frames never say the arm is assisted.
  accept(state, { role, observing, room }) {
    const trial = state.trial;
    if (!this.active && isSubjectConsole(trial, role, observing)) this.enter();
    if (!this.active) return state;
    this.room = room;
    if (trial?.display) this.display = { ...DEFAULT_DISPLAY, ...trial.display };
    if (trial?.instructions) this.instructions = trial.instructions;
    if (trial?.subject && state.catching && state.catching.informed === false) this.informed = false;
    this.show(trial ?? null);
    if (this.informed || !state.catching) return state;
    return { ...state, catching: { ...state.catching, informed: false, arm: { ...state.catching.arm, assisted: false } } };
  }

  enter() {
    this.active = true;
    this.doc.body.dataset.audience = 'subject';
    this.el.hud.hidden = false;
  }

  show(trial) {
    const { count, now } = subjectTrialText(trial, this.room);
    write(this.el.count, count);
    this.el.count.hidden = count === '';
    write(this.el.now, now);
    this.el.hud.dataset.state = trial?.state ?? '';
    const changed = trial?.state !== this.trial?.state;
    this.trial = trial;
    if (changed) this.setProblem(null); // a refusal or a drop is old news once the run moves on
    if (changed && trial?.state !== 'waiting_ready') {
      this.rereading = false;
      this.readyPressedFor = null; // asked again (the operator left and came back): Ready again
    }
    this.showPanel();
  }

  // The instructions: while the run waits for the subject (or to read again).
  showPanel() {
    const state = this.trial?.state;
    const waiting = state === 'waiting_ready' || state === 'waiting_operator';
    const open = this.active && this.instructions !== '' && (waiting || this.rereading);
    this.el.panel.hidden = !open;
    write(this.el.text, this.instructions);
    const canReady = state === 'waiting_ready';
    this.el.ready.hidden = !canReady;
    this.el.ready.disabled = canReady && this.readyPressedFor === this.trialKey();
    let note = '';
    if (state === 'waiting_operator') note = 'Please wait: the experiment is being set up.';
    else if (this.el.ready.disabled) note = 'Thank you: the first trial starts shortly.';
    write(this.el.readyNote, note);
    this.el.readyNote.hidden = note === '';
    this.el.reread.hidden = !this.active || this.instructions === '' || waiting;
    write(this.el.reread, this.rereading ? 'Close the instructions' : 'Instructions');
  }

  trialKey() {
    return `${this.trial?.state}/${this.trial?.number ?? ''}`;
  }

  pressReady() {
    if (this.trial?.state !== 'waiting_ready' || this.readyPressedFor === this.trialKey()) return;
    this.readyPressedFor = this.trialKey();
    this.readySent += 1;
    this.onReady();
    this.showPanel();
  }

  // The connection's troubles and the server's refusals, in a subject's
  // words; the details are the tooltip, for the experimenter.
  setProblem(message) {
    this.el.problem.hidden = !message;
    write(this.el.problem, message ? 'Something went wrong: please tell the experimenter.' : '');
    this.el.problem.title = message ?? '';
  }

  // What the view may draw (SceneView.setDisplay).
  viewDisplay() {
    const d = this.display;
    return { scene: d.scene, ball: d.ball, trajectory: d.trajectory, funnel: d.funnel, homeMarker: d.home_marker };
  }

  status() {
    return {
      active: this.active,
      informed: this.informed,
      display: { ...this.display },
      instructionsShown: !this.el.panel.hidden,
      readyShown: !this.el.ready.hidden && !this.el.panel.hidden,
      readySent: this.readySent,
      count: this.el.count.textContent,
      now: this.el.now.textContent,
    };
  }
}

function write(el, text) {
  if (el.textContent !== text) el.textContent = text;
}
