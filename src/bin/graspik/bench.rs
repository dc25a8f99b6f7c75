//! `graspik bench`: time per solve of the seeded random grasps (the native side of
//! benches/wasm).

use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use graspik::collision::CollisionTolerances;
use graspik::{experiment, Start};

use crate::cli::{load_model_within, runners, Failure, LimitsArg, SolveOptions, SolverArg};
use crate::validate::MAX_GRASPS;

/// `graspik bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Number of seeded random grasps.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=MAX_GRASPS))]
    n: u32,
    /// Seed (the same grasps as `validate --seed` and the wasm bench).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Which solvers.
    #[arg(long, value_enum, default_value = "both")]
    solver: SolverArg,
    /// Limit mode of the paper's method.
    #[arg(long, value_enum, default_value = "exact")]
    limits: LimitsArg,
    /// Time the box grasps on a table instead (`validate --boxes`'s, seed and n alike), each
    /// solved in the table scene with its box: the same work as `benchBoxSolves` in wasm.
    #[arg(long)]
    boxes: bool,
    #[command(flatten)]
    opts: SolveOptions,
}

/// `graspik bench`: one JSON line per solver, `{"solver", "n", "seed", "found", "iterations",
/// "ms_per_solve"}`; the same work as `bench_solves` in the wasm build.
pub fn bench(a: &BenchArgs) -> Result<ExitCode, Failure> {
    let model = load_model_within(&a.opts.model, &a.opts.robot, a.opts.max_input_mb)?;
    let runners = runners(&a.opts, a.solver, a.limits)?;
    let (cases, collider) = if a.boxes {
        let table_z = crate::boxes::default_table_z(&a.opts.model);
        let (collider, made) = experiment::box_test_set(
            &model,
            table_z,
            CollisionTolerances::default(),
            a.seed,
            a.n as usize,
        )
        .map_err(|e| e.to_string())?;
        if made.len() < a.n as usize {
            return Err(format!(
                "only {} box grasps could be made for this model",
                made.len()
            )
            .into());
        }
        let cases = made
            .into_iter()
            .map(|b| (b.source, b.grasp))
            .collect::<Vec<_>>();
        (cases, Some(collider))
    } else {
        (
            experiment::random_grasps(&model, a.seed, a.n as usize),
            None,
        )
    };
    for runner in &runners {
        let t = Instant::now();
        let (mut found, mut iterations) = (0u32, 0u64);
        for (_, g) in &cases {
            let sol = match &collider {
                None => runner.solve(&model, g, Start::Sequence),
                Some(c) => runner.solve_in(&model, g, Start::Sequence, c),
            }
            .map_err(|e| e.to_string())?;
            found += u32::from(sol.found);
            iterations += u64::from(sol.iterations);
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / f64::from(a.n);
        crate::outln!(
            "{}",
            serde_json::json!({
                "solver": runner.method().name(),
                "boxes": a.boxes,
                "limits": runner.limits(),
                "n": a.n,
                "seed": a.seed,
                "found": found,
                "iterations": iterations,
                "ms_per_solve": ms,
            })
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
