// The scene frame at the console's boundary and the world the console builds
// from it, in node (no browser): which frames are refused and why, where each
// footprint ends up in three.js, and what the new state-frame blocks hold.

import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import * as THREE from '../../web/node_modules/three/build/three.module.js';
import { FrameError, parseServerFrame } from '../../web/src/state_frame.js';
import { WorldModel, colourOfModel } from '../../web/src/world_model.js';

// A small room shaped as the server sends it (server/world/scene_json.cpp):
// a desk, a round chair, a marker, a column without a height, an unknown model.
function sceneFrame() {
  return {
    type: 'scene',
    source: 'shared/data/maps/study.map',
    robot_radius_m: 0.25,
    room: { name: 'study', outline: [[-0.5, -1.5], [3.5, -1.5], [3.5, 1.5], [-0.5, 1.5]], height_m: 2.4 },
    entities: [
      {
        name: 'desk', kind: 'rect', pose: { x_m: 2.9, y_m: 0.9, heading_rad: 0 }, obstacle: true,
        footprint: { kind: 'polygon', vertices: [[2.3, 0.6], [3.5, 0.6], [3.5, 1.2], [2.3, 1.2]] },
        height_m: 0.72, length_m: 1.2, width_m: 0.6,
      },
      {
        name: 'chair', kind: 'object', model: 'office-chair', pose: { x_m: 2.6, y_m: 0.2, heading_rad: -1.5707963267948966 },
        obstacle: true, footprint: { kind: 'circle', centre: [2.6, 0.2], radius_m: 0.28 }, height_m: 1.0,
      },
      { name: 'start', kind: 'object', model: 'start', pose: { x_m: 0, y_m: 0, heading_rad: 0 }, obstacle: false, footprint: null, height_m: null },
      {
        name: 'corner', kind: 'polygon', pose: { x_m: 0, y_m: 0, heading_rad: 0 }, obstacle: true,
        footprint: { kind: 'polygon', vertices: [[-0.5, 1.5], [-0.5, 0.8], [0.2, 1.5]] }, height_m: null,
      },
      {
        name: 'robot-arm', kind: 'object', model: 'unheard-of', pose: { x_m: 1, y_m: -1, heading_rad: 0 }, obstacle: true,
        footprint: { kind: 'circle', centre: [1, -1], radius_m: 0.2 }, height_m: 0.5,
      },
    ],
  };
}

function stateFrame(extra = {}) {
  return {
    type: 'state', session_id: 1, seq: 5, server_time_ns: 1,
    robot: { x_m: 0, y_m: 0, heading_rad: 0, speed_mps: 0, turn_rate_radps: 0 },
    command: { speed_mps: 0, curvature_per_m: 0 },
    link: { state: 'up' },
    ...extra,
  };
}

function haptics(overrides = {}) {
  return {
    loop: {
      running: true, realtime: false, target_rate_hz: 1000, rate_hz: 999.7, cycles: 5000, overruns: 0,
      period_us: { p50: 1000, p99: 1050, max: 1800 }, cycle_us: { p50: 3, p99: 9, max: 20 },
    },
    bridge: { device: 'sim', name: 'sim handle', force_limit_n: 8, rate_hz: 1000, connected_at: '2026-01-01T00:00:00Z', device_frames: 4000 },
    bridges_attached: 1, rotate_mode: false, handle_m: [0, 0.01, 0], environment_force_n: [0, -0.5, 0],
    ...overrides,
  };
}

// Applies `change` to a fresh copy of `make()` and parses it as one frame.
function parseChanged(make, change) {
  const raw = make();
  change(raw);
  return parseServerFrame(JSON.stringify(raw));
}

function boxOf(object) {
  object.updateMatrixWorld(true);
  return new THREE.Box3().setFromObject(object);
}

function assertNear(actual, expected, what, tolerance = 1e-6) {
  assert.ok(Math.abs(actual - expected) <= tolerance, `${what}: ${actual}, expected ${expected}`);
}

describe('scene frames', () => {
  test('a scene frame parses to the room and every entity, frozen', () => {
    const frame = parseServerFrame(JSON.stringify(sceneFrame()));
    assert.equal(frame.kind, 'scene');
    const { scene } = frame;
    assert.equal(scene.source, 'shared/data/maps/study.map');
    assert.equal(scene.room.outline.length, 4);
    assert.equal(scene.room.height_m, 2.4);
    assert.deepEqual(scene.entities.map((e) => e.name), ['desk', 'chair', 'start', 'corner', 'robot-arm']);
    assert.equal(scene.entities[2].footprint, null);
    assert.equal(scene.entities[3].height_m, null);
    assert.equal(scene.entities[1].model, 'office-chair');
    assert.ok(Object.isFrozen(scene.entities[0].footprint.vertices[0]));
  });

  test('a room without a height parses with height null', () => {
    const { scene } = parseChanged(sceneFrame, (s) => { s.room.height_m = null; });
    assert.equal(scene.room.height_m, null);
  });

  const refusals = [
    ['outline with a lone number', (s) => { s.room.outline[1] = [3.5]; }, /field 'room\.outline' must be an array of \[x, y\] pairs/],
    ['outline of two vertices', (s) => { s.room.outline = [[0, 0], [1, 0]]; }, /field 'room\.outline' must have at least 3 vertices, has 2/],
    ['no room', (s) => { delete s.room; }, /field 'room' must be an object/],
    ['entities not a list', (s) => { s.entities = {}; }, /field 'entities' must be an array/],
    ['negative radius', (s) => { s.entities[1].footprint.radius_m = -0.3; }, /field 'entities\[1\]\.footprint\.radius_m' must be a positive number/],
    ['unknown kind', (s) => { s.entities[0].kind = 'blob'; }, /field 'entities\[0\]\.kind' must be "rect" or "circle" or "polygon" or "object"/],
    ['unknown footprint', (s) => { s.entities[0].footprint.kind = 'ellipse'; }, /field 'entities\[0\]\.footprint\.kind'/],
    ['text height', (s) => { s.entities[0].height_m = 'tall'; }, /field 'entities\[0\]\.height_m' must be a positive number/],
    ['object without a model', (s) => { delete s.entities[1].model; }, /field 'entities\[1\]\.model' must be a string/],
    ['pose without heading', (s) => { s.entities[2].pose.heading_rad = null; }, /field 'entities\[2\]\.pose\.heading_rad' must be a finite number/],
    ['a rect with no footprint', (s) => { s.entities[0].footprint = null; }, /field 'entities\[0\]\.footprint' must not be null for a rect/],
    ['circle centre as an object', (s) => { s.entities[1].footprint.centre = { x: 1, y: 2 }; }, /field 'entities\[1\]\.footprint\.centre' must be an \[x, y\] pair/],
  ];
  for (const [what, change, message] of refusals) {
    test(`refused, naming the field: ${what}`, () => {
      assert.throws(() => parseChanged(sceneFrame, change), (err) => {
        assert.ok(err instanceof FrameError, `${err}`);
        assert.match(err.message, message);
        assert.equal(err.frameType, 'scene');
        return true;
      });
    });
  }
});

describe('state frames with haptics', () => {
  test('an older state frame without haptics, input or command mode still parses', () => {
    const { state } = parseServerFrame(JSON.stringify(stateFrame()));
    assert.equal(state.haptics, undefined);
    assert.equal(state.input, undefined);
    assert.deepEqual(state.command, { speed_mps: 0, curvature_per_m: 0 });
  });

  test('haptics, input and the spin command parse', () => {
    const { state } = parseServerFrame(JSON.stringify(stateFrame({
      haptics: haptics({ rotate_mode: true }),
      command: { mode: 'spin', speed_mps: 0, curvature_per_m: 0, turn_rate_radps: 0.6 },
      input: { live: true, source: 'haptic', age_ms: 1.5 },
    })));
    assert.equal(state.haptics.loop.rate_hz, 999.7);
    assert.equal(state.haptics.loop.period_us.p99, 1050);
    assert.equal(state.haptics.bridge.name, 'sim handle');
    assert.equal(state.haptics.rotate_mode, true);
    assert.deepEqual(state.haptics.environment_force_n, [0, -0.5, 0]);
    assert.equal(state.command.mode, 'spin');
    assert.equal(state.command.turn_rate_radps, 0.6);
    assert.deepEqual(state.input, { live: true, source: 'haptic', age_ms: 1.5 });
  });

  test('a session without a device has bridge null', () => {
    const { state } = parseServerFrame(JSON.stringify(stateFrame({ haptics: haptics({ bridge: null }) })));
    assert.equal(state.haptics.bridge, null);
  });

  const refusals = [
    ['loop rate as text', (f) => { f.haptics.loop.rate_hz = 'fast'; }, /field 'haptics\.loop\.rate_hz' must be a finite number/],
    ['no loop', (f) => { delete f.haptics.loop; }, /field 'haptics\.loop' must be an object/],
    ['no p99', (f) => { delete f.haptics.loop.period_us.p99; }, /field 'haptics\.loop\.period_us\.p99'/],
    ['bridge left out', (f) => { delete f.haptics.bridge; }, /field 'haptics\.bridge' must be an object or null/],
    ['bridge name a number', (f) => { f.haptics.bridge.name = 5; }, /field 'haptics\.bridge\.name' must be a string/],
    ['rotate mode as text', (f) => { f.haptics.rotate_mode = 'yes'; }, /field 'haptics\.rotate_mode' must be true or false/],
    ['a 2-vector handle', (f) => { f.haptics.handle_m = [1, 2]; }, /field 'haptics\.handle_m' must be an \[x, y, z\] array/],
    ['unknown command mode', (f) => { f.command.mode = 'hover'; }, /field 'command\.mode' must be "arc" or "spin"/],
    ['input source a number', (f) => { f.input.source = 3; }, /field 'input\.source' must be a string/],
  ];
  for (const [what, change, message] of refusals) {
    test(`refused, naming the field: ${what}`, () => {
      const make = () => stateFrame({ haptics: haptics(), input: { live: true, source: 'haptic', age_ms: null } });
      assert.throws(() => parseChanged(make, change), (err) => {
        assert.ok(err instanceof FrameError, `${err}`);
        assert.match(err.message, message);
        assert.equal(err.frameType, 'state');
        return true;
      });
    });
  }

  test('an unknown frame type is still refused', () => {
    assert.throws(() => parseServerFrame('{"type":"weather"}'), /unknown frame type "weather"/);
  });
});

describe('the world model', () => {
  const scene = parseServerFrame(JSON.stringify(sceneFrame())).scene;
  const named = (world, name) => world.group.children.find((c) => c.name === name);

  test('draws one object for the room and one for each entity', () => {
    const world = new WorldModel(scene);
    assert.equal(world.objectCount, scene.entities.length + 1);
    assert.equal(world.source, 'shared/data/maps/study.map');
    for (const entity of scene.entities) assert.ok(named(world, entity.name), `${entity.name} not drawn`);
  });

  // Robot floor (x forward, y left) to three.js: X = x, Y up, Z = -y.
  test('the desk stands on its footprint, y to -Z, up to its height', () => {
    const box = boxOf(named(new WorldModel(scene), 'desk'));
    assertNear(box.min.x, 2.3, 'desk min X');
    assertNear(box.max.x, 3.5, 'desk max X');
    assertNear(box.min.z, -1.2, 'desk min Z');
    assertNear(box.max.z, -0.6, 'desk max Z');
    assertNear(box.min.y, 0, 'desk bottom');
    assertNear(box.max.y, 0.72, 'desk top');
  });

  test('the chair is a cylinder on its centre, the unknown thing too', () => {
    const world = new WorldModel(scene);
    const chair = boxOf(named(world, 'chair'));
    assertNear((chair.min.x + chair.max.x) / 2, 2.6, 'chair centre X');
    assertNear((chair.min.z + chair.max.z) / 2, -0.2, 'chair centre Z');
    assertNear(chair.max.x - chair.min.x, 0.56, 'chair diameter', 1e-3);
    assertNear(chair.max.y, 1.0, 'chair top');
    const arm = boxOf(named(world, 'robot-arm'));
    assertNear((arm.min.z + arm.max.z) / 2, 1, 'unknown thing centre Z');
  });

  test('a footprint without a height gets 0.75 m; the room its own height', () => {
    const world = new WorldModel(scene);
    assertNear(boxOf(named(world, 'corner')).max.y, 0.75, 'column top');
    const room = boxOf(world.group.children[0]);
    assertNear(room.max.y, 2.4, 'wall top');
    assertNear(room.min.x, -0.5, 'room min X');
    assertNear(room.max.x, 3.5, 'room max X');
    assertNear(room.min.z, -1.5, 'room min Z');
    assertNear(room.max.z, 1.5, 'room max Z');
    const lowRoom = new WorldModel({ ...scene, room: { ...scene.room, height_m: null } });
    assertNear(boxOf(lowRoom.group.children[0]).max.y, 2.5, 'default wall top');
  });

  test('the start marker lies flat on the floor at its pose', () => {
    const box = boxOf(named(new WorldModel(scene), 'start'));
    assert.ok(box.max.y < 0.01, `marker reaches ${box.max.y} m up`);
    assertNear((box.min.x + box.max.x) / 2, 0, 'marker centre X', 1e-3);
    assertNear(box.max.x - box.min.x, 0.5, 'marker diameter (the robot radius)', 1e-2);
  });

  test('known models get their colour, unknown ones a neutral one', () => {
    const colours = ['office-chair', 'chair', 'meeting-table', 'round-table', 'plant', 'cone', 'start', 'finish'].map(colourOfModel);
    assert.equal(new Set(colours).size, colours.length, 'two known models share a colour');
    assert.ok(!colours.includes(colourOfModel('unheard-of')));
    assert.equal(colourOfModel('unheard-of'), colourOfModel('also-unheard-of'));
    const world = new WorldModel(scene);
    const chairMesh = named(world, 'chair');
    assert.equal(chairMesh.material.color.getHex(), colourOfModel('office-chair'));
  });

  test('dispose frees every geometry and material and detaches the world', () => {
    const world = new WorldModel(scene);
    const parent = new THREE.Group();
    parent.add(world.group);
    let geometries = 0;
    let disposed = 0;
    const materials = new Set();
    world.group.traverse((node) => {
      if (node.geometry) {
        geometries += 1;
        node.geometry.addEventListener('dispose', () => { disposed += 1; });
      }
      if (node.material) materials.add(node.material);
    });
    let materialsDisposed = 0;
    for (const m of materials) m.addEventListener('dispose', () => { materialsDisposed += 1; });
    world.dispose();
    assert.ok(geometries > scene.entities.length, `only ${geometries} geometries`);
    assert.equal(disposed, geometries);
    assert.equal(materialsDisposed, materials.size);
    assert.equal(parent.children.length, 0);
  });
});
