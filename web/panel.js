// The side panel: status, per-finger errors, the F plot and the moved joint's curve, the joint
// table, the solver options, the object's pose and the model loader. Everything it shows comes
// from the Demo's typed state (degrees and millimetres).

import { plotObjective, plotCurve, plotCompare } from './plots.js';
import { METHOD_NAME, count } from './transport.js';

const fmt = {
  mm: (v) => (v < 0.01 ? v.toExponential(1) : v.toFixed(v < 10 ? 2 : 1)) + ' mm',
  deg: (v) => (v < 0.01 ? v.toExponential(1) : v.toFixed(2)) + '°',
  f: (v) => (Number.isFinite(v) ? v.toExponential(2) : '–'),
};
const secs = (ms) => (ms < 10 ? `${ms.toFixed(1)} ms` : ms < 1000 ? `${ms.toFixed(0)} ms` : `${(ms / 1000).toFixed(2)} s`);

/**
 * Builds the panel for `demo`. `showTransient(error)` shows a message that fades; `onModel(info)`
 * is told when a new model is loaded. Returns `{ refresh(state, force), model() }`.
 */
export function createPanel($, demo, { showTransient, onModel }) {
  let model = demo.modelInfo();
  $('model-json').value = demo.modelJson();
  const guard = (f) => {
    try { f(); $('error').hidden = true; } catch (e) { showTransient(e); }
  };

  // ---- options ----
  const form = $('params');
  const fillOptions = (o) => {
    // f32 values shown as the decimals they were typed as (1e-5, not 0.000009999999747).
    const short = (v) => String(Number(v.toPrecision(6)));
    form.weightL.value = short(o.weightL); form.epsilon.value = short(o.epsilon); form.delta.value = short(o.delta);
    form.maxIterations.value = o.maxIterations; form.limits.value = o.paperClamp ? 'paper' : 'exact';
  };
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    guard(() => {
      // Every setter checks its value and names the option it rejects.
      const o = demo.options();
      o.weightL = Number(form.weightL.value);
      o.epsilon = Number(form.epsilon.value);
      o.delta = Number(form.delta.value);
      o.maxIterations = Number(form.maxIterations.value);
      o.paperClamp = form.limits.value === 'paper';
      demo.setOptions(o);
    });
  });
  $('method').addEventListener('change', () => guard(() => demo.setMethod($('method').value, false)));
  // The comparison belongs to one grasp of one robot: it is hidden when either changes.
  const graspKey = (st) => `${model.name}|${model.dof}|${st.targets.map((t) => t.pos.map((v) => v.toFixed(3)).join(',')).join(';')}`;
  let compared = null;
  let comparedKey = '';
  /** The caption of a comparison, from its curves: who reached ε, in how many iterations. */
  function compareCaption(curves) {
    const done = curves.filter((c) => c.found);
    const said = curves.map((c) => {
      const n = c.iterations[c.iterations.length - 1] || 0;
      return `${METHOD_NAME[c.method]} ${c.found ? `reached ε in ${count(n, 'iteration')}` : `stopped after ${count(n, 'iteration')} without reaching ε`}`;
    });
    const head = 'F against iteration (log–log) on the grasp shown, from the default start: ';
    if (done.length === 0) return `${head}no method reached ε (${said.join('; ')}).`;
    const paper = done.find((c) => c.method === 'paper');
    const lm = done.filter((c) => c.method !== 'paper');
    const rate = paper && lm.length
      ? ` The paper's single-joint descent falls linearly (a straight line here); the Levenberg–Marquardt ${lm.length === 1 ? 'method falls' : 'methods fall'} faster and faster near the solution.`
      : '';
    return `${head}${said.join('; ')}.${rate}`;
  }
  function hideComparison() {
    compared = null;
    $('plot-compare').hidden = true;
    $('compare-caption').hidden = true;
  }
  $('compare').addEventListener('click', () => guard(() => {
    const curves = demo.compareMethods();
    $('plot-compare').hidden = false;
    $('compare-caption').hidden = false;
    $('compare-caption').textContent = compareCaption(curves);
    plotCompare($('plot-compare'), curves, demo.state().options.epsilon);
    compared = curves;
    comparedKey = graspKey(demo.state());
  }));
  $('solve-scratch').addEventListener('click', () => guard(() => demo.solveFromScratch()));
  $('solve-warm').addEventListener('click', () => guard(() => demo.solveWarm()));
  $('reset').addEventListener('click', () => guard(() => demo.resetScene()));

  // ---- object ----
  const obj = $('object');
  const fillObject = (o) => {
    if (obj.contains(document.activeElement)) return;
    obj.x.value = o.center[0].toFixed(0); obj.y.value = o.center[1].toFixed(0); obj.z.value = o.center[2].toFixed(0);
    obj.yaw.value = o.yaw.toFixed(1); obj.pitch.value = o.pitch.toFixed(1); obj.roll.value = o.roll.toFixed(1);
  };
  obj.addEventListener('change', () => guard(() => demo.setObjectPose(Number(obj.x.value), Number(obj.y.value),
    Number(obj.z.value), Number(obj.yaw.value), Number(obj.pitch.value), Number(obj.roll.value))));
  $('unreachable').addEventListener('click', () => {
    const o = demo.state().object;
    guard(() => demo.setObjectPose(o.center[0] + 900, o.center[1], o.center[2] + 500, o.yaw, o.pitch, o.roll));
  });

  // ---- collisions ----
  $('collisions').addEventListener('change', () => guard(() => demo.setCollisions($('collisions').checked)));
  $('show-geometry').addEventListener('change', () => guard(() => demo.setShowGeometry($('show-geometry').checked)));
  const obst = $('obstacle');
  obst.addEventListener('change', () => guard(() => demo.moveObstacle(Number(obst.x.value), Number(obst.y.value))));
  const fillObstacle = (c) => {
    if (obst.contains(document.activeElement)) return;
    obst.x.value = c.obstacle.center[0].toFixed(0); obst.y.value = c.obstacle.center[1].toFixed(0);
  };

  function refreshCollisions(s) {
    const c = s.collision;
    $('collisions').checked = c.enabled;
    $('show-geometry').checked = c.showGeometry;
    fillObstacle(c);
    const el = $('collision-status');
    const at = s.atEnd ? 'The answer shown' : `The configuration shown (iteration ${s.shownIteration})`;
    if (c.clearanceMm === null || c.closest === null) {
      el.textContent = `${at}: no pair of the robot and the scene is checked.`;
      el.className = 'caption';
      return;
    }
    const [a, b] = c.closest;
    const d = c.clearanceMm;
    if (c.colliding.length > 0) {
      el.className = 'caption bad';
      el.textContent = `${at} collides: ${a} is ${(-d).toFixed(1)} mm into ${b} (deepest pair; ` +
        `${c.colliding.length} link${c.colliding.length === 1 ? '' : 's'} past the allowed ${c.penetrationMm} mm, in red: ` +
        `${c.colliding.join(', ')}).` + (c.enabled ? '' : ' Collisions are off: the solver ignored them.');
    } else {
      el.className = 'caption good';
      el.textContent = `${at} is clear: closest pair ${a} – ${b}, ` +
        (d >= 0 ? `${d.toFixed(1)} mm apart.` : `${(-d).toFixed(1)} mm into each other (within the allowed ${c.penetrationMm} mm).`);
    }
  }

  // ---- model ----
  const modelChanged = () => {
    model = demo.modelInfo();
    // The model card shows the model loaded, whichever card loaded it.
    $('model-json').value = demo.modelJson();
    curveTab = 0;
    buildJointTable();
    buildTabs();
    onModel(model);
  };
  $('load-model').addEventListener('click', () => guard(() => {
    demo.loadModel($('model-json').value);
    modelChanged();
  }));

  // ---- joint table ----
  let jointRows = [];
  function buildJointTable() {
    const tb = $('joints').querySelector('tbody');
    tb.innerHTML = '';
    jointRows = [];
    const starts = model.fingerStarts;
    for (let i = 0; i < model.dof; i++) {
      const k = starts.findIndex((s, kk) => i >= s && (kk + 1 >= starts.length || i < starts[kk + 1]));
      if (i === 0 || starts.includes(i)) {
        const g = document.createElement('tr');
        g.className = 'group';
        g.innerHTML = i === 0 ? '<td colspan="4">arm</td>'
          : `<td colspan="4"><span class="dot" style="background:${model.fingerColors[k]}"></span> finger ${k + 1}</td>`;
        tb.appendChild(g);
      }
      const tr = document.createElement('tr');
      const [lo, hi] = model.limitsDeg[i];
      tr.innerHTML = `<td class="name"></td><td class="val"></td><td><div class="bar"><i></i></div></td><td class="lim">[${lo.toFixed(0)}, ${hi.toFixed(0)}]</td>`;
      tr.querySelector('.name').textContent = model.jointNames[i].replace(/^finger \d+ /, '');
      tr.querySelector('.name').title = model.jointNames[i];
      tb.appendChild(tr);
      jointRows.push({ tr, val: tr.querySelector('.val'), knob: tr.querySelector('i'), lo, hi });
    }
  }
  buildJointTable();

  // ---- curve tabs ----
  let curveTab = 0;
  let lastPlotKey = '';
  let lastCurveKey = '';
  function buildTabs() {
    const t = $('curve-tabs');
    t.innerHTML = '';
    const names = [...(model.armDof > 0 ? ['arm'] : []), ...model.fingerStarts.map((_, k) => `finger ${k + 1}`)];
    names.forEach((n, i) => {
      const b = document.createElement('button');
      b.textContent = n;
      b.className = i === curveTab ? 'on' : '';
      b.addEventListener('click', () => { curveTab = i; buildTabs(); lastCurveKey = ''; });
      t.appendChild(b);
    });
  }
  buildTabs();

  function refreshStatus(s) {
    const pill = $('status-pill');
    const st = $('status');
    pill.className = 'pill ' + s.status;
    st.className = 'status ' + s.status;
    const replay = !s.atEnd && s.status !== 'running' ? ` · replaying iteration ${s.shownIteration}` : '';
    if (s.status === 'found' && s.held && s.atEnd) {
      // A drag's answer that would flip the arm: the last good configuration stays shown.
      pill.textContent = 'held';
      pill.className = 'pill running';
      st.className = 'status running';
      st.innerHTML = `Held at the last good configuration` +
        `<span class="detail">the answer for this grasp point turns ${s.held.joint} by ${Math.abs(s.held.turnDeg).toFixed(0)}° ` +
        `(more than ${s.maxDragJumpDeg}°: another branch of the arm); release the point to take it, or drag back</span>`;
    } else if (s.status === 'found') {
      pill.textContent = 'converged';
      const clear = s.solution.clearanceMm === null ? ' · collisions not checked'
        : ` · collision-free (clearance ${s.solution.clearanceMm.toFixed(1)} mm)`;
      st.innerHTML = `Converged: F = ${fmt.f(s.solution.objective)} &lt; ε${clear}` +
        `<span class="detail">${METHOD_NAME[s.method]}, ` +
        `${s.kind === 'warm' ? 'warm start' : 'from scratch'} · ${count(s.solution.iterations, 'iteration')}, ` +
        `${count(s.solution.retrials, 'retrial')} · ${secs(s.computeMs)} of solver time${replay}</span>`;
    } else if (s.status === 'running') {
      pill.textContent = 'still working';
      st.innerHTML = `Still working… iteration ${s.iterations} of at most ${s.runMaxIterations}` +
        `<span class="detail">F = ${fmt.f(s.objective)} · ${count(s.retrials, 'retrial')} so far</span>`;
    } else if (s.solution.ended === 'collision') {
      pill.textContent = 'collides';
      const [l, o] = s.solution.closest || ['a link', 'something'];
      st.innerHTML = `Not found: the answer meets ε but collides, ${l} ${(-s.solution.clearanceMm).toFixed(1)} mm into ${o}.` +
        `<span class="detail">${METHOD_NAME[s.method]} ` +
        `${s.method === 'fast' ? 'avoided collisions as it solved but found no clear answer' : 'does not avoid collisions: its answer was checked after it converged'} · ` +
        `${count(s.solution.iterations, 'iteration')}, ${secs(s.computeMs)}${replay}</span>`;
    } else if (s.solution.ended === 'unreachable') {
      pill.textContent = 'unreachable';
      st.innerHTML = `Unreachable: ${s.solution.reason}.` +
        `<span class="detail">answered by the reach bounds before any iteration (${secs(s.computeMs)}) · ` +
        `showing the configuration the solve started from${replay}</span>`;
    } else {
      pill.textContent = 'not found';
      st.innerHTML = `Not found: no configuration within ε after I<sub>max</sub> = ${s.runMaxIterations} iterations ` +
        `(${METHOD_NAME[s.method]}). ` +
        `<span class="detail">showing the best configuration found (F = ${fmt.f(s.solution.objective)}, ` +
        `${count(s.solution.retrials, 'retrial')}, ${secs(s.computeMs)}) · the targets may be out of reach or beyond the joint limits${replay}</span>`;
    }
  }

  function refreshErrors(s) {
    const tb = $('errors').querySelector('tbody');
    if (tb.children.length !== s.errors.length) {
      tb.innerHTML = s.errors.map(() => '<tr><td></td><td></td><td></td><td></td><td></td></tr>').join('');
    }
    s.errors.forEach((e, k) => {
      const c = tb.children[k].children;
      c[0].innerHTML = `<span class="dot" style="background:${model.fingerColors[k]}"></span>`;
      c[1].textContent = `finger ${k + 1}`;
      c[2].textContent = fmt.mm(e.positionMm);
      c[3].textContent = fmt.deg(e.angleDeg);
      c[4].textContent = fmt.f(e.objective);
    });
  }

  function refreshPlots(s, force) {
    const plotKey = `${s.frames}/${s.frame}/${s.iterations}/${s.status}`;
    if (force || plotKey !== lastPlotKey) {
      lastPlotKey = plotKey;
      plotObjective($('plot-f'), {
        iters: demo.historyIterations(), f: demo.historyObjective(), retrials: demo.retrials(),
        cursor: s.shownIteration, epsilon: s.options.epsilon,
      });
    }
    const curveKey = `${s.frame}/${s.iterations}/${curveTab}/${s.frames}`;
    if (force || curveKey !== lastCurveKey) {
      lastCurveKey = curveKey;
      const m = s.moves[curveTab];
      const armTab = model.armDof > 0 && curveTab === 0;
      const k = curveTab - (model.armDof > 0 ? 1 : 0);
      const color = armTab ? model.highlightColor : model.fingerColors[k];
      const empty = s.method === 'paper' || s.frame === 0 ? undefined
        : `${METHOD_NAME[s.method]} moves every joint at once: no single-joint curve`;
      const r = plotCurve($('plot-curve'), m, color, armTab ? 'arm (mean F)' : `finger ${k + 1} (F${k + 1})`, empty);
      if (!m && s.method !== 'paper' && s.frame > 0) {
        $('curve-caption').textContent = `This view belongs to the paper's one-joint method. The run shown is ` +
          `${METHOD_NAME[s.method]}, which moves every joint at once (a Levenberg–Marquardt ` +
          'step), so there is no single joint and curve to show: solve from scratch with the paper\'s method to see them.';
      } else if (!m) {
        $('curve-caption').textContent = 'The start configuration: no joint moved yet. Step forward to see the first move.';
      }
      if (m && r) {
        // The same angle 360° apart is the same F: compare modulo 360° (mm as they are).
        const gap = m.prismatic ? Math.abs(r.bestDeg - r.chosenDeg)
          : Math.abs((((r.bestDeg - r.chosenDeg) % 360) + 540) % 360 - 180);
        const off = gap > 0.5;
        const u = m.prismatic ? ' mm' : '°';
        $('curve-caption').innerHTML = `▲ exact minimum in range at ${r.bestDeg.toFixed(1)}${u} · ● chosen ${r.chosenDeg.toFixed(1)}${u}` +
          (off ? ' — the paper\'s clamp missed the constrained minimum' : '') +
          '. <i>F</i>(θ) = <i>a</i> cos θ + <i>b</i> sin θ + <i>c</i> with ' +
          `a = ${m.a.toExponential(2)}, b = ${m.b.toExponential(2)}, c = ${m.c.toExponential(2)}; shaded: outside the joint's range.`;
      }
    }
  }

  function refreshJoints(s) {
    const hot = new Set(s.moves.map((m) => m.joint));
    s.jointsDeg.forEach((v, i) => {
      const r = jointRows[i];
      if (!r) return;
      r.val.textContent = model.prismatic[i] ? `${v.toFixed(1)} mm` : `${v.toFixed(1)}°`;
      const f = (v - r.lo) / Math.max(r.hi - r.lo, 1e-9);
      r.knob.style.left = `calc(${(Math.min(Math.max(f, 0), 1) * 100).toFixed(1)}% - 1.5px)`;
      r.tr.className = (hot.has(i) ? 'hot ' : '') + (f < 0.002 || f > 0.998 ? 'edge' : '');
    });
    $('joints-note').textContent = `iteration ${s.shownIteration}; orange: moved by it`;
  }

  fillOptions(demo.state().options);
  return {
    model: () => model,
    modelChanged,
    compared: () => compared,
    refresh(s, force) {
      if (compared && graspKey(s) !== comparedKey) hideComparison();
      refreshStatus(s);
      refreshErrors(s);
      refreshPlots(s, force);
      refreshJoints(s);
      refreshCollisions(s);
      fillObject(s.object);
      if (!form.contains(document.activeElement)) {
        fillOptions(s.options);
        $('method').value = s.scratchMethod;
      }
    },
  };
}
