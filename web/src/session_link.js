import { FrameError, parseServerFrame } from './state_frame.js';

// The console's WebSocket to /ws/sessions/{id}: receives the scene and state
// frames, sends operator input (drive input, or in a catching room the
// arm's target), and reconnects with exponential backoff when
// the socket drops.

const INPUT_PERIOD_MS = 33; // ~30 Hz while the operator commands motion
const KEEPALIVE_MS = 200; // the server hears from an idle console at least this often
const BACKOFF_FIRST_MS = 250;
const BACKOFF_MAX_MS = 5000;
// Who this console is, in its client_info message; the version is
// web/package.json's (vite.config.js defines it for the build).
const CLIENT_NAME = 'console';
const CONSOLE_VERSION = typeof __CONSOLE_VERSION__ === 'string' ? __CONSOLE_VERSION__ : 'dev';

// Status strings shown in the HUD and exposed to tests as window.leadtime.status.
export const Status = Object.freeze({
  connecting: 'connecting',
  reconnecting: 'reconnecting', // opening the socket again after it dropped
  connected: 'connected',
  linkDown: 'link down',
  disconnected: 'disconnected',
});

function isMotion(input) {
  return input.speed_mps !== 0 || input.curvature_per_m !== 0;
}

export class SessionLink {
  // readInput(now) returns {speed_mps, curvature_per_m, source} in a driving
  // room, {base_m: [x, y, z] or null, source} in a catching room; the callbacks
  // report to the page: onScene(scene|null) once per connection (null: the
  // server has no world map), onState(state), onStatus(status),
  // onProblem(message|null), onClosed({code, reason}) after each drop (the
  // page may call stop() from it). sendsInput false: an observing console,
  // which receives frames and sends nothing.
  // `joinToken` operates the session (docs/access.md); without one the
  // server lets this console watch only, and it sends no input.
  // onRole(role) reports 'operator' or 'observer' once per connection.
  // readStereoMode() returns the stereo mode shown now; the server keeps it
  // in the session's provenance (sent once the server says this console operates).
  // `path`: another socket than the session's (a replay's, /ws/replay/...,
  // which `readToken` opens: the experimenter's or an observer token).
  // `watchToken`: the session's watch link, which watches it.
  constructor({ sessionId, path = null, joinToken = null, watchToken = null, readToken = null, observe = false, readInput, readStereoMode = () => 'mono', sendsInput = true, onScene = () => {}, onState, onStatus,
    onProblem, onClosed, onRole = () => {} }) {
    const query = new URLSearchParams();
    if (joinToken) query.set('token', joinToken);
    else if (readToken) query.set('token', readToken);
    if (watchToken) query.set('watch', watchToken);
    if (observe) query.set('observe', '1');
    const search = query.toString();
    this.url = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}${path ?? `/ws/sessions/${sessionId}`}${search ? `?${search}` : ''}`;
    this.onRole = onRole;
    this.role = null; // told by the server when the socket opens
    this.readInput = readInput;
    this.sendsInput = sendsInput;
    this.readStereoMode = readStereoMode;
    this.onScene = onScene;
    this.onState = onState;
    this.onStatus = onStatus;
    this.onProblem = onProblem;
    this.onClosed = onClosed;

    this.status = Status.connecting;
    this.socket = null;
    this.stopped = false;
    this.failures = 0;
    this.connectionProblem = false;
    this.retryTimer = null;
    this.inputTimer = null;
    this.inputSeq = 0;
    this.sceneSettled = false; // this connection has said whether there is a world
    this.lastSentAt = -Infinity;
    this.lastSentMotion = false;
    this.dropped = false; // this link has lost a connection it had tried
  }

  start() {
    this.stopped = false;
    this.open();
  }

  stop() {
    this.stopped = true;
    clearTimeout(this.retryTimer);
    this.retryTimer = null;
    this.stopInput();
    if (this.socket) this.socket.close(1000, 'console closed');
    this.setStatus(Status.disconnected);
  }

  open() {
    this.setStatus(this.dropped ? Status.reconnecting : Status.connecting);
    const socket = new WebSocket(this.url);
    this.socket = socket;
    socket.addEventListener('open', () => this.onOpen(socket));
    socket.addEventListener('message', (event) => this.onMessage(event));
    socket.addEventListener('close', (event) => this.onClose(socket, event));
    // 'error' is always followed by 'close', which does the reporting.
  }

  onOpen(socket) {
    if (socket !== this.socket) return;
    this.lastSentAt = -Infinity;
    this.lastSentMotion = false;
    this.sceneSettled = false;
    this.role = null;
    if (!this.sendsInput) return;
    this.inputTimer = setInterval(() => this.sendInputTick(), INPUT_PERIOD_MS);
    this.sendInputTick();
  }

  onMessage(event) {
    if (typeof event.data !== 'string') {
      this.onProblem('server sent a binary frame; expected JSON text');
      return;
    }
    let frame;
    try {
      frame = parseServerFrame(event.data);
    } catch (err) {
      if (!(err instanceof FrameError)) throw err;
      this.onProblem(`bad ${err.frameType ?? 'server'} frame: ${err.message}`);
      return;
    }
    if (frame.kind === 'error') {
      this.onProblem(`server: ${frame.message}`);
      return;
    }
    if (frame.kind === 'role') {
      this.role = frame.role;
      if (frame.role === 'observer') this.stopInput();
      else if (this.sendsInput) this.sendClientInfo();
      this.onRole(frame.role);
      return;
    }
    if (frame.kind === 'scene') {
      this.sceneSettled = true;
      this.onScene(frame.scene);
      return;
    }
    // The scene, when there is one, comes before the first state frame: a
    // state frame first means this server has no map (it may have restarted
    // without one), so a world drawn for an earlier connection goes.
    if (!this.sceneSettled) {
      this.sceneSettled = true;
      this.onScene(null);
    }
    this.failures = 0; // a state frame proves the whole path works again
    if (this.connectionProblem) {
      this.connectionProblem = false;
      this.onProblem(null);
    }
    this.setStatus(frame.state.link.state === 'up' ? Status.connected : Status.linkDown);
    this.onState(frame.state);
  }

  onClose(socket, event) {
    if (socket !== this.socket) return;
    this.socket = null;
    this.stopInput();
    if (this.stopped) return;
    this.dropped = true;
    this.setStatus(Status.disconnected);
    // The server ended the session (server/http/websocket_session.cpp): nothing to reconnect to.
    if (event.code === 1000 && event.reason === 'session ended') {
      this.stopped = true;
      this.onProblem('the session has ended; reload the page to start a new one');
      this.onClosed({ code: event.code, reason: event.reason });
      return;
    }
    const delay = Math.min(BACKOFF_MAX_MS, BACKOFF_FIRST_MS * 2 ** this.failures);
    this.failures += 1;
    const why = event.code === 1000 || event.code === 1001 ? 'closed by server' : `connection lost (code ${event.code})`;
    this.connectionProblem = true;
    this.onProblem(`WebSocket ${why}; retrying in ${(delay / 1000).toFixed(1)} s`);
    this.onClosed({ code: event.code, reason: event.reason });
    if (this.stopped) return;
    this.retryTimer = setTimeout(() => this.open(), delay);
  }

  // A message of the page's own (a replay control); false when not connected.
  send(message) {
    if (!this.socket || this.socket.readyState !== WebSocket.OPEN) return false;
    this.socket.send(JSON.stringify(message));
    return true;
  }

  stopInput() {
    clearInterval(this.inputTimer);
    this.inputTimer = null;
  }

  // Motion is sent every tick; the first zero after motion is sent at once so
  // the robot stops on release; an idle console still sends a zero as keepalive.
  // Nothing goes before the server has said which room this is (its scene, or
  // a first state frame without one): a catching room refuses drive input.
  sendInputTick() {
    if (!this.socket || this.socket.readyState !== WebSocket.OPEN || !this.sceneSettled) return;
    if (this.role !== 'operator') return; // an observer sends nothing; the role comes first
    const now = performance.now();
    const input = this.readInput(now);
    if ('base_m' in input) {
      this.sendArmTarget(input, now);
      return;
    }
    const motion = isMotion(input);
    if (!motion && !this.lastSentMotion && now - this.lastSentAt < KEEPALIVE_MS) return;
    this.inputSeq += 1;
    this.socket.send(JSON.stringify({
      type: 'input',
      seq: this.inputSeq,
      client_time_ms: Math.round(now * 10) / 10,
      speed_mps: input.speed_mps,
      curvature_per_m: input.curvature_per_m,
      source: input.source,
    }));
    this.lastSentAt = now;
    this.lastSentMotion = motion;
  }

  // A catching room: the target every tick while an input places it. There
  // is no "released" frame: without targets for the server's input timeout
  // the arm goes back to automatic catching.
  sendArmTarget(input, now) {
    this.lastSentMotion = false;
    if (!input.base_m) return;
    this.inputSeq += 1;
    this.socket.send(JSON.stringify({
      type: 'arm_target',
      seq: this.inputSeq,
      client_time_ms: Math.round(now * 10) / 10,
      base_m: input.base_m,
      source: input.source,
    }));
    this.lastSentAt = now;
  }

  // What this console shows, on connect and whenever the page changes it
  // (a new stereo mode, a headset entered or left); unsent while closed,
  // since every connection starts with it.
  sendClientInfo() {
    if (!this.socket || this.socket.readyState !== WebSocket.OPEN || this.role !== 'operator' || !this.sendsInput) return;
    this.socket.send(JSON.stringify({
      type: 'client_info',
      stereo_mode: this.readStereoMode(),
      client: CLIENT_NAME,
      version: CONSOLE_VERSION,
    }));
  }

  setStatus(status) {
    if (status === this.status) return;
    this.status = status;
    this.onStatus(status);
  }
}
