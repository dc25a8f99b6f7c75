// Times the same seeded solves natively (`graspik bench`) and in wasm under node, in one run,
// and prints the wasm/native ratio. Usage (benches/wasm/run.sh builds both first):
//   node benches/wasm/bench.mjs --native target/release/graspik --pkg target/bench-wasm \
//        [--n 20] [--seed 1] [--repeat 1] [--boxes 0|1] [--json OUT]
// --boxes 1: the fast solver on the box grasps on a table (`graspik bench --boxes`), each in
// the table scene with its box, instead of the three methods on the random grasps.
// Each side runs `repeat` times, alternating native and wasm; the best (smallest) time of each
// is kept. Both sides must find the same grasps in the same number of iterations (the solver
// is deterministic across targets): a mismatch is reported and fails the run.
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { writeFileSync } from 'node:fs';
import path from 'node:path';

function args(argv) {
  const out = { n: 20, seed: 1, repeat: 1, boxes: 0, native: 'target/release/graspik', pkg: 'target/bench-wasm', json: null };
  for (let i = 0; i < argv.length; i += 2) {
    const key = argv[i].replace(/^--/, '');
    if (!(key in out) || argv[i + 1] === undefined) {
      throw new Error(`unknown or incomplete option ${argv[i]}`);
    }
    out[key] = ['n', 'seed', 'repeat', 'boxes'].includes(key) ? Number(argv[i + 1]) : argv[i + 1];
  }
  if (out.boxes !== 0 && out.boxes !== 1) throw new Error('--boxes must be 0 or 1');
  for (const k of ['n', 'seed', 'repeat']) {
    if (!Number.isInteger(out[k]) || out[k] < (k === 'seed' ? 0 : 1)) throw new Error(`--${k} must be a positive integer`);
  }
  return out;
}

const opt = args(process.argv.slice(2));
const require = createRequire(import.meta.url);
const wasm = require(path.resolve(opt.pkg, 'graspik_wasm_bench.js'));

const SOLVERS = opt.boxes ? ['fast'] : ['fast', 'paper', 'dls'];

function native() {
  const which = opt.boxes ? ['--boxes', '--solver', 'fast'] : ['--solver', 'all'];
  const text = execFileSync(opt.native, ['bench', '--n', String(opt.n), '--seed', String(opt.seed), ...which], { encoding: 'utf8' });
  return Object.fromEntries(text.trim().split('\n').map((l) => { const r = JSON.parse(l); return [r.solver, r]; }));
}

function inWasm() {
  const run = opt.boxes ? wasm.benchBoxSolves : wasm.benchSolves;
  return Object.fromEntries(SOLVERS.map((s) => [s, JSON.parse(run(opt.n, BigInt(opt.seed), s))]));
}

const best = { native: {}, wasm: {} };
for (let r = 0; r < opt.repeat; r++) {
  for (const [side, run] of [['native', native], ['wasm', inWasm]]) {
    for (const [s, rec] of Object.entries(run())) {
      if (!best[side][s] || rec.ms_per_solve < best[side][s].ms_per_solve) best[side][s] = rec;
    }
  }
}

let ok = true;
const rows = [];
for (const s of SOLVERS) {
  const n = best.native[s], w = best.wasm[s];
  const same = n.found === w.found && n.iterations === w.iterations;
  ok &&= same;
  rows.push({ solver: s, n: opt.n, seed: opt.seed, found: `${w.found}/${opt.n}`, iterations: w.iterations,
    native_ms: n.ms_per_solve, wasm_ms: w.ms_per_solve, ratio: w.ms_per_solve / n.ms_per_solve, same_iterations: same });
}
console.log(`wasm (node ${process.version}) vs native, ${opt.n} seeded ${opt.boxes ? 'box grasps in the table scene' : 'grasps'}, seed ${opt.seed}, best of ${opt.repeat}`);
console.log('solver  found     iterations  native ms/solve  wasm ms/solve  wasm/native  same iterations');
for (const r of rows) {
  console.log(`${r.solver.padEnd(6)}  ${r.found.padEnd(8)}  ${String(r.iterations).padStart(10)}  ${r.native_ms.toFixed(3).padStart(15)}  ${r.wasm_ms.toFixed(3).padStart(13)}  ${r.ratio.toFixed(2).padStart(11)}  ${r.same_iterations ? 'yes' : 'NO'}`);
}
if (opt.json) writeFileSync(opt.json, JSON.stringify({ node: process.version, rows }, null, 2));
if (!ok) {
  console.error('native and wasm disagree on found/iterations: the solver is not deterministic across targets');
  process.exit(1);
}
