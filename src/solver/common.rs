//! The vocabulary every solver shares (Section IV): where a solve starts, the tolerances of its
//! success and retrial tests, where it stands, and the answer with its per-finger errors, judged
//! by a fresh forward kinematics.

use serde::{Deserialize, Serialize};

use super::metric;
use super::sampling::halton;
use crate::collision::Environment;
use crate::error::{Error, Result};
use crate::kinematics::{HandArm, Pose, Slack};

/// The largest L accepted (mm): beyond any robot; larger values only hide position errors.
pub const MAX_WEIGHT_L_MM: f32 = 1.0e6;
/// The smallest L accepted (mm): 1/L² must stay finite in f32 (L = 10⁻²⁰ made it infinite and
/// the objective NaN); a micrometre is far below any fingertip's tolerance.
pub const MIN_WEIGHT_L_MM: f32 = 1.0e-3;
/// The smallest ε accepted: f32 keeps it (not rounded to 0), and F converges to it.
pub const MIN_EPSILON: f32 = 1.0e-12;
/// The largest ε accepted. F = 1 is already an error of L mm or about 37° per fingertip: a
/// larger ε would let "found" mean nothing.
pub const MAX_EPSILON: f32 = 1.0;
/// The largest δ accepted (a relative decrement).
pub const MAX_DELTA: f32 = 1.0e3;
/// The largest iteration budget accepted: about five minutes of the paper's method.
pub const MAX_ITERATIONS: u32 = 100_000_000;

/// The tolerances of Section IV that every solver shares: the metric's L, the success test ε,
/// the retrial test δ and the iteration budget I_max. `Default` is the paper's Section V.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Tolerances {
    /// L (mm): weighs translation against rotation in eq. (2). Paper: 80.
    pub weight_l: f32,
    /// ε: found when the mean fingertip objective F is below it. Paper: 1e-5.
    pub epsilon: f32,
    /// δ: a retrial when the relative decrement of F over ten iterations is below it. Paper: 0.01.
    pub delta: f32,
    /// I_max: iterations in all, over every trial. Paper: 25,000.
    pub max_iterations: u32,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            weight_l: 80.0,
            epsilon: 1e-5,
            delta: 0.01,
            max_iterations: 25_000,
        }
    }
}

impl Tolerances {
    /// Checks every value's domain: L in [10⁻³, 10⁶] mm, ε in [10⁻¹², 1], δ in [0, 10³],
    /// I_max in [1, 10⁸]. The error names the field.
    pub fn validate(&self) -> Result<()> {
        let within = |v: f32, lo_open: bool, lo: f32, hi: f32| {
            v.is_finite() && (if lo_open { v > lo } else { v >= lo }) && v <= hi
        };
        if !within(self.weight_l, false, MIN_WEIGHT_L_MM, MAX_WEIGHT_L_MM) {
            return Err(Error::params(
                "weight_l",
                format!(
                    "L must be a number of mm in [{MIN_WEIGHT_L_MM:.0e}, {MAX_WEIGHT_L_MM:.0e}], got {}",
                    self.weight_l
                ),
            ));
        }
        if !within(self.epsilon, false, MIN_EPSILON, MAX_EPSILON) {
            return Err(Error::params(
                "epsilon",
                format!(
                    "ε must be in [{MIN_EPSILON:.0e}, {MAX_EPSILON}], got {}",
                    self.epsilon
                ),
            ));
        }
        if !within(self.delta, false, 0.0, MAX_DELTA) {
            return Err(Error::params(
                "delta",
                format!("δ must be in [0, {MAX_DELTA}], got {}", self.delta),
            ));
        }
        if !(1..=MAX_ITERATIONS).contains(&self.max_iterations) {
            return Err(Error::params(
                "max_iterations",
                format!(
                    "I_max must be a whole number from 1 to {MAX_ITERATIONS}, got {}",
                    self.max_iterations
                ),
            ));
        }
        Ok(())
    }

    /// How far one of `fingers` fingertip frames may be from its target in a found answer: the
    /// mean objective below ε allows one fingertip `Δ²/L² < K·ε` and `(π²/4)·4·sin²(φ/2) < K·ε`
    /// (rounded up).
    #[must_use]
    pub fn slack(&self, fingers: usize) -> Slack {
        let root = libm::sqrtf(fingers as f32 * self.epsilon) * 1.001;
        Slack {
            position_mm: self.weight_l * root,
            chord: root * 2.0 / std::f32::consts::PI,
        }
    }

    /// 1/L² (mm⁻²), the weight of the position term of the objective.
    #[must_use]
    pub fn inv_l2(&self) -> f32 {
        1.0 / (self.weight_l * self.weight_l)
    }
}

/// Where the first trial starts.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Start {
    /// The first point of the start sequence (arm from Halton, fingers at mid-range).
    #[default]
    Sequence,
    /// A given configuration (radians, inside the limits): a warm start, e.g. the previous
    /// configuration of a path. Retrials still use the sequence.
    From(Vec<f32>),
}

impl Start {
    /// The first trial's configuration: the sequence's first point, or the given one, checked
    /// (length, finite, inside the limits up to rounding; errors at `start.joints[i]`) and
    /// clamped into the limits.
    pub fn configuration(self, model: &HandArm) -> Result<Vec<f32>> {
        match self {
            Start::Sequence => Ok(start_configuration(model, 1)),
            Start::From(mut q) => {
                model
                    .check_joints(&q, 1e-6)
                    .map_err(|e| e.within("start"))?;
                for (i, v) in q.iter_mut().enumerate() {
                    let (lo, hi) = model.limits(i);
                    *v = v.clamp(lo, hi);
                }
                Ok(q)
            }
        }
    }
}

/// StartConfiguration (Section IV-A): arm joints from point `index` of the Halton sequence
/// scaled to their ranges, fingers at mid-range. Index 1 is the default start; trial t ≥ 1
/// (the t-th retrial) starts from point t + 1.
///
/// A hand on a fixed base has no arm joints to restart: from index 2 on, its fingers' real
/// joints (not the virtual contact joints) take point `index − 1` of the Halton sequence over
/// each finger's own joints instead, so that its retrials try other finger postures.
#[must_use]
pub fn start_configuration(model: &HandArm, index: u64) -> Vec<f32> {
    let mut q = model.mid_configuration();
    let scale = |q: &mut [f32], i: usize, x: f64| {
        let (lo, hi) = model.limits(i);
        q[i] = (lo + (hi - lo) * x as f32).clamp(lo, hi);
    };
    for (j, x) in halton(index, model.arm_dof()).enumerate() {
        scale(&mut q, j, x);
    }
    if model.arm_dof() == 0 && index > 1 {
        for (k, f) in model.fingers().iter().enumerate() {
            let start = model.finger_start(k);
            let real: Vec<usize> = (start..start + f.joints.len())
                .filter(|&i| !model.is_virtual(i))
                .collect();
            for (x, &i) in halton(index - 1, real.len()).zip(&real) {
                scale(&mut q, i, x);
            }
        }
    }
    q
}

/// Where a solve stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Neither converged nor out of iterations.
    Running,
    /// F < ε, checked by forward kinematics of the configuration.
    Found,
    /// I_max iterations without reaching ε.
    NotFound,
}

impl Status {
    /// `running`, `found` or `not_found`: the word used in records and in JavaScript.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Status::Running => "running",
            Status::Found => "found",
            Status::NotFound => "not_found",
        }
    }
}

/// Fingertip error of a configuration against a grasp, by forward kinematics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FingerError {
    /// Distance between the fingertip and its target (mm).
    pub position_mm: f32,
    /// Exact rotation angle between them, eq. (8) (degrees).
    pub angle_deg: f32,
    /// The finger's objective F_k, eq. (13).
    pub objective: f32,
}

/// What ended a solve.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Ending {
    /// F < ε: found.
    #[default]
    Converged,
    /// I_max iterations without reaching ε.
    Iterations,
    /// The wall-clock budget ran out first.
    Time,
    /// The grasp breaks the model's reach bounds: no configuration reaches it (the reason
    /// names the fingers, the distance and the bound).
    Unreachable(String),
    /// Stopped before the end (a solution asked for while the solver still runs).
    Running,
    /// The fingertips meet ε but a checked pair of the scene collides (closer than the
    /// collision tolerance): not found.
    Collision,
    /// In a scene, the fast solver gave up: its last retrials lowered the best score by less
    /// than 1% ([`super::FastParams::give_up_after`]).
    Stalled,
}

impl Ending {
    /// `converged`, `iterations`, `time`, `unreachable`, `running`, `collision` or `stalled`.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Ending::Converged => "converged",
            Ending::Iterations => "iterations",
            Ending::Time => "time",
            Ending::Unreachable(_) => "unreachable",
            Ending::Running => "running",
            Ending::Collision => "collision",
            Ending::Stalled => "stalled",
        }
    }

    /// The reason of an unreachable grasp.
    #[must_use]
    pub fn reason(&self) -> Option<&str> {
        match self {
            Ending::Unreachable(r) => Some(r),
            _ => None,
        }
    }
}

/// The answer of a solve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Solution {
    /// Whether the forward kinematics of `joints` meets ε.
    pub found: bool,
    /// What ended the solve: `Converged` exactly when `found`.
    pub ended: Ending,
    /// The configuration (radians), always inside the limits: the converged one, or when not
    /// found the best one seen.
    pub joints: Vec<f32>,
    /// Iterations used, over all trials.
    pub iterations: u32,
    /// Retrials made (new starts after the first).
    pub retrials: u32,
    /// Mean objective F of `joints`.
    pub objective: f32,
    /// Per-finger errors of `joints`.
    pub fingers: Vec<FingerError>,
    /// With a scene or object: the smallest signed distance (mm) over the checked pairs at
    /// `joints` (negative: penetration), by a fresh forward kinematics.
    pub clearance_mm: Option<f32>,
    /// With a scene or object: the closest pair, `[link, obstacle or link]`.
    pub closest: Option<[String; 2]>,
}

impl Solution {
    /// The answer for `joints`, judged by a fresh forward kinematics: `found` only when they
    /// are inside the limits and their mean objective F (with the tolerances' L) is below ε.
    #[must_use]
    pub fn judge(
        model: &HandArm,
        targets: &[Pose],
        joints: Vec<f32>,
        iterations: u32,
        retrials: u32,
        tolerances: &Tolerances,
    ) -> Solution {
        let fingers = finger_errors(model, targets, &joints, tolerances.weight_l);
        let objective = fingers.iter().map(|e| e.objective).sum::<f32>() / fingers.len() as f32;
        let found = objective < tolerances.epsilon && model.check_joints(&joints, 0.0).is_ok();
        Solution {
            found,
            ended: if found {
                Ending::Converged
            } else if iterations >= tolerances.max_iterations {
                Ending::Iterations
            } else {
                Ending::Running
            },
            joints,
            iterations,
            retrials,
            objective,
            fingers,
            clearance_mm: None,
            closest: None,
        }
    }
}

/// Judges `sol` against `env` too: its clearance and closest pair by a fresh forward
/// kinematics of its joints, and not found (`ended: Collision`) when the fingertips met ε but
/// a checked pair is closer than the tolerance allows.
pub fn judge_collisions(model: &HandArm, env: &Environment, sol: &mut Solution) {
    let c = env.clearance(&model.forward(&sol.joints));
    sol.clearance_mm = c.min_mm.is_finite().then_some(c.min_mm);
    sol.closest = c.closest;
    if sol.found && c.min_mm < env.tolerances().required_mm() {
        sol.found = false;
        sol.ended = Ending::Collision;
    }
}

/// Fingertip errors of configuration `q` against the targets, by forward kinematics.
#[must_use]
pub fn finger_errors(
    model: &HandArm,
    targets: &[Pose],
    q: &[f32],
    weight_l: f32,
) -> Vec<FingerError> {
    let inv_l2 = 1.0 / (weight_l * weight_l);
    let frames = model.forward(q);
    targets
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let tip = frames.tip(k);
            FingerError {
                position_mm: metric::position_error(tip, t),
                angle_deg: metric::angle(tip, t).to_degrees(),
                objective: metric::objective(tip, t, inv_l2),
            }
        })
        .collect()
}

/// An iterative inverse-kinematics solve of one grasp, one iteration at a time.
///
/// What the paper's method ([`super::PaperSolver`]) and the baseline ([`super::DlsSolver`]) have in common:
/// iterations counted over all trials, retrials, a current configuration and objective, and an
/// answer judged by forward kinematics.
pub trait IkSolver {
    /// Runs one iteration; does nothing once the status is no longer [`Status::Running`].
    /// Returns the status after it.
    fn step(&mut self) -> Status;
    /// Where the solve stands.
    fn status(&self) -> Status;
    /// Iterations done, over all trials.
    fn iterations(&self) -> u32;
    /// Retrials made (trials after the first).
    fn retrials(&self) -> u32;
    /// The current configuration (radians).
    fn joints(&self) -> &[f32];
    /// Mean objective F of the current configuration.
    fn objective(&self) -> f32;
    /// The answer so far: the current configuration when found, otherwise the best one seen,
    /// judged by a fresh forward kinematics.
    fn solution(&self) -> Solution;
    /// What the last step did, for the fast solver ([`super::FastSolver::last_step`]); `None`
    /// for the other methods.
    fn fast_step(&self) -> Option<&super::FastStep> {
        None
    }
    /// Steps until found or out of iterations, and answers.
    fn run(&mut self) -> Solution {
        while self.status() == Status::Running {
            self.step();
        }
        self.solution()
    }

    /// Steps until found, out of iterations or past `deadline` (checked every
    /// [`DEADLINE_STRIDE`] iterations), and answers; a solve the clock ended says so
    /// (`ended: Time`).
    fn run_until(&mut self, deadline: Option<&Deadline>) -> Solution {
        let Some(deadline) = deadline else {
            return self.run();
        };
        let mut n = 0u32;
        while self.status() == Status::Running {
            self.step();
            n += 1;
            if n % DEADLINE_STRIDE == 0 && deadline.passed() {
                let mut s = self.solution();
                if !s.found {
                    s.ended = Ending::Time;
                }
                return s;
            }
        }
        self.solution()
    }
}

/// Iterations between two looks at the clock (a few tens of microseconds of any solver).
pub const DEADLINE_STRIDE: u32 = 8;

/// The largest time budget accepted (ms): about three hours.
pub const MAX_BUDGET_MS: f64 = 1.0e7;

/// A wall-clock budget: a clock (ms, any origin) and when the budget ends on it. The core reads
/// no clock of its own: natively [`system_clock_ms`], in the browser the page's.
#[derive(Clone, Copy, Debug)]
pub struct Deadline {
    clock: fn() -> f64,
    until_ms: f64,
}

impl Deadline {
    /// A budget of `budget_ms` from now on `clock`; the error names `budget_ms` unless it is
    /// a number of ms in (0, 10⁷].
    pub fn after_ms(budget_ms: f64, clock: fn() -> f64) -> Result<Deadline> {
        if !(budget_ms.is_finite() && budget_ms > 0.0 && budget_ms <= MAX_BUDGET_MS) {
            return Err(Error::params(
                "budget_ms",
                format!("the time budget must be a number of ms in (0, {MAX_BUDGET_MS:.0e}], got {budget_ms}"),
            ));
        }
        Ok(Deadline {
            clock,
            until_ms: clock() + budget_ms,
        })
    }

    /// Whether the budget has run out.
    #[must_use]
    pub fn passed(&self) -> bool {
        (self.clock)() >= self.until_ms
    }
}

/// Milliseconds since the first call, from the operating system's monotonic clock (native
/// targets; on wasm32 the caller passes the page's clock).
#[cfg(not(target_arch = "wasm32"))]
#[must_use]
pub fn system_clock_ms() -> f64 {
    static ORIGIN: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    ORIGIN
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_secs_f64()
        * 1e3
}
