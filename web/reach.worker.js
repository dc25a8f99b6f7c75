// "Where can it grasp this?" off the main thread: a module worker that loads the page's wasm
// package, builds the page's robot and solves its share of the sweep (the slabs the page gave
// it) with Model.reachMap (the library's map, the computation of `graspik reach`: cells along
// a serpentine per yaw, each warm-started from the last found, the fast solver with a time
// budget per cell, then every cell not found retried from its found neighbours among these
// slabs, and cold some with 4 found neighbours when no neighbour's answer is left), posting
// the cells as they are solved or retried and, at the end, that it is done and how many cells
// its retries and cold retries found (the page counts the cells of every worker).
import init, { Model, SolveOptions } from './pkg/graspik.js';

self.onmessage = async (e) => {
  const { modelJson, request, budgetMs, chunk } = e.data;
  try {
    await init();
    const model = Model.fromJson(modelJson);
    const options = new SolveOptions();
    options.budgetMs = budgetMs;
    if (request.scene) options.scene = request.scene;
    const run = model.reachMap(request.targets, request.grid, options, request.object);
    self.postMessage({ type: 'start', shape: run.shape(), x: run.x(), y: run.y(), yawDeg: run.yawDeg() });
    while (!run.finished) {
      const idx = run.step(chunk);
      const status = run.status();
      const cells = Array.from(idx, (i) => ({ i, status: status[i], joints: status[i] === 1 ? run.cellJointsDeg(i) : null }));
      self.postMessage({ type: 'cells', cells, solved: run.solved });
    }
    self.postMessage({ type: 'done', retried: run.retried, foundByRetry: run.foundByRetry,
      coldRetried: run.coldRetried, foundByColdRetry: run.foundByColdRetry });
    run.free();
  } catch (err) {
    self.postMessage({ type: 'error', message: err && err.message ? err.message : String(err) });
  }
};
