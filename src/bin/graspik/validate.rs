//! `graspik validate` (the paper's Section V).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use graspik::experiment::{self, Unreachable};
use graspik::{Grasp, HandArm, Solution, Start};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;

use crate::cli::{
    load_model_within, pool, runners, Failure, LimitsArg, Runner, SolveOptions, SolverArg,
};
use crate::stats::{histogram, Dist, Table};

mod unreachable;
use rayon::prelude::*;
use rayon::ThreadPool;

/// The most grasps one `validate` or `bench` run holds records of (about 100 MB of them).
pub(crate) const MAX_GRASPS: i64 = 1_000_000;
/// The most path steps one `validate --paths` run holds records of.
const MAX_PATH_STEPS: u64 = 10_000_000;

/// `graspik validate`.
#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// Number of random reachable grasps (the paper: 1,000).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(1..=MAX_GRASPS))]
    n: u32,
    /// Seed of the random configurations (SplitMix64).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How the paper's method keeps a joint's optimum inside its range.
    #[arg(long, value_enum, default_value = "exact")]
    limits: LimitsArg,
    /// Which solvers to run, on the same grasps.
    #[arg(long, value_enum, default_value = "all")]
    solver: SolverArg,
    /// Write every solve's record (and the summaries) to this JSON file.
    #[arg(long, value_name = "OUT")]
    json: Option<PathBuf>,
    /// Draw only the real joints at random and put each fingertip's three virtual joints
    /// (θ11–θ13) at mid-range (random grasps and paths): a reading of the paper's test set
    /// ("randomly setting the values of all the joints") that may explain its 100%.
    #[arg(long)]
    virtual_mid: bool,
    /// Run the path experiment: smooth joint-space paths, each step warm-started from the
    /// previous answer.
    #[arg(long)]
    paths: bool,
    /// Number of paths.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    path_count: u32,
    /// Configurations per path.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(2..=100_000))]
    path_steps: u32,
    /// Largest change of any joint from a path's start to its end (degrees).
    #[arg(long, default_value_t = 30.0)]
    path_span_deg: f32,
    /// Run the unreachable-grasp experiment: every grasp must come back "not found".
    #[arg(long)]
    unreachable: bool,
    /// Unreachable grasps of each kind (a fingertip moved away; the whole grasp out of reach).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    unreachable_n: u32,
    /// Run the box experiment: N seeded box grasps on a table, each method without and with
    /// the scene (collision-free success, how many kinematic answers collide, time).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    boxes: Option<u32>,
    /// The table's height for --boxes (mm; default: the RX90's mounting face, 420 mm below
    /// its shoulder, or z = 0 for other models).
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    table_z: Option<f32>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
    #[command(flatten)]
    opts: SolveOptions,
}

/// One solve, as written by `--json`.
#[derive(Clone, Debug, Serialize)]
struct Record {
    solver: &'static str,
    limits: Option<&'static str>,
    /// Index of the grasp (random, unreachable) or of the path.
    case: usize,
    /// Step along the path (paths only).
    #[serde(skip_serializing_if = "Option::is_none")]
    step: Option<usize>,
    /// How an unreachable grasp was made (unreachable only).
    #[serde(skip_serializing_if = "Option::is_none")]
    kind: Option<Unreachable>,
    found: bool,
    /// Why the solve ended ("found", "unreachable", "iterations", ...).
    ended: String,
    iterations: u32,
    retrials: u32,
    objective: f32,
    micros: f64,
    max_position_mm: f32,
    max_angle_deg: f32,
}

/// One solver's figures over one experiment.
#[derive(Clone, Debug, Serialize)]
struct Summary {
    solver: String,
    solves: usize,
    found: usize,
    success_rate: f64,
    /// Found in the first trial (no restart).
    first_trial: usize,
    under_500_iterations: usize,
    iterations: Dist,
    retrials: Dist,
    millis: Dist,
    total_seconds: f64,
    /// Wall-clock time of the whole batch (all threads) and the throughput it gives.
    #[serde(skip_serializing_if = "Option::is_none")]
    wall_seconds: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    grasps_per_second: Option<f64>,
}

impl Summary {
    fn of(label: String, rec: &[Record]) -> Summary {
        let f = |g: fn(&Record) -> f64| rec.iter().map(g).collect::<Vec<_>>();
        let found = rec.iter().filter(|r| r.found).count();
        Summary {
            solver: label,
            solves: rec.len(),
            found,
            success_rate: found as f64 / rec.len().max(1) as f64,
            first_trial: rec.iter().filter(|r| r.found && r.retrials == 0).count(),
            under_500_iterations: rec.iter().filter(|r| r.found && r.iterations < 500).count(),
            iterations: Dist::of(&f(|r| f64::from(r.iterations))),
            retrials: Dist::of(&f(|r| f64::from(r.retrials))),
            millis: Dist::of(&f(|r| r.micros / 1000.0)),
            total_seconds: rec.iter().map(|r| r.micros).sum::<f64>() / 1e6,
            wall_seconds: None,
            grasps_per_second: None,
        }
    }

    /// One summary per runner, of its records.
    fn per_runner(runners: &[Runner], per: &[Vec<Record>]) -> Vec<Summary> {
        runners
            .iter()
            .zip(per)
            .map(|(r, rec)| Summary::of(r.label(), rec))
            .collect()
    }

    fn with_wall(mut self, seconds: f64) -> Summary {
        self.wall_seconds = Some(seconds);
        self.grasps_per_second = Some(self.solves as f64 / seconds.max(1e-9));
        self
    }
}

#[derive(Serialize)]
struct Experiment {
    name: &'static str,
    description: String,
    summaries: Vec<Summary>,
    records: Vec<Record>,
}

#[derive(Serialize)]
struct Document<'a> {
    graspik: &'static str,
    command: &'static str,
    model: &'a str,
    seed: u64,
    experiments: Vec<Experiment>,
}

fn timed(
    runner: &Runner,
    model: &HandArm,
    grasp: &Grasp,
    start: Start,
) -> Result<(Solution, f64), String> {
    let t = Instant::now();
    let sol = runner
        .solve(model, grasp, start)
        .map_err(|e| e.to_string())?;
    Ok((sol, t.elapsed().as_secs_f64() * 1e6))
}

fn record(runner: &Runner, case: usize, sol: &Solution, micros: f64) -> Record {
    Record {
        solver: runner.method().name(),
        limits: runner.limits(),
        case,
        step: None,
        kind: None,
        found: sol.found,
        ended: sol.ended.name().to_owned(),
        iterations: sol.iterations,
        retrials: sol.retrials,
        objective: sol.objective,
        micros,
        max_position_mm: sol
            .fingers
            .iter()
            .map(|e| e.position_mm)
            .fold(0.0, f32::max),
        max_angle_deg: sol.fingers.iter().map(|e| e.angle_deg).fold(0.0, f32::max),
    }
}

pub(crate) fn progress(total: u64, quiet: bool, what: &str) -> ProgressBar {
    let bar = if quiet {
        ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden())
    } else {
        ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

fn pct(a: usize, b: usize) -> String {
    format!("{a}/{b} ({:.1}%)", 100.0 * a as f64 / b.max(1) as f64)
}

/// `graspik validate`.
pub fn run(a: &ValidateArgs) -> Result<ExitCode, Failure> {
    let model = load_model_within(&a.opts.model, &a.opts.robot, a.opts.max_input_mb)?;
    let runners = runners(&a.opts, a.solver, a.limits)?;
    if !(a.path_span_deg.is_finite() && a.path_span_deg > 0.0) {
        return Err(format!(
            "--path-span-deg must be a positive number of degrees, got {}",
            a.path_span_deg
        )
        .into());
    }
    if u64::from(a.path_count) * u64::from(a.path_steps) > MAX_PATH_STEPS {
        return Err(format!(
            "--path-count × --path-steps may be at most {MAX_PATH_STEPS} (its records are kept), got {} × {}",
            a.path_count, a.path_steps
        )
        .into());
    }
    let pool = pool(a.opts.threads)?;
    if let Some(n) = a.boxes {
        let table_z = a
            .table_z
            .unwrap_or_else(|| crate::boxes::default_table_z(&a.opts.model));
        if !(table_z.is_finite() && table_z.abs() <= 1e6) {
            return Err(
                format!("--table-z must be a number of mm within ±1e6, got {table_z}").into(),
            );
        }
        let tolerances = graspik::collision::CollisionTolerances {
            penetration_mm: a.opts.scene.penetration_mm,
            clearance_mm: a.opts.scene.clearance_mm,
        };
        return crate::boxes::run(
            &model,
            &runners,
            &pool,
            n,
            a.seed,
            table_z,
            tolerances,
            pool.current_num_threads(),
        );
    }
    let mut experiments = Vec::new();
    let mut ok = true;
    let random = !(a.paths || a.unreachable);
    if random {
        experiments.push(random_grasps(a, &model, &runners, &pool)?);
    }
    if a.paths {
        experiments.push(paths(a, &model, &runners, &pool)?);
    }
    if a.unreachable {
        let (e, honest) = unreachable::run(a, &model, &runners, &pool)?;
        ok &= honest;
        experiments.push(e);
    }
    if let Some(path) = &a.json {
        let doc = Document {
            graspik: env!("CARGO_PKG_VERSION"),
            command: "validate",
            model: &a.opts.model,
            seed: a.seed,
            experiments,
        };
        let text = serde_json::to_string(&doc).map_err(|e| e.to_string())?;
        std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        eprintln!("records written to {}", path.display());
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn header(runners: &[Runner]) -> Vec<String> {
    runners.iter().map(Runner::label).collect()
}

fn random_grasps(
    a: &ValidateArgs,
    model: &HandArm,
    runners: &[Runner],
    pool: &ThreadPool,
) -> Result<Experiment, Failure> {
    let n = a.n as usize;
    let cases = experiment::random_grasps_with(model, a.seed, n, a.virtual_mid);
    let bar = progress((n * runners.len()) as u64, a.quiet, "random grasps");
    // Each solver on every grasp, the grasps spread over the threads, records in order.
    let mut walls = Vec::with_capacity(runners.len());
    let per: Vec<Vec<Record>> = runners
        .iter()
        .map(|runner| {
            let t0 = Instant::now();
            let recs = pool.install(|| {
                cases
                    .par_iter()
                    .enumerate()
                    .map(|(i, (_, grasp))| {
                        let (sol, us) = timed(runner, model, grasp, Start::Sequence)?;
                        bar.inc(1);
                        Ok(record(runner, i, &sol, us))
                    })
                    .collect::<Result<Vec<_>, String>>()
            });
            walls.push(t0.elapsed().as_secs_f64());
            recs
        })
        .collect::<Result<_, String>>()?;
    bar.finish_and_clear();

    let summaries: Vec<Summary> = runners
        .iter()
        .zip(&per)
        .zip(&walls)
        .map(|((r, rec), &w)| Summary::of(r.label(), rec).with_wall(w))
        .collect();
    crate::outln!(
        "graspik validate: {n} random reachable grasps (forward kinematics of random joint values \
         inside the limits{}), seed {}, model {}, solved from the default start",
        if a.virtual_mid {
            "; virtual joints θ11–θ13 at mid-range"
        } else {
            ""
        },
        a.seed,
        model.name()
    )?;
    let tol = graspik::Tolerances::default();
    crate::outln!(
        "paper: I_max {}, ε {:e}, δ {}, L {} mm; dls: {} iterations, same ε and success test\n",
        a.opts.max_iterations,
        tol.epsilon,
        tol.delta,
        tol.weight_l,
        a.opts.dls_max_iterations
    )?;
    let mut head = header(runners);
    // The paper's own figures are for its RX90 + MA-I, whatever model runs here.
    head.push("paper (RX90 + MA-I)".into());
    let mut t = Table::new(head);
    let cells = |f: &dyn Fn(&Summary) -> String, paper: &str| {
        let mut v: Vec<String> = summaries.iter().map(f).collect();
        v.push(paper.to_string());
        v
    };
    t.row(
        "found",
        cells(&|s| pct(s.found, s.solves), "1000/1000 (100%)"),
    );
    t.row(
        "iterations, mean",
        cells(&|s| format!("{:.0}", s.iterations.mean), "3,997"),
    );
    t.row(
        "iterations, median",
        cells(&|s| format!("{:.0}", s.iterations.median), "–"),
    );
    t.row(
        "iterations, p95",
        cells(&|s| format!("{:.0}", s.iterations.p95), "–"),
    );
    t.row(
        "retrials, mean",
        cells(&|s| format!("{:.1}", s.retrials.mean), "18"),
    );
    t.row(
        "time per solve, mean (ms)",
        cells(&|s| format!("{:.2}", s.millis.mean), "–"),
    );
    t.row(
        "time per solve, median (ms)",
        cells(&|s| format!("{:.2}", s.millis.median), "–"),
    );
    t.row(
        "time per solve, p95 (ms)",
        cells(&|s| format!("{:.2}", s.millis.p95), "–"),
    );
    t.row(
        "total time (s)",
        cells(&|s| format!("{:.1}", s.total_seconds), "–"),
    );
    t.row(
        &format!("grasps per second ({} threads)", pool.current_num_threads()),
        cells(
            &|s| format!("{:.0}", s.grasps_per_second.unwrap_or(0.0)),
            "–",
        ),
    );
    crate::outln!("{}", t.render())?;
    for (runner, rec) in runners.iter().zip(&per) {
        let it: Vec<u32> = rec.iter().map(|r| r.iterations).collect();
        let rt: Vec<u32> = rec.iter().map(|r| r.retrials).collect();
        crate::outln!(
            "{}",
            histogram(
                &format!(
                    "iterations per solve, {} (cf. the paper's Fig. 6)",
                    runner.label()
                ),
                &it,
                26
            )
        )?;
        crate::outln!(
            "{}",
            histogram(
                &format!(
                    "retrials per solve, {} (cf. the paper's Fig. 7)",
                    runner.label()
                ),
                &rt,
                25
            )
        )?;
    }
    Ok(Experiment {
        name: "random",
        description: format!("{n} random reachable grasps, seed {}", a.seed),
        summaries,
        records: per.into_iter().flatten().collect(),
    })
}

fn paths(
    a: &ValidateArgs,
    model: &HandArm,
    runners: &[Runner],
    pool: &ThreadPool,
) -> Result<Experiment, Failure> {
    let (count, steps) = (a.path_count as usize, a.path_steps as usize);
    let span = a.path_span_deg.to_radians();
    let mut paths = experiment::smooth_paths(model, a.seed, count, steps, span);
    if a.virtual_mid {
        for q in paths.iter_mut().flatten() {
            experiment::virtual_joints_to_mid(model, q);
        }
    }
    let bar = progress((count * steps * runners.len()) as u64, a.quiet, "paths");
    let mut per: Vec<Vec<Record>> = vec![Vec::new(); runners.len()];
    let mut cold_found = vec![0usize; runners.len()];
    for (r, runner) in runners.iter().enumerate() {
        // Paths spread over the threads; along a path, step 0 from the default start and every
        // later step from the previous answer.
        let walked: Vec<(bool, Vec<Record>)> = pool.install(|| {
            paths
                .par_iter()
                .enumerate()
                .map(|(p, path)| {
                    let mut start = Start::Sequence;
                    let mut cold = false;
                    let mut recs = Vec::with_capacity(path.len());
                    for (s, q) in path.iter().enumerate() {
                        let grasp = Grasp::from_configuration(model, q);
                        let (sol, us) = timed(runner, model, &grasp, start)?;
                        if s == 0 {
                            cold = sol.found;
                        } else {
                            let mut rec = record(runner, p, &sol, us);
                            rec.step = Some(s);
                            recs.push(rec);
                        }
                        start = Start::From(sol.joints);
                        bar.inc(1);
                    }
                    Ok((cold, recs))
                })
                .collect::<Result<_, String>>()
        })?;
        for (cold, recs) in walked {
            cold_found[r] += usize::from(cold);
            per[r].extend(recs);
        }
    }
    bar.finish_and_clear();
    let summaries = Summary::per_runner(runners, &per);
    crate::outln!(
        "graspik validate --paths: {count} smooth joint-space paths × {steps} configurations \
         (every joint moves at most {}° from start to end, smoothstep{}), seed {}",
        a.path_span_deg,
        if a.virtual_mid {
            "; virtual joints θ11–θ13 at mid-range"
        } else {
            ""
        },
        a.seed
    )?;
    crate::outln!(
        "step 0 solved from the default start (not counted); steps 1–{} warm-started from the \
         previous answer\n",
        steps - 1
    )?;
    let mut head = header(runners);
    // The paper's own figures are for its RX90 + MA-I, whatever model runs here.
    head.push("paper (RX90 + MA-I)".into());
    let mut t = Table::new(head);
    let cells = |f: &dyn Fn(usize, &Summary) -> String, paper: &str| {
        let mut v: Vec<String> = summaries.iter().enumerate().map(|(i, s)| f(i, s)).collect();
        v.push(paper.to_string());
        v
    };
    t.row(
        "step 0 found (cold)",
        cells(&|i, _| pct(cold_found[i], count), "–"),
    );
    t.row(
        "warm steps found",
        cells(&|_, s| pct(s.found, s.solves), "all"),
    );
    t.row(
        "found in the first trial",
        cells(&|_, s| pct(s.first_trial, s.solves), "all"),
    );
    t.row(
        "needed a retry",
        cells(&|_, s| format!("{}", s.solves - s.first_trial), "0"),
    );
    t.row(
        "found with < 500 iterations",
        cells(&|_, s| pct(s.under_500_iterations, s.solves), "all"),
    );
    t.row(
        "iterations, mean",
        cells(&|_, s| format!("{:.1}", s.iterations.mean), "–"),
    );
    t.row(
        "iterations, median",
        cells(&|_, s| format!("{:.0}", s.iterations.median), "–"),
    );
    t.row(
        "iterations, p95",
        cells(&|_, s| format!("{:.0}", s.iterations.p95), "–"),
    );
    t.row(
        "iterations, max",
        cells(&|_, s| format!("{:.0}", s.iterations.max), "< 500"),
    );
    t.row(
        "time per step, mean (ms)",
        cells(&|_, s| format!("{:.3}", s.millis.mean), "88 (2005 PC)"),
    );
    t.row(
        "time per step, median (ms)",
        cells(&|_, s| format!("{:.3}", s.millis.median), "–"),
    );
    t.row(
        "time per step, p95 (ms)",
        cells(&|_, s| format!("{:.3}", s.millis.p95), "–"),
    );
    crate::outln!("{}", t.render())?;
    Ok(Experiment {
        name: "paths",
        description: format!(
            "{count} paths × {steps} steps, span {}°, seed {}",
            a.path_span_deg, a.seed
        ),
        summaries,
        records: per.into_iter().flatten().collect(),
    })
}
