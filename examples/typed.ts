// The graspik npm package from TypeScript: this file is type-checked against the package's
// generated .d.ts by tests/run.sh (`tsc --noEmit`), so the types a web developer sees stay true.
import init, { Model, ReachMapRun, SolveOptions, type GraspAnswer, type MapGrid, type ObstacleSpec, type SceneSpec, type SolveStatus, type StepView, type UrdfImportOptions } from 'graspik';

export async function demo(): Promise<number> {
  await init(); // fetches graspik_bg.wasm next to graspik.js
  const model: Model = new Model();
  const targets: Float32Array = model.fingertips(model.midConfigurationDeg());
  const options = new SolveOptions();
  options.method = 'dls';
  options.maxIterations = 5000;
  options.budgetMs = 50;
  options.paperClamp = false;
  const result = model.solve(targets, options);
  const joints: Float32Array = result.jointsDeg();
  const worstMm: number = Math.max(...result.positionErrorsMm());
  const why: string | undefined = result.found ? undefined : `${result.ended}: ${result.reason ?? ''}`;

  const stepper = model.stepper(targets, new SolveOptions(), joints);
  let status: SolveStatus = stepper.step(10);
  while (status === 'running') status = stepper.step(100);
  const last: StepView | undefined = stepper.lastStep();
  const moved: string = last?.arm ? `${last.arm.name}: ${last.arm.fromDeg}° → ${last.arm.toDeg}°` : 'nothing';
  const check: boolean | undefined = last?.check?.retrial;

  const scene: SceneSpec = { obstacles: [{ name: 'table', halfspace: { normal: [0, 0, 1], offset_mm: -420 } }], allow: [['base', 'table']] };
  options.scene = scene;
  const object: ObstacleSpec = { name: 'box', box: { size_mm: [60, 80, 120], xyz_mm: [500, 0, 100] } };
  const inScene = model.solve(targets, options, undefined, object);
  const clearance: number | undefined = inScene.clearanceMm;
  const closest: string[] | undefined = inScene.closest;
  console.log(inScene.ended === 'collision', clearance, closest);
  const answers: GraspAnswer[] = model.solveGraspFile('{"grasps": []}', options, true);
  const errors: string[] = answers.flatMap((a) => (a.error ? [a.error.at] : []));
  console.log(result.found, worstMm, why, moved, check, errors.length);
  return result.iterations;
}

/** Any hand on any arm: a URDF arm with a URDF hand mounted on its flange. */
export function importRobot(armUrdf: string, handUrdf: string): Model {
  const options: UrdfImportOptions = {
    continuousRangeDeg: 360,
    attach: { urdf: handUrdf, at: 'ee_link', mount: [0, 0, 95, 0, 0, 0] },
  };
  const robot = Model.fromUrdf(armUrdf, options);
  const tips: string[] = robot.tipLinks();
  const radii: Float32Array = robot.contactRadiiMm();
  console.log(robot.dof, tips.join(), radii[0]);
  return robot;
}

/** A reachability map of one grasp over object poses, read as it fills. */
export function reachability(model: Model, targets: Float32Array): number {
  const grid: MapGrid = { x: [-60, 60], y: [-60, 60], z: [0, 0], stepMm: 60, yawSteps: 2 };
  const run: ReachMapRun = model.reachMap(targets, grid, new SolveOptions());
  while (!run.finished) {
    const solved: Uint32Array = run.step(4);
    const status: Uint8Array = run.status();
    console.log(solved.length, status[solved[0] ?? 0]);
  }
  const joints: Float32Array = run.jointsDeg();
  const shape: Uint32Array = run.shape();
  console.log(`${shape.join(' × ')} cells, ${joints.length / model.dof} rows of joints`);
  return run.counts()[1];
}
