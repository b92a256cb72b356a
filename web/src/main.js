import { homeTarget, offsetTarget, padArmTarget, xrArmTarget } from './arm_target.js';
import { AudioCues, safeStorage } from './audio_cues.js';
import { CameraModes } from './camera_rig.js';
import { CommandPad } from './command_pad.js';
import { GamepadInput } from './gamepad_input.js';
import { Hud } from './hud.js';
import { KeyboardInput } from './keyboard_input.js';
import { SceneView } from './scene_view.js';
import { SessionDirectory } from './session_directory.js';
import { SessionLink, Status } from './session_link.js';
import { StereoPanel } from './stereo_panel.js';
import { StereoSettings, pageStorage } from './stereo_settings.js';
import { StateFeed } from './state_feed.js';
import { SubjectDisplay } from './subject_display.js';
import { ToggleControl } from './toggle_control.js';
import { ReplayControls, replayTarget } from './replay_controls.js';
import { XrControllerInput } from './xr_controller_input.js';
import { XrSessionControl } from './xr_session.js';

// Wires the console together: pick a session, open its link, feed the view
// from the scene frame and the view and the HUD from state frames, and feed the
// link from a VR controller, the pad, a gamepad and the keyboard.

const SESSION_RETRY_MS = 2000;
const UPTIME_SLACK_MS = 1000; // clock and request time between the drop and the health answer
const HUD_PERIOD_MS = 100; // numbers that change at 60 Hz are unreadable

// ?observe=1, or a watch link (?session=N&watch=…): the console only
// watches (the experimenter pages embed it so): no input source is
// started, nothing is sent on the link, the HUD says so.
// ?replay=TRIAL (or ?replay_session=N): a recording played back, watched
// the same way, with the replay bar and the free camera; it reads study
// data, so it needs a token: ?token=, or the one the experimenter pages keep
// for this tab (docs/access.md).
let replay = null;
let replayProblem = null;
try {
  replay = replayTarget(location.search);
} catch (err) {
  replayProblem = err.message;
}
const pageParams = new URLSearchParams(location.search);
const observing = pageParams.get('observe') === '1' || pageParams.has('watch') || replay !== null;
const hud = new Hud(document.getElementById('hud'));
const view = new SceneView(document.getElementById('view'));
const keyboard = new KeyboardInput(observing ? new EventTarget() : window);
const pad = new CommandPad(document.getElementById('pad'));
document.getElementById('pad-panel').hidden = observing;
const gamepad = new GamepadInput(observing ? null : navigator);
const xrInput = new XrControllerInput();
const directory = new SessionDirectory();
const storage = safeStorage();
const audio = new AudioCues({ storage, gestureTarget: window });
const feed = new StateFeed({ view, hud, audio, hudPeriodMs: HUD_PERIOD_MS });
// Stereo display: the mode and geometry from localStorage, the mode also from
// ?stereo=<mode>; the panel changes them, the view draws with them.
const stereo = new StereoSettings({ storage: pageStorage(), search: location.search });
new StereoPanel(document.getElementById('stereo-panel'), stereo, window);
view.output.configure(stereo.values);
stereo.onChange((values) => {
  view.output.configure(values);
  page.link?.sendClientInfo();
});

// View and sound options: G the ghost, C the orbit camera, M mute (the
// ghost and mute choices are remembered).
const GHOST_STORAGE_KEY = 'leadtime.view.ghost';
const options = {
  ghost: storage.getItem(GHOST_STORAGE_KEY) !== 'false',
};
function setGhost(on) {
  options.ghost = on;
  storage.setItem(GHOST_STORAGE_KEY, String(on));
  view.setGhostVisible(on);
  ghostToggle.show(on);
}
const ghostToggle = new ToggleControl({ element: document.getElementById('ghost-toggle'), code: 'KeyG', initial: options.ghost, onToggle: setGhost });
view.setGhostVisible(options.ghost);
const cameraToggle = new ToggleControl({
  element: document.getElementById('camera-toggle'),
  code: 'KeyC',
  initial: false,
  onToggle: (on) => {
    view.setCameraMode(on ? CameraModes.orbit : CameraModes.chase);
    cameraToggle.show(view.cameraMode === CameraModes.orbit);
  },
});
// H folds the technical HUD's details away (the trial row stays).
const hudToggle = new ToggleControl({
  element: document.getElementById('hud-toggle'),
  code: 'KeyH',
  initial: false,
  onToggle: (collapsed) => setHudCollapsed(collapsed),
});
function setHudCollapsed(collapsed) {
  hud.setCollapsed(collapsed);
  hudToggle.show(collapsed);
  const button = document.getElementById('hud-toggle');
  button.setAttribute('aria-expanded', String(!collapsed));
  button.firstChild.textContent = collapsed ? 'details ' : 'hide ';
}
const muteLabel = document.getElementById('mute-label');
function showMuted(muted) {
  muteToggle.show(muted);
  muteLabel.textContent = muted ? 'sound muted' : 'sound on';
  muteLabel.parentElement.dataset.muted = String(muted);
}
const muteToggle = new ToggleControl({ element: document.getElementById('mute-toggle'), code: 'KeyM', initial: audio.muted, onToggle: (muted) => audio.setMuted(muted) });
audio.onChange(showMuted);
showMuted(audio.muted);

// A VR headset, when the browser has one: the view follows the head, the
// controller drives while its trigger is held.
const xrSession = new XrSessionControl({
  xr: observing ? null : navigator.xr,
  renderer: view.renderer,
  button: document.getElementById('xr-toggle'),
  onStart: (session) => {
    view.enterXr();
    xrInput.attach(session);
    page.inXr = true;
    page.link?.sendClientInfo();
  },
  onEnd: () => {
    xrInput.detach();
    view.leaveXr();
    page.inXr = false;
    page.link?.sendClientInfo();
  },
  onProblem: (message) => hud.setProblem(message),
});

// A study's subject sees the subject's display (subject_display.js); Ready sends {"type":"ready"}.
const subject = new SubjectDisplay(document, { onReady: () => page.link?.send({ type: 'ready' }) });
hud.problemListener = (message) => subject.setProblem(message);

const page = {
  status: Status.connecting,
  subjectDisplayKey: null, // the display block the view was last given
  subjectStereo: null, // the subject whose stereo settings this page uses
  subjectStereoKey: null,
  lastSource: 'keyboard',
  lastPictureAt: -Infinity,
  wasStale: false,
  session: null,
  link: null, // the open SessionLink
  inXr: false, // presenting in a headset: the stereo mode the server is told is 'xr'
  armHome: null, // a catching room's home target for the can's base [m, room frame]
};

const DRIVE_PAD_LABELS = { top: 'forward', bottom: 'reverse', left: 'left', right: 'right', name: 'speed and curvature pad: drag up to drive forward, sideways to turn' };
const ARM_PAD_LABELS = { top: 'up', bottom: 'down', left: 'left', right: 'right', name: 'arm target pad: drag to move the can up, down, left and right from home' };
const DRIVE_HINT = document.getElementById('pad-hint').innerHTML;
const ARM_HINT = 'drag the pad, or hold <kbd>↑</kbd><kbd>↓</kbd><kbd>←</kbd><kbd>→</kbd> / <kbd>W</kbd><kbd>A</kbd><kbd>S</kbd><kbd>D</kbd>, <kbd>Q</kbd><kbd>E</kbd> for depth, or hold a gamepad\'s <kbd>A</kbd> and use its sticks';

// Read-only view of the console for tests and for debugging in devtools.
Object.defineProperty(window, 'leadtime', {
  value: Object.freeze({
    get status() { return page.status; },
    get lastState() { return feed.lastState; },
    get framesRendered() { return view.framesRendered; },
    get statesReceived() { return feed.statesReceived; },
    get sessionId() { return page.session ? page.session.id : null; },
    get observing() { return observing; },
    // Each held key's role and when the console took its press (performance.now()).
    get keysHeldSince() { return Object.fromEntries(keyboard.heldSince); },
    // The pose drawn in the last frame and how it was found (PoseInterpolator.sample).
    get drawnPose() { return { ...view.drawn }; },
    // The last n renders, oldest first: {frame, time_ms, x_m, y_m, heading_rad, mode, display_ns, from_seq, to_seq, fraction}.
    recentRenders: (n) => view.recentRenders(n),
    // How far the display clock runs behind the fastest frame, and what it is made of.
    get interpolation() {
      const i = view.interpolator;
      return { playoutMs: i.playoutMs, periodMs: i.periodMs, jitterMs: i.jitterMs, resets: i.resets };
    },
    get stale() { return view.stale; },
    get robotDimmed() { return view.robot.dimmed; },
    get frameAgeMs() { return view.frameAge(); },
    get ghost() { return { enabled: options.ghost, visible: view.ghost.group.visible, x: view.ghost.group.position.x, z: view.ghost.group.position.z }; },
    get cameraMode() { return view.cameraMode; },
    // A catching room's home target for the can's base [m, room frame], null in a driving room.
    get armHome() { return page.armHome ? [...page.armHome] : null; },
    get cameraPosition() { return view.camera.position.toArray(); },
    get commandArrow() { return { visible: view.arrow.mesh.visible, ...view.arrow.shown, tip: [...view.arrow.shown.tip] }; },
    get gamepad() { return gamepad.status(); },
    // {state, reason, presenting, referenceSpace, controller: {connected, handedness, trigger, driving, pose, start, command}}
    get xr() { return { ...xrSession.status(), controller: xrInput.status() }; },
    get audio() {
      return { muted: audio.muted, context: audio.contextState, counts: JSON.parse(JSON.stringify(audio.counts)), collisionCues: feed.collisionCues };
    },
    // For whoever starts trials: the "go" sound.
    playGoCue: () => audio.go(),
    // A catching room's arm, ball and funnel as drawn in the last frame, and
    // the go/catch cues the stream has triggered.
    get catching() {
      const arm = view.arm;
      const c = view.catching;
      return {
        arm: arm ? { joints_rad: [...arm.joints_rad], assistedShown: arm.assistedShown, dimmed: arm.dimmed, canWorld: arm.canWorldPosition().toArray() } : null,
        ballVisible: c.ball.visible,
        trajectoryVisible: c.line.visible,
        funnelVisible: c.funnel.visible,
        ballWorld: c.ball.position.toArray(),
        trajectorySamples: c.samplesShown,
        cues: { ...feed.cues },
      };
    },
    get worldObjects() { return view.worldObjects; },
    get worldSource() { return view.worldSource; },
    // {mode, eyeSeparation_m, zeroParallax_m, screenWidth_m}
    get stereo() { return stereo.values; },
    get subjectStereo() { return page.subjectStereo; },
    // {active, informed, display, instructionsShown, readyShown, readySent, count, now}: the subject's view.
    get subject() { return subject.status(); },
    get homeMarker() { return { visible: view.homeMarker.group.visible, world: view.homeMarker.group.position.toArray() }; },
    get hudCollapsed() { return hud.root.dataset.collapsed === 'true'; },
    get sceneShown() { return view.world ? view.world.group.visible : false; },
    // The last frame's eye cameras: projection and world matrices, frustums, viewports.
    stereoDebug: () => view.output.debug(),
  }),
  enumerable: true,
});

// A VR controller wins while its trigger is held: an operator in a headset
// sees neither the pad nor the keys. Then the pad while it is held, since it
// is the deliberate, analogue input; then a gamepad while its dead-man button
// is held; then the keyboard. A controller without the trigger, like a
// gamepad without the button, commands nothing.
function currentInput(now = performance.now()) {
  if (page.armHome) return currentArmTarget(now);
  let command;
  if (xrInput.active()) {
    command = xrInput.command();
    page.lastSource = 'xr';
  } else if (pad.active) {
    command = pad.command();
    page.lastSource = 'pad';
  } else if (gamepad.active) {
    command = gamepad.command();
    page.lastSource = 'gamepad';
  } else {
    command = keyboard.command();
    if (keyboard.active) page.lastSource = 'keyboard';
  }
  return { ...command, source: page.lastSource };
}

// A catching room: the same inputs in the same order place the can's base
// (arm_target.js), each from the home target; with none held there is no
// target, and the server's automatic catching has the arm.
function currentArmTarget(now) {
  const home = page.armHome;
  let base_m = null;
  const xrMoved = xrInput.displacement(now);
  if (xrMoved) {
    base_m = xrArmTarget(home, xrMoved, view.xrYaw);
    page.lastSource = 'xr';
  } else if (pad.active) {
    base_m = padArmTarget(home, pad.offsetNow);
    page.lastSource = 'pad';
  } else if (gamepad.active) {
    base_m = gamepad.armTarget(home);
    page.lastSource = 'gamepad';
  } else if (keyboard.armActive) {
    base_m = offsetTarget(home, keyboard.armOffset(now));
    page.lastSource = 'keyboard';
  }
  return { base_m, source: page.lastSource };
}

// The scene says which room this is: with an arm, the inputs place its target.
function onScene(scene) {
  view.setWorld(scene);
  page.armHome = scene?.arm ? homeTarget(scene.arm) : null;
  pad.setLabels(page.armHome ? ARM_PAD_LABELS : DRIVE_PAD_LABELS);
  hud.setRoom(page.armHome ? 'catching' : 'driving');
  document.getElementById('pad-hint').innerHTML = page.armHome ? ARM_HINT : DRIVE_HINT;
}

function setStatus(status) {
  page.status = status;
  hud.setStatus(status);
}

function onState(state) {
  if (state.replay && replayControls) replayControls.update(state.replay);
  if (state.trial?.subject) useSubjectStereo(state.trial.subject);
  feed.accept(showToSubject(state), performance.now());
}

// A study's subject at this console: what the protocol's display allows,
// drawn and sounded; the state as the subject may see it.
function showToSubject(state) {
  const shown = subject.accept(state, { role: hud.role, observing, room: page.armHome ? 'catching' : 'driving' });
  if (!subject.active) return shown;
  const key = JSON.stringify(subject.display);
  if (key !== page.subjectDisplayKey) {
    page.subjectDisplayKey = key;
    view.setDisplay(subject.viewDisplay());
    feed.audio = subject.display.cues ? audio : null;
  }
  return shown;
}

let replayControls = null;

// A study session's subject brings their own stereo settings: used for this
// page as soon as the server says whose session it is (once per subject).
function useSubjectStereo(subject) {
  const key = `${subject.code} ${JSON.stringify(subject.stereo)}`;
  if (page.subjectStereoKey === key) return;
  page.subjectStereoKey = key;
  try {
    stereo.useSubjectSettings(subject.stereo);
    page.subjectStereo = subject.code;
  } catch (err) {
    hud.setProblem(`subject ${subject.code}'s stereo settings: ${err.message}`);
  }
}

// The token a replay reads with: the page's ?token=, or the experimenter
// pages' for this tab (their tab's sessionStorage comes with a link they open).
function replayToken() {
  const given = pageParams.get('token');
  if (given) return given;
  try {
    return window.sessionStorage.getItem('leadtime.experimenterToken');
  } catch {
    return null;
  }
}

// Plays a recording: the server's replay socket instead of a session's.
// It opens in the chase view, where the operator sat (the orbit camera, C,
// looks from anywhere, §4.3.1), paused at 0 s; the HUD names the recorded
// session the frames come from, not the trial's number.
function startReplay(target) {
  const what = target.kind === 'trials' ? `trial ${target.id}` : `session ${target.id}`;
  hud.setSession({ id: '—', name: `replay of ${what}` });
  let role = null;
  let shownSession = null;
  const link = new SessionLink({
    sessionId: target.id,
    path: `/ws/replay/${target.kind}/${target.id}`,
    readToken: replayToken(),
    sendsInput: false,
    readInput: currentInput,
    onRole: (r) => {
      role = r;
      hud.setRole(r);
    },
    onScene,
    onState: (state) => {
      if (state.session_id !== shownSession) {
        shownSession = state.session_id;
        hud.setSession({ id: state.session_id, name: `replay of ${what}` });
        if (role) hud.setRole(role);
      }
      onState(state);
    },
    onStatus: setStatus,
    onProblem: (message) => hud.setProblem(message),
    onClosed: () => {},
  });
  replayControls = new ReplayControls(document.getElementById('replay-panel'), (message) => link.send(message));
  replayControls.show(`replay of ${what}: the recorded arm, ball and robot`);
  if (!replayToken()) {
    setStatus(Status.disconnected);
    hud.setProblem('a replay reads study data: open it from the experimenter pages, or add ?token= with your token');
    return null;
  }
  link.start();
  return link;
}

// After each render: the VR controller read in this XR frame, the operator's
// own input, and how old the picture is (at once when it turns stale or live
// again, else at the HUD's rate).
function onFrame(_frames, xrFrame) {
  if (xrFrame) xrInput.update(xrFrame, view.renderer.xr.getReferenceSpace());
  if (!observing) hud.showInput(currentInput(), gamepad.supported ? gamepad.status() : null, view.presenting ? xrInput.status() : null);
  const now = performance.now();
  const stale = view.stale;
  if (stale !== page.wasStale || now - page.lastPictureAt >= HUD_PERIOD_MS) {
    page.wasStale = stale;
    page.lastPictureAt = now;
    hud.showPicture(view.frameAge(now), stale, replay ? 'replay' : 'live');
  }
}

function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}

// Keeps trying until a session is found or made: the server may still be
// starting, and the operator should see why nothing moves.
async function chooseSession() {
  for (;;) {
    try {
      return await directory.choose(location.search);
    } catch (err) {
      setStatus(Status.disconnected);
      hud.setProblem(`${err.message}; retrying`);
      await sleep(SESSION_RETRY_MS);
    }
  }
}

function connect(session) {
  page.session = session;
  hud.setSession(session);
  // This release only has the simulated agent, so the badge stays unless the
  // server says outright that the robot is real.
  document.getElementById('sim-badge').hidden = session.simulated_robot === false;
  document.getElementById('sim-note').hidden = session.simulated_robot === false;
  if (session.status !== 'active') {
    setStatus(Status.disconnected);
    hud.setProblem(`session ${session.id} has ended; open the console without ?session= to start a new one`);
    return;
  }
  hud.setProblem(null);
  let droppedAt = null; // when the connection first dropped since it last worked
  const link = new SessionLink({
    sessionId: session.id,
    joinToken: session.join_token ?? null,
    watchToken: session.watch_token ?? null,
    observe: observing,
    onRole: (role) => hud.setRole(role),
    readInput: currentInput,
    sendsInput: !observing,
    readStereoMode: () => (page.inXr ? 'xr' : stereo.values.mode),
    onScene,
    onState,
    onStatus: (status) => {
      if (status === Status.connected || status === Status.linkDown) droppedAt = null;
      setStatus(status);
    },
    onProblem: (message) => hud.setProblem(message),
    onClosed: () => {
      if (droppedAt === null) droppedAt = performance.now();
      checkSessionStillLive(link, session.id, droppedAt);
    },
  });
  page.link = link;
  link.start();
  return link;
}

// A socket that keeps closing may mean the session ended or was deleted;
// reconnecting then would only spin. If the server restarted since the
// connection dropped (it ends the sessions an earlier run left active) and
// this page chose the session itself, choose again, as at page load, and
// drive on. If the session was ended while the server ran on, or this page
// was opened for that one session (?session=), stop and say so.
async function checkSessionStillLive(link, id, droppedAt) {
  let gone = null;
  let restarted = false;
  try {
    const session = await directory.get(id);
    if (session.status === 'ended') gone = 'has ended';
  } catch (err) {
    if (err.httpStatus === 404) gone = 'no longer exists';
    // Anything else (server restarting) is left to the link's reconnect.
  }
  if (!gone || link.stopped) return;
  try {
    const health = await directory.health();
    restarted = health.uptime_s * 1000 < performance.now() - droppedAt + UPTIME_SLACK_MS;
  } catch {
    // Unknown: treated as not restarted, so nothing is driven unasked.
  }
  if (link.stopped) return;
  link.stop();
  const explicit = new URLSearchParams(location.search).has('session');
  if (explicit || !restarted) {
    hud.setProblem(`session ${id} ${gone}; reload the page to start a new one`);
    return;
  }
  hud.setProblem(`session ${id} ${gone}: the server restarted; choosing a session again`);
  connect(await chooseSession());
}

view.start(onFrame);
if (observing) hud.setObserving();
setStatus(Status.connecting);
if (replayProblem) {
  setStatus(Status.disconnected);
  hud.setProblem(replayProblem);
} else if (replay) {
  startReplay(replay);
} else {
  chooseSession().then(connect);
}
