import * as THREE from 'three';
import { layOnFloor, worldFromRobot } from './frames.js';

// The robot's site as the server's scene describes it (docs/world-maps.md):
// the room's floor and walls, every obstacle footprint raised to its height,
// and flat markers (start, finish) for things that occupy nothing. Footprints
// arrive in world coordinates, so only the marker poses need a transform.
// One child of `group` per drawn thing: the room, then each entity in order.

const DEFAULT_ROOM_HEIGHT_M = 2.5;
const DEFAULT_HEIGHT_M = 0.75;
const ROUND_SEGMENTS = 40;
const EDGE_ANGLE_DEG = 30; // edges sharper than this get an outline (not a cylinder's sides)

const FLOOR_COLOUR = 0x34465a;
const OUTLINE_COLOUR = 0xdbe6f2;
const WALL_COLOUR = 0xb8c9dc;
// See-through enough that the chase camera, which may sit outside a wall
// while the robot is near it, still shows the robot.
const WALL_OPACITY = 0.25;
const EDGE_COLOUR = 0x11161d;
const MARKER_OPACITY = 0.7;
const MARKER_HEIGHT_M = 0.003; // over the grid lines, under the trail and the command arc

// Colours by the model a map names. Wood tones are kept dull so the robot's
// orange stays the one orange thing in view (console.test.mjs counts it).
const MODEL_COLOURS = new Map([
  ['office-chair', 0x3f6fd8],
  ['chair', 0x5a8fe0],
  ['desk', 0x9a8066],
  ['table', 0x8a6f58],
  ['meeting-table', 0x8a6f58],
  ['round-table', 0x9c8268],
  ['shelf', 0x8c7a66],
  ['plant', 0x3f9e4d],
  ['cone', 0xe03c44],
  ['pole', 0xe9e4d4],
  ['bin', 0x6f7a86],
  ['ball-launcher', 0x2f3a46],
  ['start', 0x3ddc84],
  ['finish', 0xf4f4f4],
]);
// Plain rects, circles and polygons (walls, shelves, columns) have no model.
const PLAIN_COLOUR = 0x9aa4b1;
const UNKNOWN_MODEL_COLOUR = 0xa9a39a;

export function colourOfModel(model) {
  if (model === undefined) return PLAIN_COLOUR;
  return MODEL_COLOURS.get(model) ?? UNKNOWN_MODEL_COLOUR;
}

function floorShape(vertices) {
  return new THREE.Shape(vertices.map(([x, y]) => new THREE.Vector2(x, y)));
}

// The outline as a closed line at height_m, in world coordinates.
function outlineLine(outline, height_m, material) {
  const points = outline.map(([x, y]) => worldFromRobot(x, y).setY(height_m));
  return new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(points), material);
}

// One vertical quad per edge of the outline, from the floor to height_m.
function wallGeometry(outline, height_m) {
  const positions = [];
  const a = new THREE.Vector3();
  const b = new THREE.Vector3();
  outline.forEach(([x, y], i) => {
    const [nx, ny] = outline[(i + 1) % outline.length];
    worldFromRobot(x, y, a);
    worldFromRobot(nx, ny, b);
    positions.push(
      a.x, 0, a.z, b.x, 0, b.z, b.x, height_m, b.z,
      a.x, 0, a.z, b.x, height_m, b.z, a.x, height_m, a.z,
    );
  });
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  geometry.computeVertexNormals();
  return geometry;
}

export class WorldModel {
  constructor(scene) {
    this.source = scene.source;
    this.group = new THREE.Group();
    this.group.name = `world ${scene.room.name}`;
    this.materials = new Map();
    this.group.add(this.buildRoom(scene.room));
    for (const entity of scene.entities) this.group.add(this.buildEntity(entity, scene.robot_radius_m));
  }

  // How many things are drawn: the room and one per entity.
  get objectCount() {
    return this.group.children.length;
  }

  dispose() {
    this.group.traverse((node) => node.geometry?.dispose());
    for (const material of this.materials.values()) material.dispose();
    this.materials.clear();
    this.group.removeFromParent();
  }

  // Materials are shared by colour and kind, and disposed with the world.
  material(key, make) {
    if (!this.materials.has(key)) this.materials.set(key, make());
    return this.materials.get(key);
  }

  solidMaterial(colour) {
    // Faces pushed back in depth so their outline edges draw unbroken.
    return this.material(`solid ${colour}`, () => new THREE.MeshStandardMaterial({
      color: colour, roughness: 0.8, metalness: 0.05, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
    }));
  }

  lineMaterial(colour) {
    return this.material(`line ${colour}`, () => new THREE.LineBasicMaterial({ color: colour }));
  }

  buildRoom(room) {
    const height_m = room.height_m ?? DEFAULT_ROOM_HEIGHT_M;
    const group = new THREE.Group();
    group.name = `room ${room.name}`;
    group.userData = { name: room.name, kind: 'room', height_m };

    const floor = layOnFloor(new THREE.Mesh(
      new THREE.ShapeGeometry(floorShape(room.outline)),
      // Under the grid lines (at +1 and +2 mm) and over the grid's plane (-2 mm).
      this.material('floor', () => new THREE.MeshStandardMaterial({ color: FLOOR_COLOUR, roughness: 0.95 })),
    ));
    floor.position.y = -0.001;
    const walls = new THREE.Mesh(
      wallGeometry(room.outline, height_m),
      this.material('wall', () => new THREE.MeshStandardMaterial({
        color: WALL_COLOUR, roughness: 0.9, transparent: true, opacity: WALL_OPACITY, side: THREE.DoubleSide, depthWrite: false,
      })),
    );
    walls.renderOrder = 1; // after the opaque things, which show through it
    const outline = this.lineMaterial(OUTLINE_COLOUR);
    group.add(floor, walls, outlineLine(room.outline, 0.004, outline), outlineLine(room.outline, height_m, outline));
    return group;
  }

  buildEntity(entity, robotRadius_m) {
    const colour = colourOfModel(entity.model);
    const drawn = entity.footprint === null ? this.buildMarker(entity, colour, robotRadius_m) : this.buildSolid(entity, colour);
    drawn.name = entity.name;
    drawn.userData = { name: entity.name, kind: entity.kind, model: entity.model ?? null, obstacle: entity.obstacle };
    return drawn;
  }

  // A footprint raised from the floor to the entity's height.
  buildSolid(entity, colour) {
    const height_m = entity.height_m ?? DEFAULT_HEIGHT_M;
    const { footprint } = entity;
    let mesh;
    if (footprint.kind === 'circle') {
      const r = footprint.radius_m;
      const geometry = entity.model === 'cone'
        ? new THREE.ConeGeometry(r, height_m, ROUND_SEGMENTS)
        : new THREE.CylinderGeometry(r, r, height_m, ROUND_SEGMENTS);
      mesh = new THREE.Mesh(geometry, this.solidMaterial(colour));
      worldFromRobot(footprint.centre[0], footprint.centre[1], mesh.position).setY(height_m / 2);
    } else {
      const geometry = new THREE.ExtrudeGeometry(floorShape(footprint.vertices), { depth: height_m, bevelEnabled: false });
      mesh = layOnFloor(new THREE.Mesh(geometry, this.solidMaterial(colour)));
    }
    // Dark edges keep boxes readable where flat lighting makes two faces alike.
    mesh.add(new THREE.LineSegments(new THREE.EdgesGeometry(mesh.geometry, EDGE_ANGLE_DEG), this.lineMaterial(EDGE_COLOUR)));
    return mesh;
  }

  // A flat disc the robot's size with a chevron along the marker's heading,
  // built in the marker's frame and placed at its pose.
  buildMarker(entity, colour, radius_m) {
    const group = new THREE.Group();
    worldFromRobot(entity.pose.x_m, entity.pose.y_m, group.position).setY(MARKER_HEIGHT_M);
    group.rotation.y = entity.pose.heading_rad;
    const material = this.material(`marker ${colour}`, () => new THREE.MeshBasicMaterial({
      color: colour, transparent: true, opacity: MARKER_OPACITY, side: THREE.DoubleSide, depthWrite: false,
    }));
    const ring = layOnFloor(new THREE.Mesh(new THREE.RingGeometry(radius_m * 0.8, radius_m, ROUND_SEGMENTS), material));
    const chevron = new THREE.Shape([
      new THREE.Vector2(radius_m * 0.6, 0),
      new THREE.Vector2(-radius_m * 0.3, radius_m * 0.45),
      new THREE.Vector2(-radius_m * 0.1, 0),
      new THREE.Vector2(-radius_m * 0.3, -radius_m * 0.45),
    ]);
    group.add(ring, layOnFloor(new THREE.Mesh(new THREE.ShapeGeometry(chevron), material)));
    return group;
  }
}
