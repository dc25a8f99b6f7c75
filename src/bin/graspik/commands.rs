//! The commands: the argument parser's top level (clap) and what each command runs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::cli::{
    import_urdf, load_model, output_failure, Failure, RobotArgs, DEFAULT_MAX_INPUT_MB,
};
use crate::{batch, bench, reach, validate};

/// Grasp inverse kinematics of the Stäubli RX90 + MA-I hand (Rosell et al. 2005).
#[derive(Parser, Debug)]
#[command(name = "graspik", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Reproduce the paper's Section V: random reachable grasps (default), warm-started paths
    /// (--paths) or unreachable grasps (--unreachable), for the paper's method and the baseline.
    Validate(validate::ValidateArgs),
    /// Solve every grasp of a JSON file; one JSON line per grasp on stdout, in order.
    Solve(batch::SolveArgs),
    /// Write a grasp file made by forward kinematics of random configurations.
    Gen(batch::GenArgs),
    /// Time per solve of the seeded random grasps (the native side of benches/wasm).
    Bench(bench::BenchArgs),
    /// Print a model as JSON (mm, degrees), validated: a template for your own hand-arm tree.
    Model(ModelArgs),
    /// The clearance of given configurations (answer lines, e.g. from another solver) in a
    /// scene: one JSON line per answer.
    Check(batch::CheckArgs),
    /// A reachability map: one grasp swept over object poses on a grid, every cell solved and
    /// classified (found, unreachable by the bounds, collides, not found), written as `.npz`.
    Reach(reach::ReachArgs),
}

/// `graspik model`.
#[derive(Debug, clap::Args)]
pub struct ModelArgs {
    /// The model: `rx90-mai`, a model JSON file (checked, then printed back) or a `.urdf`.
    #[arg(long, default_value = "rx90-mai")]
    pub model: String,
    /// A URDF robot (an arm, a whole hand-arm robot, or a hand) to import instead of
    /// `--model`; the JSON model (mm, degrees) is printed on stdout.
    #[arg(long, value_name = "ARM_OR_WHOLE.urdf")]
    pub urdf: Option<PathBuf>,
    #[command(flatten)]
    pub robot: RobotArgs,
}

/// Parses the command line and runs it. Errors go to stderr; never a panic on user input or
/// on output errors.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Validate(a) => validate::run(&a),
        Command::Solve(a) => batch::solve(&a),
        Command::Gen(a) => batch::gen(&a),
        Command::Reach(a) => reach::run(&a),
        Command::Bench(a) => bench::bench(&a),
        Command::Model(a) => model(&a),
        Command::Check(a) => batch::check(&a),
    };
    // What is still buffered must reach its reader too.
    let flushed = {
        use std::io::Write as _;
        std::io::stdout()
            .lock()
            .flush()
            .map_err(|e| output_failure("stdout", &e))
    };
    match result.and_then(|code| flushed.map(|()| code)) {
        Ok(code) => code,
        Err(Failure::BrokenPipe) => ExitCode::from(141),
        Err(Failure::Message(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
    }
}

/// `graspik model`: the model as JSON on stdout, a summary on stderr.
fn model(a: &ModelArgs) -> Result<ExitCode, Failure> {
    let m = match &a.urdf {
        Some(_) if a.model != "rx90-mai" => {
            return Err("give --urdf or --model, not both".into());
        }
        Some(path) => import_urdf(path, &a.robot, DEFAULT_MAX_INPUT_MB)?,
        None => load_model(&a.model, &a.robot)?,
    };
    crate::outln!("{}", m.to_json())?;
    eprintln!(
        "{}: {} arm joints, {} fingers, {} joints in all",
        if m.name().is_empty() {
            "model"
        } else {
            m.name()
        },
        m.arm_dof(),
        m.finger_count(),
        m.dof()
    );
    for f in m.fingers() {
        let contact = match f.contact {
            graspik::kinematics::Contact::Sphere { radius } => {
                format!("a contact frame on its {radius} mm sphere (3 virtual joints)")
            }
            graspik::kinematics::Contact::TipFrame => "its tip frame".to_string(),
        };
        eprintln!("  {}: {} joints, target {contact}", f.name, f.joints.len());
    }
    Ok(ExitCode::SUCCESS)
}
