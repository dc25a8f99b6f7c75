//! `graspik reach`: one grasp swept over object poses (graspik::map), the slabs on threads,
//! the map written as `.npz` (ndarray-npy), a JSON summary on stdout.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use graspik::io::parse_grasp_file;
use graspik::map::{Arrays, CellStatus, Grid, ReachMap};
use ndarray::{ArrayD, IxDyn};
use ndarray_npy::NpzWriter;
use rayon::prelude::*;

use crate::cli::{
    load_model_within, pool, read_input, runners, Failure, LimitsArg, SolveOptions, SolverArg,
};

/// `graspik reach`.
#[derive(Args, Debug)]
pub struct ReachArgs {
    /// A grasp file whose first grasp's fingertip frames (and object, if any) are given in the
    /// object's frame.
    #[arg(long, value_name = "G.json")]
    grasp: PathBuf,
    /// The object frame's x range (mm), `A:B`.
    #[arg(long, value_name = "A:B", allow_hyphen_values = true, value_parser = span)]
    x: (f32, f32),
    /// Its y range (mm), `A:B`.
    #[arg(long, value_name = "A:B", allow_hyphen_values = true, value_parser = span)]
    y: (f32, f32),
    /// Its z range (mm), `A:B`.
    #[arg(long, value_name = "A:B", allow_hyphen_values = true, value_parser = span)]
    z: (f32, f32),
    /// The grid's step along x, y and z (mm).
    #[arg(long, value_name = "MM")]
    step: f32,
    /// Yaws of the object about the base's z axis, spread over 360° from 0.
    #[arg(long, value_name = "N", default_value_t = 1)]
    yaw_steps: u32,
    /// The method.
    #[arg(long, value_enum, default_value_t = SolverArg::Fast)]
    solver: SolverArg,
    /// How the paper's method keeps a joint's optimum inside its range.
    #[arg(long, value_enum, default_value_t = LimitsArg::Exact)]
    limits: LimitsArg,
    /// The map (`.npz`: x, y, z, yaw_deg, status, iterations, micros, joints).
    #[arg(long, short, value_name = "MAP.npz")]
    out: PathBuf,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
    /// After the map, re-solve up to N of its "not found" cells and N of its "unreachable"
    /// cells (evenly spread over them) with every method, many more starts and `--audit-ms`
    /// each: how many "not found" cells were solvable after all (and that no "unreachable"
    /// one is), in the summary's `audit`.
    #[arg(long, value_name = "N", default_value_t = 0)]
    audit: usize,
    /// The time budget of each method's solve of an audited cell (ms).
    #[arg(long, value_name = "MS", default_value_t = 1000.0)]
    audit_ms: f64,
    /// No second pass: by default every cell not found is retried from each neighbour found
    /// (one step along x, y, z or the yaw), in rounds until a round finds none
    /// (`graspik::map::Flood`).
    #[arg(long)]
    no_flood: bool,
    /// In the second pass, no retries from a cell's images turned about the base's z axis
    /// (by default, for an arm whose first joint turns about that axis, the answer of the
    /// cell nearest a cell turned by a step of the yaws, turned back, is a start too).
    #[arg(long)]
    no_turns: bool,
    /// The iterations of the second pass's cold retries (0: none). When its warm retries are
    /// spent, every 8th cell still open with 4 found neighbours is solved once from the
    /// method's own starts, and so on while they find cells: at the edge of the reach the
    /// neighbours' answers may be on another branch.
    #[arg(long, value_name = "N", default_value_t = graspik::map::SEED_ITERATIONS)]
    seed_iterations: u32,
    /// Test every cell not found by the rigid palm's certificate, also those after a cell not
    /// found (by default they are not: few are proved, at a third of the map's time).
    #[arg(long)]
    certify_every_cell: bool,
    /// The iteration budget of a cell after one that nothing reached on its slab's
    /// serpentine (at most the method's; default: the method's). Faster maps (README,
    /// *Reachability maps*). Below about 10 a slab's cells before its first found one (solved
    /// cold, each after a miss) seldom converge: with 3 the RX90 + MA-I's 50 mm map of the
    /// README finds no cell at all.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    miss_iterations: Option<u32>,
    #[command(flatten)]
    opts: SolveOptions,
}

/// `A:B` as two numbers.
fn span(s: &str) -> Result<(f32, f32), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("expected A:B (mm), got '{s}'"))?;
    let num = |t: &str| {
        t.trim()
            .parse::<f32>()
            .map_err(|_| format!("expected a number of mm, got '{t}' in '{s}'"))
    };
    Ok((num(a)?, num(b)?))
}

/// Runs `graspik reach`.
pub fn run(a: &ReachArgs) -> Result<ExitCode, Failure> {
    if a.limits == LimitsArg::Both || matches!(a.solver, SolverArg::Both | SolverArg::All) {
        return Err("reach takes one solver and one limit mode (not `both` or `all`)".into());
    }
    let model = load_model_within(&a.opts.model, &a.opts.robot, a.opts.max_input_mb)?;
    let runner = runners(&a.opts, a.solver, a.limits)?[0];
    let grid = Grid::new(a.x, a.y, a.z, a.step, a.yaw_steps)
        .map_err(|e| format!("{e} (--x, --y, --z, --step, --yaw-steps)"))?;
    let text = read_input(&a.grasp, a.opts.max_input_mb)?;
    let first = parse_grasp_file(&text)
        .map_err(|e| format!("{}: {e}", a.grasp.display()))?
        .into_iter()
        .next()
        .ok_or_else(|| format!("{}: the grasp file has no grasp", a.grasp.display()))?;
    let grasp = first.map_err(|e| format!("{}: {e}", a.grasp.display()))?;
    grasp
        .check_for(&model)
        .map_err(|e| format!("{}: grasps[0]: {e}", a.grasp.display()))?;
    let collider = a
        .opts
        .scene
        .collider(&model, a.opts.max_input_mb, grasp.object().is_some())?;
    // Opened before the sweep: a file that can't be written fails at once, not after it.
    let file = std::fs::File::create(&a.out)
        .map_err(|e| format!("cannot create {}: {e}", a.out.display()))?;
    let map = ReachMap {
        collider,
        budget_ms: runner.budget_ms,
        certify_every_cell: a.certify_every_cell,
        miss_iterations: a.miss_iterations,
        turns: !a.no_turns,
        seed_iterations: a.seed_iterations,
        ..ReachMap::new(
            &model,
            &grasp,
            &grid,
            runner.config,
            graspik::solver::system_clock_ms,
        )
    };
    let bar = crate::validate::progress(grid.cells() as u64, a.quiet, "cells");
    let per_slab = (grid.x.len() * grid.y.len()) as u64;
    let t0 = Instant::now();
    let slabs = pool(a.opts.threads)?.install(|| {
        (0..grid.slabs())
            .into_par_iter()
            .map(|s| {
                let cells = map.slab(s);
                bar.inc(per_slab);
                cells
            })
            .collect::<graspik::Result<Vec<_>>>()
    });
    bar.finish_and_clear();
    let slabs = slabs.map_err(|e| e.to_string())?;
    let dof = model.dof();
    let mut arrays = Arrays::gather(&grid, dof, &slabs);
    let first_pass = arrays.counts()[CellStatus::Found as usize];
    let rounds = if a.no_flood {
        0
    } else {
        let pool = pool(a.opts.threads)?;
        map.flood_with(&mut arrays, |round| {
            pool.install(|| round.par_iter().map(|r| map.retry(r)).collect())
        })
        .map_err(|e| e.to_string())?
    };
    let seconds = t0.elapsed().as_secs_f64();
    // Joints in the command line's units (degrees, mm), NaN kept where not found.
    for q in arrays.joints.chunks_mut(dof) {
        if q[0].is_finite() {
            q.copy_from_slice(&model.to_units(q));
        }
    }
    write_npz(file, a, &grid, dof, &arrays)?;
    let audit = if a.audit > 0 {
        let bar = crate::validate::progress(2 * a.audit as u64, a.quiet, "audit");
        let out = pool(a.opts.threads)?.install(|| audit(&map, &arrays.status, a, &bar))?;
        bar.finish_and_clear();
        Some(out)
    } else {
        None
    };
    let counts = arrays.counts();
    let found_micros: Vec<f64> = arrays
        .status
        .iter()
        .zip(&arrays.micros)
        .filter(|(s, _)| **s == CellStatus::Found as u8)
        .map(|(_, m)| f64::from(*m))
        .collect();
    let summary = serde_json::json!({
        "cells": grid.cells(),
        "shape": grid.shape(),
        "found": counts[CellStatus::Found as usize],
        "unreachable": counts[CellStatus::Unreachable as usize],
        // Proved before any iteration (the distance bounds), the rest during the solve (the
        // rigid palm).
        "unreachable_by_bounds": arrays
            .status
            .iter()
            .zip(&arrays.iterations)
            .filter(|(s, i)| **s == CellStatus::Unreachable as u8 && **i == 0)
            .count(),
        "collides": counts[CellStatus::Collides as usize],
        "not_found": counts[CellStatus::NotFound as usize],
        "seconds": seconds,
        "cells_per_second": grid.cells() as f64 / seconds.max(1e-9),
        "mean_micros_per_found_cell": if found_micros.is_empty() { None } else {
            Some(found_micros.iter().sum::<f64>() / found_micros.len() as f64)
        },
        "threads": a.opts.threads,
        "found_first_pass": first_pass,
        "flood_rounds": rounds,
        "out": a.out.display().to_string(),
        "audit": audit,
    });
    println!("{summary}");
    Ok(ExitCode::SUCCESS)
}

/// Re-solves up to `a.audit` cells of each of the statuses "not found" and "unreachable"
/// (spread evenly over them in index order, [`spread`]) with every method: ten times its
/// iterations (the fast solver: more trials, no certificate) and `a.audit_ms` each, in the
/// map's scene. A cell is solvable when any method finds it.
fn audit(
    map: &ReachMap,
    status: &[u8],
    a: &ReachArgs,
    bar: &indicatif::ProgressBar,
) -> Result<serde_json::Value, Failure> {
    let heavy: Vec<graspik::SolverConfig> = graspik::Method::ALL
        .iter()
        .map(|m| {
            m.default_config()
                .with_certify_after(0)
                .with_max_iterations(10 * m.default_max_iterations())
        })
        .collect();
    let mut out = serde_json::Map::new();
    for (code, name) in [
        (CellStatus::NotFound, "not_found"),
        (CellStatus::Unreachable, "unreachable"),
    ] {
        let cells: Vec<usize> = (0..status.len())
            .filter(|&i| status[i] == code as u8)
            .collect();
        let picked = spread(&cells, a.audit);
        let solved = picked
            .par_iter()
            .map(|&i| {
                let [ix, iy, iz, iyaw] = map.grid.at(i);
                let grasp = graspik::map::place(map.grasp, &map.grid.pose(ix, iy, iz, iyaw))?;
                let mut by = None;
                for (m, config) in graspik::Method::ALL.iter().zip(&heavy) {
                    let deadline = graspik::solver::Deadline::after_ms(a.audit_ms, map.clock)?;
                    let sol = config.solve_in(
                        map.model,
                        &grasp,
                        graspik::Start::Sequence,
                        map.collider.as_ref(),
                        Some(&deadline),
                    )?;
                    if sol.found {
                        by = Some(m.name());
                        break;
                    }
                }
                bar.inc(1);
                Ok(by.map(|m| (i, m)))
            })
            .collect::<graspik::Result<Vec<_>>>()
            .map_err(|e| e.to_string())?;
        let found: Vec<_> = solved.into_iter().flatten().collect();
        out.insert(
            name.into(),
            serde_json::json!({
                "cells": picked.len(),
                "of": cells.len(),
                "solvable": found.len(),
                "solvable_cells": found.iter().map(|(i, m)| serde_json::json!([i, m])).collect::<Vec<_>>(),
            }),
        );
        if code == CellStatus::Unreachable && !found.is_empty() {
            eprintln!(
                "graspik reach: {} cells marked unreachable were solved: the certificate is wrong",
                found.len()
            );
        }
    }
    out.insert("ms_per_method".into(), a.audit_ms.into());
    Ok(serde_json::Value::Object(out))
}

/// The map as `.npz` into `file`: the axes (float32), status (uint8), iterations (uint32),
/// micros (float32) over `[nx, ny, nz, nyaw]`, joints (float32) over `[nx, ny, nz, nyaw, dof]`.
fn write_npz(
    file: std::fs::File,
    a: &ReachArgs,
    grid: &Grid,
    dof: usize,
    m: &Arrays,
) -> Result<(), String> {
    fn array<T: Clone>(v: &[T], shape: &[usize]) -> ArrayD<T> {
        ArrayD::from_shape_vec(IxDyn(shape), v.to_vec()).expect("the map's shape")
    }
    let fail = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", a.out.display());
    let mut npz = NpzWriter::new(std::io::BufWriter::new(file));
    let shape = grid.shape();
    let with_dof = [shape[0], shape[1], shape[2], shape[3], dof];
    for (name, axis) in [
        ("x", &grid.x),
        ("y", &grid.y),
        ("z", &grid.z),
        ("yaw_deg", &grid.yaw_deg),
    ] {
        npz.add_array(name, &array(axis, &[axis.len()]))
            .map_err(|e| fail(&e))?;
    }
    npz.add_array("status", &array(&m.status, &shape))
        .map_err(|e| fail(&e))?;
    npz.add_array("iterations", &array(&m.iterations, &shape))
        .map_err(|e| fail(&e))?;
    npz.add_array("micros", &array(&m.micros, &shape))
        .map_err(|e| fail(&e))?;
    npz.add_array("joints", &array(&m.joints, &with_dof))
        .map_err(|e| fail(&e))?;
    npz.finish().map_err(|e| fail(&e))?;
    Ok(())
}

/// `n` of `cells` (all of them when there are fewer), evenly spread: the `⌊i·len/n⌋`-th for
/// `i < n`.
fn spread(cells: &[usize], n: usize) -> Vec<usize> {
    let n = n.min(cells.len());
    (0..n).map(|i| cells[i * cells.len() / n]).collect()
}

#[cfg(test)]
mod tests {
    use super::spread;

    #[test]
    fn the_audit_takes_as_many_cells_as_asked() {
        // 14,559 cells asked 500: stepping every ⌈14,559/500⌉ = 30th gave 486.
        let cells: Vec<usize> = (0..14_559).map(|i| 3 * i + 1).collect();
        let picked = spread(&cells, 500);
        assert_eq!(picked.len(), 500);
        assert!(picked.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(picked[0], cells[0]);
        assert!(*picked.last().unwrap() >= cells[cells.len() - 30]);
        assert_eq!(spread(&cells[..7], 500), cells[..7].to_vec());
        assert!(spread(&cells, 0).is_empty());
    }
}
