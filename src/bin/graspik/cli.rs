//! Argument parsing (clap) and the shared choices: model, limits, solvers.

use std::path::PathBuf;
use std::sync::Arc;

use clap::{Args, ValueEnum};
use graspik::collision::{Collider, CollisionTolerances, Scene};
use graspik::solver::{DlsParams, FastParams};
use graspik::{HandArm, LimitMode, Method, Params, SolverConfig, Tolerances};

/// How a URDF is imported (`--urdf`, or `--model` given a `.urdf`).
#[derive(Args, Debug, Clone, Default)]
pub struct RobotArgs {
    /// A hand URDF to mount on the arm (with --at and --mount).
    #[arg(long, value_name = "HAND.urdf")]
    pub attach: Option<PathBuf>,
    /// The arm link the hand is mounted on.
    #[arg(long, value_name = "LINK", requires = "attach")]
    pub at: Option<String>,
    /// The hand root's pose in that link's frame: mm and degrees, URDF's roll-pitch-yaw
    /// (identity when absent).
    #[arg(
        long,
        value_name = "X,Y,Z,ROLL,PITCH,YAW",
        requires = "attach",
        allow_hyphen_values = true
    )]
    pub mount: Option<String>,
    /// The fingertip links, in finger order (default: the leaf links with a joint of their
    /// own).
    #[arg(long, value_name = "LINK,LINK,...", value_delimiter = ',')]
    pub tips: Vec<String>,
    /// The link the model starts at (default: the URDF's root link).
    #[arg(long, value_name = "LINK")]
    pub root: Option<String>,
    /// Range of continuous joints: [-DEG, +DEG] (default 180).
    #[arg(long, value_name = "DEG")]
    pub continuous_range: Option<f64>,
    /// Where `package://NAME/...` mesh paths point: DIR/... (or DIR/NAME/...).
    #[arg(long, value_name = "DIR")]
    pub package_dir: Option<PathBuf>,
    /// Target the tip links' frames even where they have a collision sphere (no virtual
    /// contact joints).
    #[arg(long)]
    pub tip_frames: bool,
    /// The radius (mm) of the capsules a link without `<collision>` gets, from its origin to
    /// each child joint's origin (default 45).
    #[arg(long, value_name = "MM")]
    pub link_radius: Option<f64>,
}

impl RobotArgs {
    fn given(&self) -> Option<&'static str> {
        if self.attach.is_some() {
            Some("--attach")
        } else if !self.tips.is_empty() {
            Some("--tips")
        } else if self.root.is_some() {
            Some("--root")
        } else if self.continuous_range.is_some() {
            Some("--continuous-range")
        } else if self.package_dir.is_some() {
            Some("--package-dir")
        } else if self.tip_frames {
            Some("--tip-frames")
        } else if self.link_radius.is_some() {
            Some("--link-radius")
        } else {
            None
        }
    }
}

/// `--limits`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LimitsArg {
    /// The exact constrained minimum of each joint's objective.
    Exact,
    /// The paper's clamp of the principal value, eqs. (19)–(20).
    Paper,
    /// Both, side by side (validate only).
    Both,
}

impl LimitsArg {
    /// The modes to run.
    pub fn modes(self) -> Vec<LimitMode> {
        match self {
            LimitsArg::Exact => vec![LimitMode::Exact],
            LimitsArg::Paper => vec![LimitMode::Paper],
            LimitsArg::Both => vec![LimitMode::Exact, LimitMode::Paper],
        }
    }
}

/// `--solver`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SolverArg {
    /// The fast solver: bounded LM raced over starts fitted to the grasp (the default).
    Fast,
    /// The paper's single-joint method.
    Paper,
    /// Damped least squares (Levenberg–Marquardt) baseline.
    Dls,
    /// The paper's method and DLS, on the same grasps.
    Both,
    /// All three, on the same grasps.
    All,
}

impl SolverArg {
    /// The methods to run.
    pub fn methods(self) -> Vec<Method> {
        match self {
            SolverArg::Fast => vec![Method::Fast],
            SolverArg::Paper => vec![Method::Paper],
            SolverArg::Dls => vec![Method::Dls],
            SolverArg::Both => vec![Method::Paper, Method::Dls],
            SolverArg::All => Method::ALL.to_vec(),
        }
    }
}

/// Options shared by every command that solves.
#[derive(Args, Debug, Clone)]
pub struct SolveOptions {
    /// The model: `rx90-mai` (the paper's appendix), a model JSON file (mm, degrees) or a
    /// `.urdf` (imported with the URDF flags below).
    #[arg(long, default_value = "rx90-mai")]
    pub model: String,
    #[command(flatten)]
    pub robot: RobotArgs,
    /// I_max of the paper's method (iterations over all trials).
    #[arg(long, default_value_t = Params::default().tolerances.max_iterations)]
    pub max_iterations: u32,
    /// Iteration budget of the DLS baseline (about the same time as the paper's I_max).
    #[arg(long, default_value_t = DlsParams::default().tolerances.max_iterations)]
    pub dls_max_iterations: u32,
    /// Iteration budget of the fast solver (LM iterations over all its starts).
    #[arg(long, default_value_t = FastParams::default().tolerances.max_iterations)]
    pub fast_max_iterations: u32,
    /// In a scene: retrials in a row that lower the fast solver's best score by less than 1%
    /// before it gives up (`"ended": "stalled"`); 0: only its iteration budget ends it.
    #[arg(long, value_name = "N", default_value_t = FastParams::default().give_up_after)]
    pub fast_give_up_after: u32,
    /// Iterations after which a grasp the fast solver has not found is tested by the
    /// rigid-palm certificate (`"ended": "unreachable"` when it proves so); 0: never.
    #[arg(long, value_name = "N", default_value_t = FastParams::default().certify_after)]
    pub fast_certify_after: u32,
    /// Whether a grasp the rigid palm leaves undecided is searched again with each fingertip
    /// coupled to its contact normal (more proofs, up to tens of ms each; `false` for fast maps
    /// with a small budget).
    #[arg(long, value_name = "BOOL", default_value_t = FastParams::default().certify_normals, action = clap::ArgAction::Set)]
    pub fast_certify_normals: bool,
    /// Whether a grasp the rigid palm's searches leave open is searched once more against each
    /// finger's voxel table of its real workspace (more proofs; the tables take 0.7-0.8 s a
    /// MA-I finger, more for larger hands, to build on first use).
    #[arg(long, value_name = "BOOL", default_value_t = FastParams::default().certify_workspaces, action = clap::ArgAction::Set)]
    pub fast_certify_workspaces: bool,
    /// Wall-clock budget of each solve (ms), beside the iteration budgets: a solve that runs
    /// out of it answers "not found" with `"ended": "time"`.
    #[arg(long, value_name = "MS")]
    pub budget_ms: Option<f64>,
    /// Threads solving grasps in parallel (0: one per core). Answers keep the input's order
    /// and are the same as with one thread.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// The largest input file read (MiB).
    #[arg(long, default_value_t = DEFAULT_MAX_INPUT_MB, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub max_input_mb: u64,
    #[command(flatten)]
    pub scene: SceneArgs,
}

/// The scene a solve must stay clear of.
#[derive(Args, Debug, Clone, Default)]
pub struct SceneArgs {
    /// A scene file (`{"obstacles": [...], "allow": [[link, obstacle], ...]}`, mm, degrees):
    /// answers are found only when no checked pair (the robot against the obstacles, the
    /// grasps' objects and itself) penetrates by more than --penetration-mm.
    #[arg(long, value_name = "SCENE.json")]
    pub scene: Option<PathBuf>,
    /// The penetration tolerated by a collision-free answer (mm).
    #[arg(long, value_name = "MM", default_value_t = 1.0)]
    pub penetration_mm: f32,
    /// The clearance asked of a collision-free answer (mm).
    #[arg(long, value_name = "MM", default_value_t = 0.0)]
    pub clearance_mm: f32,
}

impl SceneArgs {
    /// The collider of `model` in the scene, if one is given; without one, a collider of
    /// an empty scene (self-collision and grasps' objects) when `always`.
    pub fn collider(
        &self,
        model: &HandArm,
        max_mb: u64,
        always: bool,
    ) -> Result<Option<Arc<Collider>>, String> {
        let tolerances = CollisionTolerances {
            penetration_mm: self.penetration_mm,
            clearance_mm: self.clearance_mm,
        };
        tolerances
            .validate()
            .map_err(|e| format!("{e} (--penetration-mm, --clearance-mm)"))?;
        let Some(path) = &self.scene else {
            if !always {
                return Ok(None);
            }
            let c =
                Collider::new(model, Scene::default(), tolerances).map_err(|e| e.to_string())?;
            return Ok(Some(Arc::new(c)));
        };
        let text = read_input(path, max_mb).map_err(|e| format!("scene: {e}"))?;
        let scene = Scene::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let c = Collider::new(model, scene, tolerances)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Some(Arc::new(c)))
    }
}

/// One solver configuration of a run: a method and its parameters, and the time budget.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Runner {
    /// The method and its parameters.
    pub config: SolverConfig,
    /// Wall-clock budget of each solve (ms).
    pub budget_ms: Option<f64>,
}

impl Runner {
    /// Solves `grasp` from `start` within the budget (the system clock).
    pub fn solve(
        &self,
        model: &HandArm,
        grasp: &graspik::Grasp,
        start: graspik::Start,
    ) -> graspik::Result<graspik::Solution> {
        self.config
            .solve_within(model, grasp, start, self.deadline()?.as_ref())
    }

    /// The deadline of one solve under `--budget-ms`, from now.
    fn deadline(&self) -> graspik::Result<Option<graspik::solver::Deadline>> {
        self.budget_ms
            .map(|ms| graspik::solver::Deadline::after_ms(ms, graspik::solver::system_clock_ms))
            .transpose()
    }

    /// [`Runner::solve`] in `collider`'s scene (with the grasp's object).
    pub fn solve_in(
        &self,
        model: &HandArm,
        grasp: &graspik::Grasp,
        start: graspik::Start,
        collider: &Arc<Collider>,
    ) -> graspik::Result<graspik::Solution> {
        self.config.solve_in(
            model,
            grasp,
            start,
            Some(collider),
            self.deadline()?.as_ref(),
        )
    }
}

/// A pool of `threads` threads (0: one per core) for batches of solves.
pub fn pool(threads: usize) -> Result<rayon::ThreadPool, String> {
    if threads > 1024 {
        return Err(format!("--threads must be from 0 to 1024, got {threads}"));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("cannot start {threads} threads: {e}"))
}

impl Runner {
    /// `paper/exact`, `paper/clamp`, `dls`.
    pub fn label(&self) -> String {
        match self.limits() {
            Some(l) => format!("{}/{l}", self.method().name()),
            None => self.method().name().to_string(),
        }
    }

    /// Which method.
    pub fn method(&self) -> Method {
        self.config.method()
    }

    /// The limit mode, for the paper's method only.
    pub fn limits(&self) -> Option<&'static str> {
        match &self.config {
            SolverConfig::Paper(p) => Some(limits_name(p.limits)),
            SolverConfig::Dls(_) | SolverConfig::Fast(_) => None,
        }
    }
}

/// `exact` or `clamp`.
pub fn limits_name(mode: LimitMode) -> &'static str {
    match mode {
        LimitMode::Exact => "exact",
        LimitMode::Paper => "clamp",
    }
}

/// Every (method, limit mode) pair asked for; DLS once whatever the limits.
pub fn runners(
    opts: &SolveOptions,
    solver: SolverArg,
    limits: LimitsArg,
) -> Result<Vec<Runner>, String> {
    let paper = Tolerances {
        max_iterations: opts.max_iterations,
        ..Tolerances::default()
    };
    paper
        .validate()
        .map_err(|e| format!("{e} (--max-iterations)"))?;
    let dls = Tolerances {
        max_iterations: opts.dls_max_iterations,
        ..Tolerances::default()
    };
    dls.validate()
        .map_err(|e| format!("{e} (--dls-max-iterations)"))?;
    let fast = Tolerances {
        max_iterations: opts.fast_max_iterations,
        ..Tolerances::default()
    };
    fast.validate()
        .map_err(|e| format!("{e} (--fast-max-iterations)"))?;
    if let Some(ms) = opts.budget_ms {
        graspik::solver::Deadline::after_ms(ms, graspik::solver::system_clock_ms)
            .map_err(|e| format!("{e} (--budget-ms)"))?;
    }
    let budget_ms = opts.budget_ms;
    let mut out = Vec::new();
    for method in solver.methods() {
        match method {
            Method::Paper => {
                for mode in limits.modes() {
                    out.push(Runner {
                        config: method.config(paper, mode),
                        budget_ms,
                    });
                }
            }
            Method::Dls => out.push(Runner {
                config: method.config(dls, LimitMode::Exact),
                budget_ms,
            }),
            Method::Fast => out.push(Runner {
                config: method
                    .config(fast, LimitMode::Exact)
                    .with_give_up_after(opts.fast_give_up_after)
                    .with_certify_after(opts.fast_certify_after)
                    .with_certify_normals(opts.fast_certify_normals)
                    .with_certify_workspaces(opts.fast_certify_workspaces),
                budget_ms,
            }),
        }
    }
    Ok(out)
}

/// The default bound on an input file (MiB): far beyond any model or grasp file a person
/// writes, small enough that `/dev/urandom` given as a file ends at once.
pub const DEFAULT_MAX_INPUT_MB: u64 = 64;

/// Reads a text file (`-`: stdin) of at most `max_mb` MiB; the error names the file.
pub fn read_input(path: &std::path::Path, max_mb: u64) -> Result<String, String> {
    use std::io::Read as _;
    let max = max_mb.saturating_mul(1 << 20);
    let name = if path.as_os_str() == "-" {
        "stdin".to_string()
    } else {
        path.display().to_string()
    };
    let reader: Box<dyn std::io::Read> = if path.as_os_str() == "-" {
        Box::new(std::io::stdin())
    } else {
        Box::new(std::fs::File::open(path).map_err(|e| format!("cannot read {name}: {e}"))?)
    };
    let mut bytes = Vec::new();
    reader
        .take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {name}: {e}"))?;
    if bytes.len() as u64 > max {
        return Err(format!(
            "{name} is larger than {max_mb} MiB (--max-input-mb raises the bound)"
        ));
    }
    String::from_utf8(bytes).map_err(|e| format!("{name} is not UTF-8 text: {e}"))
}

/// Loads `--model` (a `.urdf` imported with `robot`).
pub fn load_model(spec: &str, robot: &RobotArgs) -> Result<HandArm, String> {
    load_model_within(spec, robot, DEFAULT_MAX_INPUT_MB)
}

/// Loads `--model`, its file at most `max_mb` MiB.
pub fn load_model_within(spec: &str, robot: &RobotArgs, max_mb: u64) -> Result<HandArm, String> {
    let path = PathBuf::from(spec);
    let is_urdf = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
    if is_urdf {
        return import_urdf(&path, robot, max_mb);
    }
    if let Some(flag) = robot.given() {
        return Err(format!(
            "{flag} applies to a URDF model (--model ROBOT.urdf or graspik model --urdf), not to {spec}"
        ));
    }
    if spec == "rx90-mai" {
        return Ok(graspik::rx90_mai());
    }
    let text = read_input(&path, max_mb).map_err(|e| format!("model file: {e}"))?;
    HandArm::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Parses `--mount X,Y,Z,ROLL,PITCH,YAW`.
fn parse_mount(text: &str) -> Result<([f64; 3], [f64; 3]), String> {
    let v: Vec<f64> = text
        .split(',')
        .enumerate()
        .map(|(i, x)| {
            x.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("--mount: value {} ({x:?}) is not a finite number", i + 1))
        })
        .collect::<Result<_, _>>()?;
    let [x, y, z, r, p, w] = v[..] else {
        return Err(format!(
            "--mount takes 6 numbers X,Y,Z,ROLL,PITCH,YAW (mm, degrees), got {}",
            v.len()
        ));
    };
    Ok(([x, y, z], [r, p, w]))
}

/// Imports a URDF (and a hand mounted on it) as the flags say.
pub fn import_urdf(
    path: &std::path::Path,
    robot: &RobotArgs,
    max_mb: u64,
) -> Result<HandArm, String> {
    use graspik::kinematics::urdf::{
        continuous_range_ok, from_urdf, from_urdf_mounted, Mount, UrdfOptions,
        MAX_CONTINUOUS_RANGE_DEG,
    };
    // Checked here too, so that the message names the flag rather than the file.
    if let Some(r) = robot.continuous_range.filter(|&r| !continuous_range_ok(r)) {
        return Err(format!(
            "--continuous-range must be in (0°, {MAX_CONTINUOUS_RANGE_DEG}°], got {r}"
        ));
    }
    let options = UrdfOptions {
        tips: robot.tips.iter().map(|t| t.trim().to_string()).collect(),
        root: robot.root.clone(),
        continuous_range_deg: robot.continuous_range.unwrap_or(180.0),
        contact_spheres: !robot.tip_frames,
        link_radius_mm: robot
            .link_radius
            .unwrap_or(graspik::kinematics::DEFAULT_LINK_RADIUS_MM),
        ..UrdfOptions::default()
    };
    let text = read_input(path, max_mb).map_err(|e| format!("URDF: {e}"))?;
    let mut options = options;
    let hand_text = match &robot.attach {
        Some(h) => Some((
            h,
            read_input(h, max_mb).map_err(|e| format!("hand URDF: {e}"))?,
        )),
        None => None,
    };
    // The STL files of `<collision>` meshes, for their covering spheres.
    for (file_path, urdf_text) in
        std::iter::once((path, &text)).chain(hand_text.as_ref().map(|(p, t)| (p.as_path(), t)))
    {
        let files = graspik::kinematics::urdf::collision_mesh_files(urdf_text)
            .map_err(|e| format!("{}: {e}", file_path.display()))?;
        for file in files {
            match collision_mesh(&file, file_path, robot.package_dir.as_deref(), max_mb) {
                Ok(vertices) => {
                    options.collision_meshes.insert(file, vertices);
                }
                Err(why) => eprintln!(
                    "note: collision mesh {file}: {why}; its link gets capsules (--link-radius) instead"
                ),
            }
        }
    }
    let mut spec = match &robot.attach {
        None => from_urdf(&text, &options).map_err(|e| format!("{}: {e}", path.display()))?,
        Some(hand_path) => {
            let at = robot
                .at
                .clone()
                .ok_or("--attach needs --at LINK: the arm link the hand is mounted on")?;
            let (xyz_mm, rpy_deg) = match &robot.mount {
                Some(m) => parse_mount(m)?,
                None => ([0.0; 3], [0.0; 3]),
            };
            let hand = &hand_text.as_ref().expect("read above").1;
            let mount = Mount {
                link: at,
                xyz_mm,
                rpy_deg,
            };
            from_urdf_mounted(&text, hand, &mount, &options)
                .map_err(|e| format!("{} + {}: {e}", path.display(), hand_path.display()))?
        }
    };
    if let Some(dir) = &robot.package_dir {
        resolve_meshes(&mut spec, dir);
    }
    spec.build().map_err(|e| format!("{}: {e}", path.display()))
}

/// The vertices of collision mesh `file` (as the URDF at `urdf` names it: relative to its
/// folder, absolute, or `package://NAME/rest` under `--package-dir`), read as STL.
fn collision_mesh(
    file: &str,
    urdf: &std::path::Path,
    package_dir: Option<&std::path::Path>,
    max_mb: u64,
) -> Result<Vec<[f32; 3]>, String> {
    let here = urdf.parent().unwrap_or(std::path::Path::new("."));
    let candidates: Vec<PathBuf> = match file.strip_prefix("package://") {
        Some(rest) => {
            let (package, inner) = rest.split_once('/').unwrap_or(("", rest));
            match package_dir {
                Some(dir) => vec![dir.join(inner), dir.join(package).join(inner)],
                None => return Err("a package:// path needs --package-dir".into()),
            }
        }
        None => {
            let plain = file.strip_prefix("file://").unwrap_or(file);
            vec![here.join(plain)]
        }
    };
    let found = candidates
        .iter()
        .find(|p| p.is_file())
        .ok_or_else(|| format!("not found (looked for {})", candidates[0].display()))?;
    let limit = max_mb.saturating_mul(1 << 20);
    let size = std::fs::metadata(found).map_err(|e| e.to_string())?.len();
    if size > limit {
        return Err(format!(
            "{} is {size} bytes, over --max-input-mb",
            found.display()
        ));
    }
    let bytes =
        std::fs::read(found).map_err(|e| format!("cannot read {}: {e}", found.display()))?;
    let mesh = graspik::demo::meshes::parse_stl(&found.display().to_string(), &bytes)
        .map_err(|e| e.to_string())?;
    Ok(mesh.positions)
}

/// Rewrites `package://NAME/rest` mesh names to `DIR/rest` (or `DIR/NAME/rest`, whichever
/// exists); names a missing file on stderr (the page draws a stick figure for it).
fn resolve_meshes(spec: &mut graspik::kinematics::TreeSpec, dir: &std::path::Path) {
    use graspik::kinematics::GeometrySpec;
    for link in &mut spec.links {
        for v in &mut link.visuals {
            if let GeometrySpec::Mesh { file, .. } = &mut v.geometry {
                let Some(rest) = file.strip_prefix("package://") else {
                    continue;
                };
                let (package, inner) = rest.split_once('/').unwrap_or(("", rest));
                let candidates = [dir.join(inner), dir.join(package).join(inner)];
                match candidates.iter().find(|p| p.is_file()) {
                    Some(p) => *file = p.display().to_string(),
                    None => eprintln!(
                        "note: link {}: mesh {file} not found under {}",
                        link.name,
                        dir.display()
                    ),
                }
            }
        }
    }
}

/// What ends a command before it is done.
#[derive(Debug)]
pub enum Failure {
    /// An error for the user: printed on stderr, exit status 2.
    Message(String),
    /// The reader of stdout went away (`graspik gen | head`): end quietly with the status of
    /// a process killed by SIGPIPE, 141.
    BrokenPipe,
}

impl From<String> for Failure {
    fn from(m: String) -> Self {
        Failure::Message(m)
    }
}

impl From<&str> for Failure {
    fn from(m: &str) -> Self {
        Failure::Message(m.to_string())
    }
}

/// An output error: a closed pipe ends quietly; anything else (a full disk) is an error that
/// names what could not be written.
pub fn output_failure(what: &str, e: &std::io::Error) -> Failure {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        Failure::BrokenPipe
    } else {
        Failure::Message(format!("cannot write {what}: {e}"))
    }
}

/// Writes one line to stdout (every line the command line prints goes through here).
pub fn out_line(args: std::fmt::Arguments) -> Result<(), Failure> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    out.write_fmt(args)
        .and_then(|()| out.write_all(b"\n"))
        .map_err(|e| output_failure("stdout", &e))
}

/// `println!` through [`out_line`]: `outln!(...)?`.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::out_line(format_args!($($arg)*))
    };
}
