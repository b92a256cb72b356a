import * as THREE from 'three';

// Red–cyan anaglyph: each eye is rendered, the pair is mixed in a full-screen
// ShaderMaterial pass with Dubois's least-squares matrices (E. Dubois, "A
// projection method to generate anaglyph stereo images", ICASSP 2001; the
// red–cyan matrices of his anaglyph page). Plain channel masking (red from the
// left eye, green and blue from the right) loses colours the filters pass
// poorly and ghosts; Dubois's projection picks, per pixel, the displayable
// colour whose appearance through the red and the cyan filter comes closest
// (least squares in CIE XYZ) to what each eye should see. The matrices act on
// linear-light RGB.
//
// Each eye is drawn exactly as the mono view is, onto the canvas with its own
// multisampling (antialias: true), and copied into a texture before the other
// eye is drawn. A render target would blend the translucent walls in linear
// light while the canvas blends them in sRGB, so the anaglyph's walls would
// come out brighter than mono's (measured: a wall region of (50, 62, 76) in
// mono came out (82, 79, 100) instead of Dubois's (60, 58, 79)); three.js has
// no public way to make a render target blend like the canvas.

// Row-major: output (r, g, b) = LEFT · left eye's (r, g, b) + RIGHT · right eye's.
export const DUBOIS_RED_CYAN_LEFT = Object.freeze([
  0.456100, 0.500484, 0.176381,
  -0.0400822, -0.0378246, -0.0157589,
  -0.0152161, -0.0205971, -0.00546856,
]);
export const DUBOIS_RED_CYAN_RIGHT = Object.freeze([
  -0.0434706, -0.0879388, -0.00155529,
  0.378476, 0.73364, -0.0184503,
  -0.0721527, -0.112961, 1.2264,
]);

function matrix3(rowMajor) {
  return new THREE.Matrix3().set(...rowMajor);
}

const vertexShader = /* glsl */ `
varying vec2 vUv;
void main() {
  vUv = uv;
  gl_Position = vec4(position.xy, 0.0, 1.0);
}
`;

const fragmentShader = /* glsl */ `
uniform sampler2D leftEye;
uniform sampler2D rightEye;
uniform mat3 leftMix;
uniform mat3 rightMix;
varying vec2 vUv;
// The copies hold the canvas's sRGB-encoded bytes.
vec3 linearFromSrgb(vec3 c) {
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}
void main() {
  vec3 left = linearFromSrgb(texture2D(leftEye, vUv).rgb);
  vec3 right = linearFromSrgb(texture2D(rightEye, vUv).rgb);
  gl_FragColor = vec4(clamp(leftMix * left + rightMix * right, 0.0, 1.0), 1.0);
  #include <tonemapping_fragment>
  #include <colorspace_fragment>
}
`;

export class AnaglyphEffect {
  constructor(renderer) {
    this.renderer = renderer;
    this.leftCopy = null;
    this.rightCopy = null;
    this.material = new THREE.ShaderMaterial({
      uniforms: {
        leftEye: { value: null },
        rightEye: { value: null },
        leftMix: { value: matrix3(DUBOIS_RED_CYAN_LEFT) },
        rightMix: { value: matrix3(DUBOIS_RED_CYAN_RIGHT) },
      },
      vertexShader,
      fragmentShader,
      depthTest: false,
      depthWrite: false,
    });
    const quad = new THREE.Mesh(new THREE.PlaneGeometry(2, 2), this.material);
    quad.frustumCulled = false;
    this.quadScene = new THREE.Scene();
    this.quadScene.add(quad);
    this.quadCamera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1);
    this.size = new THREE.Vector2();
  }

  // Where each eye is drawn, in canvas CSS pixels from the top left: both
  // eyes over the whole canvas.
  layout(width, height) {
    const full = { x: 0, y: 0, width, height };
    return { left: full, right: full };
  }

  // Copies the size of the drawing buffer; remade when the canvas resizes.
  copies() {
    this.renderer.getDrawingBufferSize(this.size);
    const { x: width, y: height } = this.size;
    if (!this.leftCopy || this.leftCopy.image.width !== width || this.leftCopy.image.height !== height) {
      this.leftCopy?.dispose();
      this.rightCopy?.dispose();
      this.leftCopy = new THREE.FramebufferTexture(width, height);
      this.rightCopy = new THREE.FramebufferTexture(width, height);
      this.material.uniforms.leftEye.value = this.leftCopy;
      this.material.uniforms.rightEye.value = this.rightCopy;
    }
  }

  // Renders `rig`'s two eyes (already placed for this layout) and mixes them
  // onto the canvas.
  render(scene, rig) {
    const { renderer } = this;
    this.copies();
    renderer.render(scene, rig.left);
    renderer.copyFramebufferToTexture(this.leftCopy);
    renderer.render(scene, rig.right);
    renderer.copyFramebufferToTexture(this.rightCopy);
    renderer.render(this.quadScene, this.quadCamera);
  }

  dispose() {
    this.leftCopy?.dispose();
    this.rightCopy?.dispose();
    this.material.dispose();
    this.quadScene.children[0].geometry.dispose();
  }
}
