import { CommandPad } from './command_pad.js';
import { Hud } from './hud.js';
import { KeyboardInput } from './keyboard_input.js';
import { SceneView } from './scene_view.js';
import { SessionDirectory } from './session_directory.js';
import { SessionLink, Status } from './session_link.js';

// Wires the console together: pick a session, open its link, feed the view
// from the scene frame and the view and the HUD from state frames, and feed the
// link from the pad and the keyboard.

const SESSION_RETRY_MS = 2000;
const HUD_PERIOD_MS = 100; // numbers that change at 60 Hz are unreadable

const hud = new Hud(document.getElementById('hud'));
const view = new SceneView(document.getElementById('view'));
const keyboard = new KeyboardInput(window);
const pad = new CommandPad(document.getElementById('pad'));
const directory = new SessionDirectory();

const page = {
  status: Status.connecting,
  lastState: null,
  statesReceived: 0,
  lastSource: 'keyboard',
  lastHudAt: -Infinity,
};

// Read-only view of the console for tests and for debugging in devtools.
Object.defineProperty(window, 'leadtime', {
  value: Object.freeze({
    get status() { return page.status; },
    get lastState() { return page.lastState; },
    get framesRendered() { return view.framesRendered; },
    get statesReceived() { return page.statesReceived; },
    get worldObjects() { return view.worldObjects; },
    get worldSource() { return view.worldSource; },
  }),
  enumerable: true,
});

// The pad wins while it is held, since it is the deliberate, analogue input.
function currentInput() {
  let command;
  if (pad.active) {
    command = pad.command();
    page.lastSource = 'pad';
  } else {
    command = keyboard.command();
    if (keyboard.active) page.lastSource = 'keyboard';
  }
  return { ...command, source: page.lastSource };
}

function setStatus(status) {
  page.status = status;
  hud.setStatus(status);
}

function onState(state) {
  page.lastState = state;
  page.statesReceived += 1;
  view.setState(state);
  const now = performance.now();
  if (now - page.lastHudAt >= HUD_PERIOD_MS) {
    page.lastHudAt = now;
    hud.showState(state);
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
  hud.setSession(session);
  // This release only has the simulated agent, so the badge stays unless the
  // server says outright that the robot is real.
  document.getElementById('sim-badge').hidden = session.simulated_robot === false;
  if (session.status !== 'active') {
    setStatus(Status.disconnected);
    hud.setProblem(`session ${session.id} has ended; open the console without ?session= to start a new one`);
    return;
  }
  hud.setProblem(null);
  const link = new SessionLink({
    sessionId: session.id,
    readInput: currentInput,
    onScene: (scene) => view.setWorld(scene),
    onState,
    onStatus: setStatus,
    onProblem: (message) => hud.setProblem(message),
    onClosed: () => checkSessionStillLive(link, session.id),
  });
  link.start();
}

// A socket that keeps closing may mean the session ended or was deleted;
// reconnecting then would only spin, so stop and say so.
async function checkSessionStillLive(link, id) {
  try {
    const session = await directory.get(id);
    if (session.status === 'ended') {
      link.stop();
      hud.setProblem(`session ${id} has ended; reload the page to start a new one`);
    }
  } catch (err) {
    if (err.httpStatus === 404) {
      link.stop();
      hud.setProblem(`session ${id} no longer exists; reload the page to start a new one`);
    }
    // Anything else (server restarting) is left to the link's reconnect.
  }
}

view.start(() => hud.showInput(currentInput()));
setStatus(Status.connecting);
chooseSession().then(connect);
