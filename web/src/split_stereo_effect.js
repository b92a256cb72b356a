// Stereo pairs in two halves of the canvas: side by side for parallel viewing
// (left eye's view on the left), side by side for cross-eyed viewing (left
// eye's view on the right), or top–bottom (left eye's view on top, as 3D TVs
// and over-under viewers expect). Each half is drawn straight onto the canvas
// through the viewport and scissor, so the canvas's own antialiasing applies.

export const SPLIT_LAYOUTS = Object.freeze(['side-by-side', 'cross-eyed', 'top-bottom']);

export class SplitStereoEffect {
  constructor(renderer, layoutName) {
    if (!SPLIT_LAYOUTS.includes(layoutName)) throw new Error(`no split stereo layout "${layoutName}"`);
    this.renderer = renderer;
    this.layoutName = layoutName;
  }

  // Where each eye is drawn, in canvas CSS pixels from the top left.
  layout(width, height) {
    if (this.layoutName === 'top-bottom') {
      const top = Math.floor(height / 2);
      return {
        left: { x: 0, y: 0, width, height: top },
        right: { x: 0, y: top, width, height: height - top },
      };
    }
    const half = Math.floor(width / 2);
    const first = { x: 0, y: 0, width: half, height };
    const second = { x: half, y: 0, width: width - half, height };
    return this.layoutName === 'cross-eyed' ? { left: second, right: first } : { left: first, right: second };
  }

  // Renders `rig`'s two eyes (already placed for this layout) into their halves.
  render(scene, rig, width, height) {
    const { renderer } = this;
    const views = this.layout(width, height);
    renderer.setScissorTest(true);
    for (const [eye, view] of [[rig.left, views.left], [rig.right, views.right]]) {
      const y = height - view.y - view.height; // WebGL counts rows from the bottom
      renderer.setViewport(view.x, y, view.width, view.height);
      renderer.setScissor(view.x, y, view.width, view.height);
      renderer.render(scene, eye);
    }
    renderer.setScissorTest(false);
    renderer.setViewport(0, 0, width, height);
  }

  dispose() {}
}
