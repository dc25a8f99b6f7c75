// The graspik npm package from TypeScript: this file is type-checked against the package's
// generated .d.ts by tests/run.sh (`tsc --noEmit`), so the types a web developer sees stay true.
import init, { Model, SolveOptions, type GraspAnswer, type ObstacleSpec, type SceneSpec, type SolveStatus, type StepView, type UrdfImportOptions } from 'graspik';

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
