//! `graspik solve` (batch solving of a grasp file) and `graspik gen` (a grasp file from random
//! configurations).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use graspik::experiment;
use graspik::io::{parse_grasp_file, solve_grasp_in, AnswerLine, GraspSpec, SolveEach};
use rayon::prelude::*;
use serde::Serialize;

use crate::cli::{
    load_model, load_model_within, output_failure, pool, read_input, runners, Failure, LimitsArg,
    RobotArgs, SolveOptions, SolverArg,
};

/// `graspik solve`.
#[derive(Args, Debug)]
pub struct SolveArgs {
    /// The grasp file: `{"grasps": [{"fingertips": [{"position": [x, y, z], "rotation":
    /// [[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]]}, ...]}, ...]}` (mm; `-` for stdin).
    #[arg(value_name = "GRASPS.json")]
    grasps: PathBuf,
    /// Start each grasp from the previous grasp's answer (restarts still use the sequence).
    #[arg(long)]
    warm_start: bool,
    /// How the paper's method keeps a joint's optimum inside its range.
    #[arg(long, value_enum, default_value = "exact")]
    limits: LimitsArg,
    /// Which solver.
    #[arg(long, value_enum, default_value = "fast")]
    solver: SolverArg,
    #[command(flatten)]
    opts: SolveOptions,
}

/// `graspik solve`: exit 0 when every grasp was read (found or not), 1 when some grasp had an
/// error (reported on stderr and as an `"error"` line; the others are still solved), 2 when the
/// file itself cannot be used.
pub fn solve(a: &SolveArgs) -> Result<ExitCode, Failure> {
    if a.limits == LimitsArg::Both || matches!(a.solver, SolverArg::Both | SolverArg::All) {
        return Err("solve takes one solver and one limit mode (not `both` or `all`)".into());
    }
    let model = load_model_within(&a.opts.model, &a.opts.robot, a.opts.max_input_mb)?;
    let runner = runners(&a.opts, a.solver, a.limits)?[0];
    let text = read_input(&a.grasps, a.opts.max_input_mb)?;
    let grasps = parse_grasp_file(&text).map_err(|e| format!("{}: {e}", a.grasps.display()))?;
    // Grasps that carry their object are checked against it even without --scene.
    let objects = grasps
        .iter()
        .any(|g| g.as_ref().is_ok_and(|g| g.object().is_some()));
    let collider = a
        .opts
        .scene
        .collider(&model, a.opts.max_input_mb, objects)?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut bad = 0usize;
    let budget = runner
        .budget_ms
        .map(|ms| (ms, graspik::solver::system_clock_ms as fn() -> f64));
    let mut emit = |i: usize, solved: graspik::Result<graspik::Solution>, micros: u64| {
        if let Err(e) = &solved {
            bad += 1;
            eprintln!("grasp {i}: {e}");
        }
        let line = AnswerLine::of(&model, &solved, Some(micros)).to_json();
        writeln!(out, "{line}").map_err(|e| output_failure("stdout", &e))
    };
    if a.opts.threads == 1 {
        // One after the other, each line written as soon as it is solved.
        let mut each =
            SolveEach::new(&model, grasps, runner.config, a.warm_start).in_scene(collider.clone());
        if let Some((ms, clock)) = budget {
            each = each.within(ms, clock).map_err(|e| e.to_string())?;
        }
        for i in 0.. {
            let t = Instant::now();
            let Some(solved) = each.next() else { break };
            emit(i, solved, t.elapsed().as_micros() as u64)?;
        }
    } else {
        if a.warm_start {
            return Err(
                "--warm-start solves the grasps in order, each from the previous answer: it takes --threads 1"
                    .into(),
            );
        }
        let answers: Vec<_> = pool(a.opts.threads)?.install(|| {
            grasps
                .into_par_iter()
                .enumerate()
                .map(|(i, g)| {
                    let t = Instant::now();
                    let start = graspik::Start::Sequence;
                    let r = solve_grasp_in(
                        &model,
                        i,
                        g,
                        &runner.config,
                        start,
                        budget,
                        collider.as_ref(),
                    );
                    (r, t.elapsed().as_micros() as u64)
                })
                .collect()
        });
        for (i, (solved, micros)) in answers.into_iter().enumerate() {
            emit(i, solved, micros)?;
        }
    }
    out.flush().map_err(|e| output_failure("stdout", &e))?;
    Ok(if bad == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// `graspik gen`.
#[derive(Args, Debug)]
pub struct GenArgs {
    /// Number of grasps.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..))]
    n: u32,
    /// Seed of the random configurations (the same grasps as `validate --seed`).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The model: `rx90-mai`, a model JSON file or a `.urdf`.
    #[arg(long, default_value = "rx90-mai")]
    model: String,
    #[command(flatten)]
    robot: RobotArgs,
    /// Box grasps on a table instead (the grasps of `validate --boxes`): each grasp carries
    /// its box as its object, and its configuration touches the box with its fingertips only.
    #[arg(long)]
    boxes: bool,
    /// The table's height for --boxes (mm; default: the RX90's mounting face, 420 mm below
    /// its shoulder, or z = 0 for other models).
    #[arg(
        long,
        value_name = "MM",
        allow_hyphen_values = true,
        requires = "boxes"
    )]
    table_z: Option<f32>,
    /// Write the table scene of --boxes (for `solve --scene`) to this file.
    #[arg(long, value_name = "SCENE.json", requires = "boxes")]
    scene_out: Option<PathBuf>,
    /// Output file (stdout when absent).
    #[arg(long, short)]
    out: Option<PathBuf>,
}

/// A grasp of the generated file: the grasp, plus the configuration that made it (an extra key
/// that `graspik solve` ignores).
#[derive(Serialize)]
struct GenGrasp {
    #[serde(flatten)]
    grasp: GraspSpec,
    /// The configuration whose forward kinematics is this grasp (degrees; with --boxes, the
    /// configuration the box was made around).
    joints_deg: Vec<f32>,
}

/// `graspik gen`: `{"grasps": [...]}` made by forward kinematics of random configurations,
/// streamed: any `--n` needs no memory (a full disk is an error, a closed pipe ends quietly).
pub fn gen(a: &GenArgs) -> Result<ExitCode, Failure> {
    let model = load_model(&a.model, &a.robot)?;
    let grasps: Box<dyn Iterator<Item = (Vec<f32>, graspik::Grasp)>> = if a.boxes {
        let table_z = a
            .table_z
            .unwrap_or_else(|| crate::boxes::default_table_z(&a.model));
        if !(table_z.is_finite() && table_z.abs() <= 1e6) {
            return Err(
                format!("--table-z must be a number of mm within ±1e6, got {table_z}").into(),
            );
        }
        let tolerances = graspik::collision::CollisionTolerances::default();
        let (_, made) = experiment::box_test_set(&model, table_z, tolerances, a.seed, a.n as usize)
            .map_err(|e| e.to_string())?;
        if made.len() < a.n as usize {
            return Err(format!(
                "only {} of {} box grasps could be made for this model (see `validate --boxes`)",
                made.len(),
                a.n
            )
            .into());
        }
        if let Some(p) = &a.scene_out {
            let text = serde_json::to_string_pretty(&experiment::table_scene_json(&model, table_z))
                .map_err(|e| e.to_string())?;
            std::fs::write(p, text + "\n")
                .map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        }
        Box::new(made.into_iter().map(|b| (b.source, b.grasp)))
    } else {
        Box::new(experiment::random_grasp_iter(&model, a.seed, false).take(a.n as usize))
    };
    let (mut out, what): (Box<dyn Write>, String) = match &a.out {
        Some(p) => (
            Box::new(
                std::fs::File::create(p)
                    .map_err(|e| format!("cannot create {}: {e}", p.display()))?,
            ),
            p.display().to_string(),
        ),
        None => (Box::new(std::io::stdout().lock()), "stdout".to_string()),
    };
    let mut out = std::io::BufWriter::new(&mut out);
    let fail = |e: std::io::Error| output_failure(&what, &e);
    out.write_all(b"{\n  \"grasps\": [\n").map_err(fail)?;
    for (i, (q, g)) in grasps.enumerate() {
        let item = GenGrasp {
            grasp: GraspSpec::from(&g),
            joints_deg: model.to_units(&q),
        };
        let text = serde_json::to_string_pretty(&item).map_err(|e| e.to_string())?;
        let indented = text.replace('\n', "\n    ");
        let sep = if i + 1 < a.n as usize { "," } else { "" };
        writeln!(out, "    {indented}{sep}").map_err(fail)?;
    }
    out.write_all(b"  ]\n}\n").map_err(fail)?;
    out.flush().map_err(fail)?;
    Ok(ExitCode::SUCCESS)
}

/// `graspik check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Answer lines (JSON Lines, one per grasp, each with `"joints"` in degrees or mm, the
    /// model's joint-vector layout), as `graspik solve` writes them.
    #[arg(value_name = "ANSWERS.jsonl")]
    answers: PathBuf,
    /// The grasp file the answers belong to (their targets and objects).
    #[arg(value_name = "GRASPS.json")]
    grasps: PathBuf,
    /// The model: `rx90-mai`, a model JSON file or a `.urdf`.
    #[arg(long, default_value = "rx90-mai")]
    model: String,
    #[command(flatten)]
    robot: RobotArgs,
    #[command(flatten)]
    scene: crate::cli::SceneArgs,
    /// The largest input file read (MiB).
    #[arg(long, default_value_t = crate::cli::DEFAULT_MAX_INPUT_MB)]
    max_input_mb: u64,
}

/// One line of `graspik check`.
#[derive(Serialize)]
struct CheckLine {
    /// Whether the fingertips meet ε (the paper's L and ε) and nothing collides.
    found: bool,
    /// Mean fingertip objective F of the joints.
    objective: f32,
    /// Smallest signed distance over the checked pairs (mm).
    #[serde(skip_serializing_if = "Option::is_none")]
    clearance_mm: Option<f32>,
    /// The closest pair.
    #[serde(skip_serializing_if = "Option::is_none")]
    closest: Option<[String; 2]>,
    /// What ended it: `collision` when the fingertips meet ε but a pair collides.
    #[serde(skip_serializing_if = "Option::is_none")]
    ended: Option<&'static str>,
}

/// `graspik check`: each answer's joints judged by forward kinematics against its grasp and,
/// with `--scene` or the grasps' objects, for collisions. Exit 1 when a line cannot be read.
pub fn check(a: &CheckArgs) -> Result<ExitCode, Failure> {
    let model = load_model(&a.model, &a.robot)?;
    let collider = a
        .scene
        .collider(&model, a.max_input_mb, true)?
        .expect("a collider when always asked");
    let grasps = parse_grasp_file(&read_input(&a.grasps, a.max_input_mb)?)
        .map_err(|e| format!("{}: {e}", a.grasps.display()))?;
    let answers = read_input(&a.answers, a.max_input_mb)?;
    let tolerances = graspik::Tolerances::default();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut bad = 0usize;
    for (i, line) in answers.lines().filter(|l| !l.trim().is_empty()).enumerate() {
        let judged = (|| -> Result<CheckLine, String> {
            let v = graspik::json::parse_strict(line).map_err(|e| e.to_string())?;
            let joints: Vec<f32> = v
                .get("joints")
                .and_then(|j| j.as_array())
                .ok_or("no \"joints\" array")?
                .iter()
                .enumerate()
                .map(|(j, x)| {
                    x.as_f64()
                        .map(|x| x as f32)
                        .ok_or(format!("joints[{j}] is not a number"))
                })
                .collect::<Result<_, _>>()?;
            let q = model.from_units(&joints);
            model.check_joints(&q, 1e-4).map_err(|e| e.to_string())?;
            let grasp = match grasps.get(i) {
                Some(Ok(g)) => g.clone(),
                Some(Err(e)) => return Err(format!("its grasp: {e}")),
                None => return Err(format!("the grasp file has {} grasps", grasps.len())),
            };
            grasp.check_for(&model).map_err(|e| e.to_string())?;
            let mut sol = graspik::Solution::judge(&model, grasp.targets(), q, 0, 0, &tolerances);
            let env =
                graspik::collision::Environment::new(collider.clone(), grasp.object().cloned());
            graspik::solver::judge_collisions(&model, &env, &mut sol);
            Ok(CheckLine {
                found: sol.found,
                objective: sol.objective,
                clearance_mm: sol.clearance_mm,
                closest: sol.closest,
                ended: (sol.ended == graspik::solver::Ending::Collision).then_some("collision"),
            })
        })();
        let text = match judged {
            Ok(l) => serde_json::to_string(&l).map_err(|e| e.to_string())?,
            Err(e) => {
                bad += 1;
                eprintln!("answer {i}: {e}");
                serde_json::json!({"found": false, "error": {"at": format!("answers[{i}]"), "message": e}}).to_string()
            }
        };
        writeln!(out, "{text}").map_err(|e| output_failure("stdout", &e))?;
    }
    Ok(if bad == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
