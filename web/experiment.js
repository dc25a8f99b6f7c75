// The page side of the Section V experiment: starts the worker (experiment.worker.js), shows its
// progress, then the success rates, the medians and the histograms of iterations and of time
// per grasp (as the paper's Fig. 6) for every method. The results stay in
// `window.graspik.experiment` for the tests.

import { plotHistogram } from './plots.js';

const METHODS = ['fast', 'dls', 'paper'];

const median = (v) => { const s = [...v].sort((a, b) => a - b); return s.length ? s[Math.floor(s.length / 2)] : NaN; };
const p95 = (v) => { const s = [...v].sort((a, b) => a - b); return s.length ? s[Math.min(s.length - 1, Math.floor(s.length * 0.95))] : NaN; };

/** Wires the experiment card; `api` is window.graspik. */
export function attachExperiment($, api) {
  const form = $('experiment');
  const status = $('exp-status');
  let worker = null;
  api.experiment = { running: false, results: null, error: null };
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    const n = Number(form.n.value), seed = Number(form.seed.value);
    if (!(Number.isInteger(n) && n >= 1 && n <= 2000) || !(Number.isInteger(seed) && seed >= 0)) {
      status.textContent = 'grasps must be a whole number from 1 to 2000, seed a whole number ≥ 0';
      return;
    }
    if (worker) worker.terminate();
    worker = new Worker(new URL('./experiment.worker.js', import.meta.url), { type: 'module' });
    api.experiment = { running: true, results: null, error: null, startedAt: performance.now() };
    status.textContent = `solving ${n} grasps with ${METHODS.join(', ')}…`;
    worker.onmessage = (m) => {
      const d = m.data;
      if (d.type === 'progress') {
        status.textContent = `${d.method}: ${d.done} of ${d.n} grasps solved…`;
      } else if (d.type === 'error') {
        api.experiment = { running: false, results: null, error: d.message };
        status.textContent = `the experiment failed: ${d.message}`;
      } else if (d.type === 'done') {
        const { robot, paperMaxIterations, startedAt } = api.experiment;
        api.experiment = { running: false, results: d.results, error: null, n: d.n, seed: d.seed, wallMs: performance.now() - startedAt, robot, paperMaxIterations };
        show(d, robot, paperMaxIterations);
      }
    };
    worker.onerror = (err) => {
      api.experiment = { running: false, results: null, error: String(err.message || err) };
      status.textContent = `the worker failed: ${err.message || err}`;
    };
    const options = api.demo.state().options;
    const robot = api.demo.modelInfo().name || 'the model';
    worker.postMessage({ n, seed, methods: METHODS, modelJson: api.demo.modelJson(), options });
    api.experiment.robot = robot;
    api.experiment.paperMaxIterations = options.maxIterations;
  });

  function show({ n, seed, results }, robot, paperMaxIterations) {
    const tb = $('exp-table').querySelector('tbody');
    tb.innerHTML = '';
    for (const m of METHODS) {
      const r = results[m];
      const found = r.filter((x) => x.found).length;
      const tr = document.createElement('tr');
      tr.innerHTML = `<td>${m}</td><td>${found}/${n} (${((100 * found) / n).toFixed(1)}%)</td>` +
        `<td>${median(r.map((x) => x.iterations))}</td><td>${median(r.map((x) => x.ms)).toFixed(2)}</td><td>${p95(r.map((x) => x.ms)).toFixed(2)}</td>`;
      tb.appendChild(tr);
    }
    $('exp-table').hidden = false;
    for (const id of ['plot-exp-iters', 'plot-exp-ms']) $(id).hidden = false;
    plotHistogram($('plot-exp-iters'), METHODS.map((m) => ({ method: m, values: results[m].map((x) => x.iterations) })), 'iterations');
    plotHistogram($('plot-exp-ms'), METHODS.map((m) => ({ method: m, values: results[m].map((x) => x.ms) })), 'ms');
    status.textContent = `${n} random reachable grasps of ${robot}, seed ${seed}, the paper's I_max ${paperMaxIterations} ` +
      '(DLS and the fast solver their own): iterations (top) and time per grasp (bottom); green fast, amber DLS, blue the paper\'s method.';
  }
}
