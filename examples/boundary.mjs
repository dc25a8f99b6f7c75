// A property test of the npm package's JavaScript boundary (node boundary.mjs [CALLS] [SEED]):
// every exported function, setter and method called with arguments drawn from every JS type
// (numbers at and past their ranges, NaN, ±Infinity, strings, objects, arrays, typed arrays,
// undefined, null, BigInt, symbols, functions), half of them valid so that the calls go deep.
// Each call must return, or throw an Error with a message (a TypeError or RangeError naming
// the argument for a wrong type or range); never a WebAssembly.RuntimeError (a trap: a panic
// or a memory fault), and the module must keep answering afterwards.
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { initSync, Model, SolveOptions } from 'graspik';

const require = createRequire(import.meta.url);
initSync({ module: readFileSync(require.resolve('graspik/graspik_bg.wasm')) });

const CALLS = Number(process.argv[2] ?? 20000);
let seed = BigInt(process.argv[3] ?? 1);
// SplitMix64, so that a failure can be replayed with the same seed.
function next() {
  seed = (seed + 0x9e3779b97f4a7c15n) & 0xffffffffffffffffn;
  let z = seed;
  z = ((z ^ (z >> 30n)) * 0xbf58476d1ce4e5b9n) & 0xffffffffffffffffn;
  z = ((z ^ (z >> 27n)) * 0x94d049bb133111ebn) & 0xffffffffffffffffn;
  return Number((z ^ (z >> 31n)) >> 11n) / 2 ** 53;
}
const pick = (xs) => xs[Math.floor(next() * xs.length)];

const model = new Model();
const targets = model.fingertips(model.midConfigurationDeg());
const mid = model.midConfigurationDeg();
const graspFile = JSON.stringify({ grasps: [{ fingertips: [0, 1, 2, 3].map((k) => ({
  position: Array.from(targets.slice(12 * k, 12 * k + 3)),
  rotation: [0, 1, 2].map((r) => Array.from(targets.slice(12 * k + 3 + 3 * r, 12 * k + 6 + 3 * r))),
})) }] });
const urdf = readFileSync(new URL('../robots/ur5/ur5.urdf', import.meta.url), 'utf8');

// Values of every type; `valid` ones per argument are mixed in with probability 1/2.
const hostile = () => pick([
  undefined, null, true, false, 0, -0, 1, -1, 0.5, 3, 1e-20, 1e-300, 1e300, -1e300, NaN, Infinity,
  -Infinity, Number.MIN_VALUE, Number.MAX_SAFE_INTEGER, 2 ** 32, 2 ** 53, '', '5', 'yes', 'fast',
  'paper', '{}', '[', '<robot/>', 'x'.repeat(100000), [], [1, 2, 3], ['a'], [NaN], {}, { length: 5 },
  { obstacles: 5 }, { name: 'b', box: { size_mm: [1, 1, 1] } }, new Float32Array(0), new Float32Array(48).fill(NaN),
  new Float64Array(48), new Int32Array(34), new Uint8Array(3), Symbol('s'), 10n, () => 1, new Date(0),
  new SolveOptions(), model, targets, Array.from(targets), mid, Array.from(mid),
]);
const arg = (valid) => (next() < 0.5 ? pick(valid) : hostile());
const options = () => {
  const o = new SolveOptions();
  for (const key of ['method', 'weightL', 'epsilon', 'delta', 'maxIterations', 'paperClamp', 'penetrationMm', 'clearanceMm', 'scene']) {
    if (next() < 0.3) {
      const valid = { method: ['fast', 'paper', 'dls'], weightL: [80, 1e-3, 1e6], epsilon: [1e-5, 1e-12, 1], delta: [0, 0.01], maxIterations: [1, 50, 300], paperClamp: [true, false], penetrationMm: [0, 1], clearanceMm: [0, 5], scene: [undefined, { obstacles: [{ name: 't', halfspace: { normal: [0, 0, 1], offset_mm: -420 } }] }] }[key];
      try { o[key] = arg(valid); } catch (e) { check(e, `options.${key}`); }
    }
  }
  o.budgetMs = 30; // every solve here ends within 30 ms, whatever its I_max
  return o;
};

let calls = 0; let thrown = 0; const kinds = {}; const answered = {};
function check(e, what) {
  thrown += 1;
  if (e instanceof WebAssembly.RuntimeError) throw new Error(`${what}: the module trapped: ${e.message}\n${e.stack}`);
  if (!(e instanceof Error)) throw new Error(`${what}: threw a non-Error ${String(e)}`);
  if (!e.message || e.message.length > 2000) throw new Error(`${what}: message of ${e.message.length} characters`);
  if ((e instanceof TypeError || e instanceof RangeError) && /must be/.test(e.message) && !/[A-Za-z]+(\.[A-Za-z]+)?[:\[ ]|option/.test(e.message)) {
    throw new Error(`${what}: a ${e.constructor.name} that names nothing: ${e.message}`);
  }
  kinds[e.constructor.name] = (kinds[e.constructor.name] ?? 0) + 1;
}

const calls_ = [
  ['Model.fromJson', () => Model.fromJson(arg([model.toJson()]))],
  ['Model.fromUrdf', () => Model.fromUrdf(arg([urdf]), arg([undefined, { continuousRangeDeg: 360 }]))],
  ['Model.fingertips', () => model.fingertips(arg([mid, Array.from(mid)]))],
  ['Model.randomGrasps', () => model.randomGrasps(arg([1, 3]), arg([0, 7]))],
  ['Model.solve', () => model.solve(arg([targets]), options(), arg([undefined, null, mid]), arg([undefined, null]))],
  ['Model.solveGraspFile', () => model.solveGraspFile(arg([graspFile]), options(), arg([true, false]))],
  ['Model.stepper', () => {
    const s = model.stepper(arg([targets]), options(), arg([undefined, mid]));
    s.step(arg([0, 1, 5])); s.jointsDeg(); s.lastStep(); s.solution().fingers(); void s.status;
  }],
  ['SolveOptions', () => {
    const o = new SolveOptions();
    const key = pick(['method', 'weightL', 'epsilon', 'delta', 'maxIterations', 'budgetMs', 'paperClamp', 'penetrationMm', 'clearanceMm', 'scene']);
    o[key] = hostile();
    void o.clone()[key];
  }],
];

for (; calls < CALLS; calls++) {
  const [name, call] = pick(calls_);
  try { call(); answered[name] = (answered[name] ?? 0) + 1; } catch (e) { check(e, name); }
  if (calls % 500 === 0) {
    const r = model.solve(targets, new SolveOptions());
    if (!r.found) throw new Error(`after ${calls} calls the module no longer solves the mid grasp`);
  }
}
const r = new Model().solve(targets, new SolveOptions());
if (!r.found) throw new Error('the module no longer solves the mid grasp');
console.log(`boundary: ${calls} calls, ${thrown} refused (${Object.entries(kinds).map(([k, n]) => `${n} ${k}`).join(', ')}), no trap, still solving; answered: ${Object.entries(answered).map(([k, n]) => `${k} ${n}`).join(', ')}`);
