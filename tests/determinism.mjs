// node tests/determinism.mjs PKG GRASPS.json paper|dls exact|paper cold|--warm-start NATIVE.jsonl [ur5-allegro|rx90-mai [SCENE.json]]
// Solves GRASPS.json with the npm package PKG (wasm-pack --target web, loaded with initSync)
// and compares each answer with the native CLI's line, field by field (all but the timing),
// exactly: the solver must be bit-for-bit the same on both targets. Numbers are compared as
// f32 (Math.fround): each side prints an f32, possibly in different decimal forms of the value.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [pkg, grasps, method, limits, warm, nativeFile, which, sceneFile] = process.argv.slice(2);
const wasm = await import(pathToFileURL(path.resolve(pkg, 'graspik.js')).href);
wasm.initSync({ module: readFileSync(path.resolve(pkg, 'graspik_bg.wasm')) });
const options = new wasm.SolveOptions();
options.method = method;
options.paperClamp = limits === 'paper';
if (sceneFile) options.scene = JSON.parse(readFileSync(sceneFile, 'utf8'));
if (process.env.IMAX) options.maxIterations = Number(process.env.IMAX);
// The RX90 + MA-I, or the UR5 + Allegro imported from its URDF files as the native side does.
const robot = (f) => readFileSync(path.resolve('robots', f), 'utf8');
const model = which === 'ur5-allegro'
  ? wasm.Model.fromUrdf(robot('ur5/ur5.urdf'), {
    continuousRangeDeg: 360,
    attach: { urdf: robot('allegro_hand_right/allegro_hand_description_right.urdf'), at: 'ee_link', mount: [0, 0, 95, 0, 0, 0] },
  })
  : new wasm.Model();
// The imported model itself, byte for byte (its drawing data too: libm on both sides).
if (process.env.NATIVE_MODEL) {
  const native = readFileSync(process.env.NATIVE_MODEL, 'utf8').trim();
  if (model.toJson().trim() !== native) {
    const a = model.toJson().trim().split('\n'), b = native.split('\n');
    const i = a.findIndex((l, k) => l !== b[k]);
    console.error(`wasm and native model JSON differ at line ${i + 1}:\n  wasm   ${a[i]}\n  native ${b[i]}`);
    process.exit(1);
  }
  console.log(`model JSON identical (${native.length} bytes)`);
}
const ours = model.solveGraspFile(readFileSync(grasps, 'utf8'), options, warm !== 'cold');
const theirs = readFileSync(nativeFile, 'utf8').trim().split('\n').map((l) => JSON.parse(l));
let bad = 0;
if (ours.length !== theirs.length) {
  console.error(`wasm gave ${ours.length} answers, native ${theirs.length}`);
  process.exit(1);
}
ours.forEach((w, i) => {
  const n = theirs[i];
  const theirsOf = { clearanceMm: n.clearance_mm, closest: n.closest && n.closest.join('|'), ended: n.ended };
  const oursOf = { clearanceMm: w.clearanceMm ?? undefined, closest: w.closest ? w.closest.join('|') : undefined, ended: w.ended ?? undefined };
  for (const key of ['found', 'iterations', 'retrials', 'objective', 'clearanceMm', 'closest', 'ended']) {
    const a = key in oursOf ? oursOf[key] : w[key];
    const b = key in theirsOf ? theirsOf[key] : n[key];
    const same = typeof a === 'number' ? Math.fround(a) === Math.fround(b) : a === b;
    if (!same) { bad++; console.error(`grasp ${i} ${key}: wasm ${a} native ${b}`); }
  }
  const wj = w.jointsDeg, nj = n.joints;
  if (wj.length !== nj.length || wj.some((v, j) => Math.fround(v) !== Math.fround(nj[j]))) { bad++; console.error(`grasp ${i}: joints differ`); }
});
const found = ours.filter((r) => r.found).length;
console.log(`determinism ${which || 'rx90-mai'}${sceneFile ? ' in a scene' : ''} ${method}/${limits} ${warm}: ${ours.length} grasps (${found} found), ${bad ? bad + ' differences' : 'identical native and wasm'}`);
process.exit(bad ? 1 : 0);
