// Pixel statistics for the stereo browser test (tests/browser/stereo.test.mjs):
// channel planes of an RGBA image, normalised cross-correlation, the best
// horizontal shift of a block of one image into another, block matching of
// two whole images, and the robot's orange regions.

import { isRobotOrange } from './console_page.mjs';

// Weights of (r, g, b) for plane().
export const LUMA = [0.299, 0.587, 0.114];
export const RED = [1, 0, 0];
export const CYAN = [0, 0.5, 0.5]; // green + blue, the right eye's filter

// A weighted sum of an RGBA image's channels as floats, row-major, over `rect`.
export function plane(image, weights, rect = { x: 0, y: 0, width: image.width, height: image.height }) {
  const [wr, wg, wb] = weights;
  const out = new Float32Array(rect.width * rect.height);
  for (let y = 0; y < rect.height; y += 1) {
    for (let x = 0; x < rect.width; x += 1) {
      const i = 4 * ((rect.y + y) * image.width + rect.x + x);
      out[y * rect.width + x] = wr * image.data[i] + wg * image.data[i + 1] + wb * image.data[i + 2];
    }
  }
  return { width: rect.width, height: rect.height, data: out };
}

// Normalised cross-correlation of the w×h block of plane `a` at (ax, ay) with
// the block of plane `b` at (bx, by), in [-1, 1]; null if either is flat.
export function ncc(a, ax, ay, b, bx, by, w, h) {
  let sa = 0;
  let sb = 0;
  let saa = 0;
  let sbb = 0;
  let sab = 0;
  for (let y = 0; y < h; y += 1) {
    let ia = (ay + y) * a.width + ax;
    let ib = (by + y) * b.width + bx;
    for (let x = 0; x < w; x += 1, ia += 1, ib += 1) {
      const va = a.data[ia];
      const vb = b.data[ib];
      sa += va;
      sb += vb;
      saa += va * va;
      sbb += vb * vb;
      sab += va * vb;
    }
  }
  const n = w * h;
  const varA = saa - (sa * sa) / n;
  const varB = sbb - (sb * sb) / n;
  if (varA <= 1e-6 || varB <= 1e-6) return null;
  return (sab - (sa * sb) / n) / Math.sqrt(varA * varB);
}

// The horizontal shift s in [-maxShift, maxShift] for which the block `rect`
// of `a` best matches the block of `b` at (x + s, y), and that correlation.
export function bestShift(a, b, rect, maxShift) {
  const { x, y, width, height } = rect;
  let best = { shift: null, score: -Infinity };
  for (let s = -maxShift; s <= maxShift; s += 1) {
    const bx = x + s;
    if (bx < 0 || bx + width > b.width) continue;
    const score = ncc(a, x, y, b, bx, y, width, height);
    if (score !== null && score > best.score) best = { shift: s, score };
  }
  return best;
}

function median(sorted) {
  return sorted.length ? sorted[Math.floor(sorted.length / 2)] : null;
}

// Block matching of plane `a` against plane `b` of the same size: every
// BLOCK×BLOCK block of `a` with texture (a standard deviation of at least
// MIN_BLOCK_STD grey levels) gets its best horizontal shift into `b`. Two
// views of one scene match block by block (each block at its own disparity);
// two different pictures do not. Returns how many blocks had texture, the
// median of their best correlations, and the median shift of the blocks that
// match well (correlation ≥ GOOD_MATCH).
export const BLOCK = 32;
export const MIN_BLOCK_STD = 6;
export const GOOD_MATCH = 0.9;
export function blockMatch(a, b, maxShift) {
  const scores = [];
  const shifts = [];
  for (let y = 0; y + BLOCK <= a.height; y += BLOCK) {
    for (let x = 0; x + BLOCK <= a.width; x += BLOCK) {
      let s = 0;
      let ss = 0;
      for (let j = 0; j < BLOCK; j += 1) {
        for (let i = 0; i < BLOCK; i += 1) {
          const v = a.data[(y + j) * a.width + x + i];
          s += v;
          ss += v * v;
        }
      }
      const n = BLOCK * BLOCK;
      if (Math.sqrt(Math.max(0, ss / n - (s / n) ** 2)) < MIN_BLOCK_STD) continue;
      const best = bestShift(a, b, { x, y, width: BLOCK, height: BLOCK }, maxShift);
      scores.push(best.score);
      if (best.score >= GOOD_MATCH) shifts.push(best.shift);
    }
  }
  scores.sort((p, q) => p - q);
  shifts.sort((p, q) => p - q);
  return { textured: scores.length, medianScore: median(scores), good: shifts.length, medianShift: median(shifts) };
}

// Mean absolute difference per channel of two same-sized regions of RGBA
// images, the first moved right by `shift` pixels (over the overlap).
export function meanDifference(a, ra, b, rb, shift = 0) {
  let sum = 0;
  const x0 = Math.max(0, -shift);
  const x1 = Math.min(ra.width, ra.width - shift);
  for (let y = 0; y < ra.height; y += 1) {
    for (let x = x0; x < x1; x += 1) {
      const i = 4 * ((ra.y + y) * a.width + ra.x + x);
      const j = 4 * ((rb.y + y) * b.width + rb.x + x + shift);
      sum += Math.abs(a.data[i] - b.data[j]) + Math.abs(a.data[i + 1] - b.data[j + 1]) + Math.abs(a.data[i + 2] - b.data[j + 2]);
    }
  }
  return sum / (3 * (x1 - x0) * ra.height);
}

// The smallest meanDifference over shifts in [-maxShift, maxShift]: two renders
// of one view match up to the small turn of a chase camera between them.
export function alignedDifference(a, ra, b, rb, maxShift) {
  let best = { shift: 0, difference: Infinity };
  for (let s = -maxShift; s <= maxShift; s += 1) {
    const difference = meanDifference(a, ra, b, rb, s);
    if (difference < best.difference) best = { shift: s, difference };
  }
  return best;
}

// Connected regions (4-neighbour) of the robot body's orange, largest first, with their pixel count, centroid and
// bounding box. The body is a cylinder, so the middle of its box is where
// its axis projects.
export function orangeBlobs(image, minPixels = 200) {
  const { width, height, data } = image;
  const mask = new Uint8Array(width * height);
  for (let p = 0; p < width * height; p += 1) {
    if (isRobotOrange(data[4 * p], data[4 * p + 1], data[4 * p + 2])) mask[p] = 1;
  }
  const blobs = [];
  const stack = [];
  for (let start = 0; start < mask.length; start += 1) {
    if (mask[start] !== 1) continue;
    let n = 0;
    let sx = 0;
    let sy = 0;
    let minX = Infinity;
    let maxX = -Infinity;
    let minY = Infinity;
    let maxY = -Infinity;
    mask[start] = 2;
    stack.push(start);
    while (stack.length) {
      const p = stack.pop();
      const x = p % width;
      const y = (p - x) / width;
      n += 1;
      sx += x;
      sy += y;
      minX = Math.min(minX, x);
      maxX = Math.max(maxX, x);
      minY = Math.min(minY, y);
      maxY = Math.max(maxY, y);
      const neighbours = [x > 0 ? p - 1 : -1, x < width - 1 ? p + 1 : -1, y > 0 ? p - width : -1, y < height - 1 ? p + width : -1];
      for (const q of neighbours) {
        if (q >= 0 && mask[q] === 1) {
          mask[q] = 2;
          stack.push(q);
        }
      }
    }
    if (n >= minPixels) {
      blobs.push({ pixels: n, x: sx / n, y: sy / n, minX, maxX, minY, maxY, middle: (minX + maxX) / 2, width: maxX - minX + 1 });
    }
  }
  return blobs.sort((p, q) => q.pixels - p.pixels);
}

// Regions at least `minWidth` pixels wide and `rows` rows tall (aligned to
// multiples of `rows`) over which an image is one colour (every channel
// within ±1 of the region's first pixel): [{x0, x1, y0, colour}].
export function uniformRuns(image, minWidth, rows = 16) {
  const { width, height, data } = image;
  const at = (x, y) => 4 * (y * width + x);
  const runs = [];
  for (let y0 = 0; y0 + rows <= height; y0 += rows) {
    const columnIs = (x, c) => {
      for (let y = y0; y < y0 + rows; y += 1) {
        const i = at(x, y);
        if (Math.abs(data[i] - c[0]) > 1 || Math.abs(data[i + 1] - c[1]) > 1 || Math.abs(data[i + 2] - c[2]) > 1) return false;
      }
      return true;
    };
    let start = 0;
    let colour = [...data.subarray(at(0, y0), at(0, y0) + 3)];
    for (let x = 0; x <= width; x += 1) {
      if (x < width && columnIs(x, colour)) continue;
      if (x - start >= minWidth) runs.push({ x0: start, x1: x, y0, colour });
      start = x;
      if (x < width) colour = [...data.subarray(at(x, y0), at(x, y0) + 3)];
    }
  }
  return runs;
}
