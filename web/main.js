// The page: loads the wasm package, forwards pointer events to the Demo, runs the frame loop,
// and keeps the panel (status, errors, plots, joint table, parameters) in step with it.
// `window.graspik` exposes the demo and its state for tests and the curious.

import init, { Demo } from './pkg/graspik.js';
import { plotObjective, plotCurve } from './plot.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const backendWanted = (params.get('backend') || 'auto').toLowerCase();
// Drawing-buffer scale: ?scale=0.5 draws at half the device resolution (for slow software GPUs).
const scaleWanted = Number(params.get('scale'));

const api = { ready: false, error: null, demo: null, rafFps: 0, drawFps: 0 };
window.graspik = api;

function showError(msg) {
  api.error = String(msg);
  const el = $('error');
  el.hidden = false;
  el.textContent = String(msg);
  $('status').textContent = 'The demo could not start.';
  $('status-pill').textContent = 'error';
  console.error(msg);
}

const svg = (d) => `<svg viewBox="0 0 16 16" width="14" height="14" aria-hidden="true"><path d="${d}" fill="currentColor"/></svg>`;
const ICON = {
  start: svg('M3 3h2v10H3zM13 3v10L6 8z'),
  back: svg('M12 3v10L5 8z'),
  play: svg('M4 2.5v11L13.5 8z'),
  pause: svg('M3.5 3h3v10h-3zM9.5 3h3v10h-3z'),
  fwd: svg('M4 3v10l7-5zM11.5 3h2v10h-2z'),
  end: svg('M3 3v10l7-5zM11 3h2v10h-2z'),
};

const fmt = {
  mm: (v) => (v < 0.01 ? v.toExponential(1) : v.toFixed(v < 10 ? 2 : 1)) + ' mm',
  deg: (v) => (v < 0.01 ? v.toExponential(1) : v.toFixed(2)) + '°',
  f: (v) => (Number.isFinite(v) ? v.toExponential(2) : '–'),
};

// Speed slider: 0..99 → 1..3000 it/s (log), 100 → live.
const speedOf = (s) => (s >= 100 ? Infinity : Math.round(Math.pow(10, (s / 99) * Math.log10(3000))));
const sliderOf = (its) => (Number.isFinite(its) ? Math.round((Math.log10(Math.max(its, 1)) / Math.log10(3000)) * 99) : 100);

async function main() {
  await init();
  const canvas = $('canvas');
  const rect = canvas.getBoundingClientRect();
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  canvas.width = Math.max(1, Math.round(rect.width * dpr));
  canvas.height = Math.max(1, Math.round(rect.height * dpr));
  let demo;
  try {
    demo = await Demo.create(canvas, backendWanted);
  } catch (e) {
    showError(`Could not start the renderer (asked for '${backendWanted}'):\n${e && e.message ? e.message : e}`);
    return;
  }
  api.demo = demo;
  const first = JSON.parse(demo.stateJson());
  const scale = scaleWanted > 0 ? Math.min(scaleWanted, 2) : 1;
  api.software = first.software;
  const pixelRatio = () => Math.min(window.devicePixelRatio || 1, 2) * scale;
  api.scale = scale;
  demo.resize(rect.width, rect.height, pixelRatio());
  let model = JSON.parse(demo.modelJson());
  api.model = model;
  api.backend = demo.backend();
  $('backend').textContent = api.backend;
  $('model-json').value = demo.modelSpecJson();

  // ---- state access for tests ----
  let state = JSON.parse(demo.stateJson());
  api.state = () => JSON.parse(demo.stateJson());
  api.pointScreen = (k, du = 0, dv = 0) => demo.pointScreen(k, du, dv);
  api.history = () => ({ iters: demo.historyIterations(), f: demo.historyObjective(), restarts: demo.restarts() });
  $('backend').title = `${state.adapter} · ${state.format} · ${state.samples}× MSAA · drawing at ${scale}× resolution`;

  // ---- resize ----
  const ro = new ResizeObserver(() => {
    const r = canvas.getBoundingClientRect();
    demo.resize(r.width, r.height, pixelRatio());
  });
  ro.observe(canvas);

  // ---- pointer and touch ----
  const pointers = new Map();
  let pinch = null;
  const local = (e) => { const r = canvas.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; };
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    try { canvas.setPointerCapture(e.pointerId); } catch { /* synthetic or already released pointer */ }
    pointers.set(e.pointerId, local(e));
    if (pointers.size === 1) {
      const [x, y] = local(e);
      demo.pointerDown(x, y, e.button, e.shiftKey);
    } else if (pointers.size === 2) {
      demo.pointerUp();
      const [a, b] = [...pointers.values()];
      pinch = { d: Math.hypot(a[0] - b[0], a[1] - b[1]), c: [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2] };
    }
    e.preventDefault();
  });
  canvas.addEventListener('pointermove', (e) => {
    const p = local(e);
    if (pointers.has(e.pointerId)) pointers.set(e.pointerId, p);
    if (pinch && pointers.size === 2) {
      const [a, b] = [...pointers.values()];
      const d = Math.hypot(a[0] - b[0], a[1] - b[1]);
      const c = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2];
      if (d > 1 && pinch.d > 1) demo.zoom(pinch.d / d);
      demo.pan(c[0] - pinch.c[0], c[1] - pinch.c[1]);
      pinch = { d, c };
      return;
    }
    canvas.style.cursor = demo.pointerMove(p[0], p[1]);
  });
  const release = (e) => {
    if (!pointers.has(e.pointerId)) return;
    pointers.delete(e.pointerId);
    if (pinch) { if (pointers.size === 0) pinch = null; return; }
    if (pointers.size === 0) demo.pointerUp();
  };
  canvas.addEventListener('pointerup', release);
  canvas.addEventListener('pointercancel', release);
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    const dy = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaY;
    demo.zoom(Math.exp(dy * 0.0012));
  }, { passive: false });

  $('view-grasp').addEventListener('click', () => demo.focus(true));
  $('view-robot').addEventListener('click', () => demo.focus(false));
  canvas.addEventListener('dblclick', () => demo.focus(true));

  // ---- transport ----
  $('to-start').innerHTML = ICON.start; $('step-back').innerHTML = ICON.back; $('play').innerHTML = ICON.play;
  $('step-fwd').innerHTML = ICON.fwd; $('to-end').innerHTML = ICON.end;
  const speed = $('speed');
  const setSpeedLabel = () => {
    const s = speedOf(Number(speed.value));
    $('speed-label').textContent = Number.isFinite(s) ? `${s} it/s` : 'live';
    $('speed-label').title = Number.isFinite(s) ? 'iterations shown per second' : 'follow the solver as it runs';
    demo.setSpeed(Number.isFinite(s) ? s : 0);
  };
  speed.value = String(sliderOf(250));
  speed.addEventListener('input', setSpeedLabel);
  setSpeedLabel();
  $('play').addEventListener('click', () => { if (state.playing && !state.atEnd) demo.pause(); else demo.play(); });
  $('step-back').addEventListener('click', () => demo.stepFrames(-1));
  $('step-fwd').addEventListener('click', () => demo.stepFrames(1));
  $('to-start').addEventListener('click', () => demo.seek(0));
  $('to-end').addEventListener('click', () => { demo.seek(1e12); demo.play(); });
  $('scrub').addEventListener('input', (e) => demo.seek(Number(e.target.value)));
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLTextAreaElement) return;
    if (e.key === ' ') { e.preventDefault(); $('play').click(); }
    if (e.key === 'ArrowLeft') demo.stepFrames(-1);
    if (e.key === 'ArrowRight') demo.stepFrames(1);
  });

  // ---- parameters, solves, object ----
  const form = $('params');
  const fillParams = (p) => {
    form.weight_l.value = p.weight_l; form.epsilon.value = p.epsilon; form.delta.value = p.delta;
    form.max_iterations.value = p.max_iterations; form.limits.value = p.limits;
  };
  fillParams(state.params);
  const guard = (f) => { try { f(); $('error').hidden = true; } catch (e) { showTransient(e); } };
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    guard(() => demo.setParams(Number(form.weight_l.value), Number(form.epsilon.value), Number(form.delta.value),
      Math.round(Number(form.max_iterations.value)), form.limits.value === 'paper'));
  });
  $('solve-scratch').addEventListener('click', () => guard(() => demo.solveFromScratch()));
  $('solve-warm').addEventListener('click', () => guard(() => demo.solveWarm()));
  $('reset').addEventListener('click', () => guard(() => demo.resetScene()));
  $('unreachable').addEventListener('click', () => {
    const o = state.object;
    guard(() => demo.setObjectPose(o.center[0] + 900, o.center[1], o.center[2] + 500, o.yaw, o.pitch, o.roll));
  });
  const obj = $('object');
  const fillObject = (o) => {
    if (obj.contains(document.activeElement)) return;
    obj.x.value = o.center[0].toFixed(0); obj.y.value = o.center[1].toFixed(0); obj.z.value = o.center[2].toFixed(0);
    obj.yaw.value = o.yaw.toFixed(1); obj.pitch.value = o.pitch.toFixed(1); obj.roll.value = o.roll.toFixed(1);
  };
  obj.addEventListener('change', () => guard(() => demo.setObjectPose(Number(obj.x.value), Number(obj.y.value),
    Number(obj.z.value), Number(obj.yaw.value), Number(obj.pitch.value), Number(obj.roll.value))));
  $('load-model').addEventListener('click', () => guard(() => {
    demo.loadModel($('model-json').value);
    model = JSON.parse(demo.modelJson());
    api.model = model;
    buildJointTable();
    buildTabs();
  }));

  function showTransient(e) {
    const el = $('error');
    el.hidden = false;
    el.textContent = e && e.message ? e.message : String(e);
    clearTimeout(showTransient.t);
    showTransient.t = setTimeout(() => { el.hidden = true; }, 6000);
  }

  // ---- joint table ----
  let jointRows = [];
  function buildJointTable() {
    const tb = $('joints').querySelector('tbody');
    tb.innerHTML = '';
    jointRows = [];
    for (let i = 0; i < model.dof; i++) {
      const k = model.finger_starts.findIndex((s, kk) => i >= s && (kk + 1 >= model.finger_starts.length || i < model.finger_starts[kk + 1]));
      if (i === 0 || model.finger_starts.includes(i)) {
        const g = document.createElement('tr');
        g.className = 'group';
        g.innerHTML = i === 0 ? '<td colspan="4">arm</td>'
          : `<td colspan="4"><span class="dot" style="background:${model.finger_colors[k]}"></span> finger ${k + 1}</td>`;
        tb.appendChild(g);
      }
      const tr = document.createElement('tr');
      const [lo, hi] = model.limits_deg[i];
      tr.innerHTML = `<td class="name"></td><td class="val"></td><td><div class="bar"><i></i></div></td><td class="lim">[${lo.toFixed(0)}, ${hi.toFixed(0)}]</td>`;
      tr.querySelector('.name').textContent = model.joint_names[i].replace(/^finger \d+ /, '');
      tb.appendChild(tr);
      jointRows.push({ tr, val: tr.querySelector('.val'), knob: tr.querySelector('i'), lo, hi });
    }
  }
  buildJointTable();

  // ---- curve tabs ----
  let curveTab = 0;
  function buildTabs() {
    const t = $('curve-tabs');
    t.innerHTML = '';
    const names = ['arm', ...model.finger_starts.map((_, k) => `finger ${k + 1}`)];
    names.forEach((n, i) => {
      const b = document.createElement('button');
      b.textContent = n;
      b.className = i === curveTab ? 'on' : '';
      b.addEventListener('click', () => { curveTab = i; buildTabs(); lastCurveKey = ''; });
      t.appendChild(b);
    });
  }
  buildTabs();

  // ---- panel refresh ----
  let lastPanel = 0, lastPlotKey = '', lastCurveKey = '';
  function refreshPanel(now, force) {
    state = JSON.parse(demo.stateJson());
    const s = state;
    const pill = $('status-pill');
    const st = $('status');
    pill.className = 'pill ' + s.status;
    st.className = 'status ' + s.status;
    const secs = (ms) => (ms < 10 ? `${ms.toFixed(1)} ms` : ms < 1000 ? `${ms.toFixed(0)} ms` : `${(ms / 1000).toFixed(2)} s`);
    const replay = !s.atEnd && s.status !== 'running' ? ` · replaying iteration ${s.shownIteration}` : '';
    if (s.status === 'found') {
      pill.textContent = 'converged';
      st.innerHTML = `Converged: F = ${fmt.f(s.solution.objective)} &lt; ε` +
        `<span class="detail">${s.kind === 'warm' ? 'warm start' : 'from scratch'} · ${s.solution.iterations} iterations, ` +
        `${s.solution.retrials} retries · ${secs(s.computeMs)} of solver time${replay}</span>`;
    } else if (s.status === 'running') {
      pill.textContent = 'still working';
      st.innerHTML = `Still working… iteration ${s.iterations} of at most ${s.params.max_iterations}` +
        `<span class="detail">F = ${fmt.f(s.objective)} · ${s.retrials} retries so far</span>`;
    } else {
      pill.textContent = 'not found';
      st.innerHTML = `Not found: no configuration within ε after I<sub>max</sub> = ${s.params.max_iterations} iterations. ` +
        `<span class="detail">showing the best configuration found (F = ${fmt.f(s.solution.objective)}, ` +
        `${s.solution.retrials} retries, ${secs(s.computeMs)}) · the targets may be out of reach or beyond the joint limits${replay}</span>`;
    }
    $('fps').textContent = api.drawFps >= 0.5 ? `${api.drawFps.toFixed(0)} fps` : 'idle';

    // Per-finger errors of the configuration shown.
    const tb = $('errors').querySelector('tbody');
    if (tb.children.length !== s.errors.length) {
      tb.innerHTML = s.errors.map(() => '<tr><td></td><td></td><td></td><td></td><td></td></tr>').join('');
    }
    s.errors.forEach((e, k) => {
      const c = tb.children[k].children;
      c[0].innerHTML = `<span class="dot" style="background:${model.finger_colors[k]}"></span>`;
      c[1].textContent = `finger ${k + 1}`;
      c[2].textContent = fmt.mm(e.position_mm);
      c[3].textContent = fmt.deg(e.angle_deg);
      c[4].textContent = fmt.f(e.objective);
    });

    // Transport.
    const playing = s.playing && !s.atEnd && s.frame + 1 < s.frames;
    if ($('play').dataset.on !== String(playing)) { $('play').dataset.on = String(playing); $('play').innerHTML = playing ? ICON.pause : ICON.play; }
    const scrub = $('scrub');
    scrub.max = String(Math.max(0, s.frames - 1));
    if (document.activeElement !== scrub) scrub.value = String(s.frame);
    $('scrub-label').textContent = `iteration ${s.shownIteration} / ${s.iterations}` + (s.stride > 1 ? ` (every ${s.stride}th kept)` : '');
    $('moved').textContent = s.moves.length ? `moved: ${s.moves.map((m) => m.name.replace(/^finger (\d+) /, 'f$1 ')).join(', ')}` : 'start configuration';

    // F plot: redraw when the run grows or the cursor moves.
    const plotKey = `${s.frames}/${s.frame}/${s.iterations}/${s.status}`;
    if (force || plotKey !== lastPlotKey) {
      lastPlotKey = plotKey;
      plotObjective($('plot-f'), {
        iters: demo.historyIterations(), f: demo.historyObjective(), restarts: demo.restarts(),
        cursor: s.shownIteration, epsilon: s.params.epsilon,
      });
    }
    const curveKey = `${s.frame}/${s.iterations}/${curveTab}/${s.frames}`;
    if (force || curveKey !== lastCurveKey) {
      lastCurveKey = curveKey;
      const m = s.moves[curveTab];
      const color = curveTab === 0 ? '#ffb703' : model.finger_colors[curveTab - 1];
      const r = plotCurve($('plot-curve'), m, color, curveTab === 0 ? 'arm (mean F)' : `finger ${curveTab} (F${curveTab})`);
      if (m && r) {
        const off = Math.abs(r.bestDeg - r.chosenDeg) > 0.5;
        $('curve-caption').innerHTML = `▲ exact minimum in range at ${r.bestDeg.toFixed(1)}° · ● chosen ${r.chosenDeg.toFixed(1)}°` +
          (off ? ' — the paper\'s clamp missed the constrained minimum' : '') +
          '. <i>F</i>(θ) = <i>a</i> cos θ + <i>b</i> sin θ + <i>c</i> with ' +
          `a = ${m.a.toExponential(2)}, b = ${m.b.toExponential(2)}, c = ${m.c.toExponential(2)}; shaded: outside the joint's range.`;
      }
    }

    // Joint table.
    const hot = new Set(s.moves.map((m) => m.joint));
    s.jointsDeg.forEach((v, i) => {
      const r = jointRows[i];
      if (!r) return;
      r.val.textContent = `${v.toFixed(1)}°`;
      const f = (v - r.lo) / Math.max(r.hi - r.lo, 1e-9);
      r.knob.style.left = `calc(${(Math.min(Math.max(f, 0), 1) * 100).toFixed(1)}% - 1.5px)`;
      r.tr.className = (hot.has(i) ? 'hot ' : '') + (f < 0.002 || f > 0.998 ? 'edge' : '');
    });
    $('joints-note').textContent = `iteration ${s.shownIteration}; orange: moved by it`;
    fillObject(s.object);
    if (!form.contains(document.activeElement)) fillParams(s.params);
    api.lastState = s;
  }

  // ---- frame loop ----
  let frames = 0, draws = 0, t0 = performance.now();
  const ema = (old, v) => (old ? old * 0.9 + v * 0.1 : v);
  function loop(now) {
    const t = performance.now();
    try {
      if (demo.frame(now)) draws++;
    } catch (e) {
      showError(e && e.message ? e.message : e);
    }
    api.frameMs = ema(api.frameMs, performance.now() - t);
    frames++;
    if (now - t0 >= 1000) {
      api.rafFps = (frames * 1000) / (now - t0);
      api.drawFps = (draws * 1000) / (now - t0);
      frames = 0; draws = 0; t0 = now;
    }
    if (now - lastPanel > 80) {
      lastPanel = now;
      const tp = performance.now();
      refreshPanel(now, false);
      api.panelMs = ema(api.panelMs, performance.now() - tp);
    }
    requestAnimationFrame(loop);
  }
  refreshPanel(performance.now(), true);
  api.ready = true;
  requestAnimationFrame(loop);
}

main().catch((e) => showError(e && e.stack ? e.stack : e));
