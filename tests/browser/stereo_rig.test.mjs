// The stereo geometry in node (no browser): the two eye cameras of
// web/src/stereo_rig.js are an off-axis (asymmetric-frustum) pair, not toe-in,
// with the disparities the formula in that file promises; and the stereo
// settings parse, check and persist as web/src/stereo_settings.js says.

import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import * as THREE from '../../web/node_modules/three/build/three.module.js';
import { LEFT_EYE_LAYER, RIGHT_EYE_LAYER, StereoRig } from '../../web/src/stereo_rig.js';
import { STEREO_DEFAULTS, STORAGE_KEY, StereoSettings, StereoSettingsError } from '../../web/src/stereo_settings.js';

const PARAMS = { eyeSeparation_m: 0.064, zeroParallax_m: 3, screenWidth_m: 0.5 };
const ASPECT = 16 / 9;

// A chase camera like the console's: behind and above the origin, looking
// down at a point ahead, turned so no axis is special.
function chaseCamera() {
  const camera = new THREE.PerspectiveCamera(55, ASPECT, 0.05, 80);
  camera.position.set(-2.9, 1.9, 1.3);
  camera.lookAt(1.2, 0.2, -0.4);
  camera.updateMatrixWorld();
  return camera;
}

function placedRig(params = PARAMS, view = { aspect: ASPECT, viewWidth_m: params.screenWidth_m }) {
  const centre = chaseCamera();
  const rig = new StereoRig();
  rig.update(centre, params, view);
  return { centre, rig };
}

// A world point at `depth` metres along the centre camera's axis, `x` right
// and `y` up of the axis.
function pointAt(centre, depth, x = 0, y = 0) {
  return new THREE.Vector3(x, y, -depth).applyMatrix4(centre.matrixWorld);
}

function ndc(point, camera) {
  return point.clone().project(camera);
}

function near(actual, expected, what, tolerance = 1e-9) {
  assert.ok(Math.abs(actual - expected) <= tolerance, `${what}: ${actual}, expected ${expected} (±${tolerance})`);
}

describe('the stereo rig', () => {
  test('both eyes look along the centre camera\'s axis, offset along its x axis only', () => {
    const { centre, rig } = placedRig();
    const axis = centre.getWorldDirection(new THREE.Vector3());
    const up = new THREE.Vector3().setFromMatrixColumn(centre.matrixWorld, 1);
    for (const eye of [rig.left, rig.right]) {
      const direction = eye.getWorldDirection(new THREE.Vector3());
      near(direction.angleTo(axis), 0, `${eye.name} view direction vs the centre's [rad]`, 1e-7);
      near(new THREE.Vector3().setFromMatrixColumn(eye.matrixWorld, 1).angleTo(up), 0, `${eye.name} up vs the centre's [rad]`, 1e-7);
    }
    // The baseline is the camera's x axis, centred on the camera, e long.
    const baseline = rig.right.position.clone().sub(rig.left.position);
    const x = new THREE.Vector3().setFromMatrixColumn(centre.matrixWorld, 0);
    near(baseline.angleTo(x), 0, 'baseline vs the camera x axis [rad]', 1e-7);
    near(rig.left.position.clone().add(rig.right.position).multiplyScalar(0.5).distanceTo(centre.position), 0, 'rig centre', 1e-12);
    // e = eyeSeparation · W / screenWidth, W = 2 d a tan(fovy/2) = 5.553 m.
    const W = 2 * 3 * ASPECT * Math.tan((55 * Math.PI) / 360);
    near(rig.windowWidth, W, 'zero-parallax window width [m]');
    near(baseline.length(), (0.064 * W) / 0.5, 'eye separation in the scene [m]', 1e-12);
    console.log(`zero-parallax window ${W.toFixed(3)} m wide, eyes ${baseline.length().toFixed(4)} m apart in the scene (×${rig.scale.toFixed(2)})`);
  });

  test('the frustums are sheared by ±e/W, the same height and width as the centre\'s, not symmetric', () => {
    const { centre, rig } = placedRig();
    const expectedShear = 0.064 / 0.5; // e/W = eyeSeparation / screen width
    const c = centre.projectionMatrix.elements;
    const l = rig.left.projectionMatrix.elements;
    const r = rig.right.projectionMatrix.elements;
    near(l[8], +expectedShear, 'left eye (r+l)/(r-l)', 1e-12);
    near(r[8], -expectedShear, 'right eye (r+l)/(r-l)', 1e-12);
    near(c[8], 0, 'centre camera (r+l)/(r-l)');
    for (const [m, who] of [[l, 'left'], [r, 'right']]) {
      near(m[0], c[0], `${who} eye horizontal scale`, 1e-12);
      near(m[5], c[5], `${who} eye vertical scale`, 1e-12);
      near(m[9], 0, `${who} eye vertical shear`);
      near(m[10], c[10], `${who} eye depth row`, 1e-12);
      near(m[14], c[14], `${who} eye depth row`, 1e-12);
    }
    // The bounds at the near plane, by the formula in stereo_rig.js.
    const { left, right } = rig.frustums();
    const n = 0.05;
    const e = rig.eyeSeparation;
    const W = rig.windowWidth;
    near(left.left, (-(W / 2 - e / 2) * n) / 3, 'left eye, left bound', 1e-12);
    near(left.right, ((W / 2 + e / 2) * n) / 3, 'left eye, right bound', 1e-12);
    near(right.left, (-(W / 2 + e / 2) * n) / 3, 'right eye, left bound', 1e-12);
    near(right.right, ((W / 2 - e / 2) * n) / 3, 'right eye, right bound', 1e-12);
    near(left.top, n * Math.tan((55 * Math.PI) / 360), 'top bound', 1e-12);
    near(left.bottom, -left.top, 'bottom bound', 1e-12);
  });

  test('points on the zero-parallax plane land on the same screen point in both eyes', () => {
    const { centre, rig } = placedRig();
    for (const [x, y] of [[0, 0], [2.1, -0.7], [-2.5, 1.4], [0.3, -1.5]]) {
      const p = pointAt(centre, 3, x, y);
      const a = ndc(p, rig.left);
      const b = ndc(p, rig.right);
      near(b.x - a.x, 0, `disparity at (${x}, ${y}) on the plane`, 1e-9);
      near(b.y - a.y, 0, `vertical disparity at (${x}, ${y})`, 1e-9);
    }
  });

  test('nearer points have crossed disparity, farther uncrossed, by eyeSeparation·(1 - d/z), never vertical', () => {
    const { centre, rig } = placedRig();
    const screenPerNdc = 0.5 / 2; // the view is 0.5 m wide, NDC spans 2
    const rows = [];
    for (const z of [0.5, 1, 2, 2.9, 3.1, 5, 10, 40, 1e6]) {
      for (const [x, y] of [[0, 0], [0.4 * z, -0.2 * z], [-0.6 * z, 0.3 * z]]) {
        const p = pointAt(centre, z, x, y);
        const a = ndc(p, rig.left);
        const b = ndc(p, rig.right);
        const disparity_m = (b.x - a.x) * screenPerNdc; // on the physical screen
        const expected_m = 0.064 * (1 - 3 / z);
        near(disparity_m, expected_m, `screen disparity at depth ${z} m`, 1e-9);
        if (z < 3) assert.ok(disparity_m < 0, `a point at ${z} m (nearer than the plane) must be crossed: ${disparity_m}`);
        if (z > 3) assert.ok(disparity_m > 0, `a point at ${z} m (beyond the plane) must be uncrossed: ${disparity_m}`);
        // Toe-in gives vertical disparity off the centre; parallel axes give none.
        near(b.y - a.y, 0, `vertical disparity at depth ${z} m`, 1e-9);
        if (x === 0) rows.push(`${z} m: ${(1000 * disparity_m).toFixed(1)} mm`);
      }
    }
    // Nothing, however far, asks the eyes to diverge.
    const far = ndc(pointAt(centre, 1e9), rig.right).x - ndc(pointAt(centre, 1e9), rig.left).x;
    assert.ok(far * screenPerNdc <= 0.064 + 1e-9, `parallax at infinity ${far * screenPerNdc} m exceeds the eye separation`);
    console.log(`screen disparity by depth: ${rows.join(', ')}`);
  });

  test('a half-width view (side by side) keeps the vertical field and the screen disparity in metres', () => {
    // Each half of a split canvas is half as wide on the screen and half the aspect.
    const { centre, rig } = placedRig(PARAMS, { aspect: ASPECT / 2, viewWidth_m: 0.25 });
    const c = centre.projectionMatrix.elements;
    near(rig.left.projectionMatrix.elements[8], 0.064 / 0.25, 'left eye shear for a 0.25 m view', 1e-12);
    near(rig.left.projectionMatrix.elements[5], c[5], 'vertical scale', 1e-12);
    near(rig.left.projectionMatrix.elements[0], 2 * c[0], 'horizontal scale (half the field)', 1e-12);
    const p = pointAt(centre, 6, 0.5, 0.2);
    const disparity_m = (ndc(p, rig.right).x - ndc(p, rig.left).x) * (0.25 / 2);
    near(disparity_m, 0.064 * (1 - 3 / 6), 'disparity at 6 m in a half view', 1e-9);
  });

  test('a half-height view (top-bottom) keeps the horizontal field, so it is a crop of the mono view', () => {
    const { centre, rig } = placedRig(PARAMS, { aspect: 2 * ASPECT, heightFraction: 0.5, viewWidth_m: 0.5 });
    const c = centre.projectionMatrix.elements;
    near(rig.left.projectionMatrix.elements[0], c[0], 'horizontal scale', 1e-12);
    near(rig.left.projectionMatrix.elements[5], 2 * c[5], 'vertical scale (half the field)', 1e-12);
    near(rig.right.projectionMatrix.elements[8], -0.064 / 0.5, 'right eye shear', 1e-12);
    const p = pointAt(centre, 1.5, -0.3, 0.1);
    near((ndc(p, rig.right).x - ndc(p, rig.left).x) * (0.5 / 2), 0.064 * (1 - 3 / 1.5), 'disparity at 1.5 m', 1e-9);
  });

  test('changing the zero-parallax distance moves the plane of zero disparity', () => {
    const { centre, rig } = placedRig({ ...PARAMS, zeroParallax_m: 7.5 });
    const at = (z) => ndc(pointAt(centre, z), rig.right).x - ndc(pointAt(centre, z), rig.left).x;
    near(at(7.5), 0, 'disparity on the 7.5 m plane', 1e-9);
    assert.ok(at(3) < 0, 'a point at 3 m is now in front of the plane (crossed)');
    near(at(3) * 0.25, 0.064 * (1 - 7.5 / 3), 'disparity at 3 m', 1e-9);
  });

  test('each eye sees the centre camera\'s layers plus its own', () => {
    const { rig } = placedRig();
    assert.equal(rig.left.layers.isEnabled(0), true);
    assert.equal(rig.left.layers.isEnabled(LEFT_EYE_LAYER), true);
    assert.equal(rig.left.layers.isEnabled(RIGHT_EYE_LAYER), false);
    assert.equal(rig.right.layers.isEnabled(RIGHT_EYE_LAYER), true);
    assert.equal(rig.right.layers.isEnabled(LEFT_EYE_LAYER), false);
  });
});

// A Web Storage stand-in.
class MemoryStorage {
  constructor(entries = {}) {
    this.map = new Map(Object.entries(entries));
  }

  getItem(key) {
    return this.map.has(key) ? this.map.get(key) : null;
  }

  setItem(key, value) {
    this.map.set(key, String(value));
  }
}

describe('the stereo settings', () => {
  test('start at the defaults', () => {
    const settings = new StereoSettings({ storage: new MemoryStorage() });
    assert.deepEqual({ ...settings.values }, { mode: 'mono', eyeSeparation_m: 0.064, zeroParallax_m: 3, screenWidth_m: 0.5 });
    assert.ok(Object.isFrozen(settings.values));
  });

  test('a change is stored and read back by the next page', () => {
    const storage = new MemoryStorage();
    const first = new StereoSettings({ storage });
    let heard = null;
    first.onChange((values) => { heard = values; });
    first.set({ mode: 'anaglyph', zeroParallax_m: 4.5 });
    assert.equal(heard.mode, 'anaglyph');
    const again = new StereoSettings({ storage });
    assert.deepEqual({ ...again.values }, { ...STEREO_DEFAULTS, mode: 'anaglyph', zeroParallax_m: 4.5 });
  });

  test('?stereo= picks the mode for the page without storing it', () => {
    const storage = new MemoryStorage({ [STORAGE_KEY]: JSON.stringify({ mode: 'top-bottom', screenWidth_m: 1.2 }) });
    const settings = new StereoSettings({ storage, search: '?session=4&stereo=cross-eyed' });
    assert.equal(settings.values.mode, 'cross-eyed');
    assert.equal(settings.values.screenWidth_m, 1.2);
    settings.set({ eyeSeparation_m: 0.06 });
    assert.deepEqual(JSON.parse(storage.getItem(STORAGE_KEY)), { ...STEREO_DEFAULTS, mode: 'top-bottom', screenWidth_m: 1.2, eyeSeparation_m: 0.06 });
    const bad = new StereoSettings({ storage, search: '?stereo=hologram' });
    assert.equal(bad.values.mode, 'top-bottom');
    assert.match(bad.urlProblem, /\?stereo=hologram is not a stereo mode/);
  });

  test('out-of-range values are refused and change nothing', () => {
    const storage = new MemoryStorage();
    const settings = new StereoSettings({ storage });
    for (const change of [{ eyeSeparation_m: 0.5 }, { zeroParallax_m: 0 }, { screenWidth_m: Number.NaN }, { mode: 'hologram' },
      { zeroParallax_m: '3' }, { eyeSeparation_m: 0.06, screenWidth_m: -1 }, { colour: 'red' }]) {
      assert.throws(() => settings.set(change), StereoSettingsError, JSON.stringify(change));
    }
    assert.throws(() => settings.set({ zeroParallax_m: 0 }), /^StereoSettingsError: zero-parallax distance must be a number from 0\.2 to 50 m, not 0$/);
    assert.deepEqual({ ...settings.values }, { ...STEREO_DEFAULTS });
    assert.equal(storage.getItem(STORAGE_KEY), null);
  });

  test('a damaged or stale store falls back per value', () => {
    const garbled = new StereoSettings({ storage: new MemoryStorage({ [STORAGE_KEY]: '{not json' }) });
    assert.deepEqual({ ...garbled.values }, { ...STEREO_DEFAULTS });
    const partly = new StereoSettings({ storage: new MemoryStorage({ [STORAGE_KEY]: JSON.stringify({ mode: 'interlaced', eyeSeparation_m: 0.07, zeroParallax_m: -2 }) }) });
    assert.deepEqual({ ...partly.values }, { ...STEREO_DEFAULTS, eyeSeparation_m: 0.07 });
    const refusing = { getItem() { throw new Error('SecurityError'); }, setItem() { throw new Error('QuotaExceededError'); } };
    const settings = new StereoSettings({ storage: refusing });
    assert.equal(settings.set({ mode: 'side-by-side' }).mode, 'side-by-side');
  });
});
