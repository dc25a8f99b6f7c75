//! `graspik validate --boxes N`: Section V on seeded box grasps on a table, with collisions.
//! Each method solves every grasp twice: without the scene (kinematic answers, then judged
//! for collisions by the same check) and in it (found = on target and collision-free).
//! The reference is the set of grasps that some run found collision-free, including a fast
//! solve in the scene with 20 times its iteration budget that never gives up.

use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use graspik::collision::{Collider, CollisionTolerances, Environment};
use graspik::experiment::box_test_set;
use graspik::{HandArm, Solution, Start};
use rayon::prelude::*;

use crate::cli::{Failure, Runner};
use crate::stats::{Dist, Table};

/// The table's height (mm) for `model_arg`: the RX90's mounting face (its shoulder is the
/// base frame, 420 mm above it) or z = 0.
pub fn default_table_z(model_arg: &str) -> f32 {
    if model_arg == "rx90-mai" {
        -graspik::kinematics::RX90_SHOULDER_HEIGHT_MM as f32
    } else {
        0.0
    }
}

struct Run {
    solutions: Vec<Solution>,
    micros: Vec<f64>,
    wall_s: f64,
}

fn solve_all(
    pool: &rayon::ThreadPool,
    model: &HandArm,
    grasps: &[graspik::Grasp],
    runner: &Runner,
    collider: Option<&Arc<Collider>>,
) -> Result<Run, Failure> {
    let t0 = Instant::now();
    let out: Vec<Result<(Solution, f64), String>> = pool.install(|| {
        grasps
            .par_iter()
            .map(|g| {
                let t = Instant::now();
                let s = runner
                    .config
                    .solve_in(model, g, Start::Sequence, collider, None)
                    .map_err(|e| e.to_string())?;
                Ok((s, t.elapsed().as_secs_f64() * 1e6))
            })
            .collect()
    });
    let wall_s = t0.elapsed().as_secs_f64();
    let mut solutions = Vec::new();
    let mut micros = Vec::new();
    for r in out {
        let (s, us) = r?;
        solutions.push(s);
        micros.push(us);
    }
    Ok(Run {
        solutions,
        micros,
        wall_s,
    })
}

/// Runs the box experiment and prints its table.
#[allow(clippy::too_many_arguments)]
pub fn run(
    model: &HandArm,
    runners: &[Runner],
    pool: &rayon::ThreadPool,
    n: u32,
    seed: u64,
    table_z: f32,
    tolerances: CollisionTolerances,
    threads: usize,
) -> Result<ExitCode, Failure> {
    let (collider, made) =
        box_test_set(model, table_z, tolerances, seed, n as usize).map_err(|e| e.to_string())?;
    if made.is_empty() {
        return Err(format!(
            "no box grasp could be made for this model in {} draws: it needs two fingers or more, \
             and a drawn configuration clear of the table at z = {table_z} mm whose thumb (the last \
             finger) and other fingers face each other across a box only their fingertips touch",
            2000 * u64::from(n)
        )
        .into());
    }
    let grasps: Vec<graspik::Grasp> = made.into_iter().map(|b| b.grasp).collect();
    let count = grasps.len();
    println!(
        "{count} box grasps on a table at z = {table_z} mm (seed {seed}; thumb = the last finger), found = on target and no pair closer than {} mm",
        tolerances.required_mm()
    );
    // The reference: the fast solver in the scene with 20× its budget, never giving up.
    let mut reference: Vec<bool> = vec![false; count];
    let big = {
        let mut f = graspik::solver::FastParams::default();
        f.tolerances.max_iterations *= 20;
        f.give_up_after = 0;
        Runner {
            config: graspik::SolverConfig::Fast(f),
            budget_ms: None,
        }
    };
    let r = solve_all(pool, model, &grasps, &big, Some(&collider))?;
    for (i, s) in r.solutions.iter().enumerate() {
        reference[i] |= s.found;
    }
    let mut table = Table::new(
        runners
            .iter()
            .map(|r| r.config.method().name().to_string())
            .collect(),
    );
    let mut rows: Vec<Vec<String>> = vec![Vec::new(); 10];
    let mut aware_found: Vec<Vec<bool>> = Vec::new();
    for runner in runners {
        let plain = solve_all(pool, model, &grasps, runner, None)?;
        let aware = solve_all(pool, model, &grasps, runner, Some(&collider))?;
        let mut collide = 0;
        for (g, s) in grasps.iter().zip(&plain.solutions) {
            if s.found {
                let env = Environment::new(collider.clone(), g.object().cloned());
                let mut judged = s.clone();
                graspik::solver::judge_collisions(model, &env, &mut judged);
                if !judged.found {
                    collide += 1;
                }
            }
        }
        let kin = plain.solutions.iter().filter(|s| s.found).count();
        let found: Vec<bool> = aware.solutions.iter().map(|s| s.found).collect();
        for (i, f) in found.iter().enumerate() {
            reference[i] |= f;
        }
        let free = found.iter().filter(|f| **f).count();
        let ms: Vec<f64> = aware.micros.iter().map(|u| u / 1e3).collect();
        let d = Dist::of(&ms);
        let iters: Vec<f64> = aware
            .solutions
            .iter()
            .map(|s| f64::from(s.iterations))
            .collect();
        let penetrating = aware
            .solutions
            .iter()
            .filter(|s| s.found && s.clearance_mm.is_some_and(|c| c < tolerances.required_mm()))
            .count();
        rows[0].push(format!("{kin}/{count}"));
        rows[1].push(format!("{collide}/{kin}"));
        rows[2].push(format!("{free}/{count}"));
        rows[3].push(String::new());
        rows[4].push(format!("{penetrating}"));
        rows[5].push(format!("{:.3}", d.median));
        rows[6].push(format!("{:.3}", d.p95));
        rows[7].push(format!("{:.0}", Dist::of(&iters).mean));
        rows[8].push(format!("{:.0}", free as f64 / aware.wall_s));
        let plain_ms: Vec<f64> = plain.micros.iter().map(|u| u / 1e3).collect();
        rows[9].push(format!("{:.3}", Dist::of(&plain_ms).median));
        aware_found.push(found);
    }
    let reach = reference.iter().filter(|r| **r).count();
    for (m, found) in aware_found.iter().enumerate() {
        let both = found
            .iter()
            .zip(&reference)
            .filter(|(f, r)| **f && **r)
            .count();
        rows[3][m] = format!(
            "{both}/{reach} ({:.1}%)",
            100.0 * both as f64 / reach.max(1) as f64
        );
    }
    let names = [
        "found without the scene",
        "  of those, colliding",
        "found collision-free",
        "  of the reference set",
        "found but penetrating",
        "median ms per solve",
        "p95 ms per solve",
        "mean iterations",
        &format!("collision-free grasps/s ({threads} thr.)"),
        "median ms without the scene",
    ];
    for (name, cells) in names.iter().zip(rows) {
        table.row(name, cells);
    }
    println!("{}", table.render());
    println!(
        "reference set: {reach} grasps found collision-free by some run (the methods above, and the fast solver with {}× its I_max)",
        20
    );
    Ok(ExitCode::SUCCESS)
}
