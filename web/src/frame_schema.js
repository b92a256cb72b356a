import Ajv2020 from 'ajv/dist/2020.js';
import schema from '../../docs/console-frames.schema.json' with { type: 'json' };

// The console frames' one definition, docs/console-frames.schema.json,
// compiled once at load by ajv; each frame kind is one of its $defs. A frame
// that fails is reported as one message naming the field, in the console's
// words: the words come from the $defs name of the value at fault ("vector3":
// an [x, y, z] array), else from the schema keyword that failed.

export const frameSchema = schema;
const defs = schema.$defs;

const compileStart = performance.now();
// Unknown keywords, NaN and keywords for a type the schema does not allow
// are refused. The schema itself is checked against the draft's meta-schema
// by tests/browser/frame_schema_parts.test.mjs, not at every page load
// (compiling the meta-schema would double the console's start-up work).
const ajv = new Ajv2020({
  strictSchema: true, strictNumbers: true, strictTypes: true, strictTuples: true, allowUnionTypes: true, validateSchema: false,
});
ajv.addSchema(schema);

const compiled = new Map();
// The compiled validator of one of the schema's $defs (a frame kind or a
// part), or of the whole schema (def '': any frame, by its type).
export function validatorFor(def) {
  let validate = compiled.get(def);
  if (!validate) {
    if (def !== '' && !Object.hasOwn(defs, def)) throw new Error(`docs/console-frames.schema.json has no $defs/${def}`);
    validate = ajv.getSchema(def === '' ? schema.$id : `${schema.$id}#/$defs/${def}`);
    compiled.set(def, validate);
  }
  return validate;
}
// The frames the console reads, compiled as the page loads rather than on the first frame.
for (const def of ['role_frame', 'error_frame', 'scene_frame', 'state_frame']) validatorFor(def);
// What that took, for the console benchmark (web/src/bench.js).
export const schemaCompileMs = performance.now() - compileStart;

const isNumber = (v) => typeof v === 'number' && Number.isFinite(v);
const allNumbers = (v) => Array.isArray(v) && v.every(isNumber);
const isPair = (p) => Array.isArray(p) && p.length === 2 && allNumbers(p);
const present = (words) => (value) => (value === undefined ? words : null);
const vectorWords = () => 'must be an [x, y, z] array of finite numbers';

// What a value of each $defs shape must be, given the value (undefined when
// missing) and the object holding it; null leaves the words to a part inside.
const SHAPE_WORDS = {
  positive_number: () => 'must be a positive number',
  height_m: () => 'must be a positive number',
  count: () => 'must be a count',
  nullable_count: () => 'must be a count',
  throw_number: () => 'must be a count',
  stamp_ns: () => 'must be an integer',
  vector3: vectorWords,
  nullable_vector3: vectorWords,
  unit_vector3: vectorWords,
  velocity_mps: vectorWords,
  room_point_m: (v) => (Array.isArray(v) && v.length === 3 && allNumbers(v)
    ? `must be an [x, y, z] array of numbers ${rangeWords(defs.room_coordinate_m)}` : vectorWords()),
  room_coordinate_m: (v) => (isNumber(v) ? `must be a number ${rangeWords(defs.room_coordinate_m)}` : 'must be a finite number'),
  arm_value: (v) => (isNumber(v) ? `must be a number ${rangeWords(defs.arm_value)}` : 'must be a finite number'),
  joints_rad: () => 'must be an array of 6 finite joint angles',
  home_joints_rad: () => 'must be an array of 6 finite joint angles',
  pair: () => 'must be an [x, y] pair of finite numbers',
  polygon: (v) => (Array.isArray(v) && v.every(isPair) ? `must have at least ${defs.polygon.minItems} vertices, has ${v.length}` : 'must be an array of [x, y] pairs'),
  semi_axes_m: () => 'must be two non-negative numbers',
  ball: present('must be present (null when there is none)'),
  last_throw: present('must be present (null when there is none)'),
  trajectory: (v) => {
    if (v === undefined) return 'must be present (null when there is none)';
    if (v !== null && !Array.isArray(v)) return 'must be an array of samples or null';
    if (Array.isArray(v) && v.length > defs.trajectory.maxItems) return `has ${v.length} samples, at most ${defs.trajectory.maxItems}`;
    return null;
  },
  bridge: present('must be an object or null'),
  drawn_footprint: (v, holder) => `must not be null for a ${holder?.kind}`,
};

function rangeWords(node) {
  return `from ${node.minimum ?? node.exclusiveMinimum} to ${node.maximum ?? node.exclusiveMaximum}`;
}

const TYPE_WORDS = {
  object: 'an object', array: 'an array', string: 'a string', number: 'a finite number', integer: 'a count', boolean: 'true or false', null: 'null',
};
const typeWords = (type) => `must be ${[type].flat().map((t) => TYPE_WORDS[t]).join(' or ')}`;
const oneOfWords = (allowed) => `must be ${allowed.map((a) => JSON.stringify(a)).join(' or ')}`;

function refOf(node) {
  const prefix = '#/$defs/';
  return typeof node.$ref === 'string' && node.$ref.startsWith(prefix) ? node.$ref.slice(prefix.length) : null;
}

// Every schema that applies at one place: the node, what it refers to, and
// its allOf members and if-branches (which of them applies to this value
// is settled by validating the value against each named shape).
function expand(node, def = null, out = []) {
  if (!node || typeof node !== 'object') return out;
  out.push({ node, def });
  const ref = refOf(node);
  if (ref) expand(defs[ref], ref, out);
  for (const part of node.allOf ?? []) expand(part, null, out);
  if (node.then) expand(node.then, null, out);
  if (node.else) expand(node.else, null, out);
  return out;
}

function childSchemas(node, key) {
  const out = [];
  if (typeof key === 'number') {
    if (node.items && typeof node.items === 'object') out.push(node.items);
  } else if (node.properties && Object.hasOwn(node.properties, key)) {
    out.push(node.properties[key]);
  } else if (node.additionalProperties && typeof node.additionalProperties === 'object') {
    out.push(node.additionalProperties);
  }
  return out;
}

function pathText(segments) {
  return segments.map((s, i) => (typeof s === 'number' ? `[${s}]` : `${i ? '.' : ''}${s}`)).join('');
}

function segmentsOf(pointer) {
  if (!pointer) return [];
  return pointer.slice(1).split('/').map((s) => s.replace(/~1/g, '/').replace(/~0/g, '~')).map((s) => (/^\d+$/.test(s) ? Number(s) : s));
}

// Where ajv's first error on a frame is, as the places from the frame down:
// property names and array indices (a missing or unknown property included).
function errorSegments(error) {
  const segments = segmentsOf(error.instancePath);
  if (error.keyword === 'required') segments.push(error.params.missingProperty);
  if (error.keyword === 'additionalProperties') segments.push(error.params.additionalProperty);
  return segments;
}

// The console's words for ajv's first error on `frame` (validated as $defs/def).
function describe(def, frame, error) {
  const segments = errorSegments(error);
  const path = pathText(segments);
  // The schemas and the value at each place from the frame down to the error.
  const levels = [];
  let entries = expand(def === '' ? schema : { $ref: `#/$defs/${def}` });
  let value = frame;
  let holder;
  levels.push({ entries, value, holder });
  segments.forEach((segment, i) => {
    holder = value;
    value = value !== null && typeof value === 'object' ? value[segment] : undefined;
    entries = entries.flatMap((e) => childSchemas(e.node, segment)).flatMap((n) => expand(n));
    levels.push({ entries, value, holder, path: pathText(segments.slice(0, i + 1)) });
  });
  if (error.keyword === 'additionalProperties') return `field '${path}' is not part of this frame`;
  // The outermost named shape that refuses its value says what is wrong.
  for (const level of levels.slice(1)) {
    for (const { def: shape } of level.entries) {
      if (!shape || !Object.hasOwn(SHAPE_WORDS, shape) || validatorFor(shape)(level.value)) continue;
      const words = SHAPE_WORDS[shape](level.value, level.holder);
      if (words) return `field '${level.path}' ${words}`;
    }
  }
  const nodes = levels.at(-1).entries.map((e) => e.node);
  const choice = nodes.find((n) => n.enum || 'const' in n);
  if (choice) return `field '${path}' ${oneOfWords(choice.enum ?? [choice.const])}`;
  if (error.keyword === 'required' || error.keyword === 'type') {
    const typed = nodes.find((n) => n.type);
    return `field '${path}' ${typed ? typeWords(typed.type) : 'is required'}`;
  }
  const p = error.params;
  const because = {
    minimum: () => `must be a number of at least ${p.limit}`,
    exclusiveMinimum: () => `must be a number above ${p.limit}`,
    maximum: () => `must be a number of at most ${p.limit}`,
    exclusiveMaximum: () => `must be a number below ${p.limit}`,
    minItems: () => `must have at least ${p.limit} items`,
    maxItems: () => `must have at most ${p.limit} items`,
    pattern: () => `must match ${p.pattern}`,
  }[error.keyword];
  return `field '${path}' ${because ? because() : error.message}`;
}

// Where the first field at fault is ("catching.ball.position_m[1]"), as the
// schema's own error names it, or null for a valid frame: what the C++
// validator (shared/core/json_schema.hpp) must find too.
export function schemaErrorPath(def, frame) {
  const validate = validatorFor(def);
  return validate(frame) ? null : pathText(errorSegments(validate.errors[0]));
}

// Checks one frame (parsed JSON) against $defs/def ('' for the whole
// schema): null when it is one, else the words naming the field at fault.
export function frameProblem(def, frame) {
  const validate = validatorFor(def);
  if (validate(frame)) return null;
  return describe(def, frame, validate.errors[0]);
}

// The fields of `frame` that no schema of $defs/def ('' for the whole
// schema) declares. The schema leaves objects open, as the console ignores
// what it does not read; the tests hold the server to declaring every field
// it sends, so the schema stays the whole description of the frames.
export function undeclaredFields(def, frame) {
  const out = [];
  const walk = (entries, value, segments) => {
    if (value === null || typeof value !== 'object') return;
    const keys = Array.isArray(value) ? [...value.keys()] : Object.keys(value);
    for (const key of keys) {
      const next = [...segments, key];
      const children = entries.flatMap((e) => childSchemas(e.node, key)).flatMap((n) => expand(n));
      if (children.length === 0) out.push(pathText(next));
      else walk(children, value[key], next);
    }
  };
  walk(expand(def === '' ? schema : { $ref: `#/$defs/${def}` }), frame, []);
  return out;
}
