// The console frames' schema (docs/console-frames.schema.json) in node, as
// the console compiles it with ajv: it judges the shared cases of
// tests/support/console_frame_cases.json as the C++ validator does (the
// same verdict, the same first field at fault), and what the console itself
// sends (drive input, arm targets, client_info, replay controls) passes it.

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { describe, test } from 'node:test';
import { fileURLToPath } from 'node:url';
import Ajv2020 from '../../web/node_modules/ajv/dist/2020.js';
import { homeTarget, offsetTarget, padArmTarget, xrArmTarget } from '../../web/src/arm_target.js';
import { frameProblem, frameSchema, schemaErrorPath, undeclaredFields } from '../../web/src/frame_schema.js';
import { KeyboardInput } from '../../web/src/keyboard_input.js';
import { ReplayControls, REPLAY_SPEEDS } from '../../web/src/replay_controls.js';
import { SessionLink } from '../../web/src/session_link.js';
import { STEREO_MODES } from '../../web/src/stereo_settings.js';

const here = path.dirname(fileURLToPath(import.meta.url));
const shared = JSON.parse(fs.readFileSync(path.join(here, '..', 'support', 'console_frame_cases.json'), 'utf8'));

// JSON pointer ("/catching/ball/0") to [holder, key].
function locate(root, pointer) {
  const keys = pointer.slice(1).split('/').map((k) => k.replace(/~1/g, '/').replace(/~0/g, '~'));
  let holder = root;
  for (const k of keys.slice(0, -1)) holder = holder[Array.isArray(holder) ? Number(k) : k];
  const last = keys.at(-1);
  return [holder, Array.isArray(holder) ? Number(last) : last];
}

function caseFrame(c) {
  const frame = structuredClone(shared.bases[c.base]);
  for (const [pointer, value] of c.set ?? []) {
    const [holder, key] = locate(frame, pointer);
    holder[key] = value;
  }
  for (const pointer of c.remove ?? []) {
    const [holder, key] = locate(frame, pointer);
    if (Array.isArray(holder)) holder.splice(key, 1);
    else delete holder[key];
  }
  if (c.fill) {
    const [target, copies, source] = c.fill;
    const [fromHolder, fromKey] = locate(frame, source);
    const [holder, key] = locate(frame, target);
    holder[key] = Array.from({ length: copies }, () => structuredClone(fromHolder[fromKey]));
  }
  return frame;
}

describe('the shared cases, judged by ajv', () => {
  test('there are valid and refused cases of every frame kind', () => {
    const kinds = new Set(shared.cases.map((c) => c.base));
    assert.deepEqual([...kinds].sort(), Object.keys(shared.bases).sort());
    assert.ok(shared.cases.filter((c) => c.valid).length >= 15);
    assert.ok(shared.cases.filter((c) => !c.valid).length >= 60);
  });

  for (const c of shared.cases) {
    test(`${c.valid ? 'valid' : 'refused'}: ${c.name}`, () => {
      const frame = caseFrame(c);
      const expected = c.valid ? null : c.path;
      if (c.def !== '') assert.equal(schemaErrorPath(c.def, frame), expected, `against $defs/${c.def}`);
      assert.equal(schemaErrorPath('', frame), c.valid ? null : (c.whole_path ?? c.path), 'against the whole schema');
      if (!c.valid) assert.match(frameProblem(c.def, frame), /^field '/);
    });
  }
});

describe('the schema itself', () => {
  test('is a valid draft 2020-12 schema (the console skips this check as it loads)', () => {
    const ajv = new Ajv2020({ allowUnionTypes: true });
    assert.equal(ajv.validateSchema(frameSchema), true, JSON.stringify(ajv.errors));
    assert.equal(frameSchema.$schema, 'https://json-schema.org/draft/2020-12/schema');
  });

  test('a schema with a misspelt keyword does not compile in the console\'s strict mode', () => {
    const strict = new Ajv2020({ strictSchema: true, allowUnionTypes: true, validateSchema: false });
    assert.throws(() => strict.compile({ type: 'object', propertys: {} }), /unknown keyword: "propertys"/);
  });

  test('names the fields a frame has that it does not declare, and the bases have none', () => {
    for (const [name, frame] of Object.entries(shared.bases)) assert.deepEqual(undeclaredFields('', frame), [], name);
    const frame = structuredClone(shared.bases.catching_state);
    frame.catching.colour = 'red';
    frame.catching.trajectory[1].ellipse.tilt_rad = 0.1;
    frame.link.datagrams_dropped = { late: 2 }; // any reason: the schema declares them all
    assert.deepEqual(undeclaredFields('state_frame', frame), ['catching.trajectory[1].ellipse.tilt_rad', 'catching.colour']);
    assert.equal(frameProblem('state_frame', frame), null, 'an undeclared field is not refused: the console ignores it');
  });

  test('the stereo modes the console offers, and xr, are the client_info modes', () => {
    assert.deepEqual(frameSchema.$defs.client_info_frame.properties.stereo_mode.enum, [...STEREO_MODES, 'xr']);
  });
});

// Just enough of a browser WebSocket for SessionLink: it records what is sent.
class RecordingSocket {
  static OPEN = 1;
  static all = [];
  constructor(url) {
    this.url = url;
    this.readyState = RecordingSocket.OPEN;
    this.sent = [];
    this.listeners = {};
    RecordingSocket.all.push(this);
  }
  addEventListener(type, listener) { (this.listeners[type] ??= []).push(listener); }
  send(text) { this.sent.push(JSON.parse(text)); }
  close() {}
  emit(type, event = {}) { for (const l of this.listeners[type] ?? []) l(event); }
  receive(frame) { this.emit('message', { data: JSON.stringify(frame) }); }
}

const DRIVING_SCENE = structuredClone(shared.bases.scene);
DRIVING_SCENE.arm = null;

// A console link on a recording socket, told it operates, and the scene.
function operatingLink({ readInput, readStereoMode = () => 'mono', scene }) {
  globalThis.WebSocket = RecordingSocket;
  globalThis.location = { protocol: 'http:', host: '127.0.0.1:8080' };
  const link = new SessionLink({
    sessionId: 3, readInput, readStereoMode, onState() {}, onStatus() {}, onProblem() {}, onClosed() {},
  });
  link.start();
  const socket = RecordingSocket.all.at(-1);
  socket.emit('open');
  socket.receive({ type: 'role', role: 'operator' });
  socket.receive(scene);
  return { link, socket };
}

function assertValidFrames(frames, kinds) {
  assert.deepEqual([...new Set(frames.map((f) => f.type))].sort(), [...kinds].sort());
  for (const frame of frames) assert.equal(frameProblem(`${frame.type}_frame`, frame), null, JSON.stringify(frame));
}

// Key events for KeyboardInput, on a target of our own (and a document for its visibility listener).
function keyTarget() {
  globalThis.document ??= { hidden: false, addEventListener() {} };
  const listeners = {};
  return {
    addEventListener(type, l) { (listeners[type] ??= []).push(l); },
    press(code, down, now) {
      for (const l of listeners[down ? 'keydown' : 'keyup'] ?? []) l({ code, preventDefault() {}, timeStamp: now });
    },
  };
}

describe('what the console sends passes the schema', () => {
  test('drive input from the keyboard, and client_info in every stereo mode', () => {
    const keys = keyTarget();
    const keyboard = new KeyboardInput(keys);
    let mode = 'mono';
    const { link, socket } = operatingLink({
      readInput: (now) => ({ ...keyboard.command(now), source: 'keyboard' }),
      readStereoMode: () => mode,
      scene: DRIVING_SCENE,
    });
    keys.press('ArrowUp', true);
    keys.press('ArrowLeft', true);
    for (let i = 0; i < 5; i += 1) link.sendInputTick();
    keys.press('ArrowUp', false);
    keys.press('ArrowLeft', false);
    link.sendInputTick();
    for (mode of [...STEREO_MODES, 'xr']) link.sendClientInfo();
    link.stop();
    const inputs = socket.sent.filter((f) => f.type === 'input');
    assert.ok(inputs.length >= 6, `${inputs.length} inputs`);
    assert.ok(inputs.some((f) => f.speed_mps > 0 && f.curvature_per_m === 1.5), 'a moving input was sent');
    assert.equal(socket.sent.filter((f) => f.type === 'client_info').length, 1 + STEREO_MODES.length + 1);
    assertValidFrames(socket.sent, ['input', 'client_info']);
  });

  test('arm targets from the pad, the keyboard offset and an XR controller', () => {
    const scene = shared.bases.scene;
    const home = homeTarget(scene.arm);
    const targets = [
      { base_m: padArmTarget(home, { x: 1, y: -1 }), source: 'pad' },
      { base_m: padArmTarget(home, { x: -0.4, y: 0.7 }), source: 'pad' },
      { base_m: offsetTarget(home, [0.15, -0.3, 0.3]), source: 'keyboard' },
      { base_m: xrArmTarget(home, [0.1, 0.05, -0.2], 0.5), source: 'xr' },
      { base_m: null, source: 'pad' }, // nothing held: nothing sent
    ];
    let next = 0;
    const { link, socket } = operatingLink({ readInput: () => targets[next], scene });
    for (next = 0; next < targets.length; next += 1) link.sendInputTick();
    link.stop();
    const sent = socket.sent.filter((f) => f.type === 'arm_target');
    assert.equal(sent.length, 4);
    assert.deepEqual(sent.map((f) => f.source), ['pad', 'pad', 'keyboard', 'xr']);
    assertValidFrames(socket.sent, ['arm_target', 'client_info']);
  });

  test('the replay bar\'s play, speed and seek controls', () => {
    const elements = {};
    const element = (id) => (elements[id] ??= {
      id, value: '', listeners: {}, append() {}, addEventListener(type, l) { (this.listeners[type] ??= []).push(l); },
      fire(type) { for (const l of this.listeners[type] ?? []) l(); },
    });
    globalThis.document = { createElement: () => ({}), addEventListener() {}, hidden: false };
    const sent = [];
    const bar = new ReplayControls({ querySelector: (selector) => element(selector.slice(1)) }, (m) => sent.push(m));
    element('replay-play').fire('click');
    for (const speed of REPLAY_SPEEDS) {
      element('replay-speed').value = String(speed);
      element('replay-speed').fire('change');
    }
    element('replay-position').value = '2.5';
    element('replay-position').fire('change');
    assert.ok(bar);
    assert.equal(sent.length, 1 + REPLAY_SPEEDS.length + 1);
    for (const frame of sent) assert.equal(frameProblem('replay_control_frame', frame), null, JSON.stringify(frame));
  });
});
