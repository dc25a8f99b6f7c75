// Small hand-written 2D-canvas plots: F against iteration (log scale), the one-dimensional
// objective F(θ) = a cos θ + b sin θ + c of the joint being moved, the methods' convergence
// side by side, and the histograms of the Section V experiment.

const C = {
  grid: '#1c2431',
  axis: '#3a4658',
  text: '#8b97a9',
  line: '#60a5fa',
  retry: '#f87171',
  eps: '#34d399',
  accent: '#ffb703',
  out: 'rgba(248,113,113,0.07)',
};

/** Sizes the canvas backing store to its CSS box; returns the 2D context and CSS size. */
function prepare(canvas) {
  const dpr = Math.min(window.devicePixelRatio || 1, 3);
  const w = canvas.clientWidth || 360;
  const h = canvas.clientHeight || Number(canvas.getAttribute('height')) || 160;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  const g = canvas.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, w, h);
  g.font = '11px ui-monospace, Menlo, Consolas, monospace';
  // Every text drawn through `text` below, with its box: the browser test checks that none
  // leaves the canvas.
  labels.set(canvas, []);
  g.canvas.dataset.labels = '[]';
  return { g, w, h };
}

/** The texts of each canvas's last drawing with their boxes [left, top, right, bottom]. */
const labels = new WeakMap();

/**
 * Draws `str` at (x, y) with the context's baseline, centred on x (or with `align`), moved
 * inwards as needed so that it lies inside the canvas's `w` × `h` CSS pixels.
 */
function text(g, str, x, y, w, h, align = 'center') {
  const width = g.measureText(str).width;
  let left = align === 'center' ? x - width / 2 : align === 'right' ? x - width : x;
  left = Math.max(1, Math.min(left, w - width - 1));
  const ascent = 11, top = g.textBaseline === 'top' ? y : g.textBaseline === 'middle' ? y - ascent / 2 : g.textBaseline === 'bottom' ? y - ascent : y - ascent;
  const dy = Math.max(0, 1 - top) - Math.max(0, top + ascent - (h - 1));
  const saved = g.textAlign;
  g.textAlign = 'left';
  g.fillText(str, left, y + dy);
  g.textAlign = saved;
  const box = [left, top + dy, left + width, top + dy + ascent];
  const list = labels.get(g.canvas);
  if (list) { list.push({ text: str, box }); g.canvas.dataset.labels = JSON.stringify(list); }
}

function fmtExp(e) {
  const sup = { '-': '⁻', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵', 6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };
  return '10' + String(e).split('').map((c) => sup[c] ?? c).join('');
}

/** The horizontal grid of a log-scale y axis from 10^e0 to 10^e1, labelled on the left. */
function logRows(g, Y, e0, e1, L, pw, w, h) {
  g.strokeStyle = C.grid; g.fillStyle = C.text; g.lineWidth = 1;
  const every = Math.max(1, Math.ceil((e1 - e0) / 5));
  for (let e = e0; e <= e1; e += every) {
    const y = Math.round(Y(Math.pow(10, e))) + 0.5;
    g.beginPath(); g.moveTo(L, y); g.lineTo(L + pw, y); g.stroke();
    g.textBaseline = 'middle'; text(g, fmtExp(e), L - 5, y, w, h, 'right');
  }
}

function niceStep(range, n) {
  const raw = range / Math.max(n, 1);
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}

/**
 * F against iteration. `iters`, `f`: recorded frames; `retrials`: iterations that ended with a retrial;
 * `cursor`: iteration shown; `epsilon`: the stop threshold.
 */
export function plotObjective(canvas, { iters, f, retrials, cursor, epsilon }) {
  const { g, w, h } = prepare(canvas);
  const L = 44, R = 10, T = 10, B = 22;
  const pw = w - L - R, ph = h - T - B;
  const n = f.length;
  const maxIt = Math.max(10, n ? iters[n - 1] : 10);
  let lo = Infinity, hi = -Infinity;
  for (let i = 0; i < n; i++) {
    const v = Math.max(f[i], 1e-12);
    if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  }
  if (!Number.isFinite(lo)) { lo = 1e-6; hi = 1; }
  lo = Math.min(lo, epsilon * 0.5);
  let e0 = Math.floor(Math.log10(lo)), e1 = Math.ceil(Math.log10(hi));
  if (e1 <= e0) e1 = e0 + 1;
  const X = (it) => L + (it / maxIt) * pw;
  const Y = (v) => T + (1 - (Math.log10(Math.max(v, 1e-12)) - e0) / (e1 - e0)) * ph;

  // Grid and labels.
  logRows(g, Y, e0, e1, L, pw, w, h);
  const step = niceStep(maxIt, 5);
  g.textBaseline = 'top';
  for (let it = 0; it <= maxIt + 1e-9; it += step) {
    const x = Math.round(X(it)) + 0.5;
    g.beginPath(); g.moveTo(x, T); g.lineTo(x, T + ph); g.stroke();
    text(g, String(Math.round(it)), x, T + ph + 5, w, h);
  }

  // ε.
  g.strokeStyle = C.eps; g.setLineDash([2, 3]);
  g.beginPath(); g.moveTo(L, Y(epsilon)); g.lineTo(L + pw, Y(epsilon)); g.stroke();
  g.setLineDash([]);
  g.fillStyle = C.eps; g.textBaseline = 'bottom';
  text(g, 'ε', L + 4, Y(epsilon) - 1, w, h, 'left');

  // Retries.
  g.strokeStyle = C.retry; g.setLineDash([4, 3]); g.globalAlpha = 0.7;
  for (const it of retrials) {
    const x = Math.round(X(it)) + 0.5;
    g.beginPath(); g.moveTo(x, T); g.lineTo(x, T + ph); g.stroke();
  }
  g.setLineDash([]); g.globalAlpha = 1;

  // The curve, one min–max segment per pixel column when dense.
  g.strokeStyle = C.line; g.lineWidth = 1.5;
  g.beginPath();
  if (n > pw * 2) {
    let col = -1, mn = 0, mx = 0;
    const flush = () => { if (col >= 0) { g.moveTo(L + col + 0.5, Y(mx)); g.lineTo(L + col + 0.5, Y(mn) + 0.5); } };
    for (let i = 0; i < n; i++) {
      const c = Math.floor(((X(iters[i]) - L)));
      if (c !== col) { flush(); col = c; mn = f[i]; mx = f[i]; } else { mn = Math.min(mn, f[i]); mx = Math.max(mx, f[i]); }
    }
    flush();
  } else {
    for (let i = 0; i < n; i++) {
      const x = X(iters[i]), y = Y(f[i]);
      if (i === 0) g.moveTo(x, y); else g.lineTo(x, y);
    }
  }
  g.stroke();

  // Cursor.
  if (cursor !== undefined && n) {
    const x = Math.round(X(cursor)) + 0.5;
    g.strokeStyle = C.accent; g.lineWidth = 1;
    g.beginPath(); g.moveTo(x, T); g.lineTo(x, T + ph); g.stroke();
  }
  g.strokeStyle = C.axis; g.strokeRect(L + 0.5, T + 0.5, pw, ph);
}

/**
 * The objective along one joint over its range (degrees on the axis, radians inside).
 * `m`: {name, a, b, c, loDeg, hiDeg, fromDeg, toDeg, prismatic} (mm for a prismatic joint);
 * `color`: the curve's colour; `empty`: what the plot says without a move.
 */
export function plotCurve(canvas, m, color, label, empty = 'the start configuration: no joint moved yet') {
  const { g, w, h } = prepare(canvas);
  const L = 48, R = 12, T = 20, B = 22;
  const pw = w - L - R, ph = h - T - B;
  if (!m) {
    // The message in as many centred lines as the width needs.
    g.fillStyle = C.text; g.textBaseline = 'middle';
    const lines = [];
    for (const word of empty.split(' ')) {
      const last = lines[lines.length - 1];
      if (last !== undefined && g.measureText(`${last} ${word}`).width <= w - 16) lines[lines.length - 1] = `${last} ${word}`;
      else lines.push(word);
    }
    lines.forEach((line, i) => text(g, line, w / 2, h / 2 + (i - (lines.length - 1) / 2) * 15, w, h));
    return;
  }
  // A revolute joint's a cos θ + b sin θ + c (θ in radians), a prismatic joint's a d² + b d + c (mm).
  const F = m.prismatic
    ? (d) => (m.a * d + m.b) * d + m.c
    : (deg) => { const t = (deg * Math.PI) / 180; return m.a * Math.cos(t) + m.b * Math.sin(t) + m.c; };
  const unit = m.prismatic ? ' mm' : '°';
  const span = Math.max(m.hiDeg - m.loDeg, 1);
  const x0 = m.loDeg - span * 0.08, x1 = m.hiDeg + span * 0.08;
  const N = 360;
  let lo = Infinity, hi = -Infinity, best = m.loDeg, bestF = Infinity;
  for (let i = 0; i <= N; i++) {
    const d = x0 + ((x1 - x0) * i) / N;
    const v = F(d);
    lo = Math.min(lo, v); hi = Math.max(hi, v);
  }
  for (let i = 0; i <= 4000; i++) {
    const d = m.loDeg + (span * i) / 4000;
    const v = F(d);
    if (v < bestF) { bestF = v; best = d; }
  }
  if (hi - lo < 1e-12) { hi = lo + 1e-6; }
  const pad = (hi - lo) * 0.08;
  lo -= pad; hi += pad;
  const X = (d) => L + ((d - x0) / (x1 - x0)) * pw;
  const Y = (v) => T + (1 - (v - lo) / (hi - lo)) * ph;

  // Outside the joint's range.
  g.fillStyle = C.out;
  g.fillRect(L, T, X(m.loDeg) - L, ph);
  g.fillRect(X(m.hiDeg), T, L + pw - X(m.hiDeg), ph);

  // Grid.
  g.strokeStyle = C.grid; g.fillStyle = C.text; g.lineWidth = 1;
  const sx = niceStep(x1 - x0, 5);
  g.textBaseline = 'top';
  for (let d = Math.ceil(x0 / sx) * sx; d <= x1; d += sx) {
    const x = Math.round(X(d)) + 0.5;
    g.beginPath(); g.moveTo(x, T); g.lineTo(x, T + ph); g.stroke();
    text(g, `${Math.round(d)}${unit}`, x, T + ph + 5, w, h);
  }
  const sy = niceStep(hi - lo, 4);
  g.textBaseline = 'middle';
  for (let v = Math.ceil(lo / sy) * sy; v <= hi; v += sy) {
    const y = Math.round(Y(v)) + 0.5;
    g.beginPath(); g.moveTo(L, y); g.lineTo(L + pw, y); g.stroke();
    text(g, Math.abs(sy) < 0.01 ? v.toExponential(1) : v.toFixed(sy < 0.1 ? 2 : 1), L - 5, y, w, h, 'right');
  }

  // Limits.
  g.strokeStyle = C.retry; g.lineWidth = 1.2;
  for (const d of [m.loDeg, m.hiDeg]) {
    const x = Math.round(X(d)) + 0.5;
    g.beginPath(); g.moveTo(x, T); g.lineTo(x, T + ph); g.stroke();
  }

  // Curve: dashed outside the range, solid inside.
  const seg = (a, b, dash, width, col) => {
    g.strokeStyle = col; g.lineWidth = width; g.setLineDash(dash);
    g.beginPath();
    for (let i = 0; i <= 200; i++) {
      const d = a + ((b - a) * i) / 200;
      if (i === 0) g.moveTo(X(d), Y(F(d))); else g.lineTo(X(d), Y(F(d)));
    }
    g.stroke(); g.setLineDash([]);
  };
  seg(x0, m.loDeg, [3, 3], 1, C.text);
  seg(m.hiDeg, x1, [3, 3], 1, C.text);
  seg(m.loDeg, m.hiDeg, [], 2, color);

  // Exact constrained minimum (triangle), the value before (ring) and the value chosen (dot).
  const tri = (d) => {
    const x = X(d), y = Y(F(d));
    g.fillStyle = C.eps; g.beginPath(); g.moveTo(x, y + 3); g.lineTo(x - 5, y + 11); g.lineTo(x + 5, y + 11); g.closePath(); g.fill();
  };
  tri(best);
  g.strokeStyle = '#e5e7eb'; g.lineWidth = 1.5;
  g.beginPath(); g.arc(X(m.fromDeg), Y(F(m.fromDeg)), 4.5, 0, Math.PI * 2); g.stroke();
  g.fillStyle = C.accent;
  g.beginPath(); g.arc(X(m.toDeg), Y(F(m.toDeg)), 4.5, 0, Math.PI * 2); g.fill();

  g.fillStyle = '#dfe5ee'; g.textBaseline = 'top';
  // A long joint name is cut to what fits.
  let head = `${label}: ${m.name}   ${m.fromDeg.toFixed(1)}${unit} → ${m.toDeg.toFixed(1)}${unit}`;
  const room = w - L - 2;
  if (g.measureText(head).width > room) {
    const tail = `   ${m.fromDeg.toFixed(1)}${unit} → ${m.toDeg.toFixed(1)}${unit}`;
    let name = m.name;
    while (name.length > 1 && g.measureText(`${label}: ${name}…${tail}`).width > room) name = name.slice(0, -1);
    head = `${label}: ${name}…${tail}`;
  }
  text(g, head, L, 4, w, h, 'left');
  g.strokeStyle = C.axis; g.lineWidth = 1; g.strokeRect(L + 0.5, T + 0.5, pw, ph);
  return { bestDeg: best, chosenDeg: m.toDeg };
}

const METHOD_COLORS = { paper: '#60a5fa', fast: '#34d399', dls: '#f59e0b' };

/**
 * F against iteration for several methods on one grasp (log–log: the paper's thousands of
 * linear-rate iterations and the fast solver's handful of quadratic ones on one axis).
 * `curves`: [{ method, iterations, objective, found }].
 */
export function plotCompare(canvas, curves, epsilon) {
  const { g, w, h } = prepare(canvas);
  // The legend has its own band above the plot, so that it never covers a curve.
  const LEGEND = 13 * curves.length + 4;
  const L = 44, R = 10, T = 10 + LEGEND, B = 22;
  const pw = w - L - R, ph = h - T - B;
  let maxIt = 10, lo = epsilon * 0.5, hi = 1;
  for (const c of curves) {
    maxIt = Math.max(maxIt, c.iterations[c.iterations.length - 1] || 0);
    for (const v of c.objective) if (Number.isFinite(v) && v > 0) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  }
  const x0 = 0, x1 = Math.log10(maxIt + 1);
  const e0 = Math.floor(Math.log10(lo)), e1 = Math.max(Math.ceil(Math.log10(hi)), e0 + 1);
  const X = (it) => L + ((Math.log10(it + 1) - x0) / (x1 - x0)) * pw;
  const Y = (v) => T + (1 - (Math.log10(Math.max(v, 1e-12)) - e0) / (e1 - e0)) * ph;
  logRows(g, Y, e0, e1, L, pw, w, h);
  g.textBaseline = 'top';
  for (let p = 0; Math.pow(10, p) <= maxIt * 1.001; p++) {
    const x = Math.round(X(Math.pow(10, p))) + 0.5;
    g.beginPath(); g.moveTo(x, T); g.lineTo(x, T + ph); g.stroke();
    text(g, String(Math.pow(10, p)), x, T + ph + 5, w, h);
  }
  g.strokeStyle = C.eps; g.setLineDash([2, 3]);
  g.beginPath(); g.moveTo(L, Y(epsilon)); g.lineTo(L + pw, Y(epsilon)); g.stroke();
  g.setLineDash([]);
  curves.forEach((c, i) => {
    g.strokeStyle = METHOD_COLORS[c.method] || C.line; g.lineWidth = 1.6;
    g.beginPath();
    let last = -1;
    c.iterations.forEach((it, j) => {
      const x = X(it);
      if (j > 0 && x - last < 0.5 && j + 1 < c.iterations.length) return;
      last = x;
      if (j === 0) g.moveTo(x, Y(c.objective[j])); else g.lineTo(x, Y(c.objective[j]));
    });
    g.stroke();
    g.fillStyle = METHOD_COLORS[c.method] || C.line; g.textBaseline = 'top';
    const end = c.iterations[c.iterations.length - 1];
    text(g, `${c.method}: ${end} it${c.found ? '' : ' (not found)'}`, L + pw - 2, 4 + 13 * i, w, h, 'right');
  });
}

/**
 * A histogram of `values`, one bar series per method: `series` = [{ method, values }], with
 * a legend above the bars. When the values span more than two decades (the paper's thousands
 * of iterations beside the fast solver's tens) the bins are logarithmic, so that each method
 * gets bars of its own instead of all sharing the first bin. `unit` labels the axis.
 */
export function plotHistogram(canvas, series, unit, bins = 20) {
  const { g, w, h } = prepare(canvas);
  const L = 34, R = 10, T = 24, B = 22;
  const pw = w - L - R, ph = h - T - B;
  const all = series.flatMap((s) => s.values).filter((v) => Number.isFinite(v) && v >= 0);
  const max = Math.max(1e-9, ...all);
  const min = Math.max(1e-9, Math.min(...all.filter((v) => v > 0), max));
  const log = max / min > 100;
  const lo = log ? Math.log10(min) : 0, hi = log ? Math.log10(max) : max;
  const at = (v) => (log ? (Math.log10(Math.max(v, min)) - lo) / Math.max(hi - lo, 1e-9) : v / hi);
  const counts = series.map((s) => {
    const c = new Array(bins).fill(0);
    for (const v of s.values) c[Math.min(bins - 1, Math.max(0, Math.floor(at(v) * bins)))]++;
    return c;
  });
  const top = Math.max(1, ...counts.flat());
  g.strokeStyle = C.grid; g.fillStyle = C.text; g.lineWidth = 1;
  g.textBaseline = 'middle';
  text(g, String(top), L - 4, T, w, h, 'right'); text(g, '0', L - 4, T + ph, w, h, 'right');
  g.textBaseline = 'top';
  const num = (v) => (v < 10 ? v.toPrecision(2) : String(Math.round(v)));
  text(g, log ? num(min) : '0', L, T + ph + 5, w, h, 'left');
  text(g, `${num(max)} ${unit}${log ? ' (log bins)' : ''}`, L + pw, T + ph + 5, w, h, 'right');
  const bw = pw / bins / Math.max(1, series.length);
  counts.forEach((c, si) => {
    g.fillStyle = METHOD_COLORS[series[si].method] || C.line;
    c.forEach((n, b) => {
      if (!n) return;
      const bh = (n / top) * ph;
      g.fillRect(L + (b * series.length + si) * bw, T + ph - bh, Math.max(1, bw - 1), bh);
    });
  });
  // The legend: each method's colour and name.
  let x = L;
  g.textBaseline = 'top';
  for (const s of series) {
    g.fillStyle = METHOD_COLORS[s.method] || C.line;
    g.fillRect(x, 7, 9, 9);
    g.fillStyle = C.text;
    text(g, s.method, x + 13, 6, w, h, 'left');
    x += 13 + g.measureText(s.method).width + 14;
  }
  g.strokeStyle = C.axis;
  g.beginPath(); g.moveTo(L, T + ph + 0.5); g.lineTo(L + pw, T + ph + 0.5); g.stroke();
}
