import * as THREE from 'three';

// The two eye cameras of a stereo view, built around the console's (centre)
// camera with the asymmetric, off-axis frustum of Bratt (2009) §2.2.2, Fig. 2.9:
// both eyes look along the centre camera's axis (parallel projection axes,
// never toe-in), each is moved sideways by half the eye separation, and each
// frustum is sheared so that the two frustums cut the same window out of the
// zero-parallax plane. Points on that plane land on the same screen x in both
// eyes (they appear on the screen), farther points have uncrossed disparity
// (behind the screen), nearer ones crossed disparity (in front of it).
//
// Geometry, for one eye view of aspect a (width / height) that spans the
// fraction h of the canvas's height and is shown `viewWidth_m` wide on the
// operator's screen, with the centre camera's vertical field of view fovy,
// near plane n, and zero-parallax distance d (scene metres along the view axis):
//
//   t   = h·tan(fovy/2)                           the eye view's tan(fovy_eye/2): the same
//                                                 focal length in pixels as the mono view,
//                                                 so a half-canvas view is a crop of it
//   top = n·t,  bottom = -top                     (the same for both eyes)
//   W   = 2·d·a·t                                 width of the zero-parallax window
//   k   = W / viewWidth_m                         scene metres per metre of screen
//   e   = eyeSeparation_m · k                     the eye separation in the scene
//   left eye,  at -e/2 along the camera's x axis:
//     left  = -(W/2 - e/2)·n/d,  right = (W/2 + e/2)·n/d
//   right eye, at +e/2:
//     left  = -(W/2 + e/2)·n/d,  right = (W/2 - e/2)·n/d
//
// The window W is mapped onto the physical view width, so the screen width
// and the zero-parallax distance together set the scale k. With it, the
// screen disparity of a point at depth z is
//
//   x_right - x_left = eyeSeparation_m · (1 - d/z)    (metres on the screen)
//
// zero at z = d, negative (crossed) for z < d, and at most the viewer's own eye
// separation for z → ∞, so the eyes never have to diverge on a screen of the
// stated width. In normalised device coordinates the disparity is
// 2·(e/W)·(1 - d/z), and the frustum's shear, (right + left)/(right - left),
// is +e/W for the left eye and -e/W for the right.
//
// Per-eye content goes on layers (the three.js convention): layer 1 is seen by
// the left eye only, layer 2 by the right eye only; both see what the centre
// camera sees.

export const LEFT_EYE_LAYER = 1;
export const RIGHT_EYE_LAYER = 2;

const DEG_TO_RAD = Math.PI / 180;

function frustumOf(camera) {
  const m = camera.projectionMatrix.elements;
  const near = camera.near;
  // Inverse of makePerspective for the x and y rows.
  const width = (2 * near) / m[0];
  const height = (2 * near) / m[5];
  const cx = (m[8] * width) / 2;
  const cy = (m[9] * height) / 2;
  return { left: cx - width / 2, right: cx + width / 2, top: cy + height / 2, bottom: cy - height / 2, near, far: camera.far };
}

export class StereoRig {
  constructor() {
    this.left = new THREE.PerspectiveCamera();
    this.right = new THREE.PerspectiveCamera();
    this.left.name = 'left eye';
    this.right.name = 'right eye';
    // Scene-space quantities of the last update, for the debug view.
    this.eyeSeparation = 0; // e [scene m]
    this.windowWidth = 0; // W [scene m]
    this.scale = 0; // k [scene m per screen m]
    this.aspect = 1;
    this.viewWidth_m = 0;
    this.axis = new THREE.Vector3();
    this.origin = new THREE.Vector3();
    this.orientation = new THREE.Quaternion();
    this.scratchScale = new THREE.Vector3();
  }

  // Places both eyes around `centre` (a PerspectiveCamera whose pose is set)
  // for an eye view of `aspect` that spans `heightFraction` of the canvas's
  // height and is shown `viewWidth_m` wide on the screen.
  update(centre, { eyeSeparation_m, zeroParallax_m }, { aspect, heightFraction = 1, viewWidth_m }) {
    centre.updateMatrixWorld();
    centre.matrixWorld.decompose(this.origin, this.orientation, this.scratchScale);
    this.axis.setFromMatrixColumn(centre.matrixWorld, 0).normalize(); // the camera's x (right) axis

    const n = centre.near;
    const d = zeroParallax_m;
    const t = (heightFraction * Math.tan((centre.fov * DEG_TO_RAD) / 2)) / centre.zoom;
    const top = n * t;
    const W = 2 * d * aspect * t;
    const k = W / viewWidth_m;
    const e = eyeSeparation_m * k;

    this.eyeSeparation = e;
    this.windowWidth = W;
    this.scale = k;
    this.aspect = aspect;
    this.viewWidth_m = viewWidth_m;

    this.place(this.left, centre, -e / 2, -(W / 2 - e / 2) * (n / d), (W / 2 + e / 2) * (n / d), top, LEFT_EYE_LAYER);
    this.place(this.right, centre, e / 2, -(W / 2 + e / 2) * (n / d), (W / 2 - e / 2) * (n / d), top, RIGHT_EYE_LAYER);
  }

  place(eye, centre, offset, left, right, top, layer) {
    eye.position.copy(this.origin).addScaledVector(this.axis, offset);
    eye.quaternion.copy(this.orientation); // parallel to the centre camera: no toe-in
    eye.near = centre.near;
    eye.far = centre.far;
    eye.fov = 2 * Math.atan(top / eye.near) / DEG_TO_RAD; // for the record; the matrix is set below
    eye.aspect = this.aspect;
    eye.layers.mask = centre.layers.mask;
    eye.layers.enable(layer);
    // Set here and never through updateProjectionMatrix(), which would
    // replace it with a symmetric frustum.
    eye.projectionMatrix.makePerspective(left, right, top, -top, centre.near, centre.far, eye.coordinateSystem, eye.reversedDepth);
    eye.projectionMatrixInverse.copy(eye.projectionMatrix).invert();
    eye.updateMatrixWorld(true);
  }

  // The eyes' frustum bounds, read back from their projection matrices.
  frustums() {
    return { left: frustumOf(this.left), right: frustumOf(this.right) };
  }
}
