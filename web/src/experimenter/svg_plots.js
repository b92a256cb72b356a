// The experimenter pages' plots, drawn as SVG: grouped bars (one group per
// subject, one bar per system, each labelled with its counts) and step
// curves of cumulative proportions (one per system). Every bar and curve
// carries its numbers in data- attributes, so what is drawn can be checked.

const NS = 'http://www.w3.org/2000/svg';
const COLOURS = ['#35c8ff', '#ffb020', '#3ddc84', '#ff5a5a', '#c28cff', '#f28cc7'];
const SIZE = { width: 560, height: 260, left: 48, right: 12, top: 14, bottom: 46 };

function s(tag, attrs = {}, text) {
  const el = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, String(v));
  if (text !== undefined) el.textContent = text;
  return el;
}

export function colourOf(index) {
  return COLOURS[index % COLOURS.length];
}

function frame(title) {
  const svg = s('svg', { viewBox: `0 0 ${SIZE.width} ${SIZE.height}`, role: 'img', 'aria-label': title, class: 'plot' });
  svg.append(s('title', {}, title));
  return svg;
}

function plotArea() {
  return { x0: SIZE.left, x1: SIZE.width - SIZE.right, y0: SIZE.height - SIZE.bottom, y1: SIZE.top };
}

// The proportion axis, 0 to 100 %.
function proportionAxis(svg, a, label) {
  for (const p of [0, 0.25, 0.5, 0.75, 1]) {
    const y = a.y0 + (a.y1 - a.y0) * p;
    svg.append(s('line', { x1: a.x0, x2: a.x1, y1: y, y2: y, class: 'grid' }));
    svg.append(s('text', { x: a.x0 - 6, y: y + 4, 'text-anchor': 'end', class: 'tick' }, `${Math.round(p * 100)}%`));
  }
  svg.append(s('text', { x: 12, y: (a.y0 + a.y1) / 2, transform: `rotate(-90 12 ${(a.y0 + a.y1) / 2})`, 'text-anchor': 'middle', class: 'axis-label' }, label));
}

function legend(svg, keys, a) {
  keys.forEach((key, i) => {
    const x = a.x0 + i * 110;
    svg.append(s('rect', { x, y: SIZE.height - 14, width: 10, height: 10, fill: colourOf(i) }));
    svg.append(s('text', { x: x + 14, y: SIZE.height - 5, class: 'tick' }, key));
  });
}

// groups: [{label, cells: {key: {successes, attempts, rate}}}]; keys: the bars of each group.
export function groupedBars({ title, groups, keys, yLabel }) {
  const svg = frame(title);
  const a = plotArea();
  proportionAxis(svg, a, yLabel);
  const groupWidth = (a.x1 - a.x0) / Math.max(1, groups.length);
  const barWidth = Math.min(48, (groupWidth * 0.8) / Math.max(1, keys.length));
  groups.forEach((g, gi) => {
    const gx = a.x0 + gi * groupWidth + (groupWidth - barWidth * keys.length) / 2;
    keys.forEach((key, ki) => {
      const cell = g.cells[key];
      if (!cell) return;
      const top = a.y0 + (a.y1 - a.y0) * cell.rate;
      const x = gx + ki * barWidth;
      const bar = s('rect', {
        x: x + 1, y: top, width: barWidth - 2, height: Math.max(0, a.y0 - top), fill: colourOf(ki), class: 'bar',
        'data-group': g.label, 'data-key': key, 'data-successes': cell.successes, 'data-attempts': cell.attempts,
        'data-rate': cell.rate.toFixed(4),
      });
      bar.append(s('title', {}, `${g.label} · ${key}: ${cell.successes} of ${cell.attempts} (${Math.round(cell.rate * 100)}%)`));
      svg.append(bar);
      svg.append(s('text', { x: x + barWidth / 2, y: top - 3, 'text-anchor': 'middle', class: 'count' }, `${cell.successes}/${cell.attempts}`));
    });
    svg.append(s('text', { x: a.x0 + (gi + 0.5) * groupWidth, y: a.y0 + 16, 'text-anchor': 'middle', class: 'tick' }, g.label));
  });
  legend(svg, keys, a);
  return svg;
}

// series: [{key, n, steps: [{x, p}], upTo}]: a proportion of values below
// x holds p from its x to the next step (0 before the first); one of values
// at or above x (upTo) holds p up to its x, from the step before (0 after
// the last).
export function stepCurves({ title, series, xLabel, yLabel }) {
  const svg = frame(title);
  const a = plotArea();
  proportionAxis(svg, a, yLabel);
  const xs = series.flatMap((c) => c.steps.map((st) => st.x));
  const lo = Math.min(0, ...xs);
  // Some room right of the last step, so its level shows.
  const top = Math.max(...xs, lo + 1e-9);
  const hi = top + 0.1 * (top - lo);
  const px = (x) => a.x0 + ((x - lo) / (hi - lo)) * (a.x1 - a.x0);
  const py = (p) => a.y0 + (a.y1 - a.y0) * p;
  for (const t of [lo, (lo + hi) / 2, hi]) {
    svg.append(s('text', { x: px(t), y: a.y0 + 16, 'text-anchor': 'middle', class: 'tick' }, t.toFixed(2)));
  }
  svg.append(s('text', { x: (a.x0 + a.x1) / 2, y: a.y0 + 30, 'text-anchor': 'middle', class: 'axis-label' }, xLabel));
  series.forEach((c, i) => {
    let d;
    if (c.upTo) {
      d = `M${px(lo)},${py(c.steps[0].p)}`;
      c.steps.forEach((st, j) => { d += `H${px(st.x)}V${py(c.steps[j + 1]?.p ?? 0)}`; });
    } else {
      d = `M${px(lo)},${py(0)}`;
      for (const st of c.steps) d += `H${px(st.x)}V${py(st.p)}`;
    }
    d += `H${px(hi)}`;
    svg.append(s('path', {
      d, fill: 'none', stroke: colourOf(i), 'stroke-width': 2, class: 'curve',
      'data-key': c.key, 'data-n': c.n ?? c.steps.length, 'data-steps': JSON.stringify(c.steps.map((st) => [st.x, Number(st.p.toFixed(4))])),
    }));
  });
  legend(svg, series.map((c) => `${c.key} (n ${c.n})`), a);
  return svg;
}

// A value axis from 0 to top, labelled with `format`.
function valueAxis(svg, a, top, label, format) {
  for (const f of [0, 0.25, 0.5, 0.75, 1]) {
    const y = a.y0 + (a.y1 - a.y0) * f;
    svg.append(s('line', { x1: a.x0, x2: a.x1, y1: y, y2: y, class: 'grid' }));
    svg.append(s('text', { x: a.x0 - 6, y: y + 4, 'text-anchor': 'end', class: 'tick' }, format(f * top)));
  }
  svg.append(s('text', { x: 12, y: (a.y0 + a.y1) / 2, transform: `rotate(-90 12 ${(a.y0 + a.y1) / 2})`, 'text-anchor': 'middle', class: 'axis-label' }, label));
}

// series: [{key, n, points: [[x, y], …]}], joined by straight lines (a
// point with a null y breaks the line). yMax: the top of the y axis (1
// with percent ticks when proportion is set); xMax: the right end (the
// largest x by default); xReversed: x grows to the left (time before impact).
export function lineCurves({ title, series, xLabel, yLabel, proportion = false, yMax, xMax, xReversed = false }) {
  const svg = frame(title);
  const a = plotArea();
  const ys = series.flatMap((c) => c.points.map((p) => p[1])).filter((y) => Number.isFinite(y));
  const top = proportion ? 1 : (yMax ?? Math.max(1e-9, ...ys) * 1.1);
  if (proportion) proportionAxis(svg, a, yLabel);
  else valueAxis(svg, a, top, yLabel, (v) => (top < 0.1 ? `${(v * 100).toFixed(1)} cm` : v.toFixed(2)));
  const xs = series.flatMap((c) => c.points.map((p) => p[0]));
  const lo = Math.min(0, ...xs);
  const hi = xMax ?? Math.max(lo + 1e-9, ...xs);
  const px = (x) => (xReversed ? a.x1 - ((x - lo) / (hi - lo)) * (a.x1 - a.x0) : a.x0 + ((x - lo) / (hi - lo)) * (a.x1 - a.x0));
  const py = (y) => a.y0 + (a.y1 - a.y0) * Math.min(1, y / top);
  for (const t of [lo, (lo + hi) / 2, hi]) {
    svg.append(s('text', { x: px(t), y: a.y0 + 16, 'text-anchor': 'middle', class: 'tick' }, t.toFixed(2)));
  }
  svg.append(s('text', { x: (a.x0 + a.x1) / 2, y: a.y0 + 30, 'text-anchor': 'middle', class: 'axis-label' }, xLabel));
  series.forEach((c, i) => {
    let d = '';
    let pen = false;
    for (const [x, y] of c.points) {
      if (!Number.isFinite(y)) {
        pen = false;
        continue;
      }
      d += `${pen ? 'L' : 'M'}${px(x).toFixed(2)},${py(y).toFixed(2)}`;
      pen = true;
    }
    svg.append(s('path', {
      d: d || 'M0,0', fill: 'none', stroke: colourOf(i), 'stroke-width': 2, class: 'curve',
      'data-key': c.key, 'data-n': c.n ?? c.points.length, 'data-points': JSON.stringify(c.points),
    }));
  });
  legend(svg, series.map((c) => (c.n === undefined ? c.key : `${c.key} (n ${c.n})`)), a);
  return svg;
}
