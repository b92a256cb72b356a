// A catching room's console in the browser tests: the state frames the real
// server sends with synthetic catching (and trial) blocks added inside the
// page (web/src/synthetic_throw.js), and where the mono camera drew a point.

import fs from 'node:fs';
import path from 'node:path';
import * as THREE from '../../web/node_modules/three/build/three.module.js';
import { repoRoot } from './stack.mjs';

// Where the mono camera of the last frame drew a three.js world point [px].
export function project(debug, point, width, height) {
  const view = new THREE.Matrix4().fromArray(debug.centre.matrixWorld).invert();
  const ndc = new THREE.Vector3(...point).applyMatrix4(view).applyMatrix4(new THREE.Matrix4().fromArray(debug.centre.projectionMatrix));
  return { x: ((ndc.x + 1) / 2) * width, y: ((1 - ndc.y) / 2) * height };
}

// The page's side: synthetic_throw.js's functions, and every 'message'
// listener of a WebSocket handed the state frame with the script's catching
// (and trial) block added, as the catching server will send it.
export function catchingInPage() {
  const source = fs.readFileSync(path.join(repoRoot, 'web', 'src', 'synthetic_throw.js'), 'utf8').replace(/^export /gm, '');
  return `(() => {
${source}
  const script = { t_s: -1, live: false, liveFrom: 0, throwNumber: 0, options: {}, joints: HOME_RAD, trial: undefined, hold: false };
  window.__catching = { script };
  function augment(data) {
    if (typeof data !== 'string' || !data.startsWith('{')) return data;
    const frame = JSON.parse(data);
    if (frame.type !== 'state') return data;
    const t = script.live ? (performance.now() - script.liveFrom) / 1000 : script.t_s;
    frame.catching = catchingBlock(t, { throwNumber: script.throwNumber, joints_rad: script.joints, ...script.options });
    if (script.trial !== undefined) frame.trial = script.trial;
    return JSON.stringify(frame);
  }
  const add = WebSocket.prototype.addEventListener;
  WebSocket.prototype.addEventListener = function addListener(type, listener, options) {
    if (type !== 'message') return add.call(this, type, listener, options);
    return add.call(this, type, (event) => {
      if (script.hold) return;
      listener.call(this, new MessageEvent('message', { data: augment(event.data), origin: event.origin }));
    }, options);
  };
})();`;
}

// Floor frame (x, y, z up) to three.js (X, Y up, Z = -y).
export const three = ([x, y, z]) => [x, z, -y];
