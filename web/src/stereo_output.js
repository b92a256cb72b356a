import * as THREE from 'three';
import { AnaglyphEffect } from './anaglyph_effect.js';
import { SplitStereoEffect } from './split_stereo_effect.js';
import { StereoRig } from './stereo_rig.js';
import { STEREO_DEFAULTS } from './stereo_settings.js';

// How a frame reaches the canvas: straight from the console's camera in mono,
// or through the stereo rig's two off-axis eyes and one of the stereo effects.
// The scene view calls render() once per animation frame. In a VR headset
// the stereo modes stand aside: three.js draws each eye with the headset's
// own head-tracked off-axis projection, and the chosen mode comes back when
// the session ends.

export class StereoOutput {
  constructor(renderer) {
    this.renderer = renderer;
    this.rig = new StereoRig();
    this.effects = new Map();
    this.settings = STEREO_DEFAULTS;
    this.size = new THREE.Vector2();
    this.centreWorld = new THREE.Matrix4();
    this.centreProjection = new THREE.Matrix4();
    this.views = null;
  }

  // settings: {mode, eyeSeparation_m, zeroParallax_m, screenWidth_m}, checked
  // by StereoSettings.
  configure(settings) {
    this.settings = settings;
  }

  get mode() {
    return this.settings.mode;
  }

  effect(mode) {
    if (!this.effects.has(mode)) {
      this.effects.set(mode, mode === 'anaglyph' ? new AnaglyphEffect(this.renderer) : new SplitStereoEffect(this.renderer, mode));
    }
    return this.effects.get(mode);
  }

  render(scene, camera) {
    const { renderer, settings } = this;
    if (renderer.xr.isPresenting) {
      this.views = null;
      renderer.render(scene, camera); // camera: the scene view's XR camera
      this.remember(camera);
      return;
    }
    if (settings.mode === 'mono') {
      this.views = null;
      renderer.render(scene, camera); // exactly as without stereo
      this.remember(camera);
      return;
    }
    const effect = this.effect(settings.mode);
    renderer.getSize(this.size);
    const { x: width, y: height } = this.size;
    this.views = effect.layout(width, height);
    // Both eyes' views have the same size (a split canvas's halves at most a
    // pixel apart), and each is shown at its share of the screen's width.
    const view = this.views.left;
    this.rig.update(camera, settings, {
      aspect: view.width / view.height,
      heightFraction: view.height / height,
      viewWidth_m: (settings.screenWidth_m * view.width) / width,
    });
    effect.render(scene, this.rig, width, height);
    this.remember(camera);
  }

  // The centre camera as this frame was drawn with it, for debug().
  remember(camera) {
    this.centreWorld.copy(camera.matrixWorld);
    this.centreProjection.copy(camera.projectionMatrix);
  }

  // What the last frame was drawn with, as plain numbers (matrices column-major
  // as three.js keeps them), for tests and devtools.
  debug() {
    const { renderer, settings } = this;
    renderer.getSize(this.size);
    const gl = renderer.getContext();
    const context = gl.getContextAttributes();
    const xr = renderer.xr.isPresenting;
    const out = {
      mode: settings.mode, // the chosen mode, also while a headset presents (xr)
      xr,
      settings: { ...settings },
      canvas: { width: this.size.x, height: this.size.y, pixelRatio: renderer.getPixelRatio() },
      // Every mode draws its eyes onto the canvas, so its multisampling is theirs.
      antialias: { canvas: Boolean(context?.antialias), samples: gl.getParameter(gl.SAMPLES) },
      centre: { projectionMatrix: this.centreProjection.toArray(), matrixWorld: this.centreWorld.toArray() },
      eyes: null,
    };
    if (xr) return { ...out, eyes: this.xrEyes() };
    if (settings.mode === 'mono' || !this.views) return out;
    const frustums = this.rig.frustums();
    const eye = (camera, name) => ({
      projectionMatrix: camera.projectionMatrix.toArray(),
      matrixWorld: camera.matrixWorld.toArray(),
      matrixWorldInverse: camera.matrixWorldInverse.toArray(),
      frustum: frustums[name],
      viewport: { ...this.views[name] }, // CSS pixels from the canvas's top left
      layers: camera.layers.mask,
    });
    out.eyes = { left: eye(this.rig.left, 'left'), right: eye(this.rig.right, 'right') };
    out.scene = {
      eyeSeparation_m: this.rig.eyeSeparation,
      windowWidth_m: this.rig.windowWidth,
      metresPerScreenMetre: this.rig.scale,
      viewWidth_m: this.rig.viewWidth_m,
      aspect: this.rig.aspect,
    };
    return out;
  }

  // The headset's eyes as three.js drew the last frame: world matrices through
  // the scene view's xrRig, the session's projections, framebuffer viewports.
  xrEyes() {
    const [left, right] = this.renderer.xr.getCamera().cameras;
    const eye = (camera) => camera && {
      projectionMatrix: camera.projectionMatrix.toArray(),
      matrixWorld: camera.matrixWorld.toArray(),
      viewport: { x: camera.viewport.x, y: camera.viewport.y, width: camera.viewport.z, height: camera.viewport.w },
    };
    return { left: eye(left), right: eye(right) };
  }

  dispose() {
    for (const effect of this.effects.values()) effect.dispose();
    this.effects.clear();
  }
}
