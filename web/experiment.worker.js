// The Section V experiment off the main thread: a module worker that loads the same wasm
// package as the page, makes `n` seeded random reachable grasps of the page's robot
// (Model.randomGrasps: the grasps of `graspik validate --seed`), solves each with every method
// asked for under the page's options (L, ε, δ for every method; the paper's I_max and clamp
// for the paper's method, the others their own I_max, as the page's solves), and posts progress
// and, at the end, one record per solve: { found, iterations, ms }.
import init, { Model, SolveOptions } from './pkg/graspik.js';

self.onmessage = async (e) => {
  const { n, seed, methods, modelJson, options: page } = e.data;
  try {
    await init();
    const model = Model.fromJson(modelJson);
    const per = model.fingerCount * 12;
    const grasps = model.randomGrasps(n, seed);
    const results = {};
    for (const method of methods) {
      const options = new SolveOptions();
      options.method = method;
      options.weightL = page.weightL;
      options.epsilon = page.epsilon;
      options.delta = page.delta;
      if (method === 'paper') {
        options.maxIterations = page.maxIterations;
        options.paperClamp = page.paperClamp;
      }
      const records = [];
      for (let i = 0; i < n; i++) {
        const t0 = performance.now();
        const r = model.solve(grasps.subarray(i * per, (i + 1) * per), options);
        records.push({ found: r.found, iterations: r.iterations, ms: performance.now() - t0 });
        r.free();
        if (i % 5 === 4 || i + 1 === n) self.postMessage({ type: 'progress', method, done: i + 1, n });
      }
      results[method] = records;
    }
    self.postMessage({ type: 'done', n, seed, results });
  } catch (err) {
    self.postMessage({ type: 'error', message: err && err.message ? err.message : String(err) });
  }
};
