// The page: loads the demo's wasm package (web/pkg, built by wasm-pack), starts the renderer,
// wires the input, the transport and the panel (web/input.js, transport.js, panel.js) and runs
// the frame loop. `window.graspik` exposes the demo and its typed state for tests and the
// curious: `state()` is the Demo's DemoState (degrees, millimetres, camelCase).

import init, { Demo } from './pkg/graspik.js';
import { attachInput } from './input.js';
import { attachTransport } from './transport.js';
import { createPanel } from './panel.js';
import { attachExperiment } from './experiment.js';
import { attachRobot } from './robot.js';
import { attachReach } from './reach.js';
import { attachPseudocode } from './pseudocode.js';

const $ = (id) => document.getElementById(id);
const query = new URLSearchParams(location.search);
const backendWanted = (query.get('backend') || 'auto').toLowerCase();
// Drawing-buffer scale: ?scale=0.5 draws at half the device resolution (for slow software GPUs).
const scaleWanted = Number(query.get('scale'));

/**
 * The test and console hooks, typed by the package's graspik.d.ts.
 * @typedef {import('./pkg/graspik.js').DemoState} DemoState
 * @typedef {import('./pkg/graspik.js').ModelInfo} ModelInfo
 * @type {{ ready: boolean, error: string | null, demo: import('./pkg/graspik.js').Demo | null,
 *   state?: () => DemoState, lastState?: DemoState, model?: ModelInfo, backend?: string,
 *   software?: boolean, scale?: number, rafFps: number, drawFps: number, frameMs?: number,
 *   panelMs?: number, pointScreen?: (k: number, du?: number, dv?: number) => Float32Array | undefined,
 *   history?: () => { iters: Uint32Array, f: Float32Array, retrials: Uint32Array },
 *   compared?: () => import('./pkg/graspik.js').MethodCurves | null,
 *   experiment?: { running: boolean, results: object | null, error: string | null },
 *   reach?: { running: boolean, done: boolean, error: string | null, counts?: Uint32Array, tiles?: Uint32Array, wallMs?: number },
 *   robot?: { busy: boolean, lastError: string | null, loaded: string,
 *     loadExample: (name: string) => Promise<boolean>, addFiles: (files: Iterable<File>) => Promise<void> } }}
 */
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

function showTransient(e) {
  const el = $('error');
  el.hidden = false;
  el.textContent = e && e.message ? e.message : String(e);
  clearTimeout(showTransient.t);
  showTransient.t = setTimeout(() => { el.hidden = true; }, 6000);
}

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
  const scale = scaleWanted > 0 ? Math.min(scaleWanted, 2) : 1;
  const pixelRatio = () => Math.min(window.devicePixelRatio || 1, 2) * scale;
  api.scale = scale;
  demo.resize(rect.width, rect.height, pixelRatio());
  new ResizeObserver(() => {
    const r = canvas.getBoundingClientRect();
    demo.resize(r.width, r.height, pixelRatio());
  }).observe(canvas);

  let state = demo.state();
  api.software = state.software;
  api.backend = demo.backend();
  $('backend').textContent = api.backend;
  $('backend').title = `${state.adapter || 'adapter not named by the browser'} · ${state.format} · ${state.samples}× MSAA · drawing at ${scale}× resolution`;

  const panel = createPanel($, demo, { showTransient, onModel: (m) => { api.model = m; } });
  api.model = panel.model();
  api.state = () => demo.state();
  // The panel redrawn now for the state shown (the browser test reads captions after a seek).
  api.refresh = () => refresh(true);
  api.pointScreen = (k, du = 0, dv = 0) => demo.pointScreen(k, du, dv);
  api.history = () => ({ iters: demo.historyIterations(), f: demo.historyObjective(), retrials: demo.retrials() });

  api.compared = () => panel.compared();
  api.robot = attachRobot($, demo, { showTransient, modelChanged: () => { panel.modelChanged(); refresh(true); } });
  attachExperiment($, api);
  attachReach($, api);
  const pseudo = attachPseudocode($, api);
  const transport = attachTransport($, demo, () => state);
  attachInput(canvas, demo, (action) => transport.key(action));
  $('view-grasp').addEventListener('click', () => demo.focus(true));
  $('view-robot').addEventListener('click', () => demo.focus(false));

  const refresh = (force) => {
    state = demo.state();
    panel.refresh(state, force);
    transport.refresh(state);
    pseudo.refresh();
    $('fps').textContent = api.drawFps >= 0.5 ? `${api.drawFps.toFixed(0)} fps` : 'idle';
    api.lastState = state;
  };

  // ---- frame loop ----
  let frames = 0, draws = 0, t0 = performance.now(), lastPanel = 0;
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
      refresh(false);
      api.panelMs = ema(api.panelMs, performance.now() - tp);
    }
    requestAnimationFrame(loop);
  }
  refresh(true);
  api.ready = true;
  requestAnimationFrame(loop);
}

main().catch((e) => showError(e && e.stack ? e.stack : e));
