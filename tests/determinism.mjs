// node tests/determinism.mjs PKG GRASPS.json paper|dls exact|paper cold|--warm-start NATIVE.jsonl
// Solves GRASPS.json with the npm package PKG (wasm-pack --target web, loaded with initSync)
// and compares each answer with the native CLI's line, field by field (all but the timing),
// exactly: the solver must be bit-for-bit the same on both targets. Numbers are compared as
// f32 (Math.fround): each side prints an f32, possibly in different decimal forms of the value.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [pkg, grasps, method, limits, warm, nativeFile] = process.argv.slice(2);
const wasm = await import(pathToFileURL(path.resolve(pkg, 'graspik.js')).href);
wasm.initSync({ module: readFileSync(path.resolve(pkg, 'graspik_bg.wasm')) });
const options = new wasm.SolveOptions();
options.method = method;
options.paperClamp = limits === 'paper';
const model = new wasm.Model();
const ours = model.solveGraspFile(readFileSync(grasps, 'utf8'), options, warm !== 'cold');
const theirs = readFileSync(nativeFile, 'utf8').trim().split('\n').map((l) => JSON.parse(l));
let bad = 0;
if (ours.length !== theirs.length) {
  console.error(`wasm gave ${ours.length} answers, native ${theirs.length}`);
  process.exit(1);
}
ours.forEach((w, i) => {
  const n = theirs[i];
  for (const key of ['found', 'iterations', 'retrials', 'objective']) {
    const same = typeof w[key] === 'number' ? Math.fround(w[key]) === Math.fround(n[key]) : w[key] === n[key];
    if (!same) { bad++; console.error(`grasp ${i} ${key}: wasm ${w[key]} native ${n[key]}`); }
  }
  const wj = w.jointsDeg, nj = n.joints;
  if (wj.length !== nj.length || wj.some((v, j) => Math.fround(v) !== Math.fround(nj[j]))) { bad++; console.error(`grasp ${i}: joints differ`); }
});
const found = ours.filter((r) => r.found).length;
console.log(`determinism ${method}/${limits} ${warm}: ${ours.length} grasps (${found} found), ${bad ? bad + ' differences' : 'identical native and wasm'}`);
process.exit(bad ? 1 : 0);
