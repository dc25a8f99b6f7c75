// The graspik npm package from Node.js, with nothing but its public API:
//   web/pkg.sh && (cd examples && npm install && node solve.mjs)
// Makes a grasp the robot can reach (the fingertips of a configuration), solves it with the
// paper's method and with DLS, checks the answer by forward kinematics, animates a few
// iterations, solves a grasp file, and shows what a bad option does.
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { initSync, Model, SolveOptions } from 'graspik';

// In a browser `await init()` fetches the .wasm; in Node.js hand it the bytes.
const require = createRequire(import.meta.url);
initSync({ module: readFileSync(require.resolve('graspik/graspik_bg.wasm')) });

const model = new Model(); // Stäubli RX90 + MA-I
console.log(`${model.name}: ${model.armDof} arm joints, ${model.fingerCount} fingers, ${model.dof} joints`);

// A reachable grasp: forward kinematics of a configuration (degrees) → 4 fingertip frames.
const q = model.midConfigurationDeg();
q[0] += 25; q[2] -= 20;
const targets = model.fingertips(q); // Float32Array, 12 floats a finger

for (const method of ['fast', 'paper', 'dls']) {
  const options = new SolveOptions();
  options.method = method;
  const t0 = performance.now();
  const r = model.solve(targets, options);
  const ms = performance.now() - t0;
  // Never trust, verify: forward kinematics of the answer against the targets.
  const back = model.fingertips(r.jointsDeg());
  const worst = Math.max(...[0, 1, 2, 3].map((k) => Math.hypot(...[0, 1, 2].map((i) => back[12 * k + i] - targets[12 * k + i]))));
  console.log(`${method}: found ${r.found} in ${r.iterations} iterations, ${r.retrials} retrials, ${ms.toFixed(1)} ms; worst fingertip ${worst.toFixed(3)} mm`);
  if (!r.found || worst > 1) process.exit(1);
}

// Collisions: the RX90 on a table, and a box in the way of the palm. Found now means on target
// and nothing through the table, the box or the hand itself (at most 1 mm).
{
  const options = new SolveOptions();
  options.scene = {
    obstacles: [{ name: 'table', halfspace: { normal: [0, 0, 1], offset_mm: -420 } }],
    allow: [['base', 'table']],
  };
  const r = model.solve(targets, options);
  console.log(`in a scene: found ${r.found}, clearance ${r.clearanceMm.toFixed(1)} mm (${r.closest.join(' – ')})`);
  if (r.found && r.clearanceMm < -1) process.exit(1);
  const block = { name: 'block', box: { size_mm: [2000, 2000, 2000], xyz_mm: [targets[0], targets[1], targets[2]] } };
  const no = model.solve(targets, new SolveOptions(), undefined, block);
  console.log(`through a block: found ${no.found}, ended by ${no.ended}, clearance ${no.clearanceMm.toFixed(0)} mm`);
  if (no.found) process.exit(1);
}

// The paper's method, a few iterations at a time, as the demo animates it.
const paper = new SolveOptions();
paper.method = 'paper';
const stepper = model.stepper(targets, paper);
stepper.step(1);
const step = stepper.lastStep();
console.log(`iteration ${step.iteration}: arm joint ${step.arm.name} ${step.arm.fromDeg.toFixed(1)}° → ${step.arm.toDeg.toFixed(1)}°, F ${step.objectiveBefore.toExponential(2)} → ${step.objectiveAfter.toExponential(2)}`);
while (stepper.step(500) === 'running');
console.log(`stepped to ${stepper.status} after ${stepper.iterations} iterations`);

// A grasp file (the format of `graspik solve`), one answer per grasp; a bad grasp is named.
const file = JSON.stringify({
  grasps: [
    { fingertips: [0, 1, 2, 3].map((k) => ({ position: [...targets.slice(12 * k, 12 * k + 3)], rotation: [0, 1, 2].map((r) => [...targets.slice(12 * k + 3 + 3 * r, 12 * k + 6 + 3 * r)]) })) },
    { fingertips: [] },
  ],
});
for (const a of model.solveGraspFile(file, new SolveOptions(), false)) {
  console.log(a.error ? `grasp error at ${a.error.at}: ${a.error.message}` : `grasp found ${a.found}, ${a.iterations} iterations`);
}

// A grasp out of reach is answered at once, with the reason.
const far = targets.slice();
far[24] += 5000; // fingertip 3, five metres out
const no = model.solve(far, new SolveOptions());
console.log(`far grasp: found ${no.found}, ended by ${no.ended} after ${no.iterations} iterations: ${no.reason}`);

// Options are checked when set: the error names the option.
const options = new SolveOptions();
try {
  options.maxIterations = -1;
} catch (e) {
  console.log(`refused: ${e.message}`);
}
console.log(`maxIterations is still ${options.maxIterations}`);

// Any hand on any arm: a UR5 from its URDF with an Allegro hand (URDF) mounted on its flange.
// Metres become mm, the fingertips' 12 mm collision spheres become contact frames.
const robots = new URL('../robots/', import.meta.url);
const urdf = (f) => readFileSync(new URL(f, robots), 'utf8');
const ur5 = Model.fromUrdf(urdf('ur5/ur5.urdf'), {
  continuousRangeDeg: 360,
  attach: { urdf: urdf('allegro_hand_right/allegro_hand_description_right.urdf'), at: 'ee_link', mount: [0, 0, 95, 0, 0, 0] },
});
console.log(`${ur5.name}: ${ur5.armDof} arm joints, ${ur5.fingerCount} fingers (${ur5.tipLinks().join(', ')}), ${ur5.dof} joints`);
const grasp = ur5.randomGrasps(1, 7);
const answer = ur5.solve(grasp, new SolveOptions());
const reached = ur5.fingertips(answer.jointsDeg());
const off = Math.max(...[0, 1, 2, 3].map((k) => Math.hypot(...[0, 1, 2].map((i) => reached[12 * k + i] - grasp[12 * k + i]))));
console.log(`UR5 + Allegro: found ${answer.found} in ${answer.iterations} iterations; worst fingertip ${off.toFixed(3)} mm`);
if (!answer.found || off > 1) process.exit(1);
try {
  Model.fromUrdf(urdf('ur5/ur5.urdf'), { tips: ['tool0'] });
} catch (e) {
  console.log(`refused: ${e.message}`);
}

// Where can the robot take this grasp? A reachability map: the grasp (here the preset's
// fingertips, in a frame at the base's origin) moved over a 3 × 3 grid, two yaws, solved a few
// cells a step; every found cell checked here by forward kinematics.
const map = model.reachMap(targets, { x: [-60, 60], y: [-60, 60], z: [0, 0], stepMm: 60, yawSteps: 2 }, new SolveOptions());
while (!map.finished) map.step(4);
const [nx, ny, , nyaw] = map.shape();
const status = map.status(), joints = map.jointsDeg(), xs = map.x(), ys = map.y(), yaws = map.yawDeg();
let worst = 0;
for (let i = 0; i < status.length; i++) {
  if (status[i] !== 1) continue;
  const [ix, iy, iw] = [Math.floor(i / (ny * nyaw)), Math.floor(i / nyaw) % ny, i % nyaw];
  const c = Math.cos((yaws[iw] * Math.PI) / 180), s = Math.sin((yaws[iw] * Math.PI) / 180);
  const tips = model.fingertips(joints.subarray(i * model.dof, (i + 1) * model.dof));
  for (let k = 0; k < model.fingerCount; k++) {
    const [x, y, z] = [targets[12 * k], targets[12 * k + 1], targets[12 * k + 2]];
    const want = [c * x - s * y + xs[ix], s * x + c * y + ys[iy], z];
    worst = Math.max(worst, Math.hypot(...[0, 1, 2].map((j) => tips[12 * k + j] - want[j])));
  }
}
const counts = map.counts();
console.log(`map of ${nx} × ${ny} × ${nyaw} cells: ${counts[1]} found, ${counts[2]} proved unreachable, ${counts[0]} not found; worst found fingertip ${worst.toFixed(3)} mm`);
if (counts[1] === 0 || worst > 1) process.exit(1);
