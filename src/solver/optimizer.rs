//! The hand-arm inverse kinematics algorithm of Section IV, as a state machine.
//!
//! [`Solver::step`] runs one iteration of the pseudocode: OptimizeArm moves the one arm joint
//! whose optimum lowers the summed objective most, then every finger moves its one best joint;
//! every tenth iteration the relative decrement `(F_ant − F)/F` is compared with δ and, when it
//! is smaller, the arm restarts from the next point of a Halton sequence (fingers at mid-range).
//! [`Solver::run`] is the same code run to the end.

use std::borrow::Borrow;

use serde::Serialize;

use super::metric;
use super::objective::{Curve, Fingertip, Harmonic, LimitMode};
use super::sampling::halton;
use super::trials::Trials;
use crate::error::{Error, Result};
use crate::grasp::Grasp;
use crate::kinematics::{HandArm, Pose, TreeFrames};

/// Parameters of the method. `Default` is the paper's Section V.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Params {
    /// L (mm): weighs translation against rotation in eq. (2). Paper: 80.
    pub weight_l: f32,
    /// ε: stop when the mean fingertip objective F is below it. Paper: 1e-5.
    pub epsilon: f32,
    /// δ: restart when the relative decrement over ten iterations is below it. Paper: 0.01.
    pub delta: f32,
    /// I_max: iterations in all, over every trial. Paper: 25,000.
    pub max_iterations: u32,
    /// How a joint's optimum is kept inside its range.
    pub limits: LimitMode,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            weight_l: 80.0,
            epsilon: 1e-5,
            delta: 0.01,
            max_iterations: 25_000,
            limits: LimitMode::Exact,
        }
    }
}

impl Params {
    /// Checks every parameter's domain.
    pub fn validate(&self) -> Result<()> {
        if !(self.weight_l.is_finite() && self.weight_l > 0.0) {
            return Err(Error::params(
                "weight_l",
                format!("L must be a positive number of mm, got {}", self.weight_l),
            ));
        }
        if !(self.epsilon.is_finite() && self.epsilon > 0.0) {
            return Err(Error::params(
                "epsilon",
                format!("ε must be positive, got {}", self.epsilon),
            ));
        }
        if !(self.delta.is_finite() && self.delta >= 0.0) {
            return Err(Error::params(
                "delta",
                format!("δ must be zero or positive, got {}", self.delta),
            ));
        }
        if self.max_iterations == 0 {
            return Err(Error::params("max_iterations", "I_max must be at least 1"));
        }
        Ok(())
    }
}

/// Where the first trial starts.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Start {
    /// The first point of the start sequence (arm from Halton, fingers at mid-range).
    #[default]
    Sequence,
    /// A given configuration (radians, inside the limits): a warm start, e.g. the previous
    /// configuration of a path. Restarts still use the sequence.
    From(Vec<f32>),
}

impl Start {
    /// The first trial's configuration: the sequence's first point, or the given one, checked
    /// (length, finite, inside the limits up to rounding; errors at `start.joints[i]`) and
    /// clamped into the limits.
    pub(crate) fn configuration(self, model: &HandArm) -> Result<Vec<f32>> {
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

/// One joint moved by one iteration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct JointMove {
    /// Index in the joint vector (the 34-value layout for the preset).
    pub joint: usize,
    /// Value before (radians).
    pub from: f32,
    /// Value after (radians).
    pub to: f32,
    /// Objective before: the grasp's mean F for an arm move, the finger's F_k for a finger move.
    pub objective_before: f32,
    /// The same objective after the move, by forward kinematics.
    pub objective_after: f32,
    /// That objective along this joint, over its range, before the move (absolute θ).
    pub curve: Curve,
}

/// The relative-decrement test of an iteration that is a multiple of ten.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DecrementCheck {
    /// F ten iterations ago (`None` at the first check of a trial).
    pub previous: Option<f32>,
    /// `(F_ant − F)/F`, when there is an F_ant.
    pub relative: Option<f32>,
    /// Whether it was below δ.
    pub retry: bool,
}

/// What one iteration did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepReport {
    /// Iterations done so far, this one included (1-based).
    pub iteration: u32,
    /// Trial this iteration belonged to (0 = the first start).
    pub trial: u32,
    /// Mean objective F before the iteration.
    pub objective_before: f32,
    /// Mean objective F after it (before any restart).
    pub objective_after: f32,
    /// The arm joint moved.
    pub arm: JointMove,
    /// The joint each finger moved, in finger order.
    pub fingers: Vec<JointMove>,
    /// The relative-decrement test, on every tenth iteration.
    pub check: Option<DecrementCheck>,
    /// Whether the iteration ended with a retry: the configuration is now the next start.
    pub restarted: bool,
    /// Status after the iteration.
    pub status: Status,
}

/// Fingertip error of a configuration against a grasp, by forward kinematics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FingerError {
    /// Distance between the fingertip and its target (mm).
    pub position_mm: f32,
    /// Exact rotation angle between them, eq. (8) (degrees).
    pub angle_deg: f32,
    /// The finger's objective F_k.
    pub objective: f32,
}

/// The answer of a solve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Solution {
    /// Whether the forward kinematics of `joints` meets ε.
    pub found: bool,
    /// The configuration (radians), always inside the limits: the converged one, or when not
    /// found the best one seen.
    pub joints: Vec<f32>,
    /// Iterations used, over all trials.
    pub iterations: u32,
    /// Restarts made.
    pub retrials: u32,
    /// Mean objective F of `joints`.
    pub objective: f32,
    /// Per-finger errors of `joints`.
    pub fingers: Vec<FingerError>,
}

impl Solution {
    /// The answer for `joints`, judged by a fresh forward kinematics: `found` only when they
    /// are inside the limits and their mean objective F (with L = `weight_l`) is below `epsilon`.
    #[must_use]
    pub fn judge(
        model: &HandArm,
        targets: &[Pose],
        joints: Vec<f32>,
        iterations: u32,
        retrials: u32,
        weight_l: f32,
        epsilon: f32,
    ) -> Solution {
        let fingers = finger_errors(model, targets, &joints, weight_l);
        let objective = fingers.iter().map(|e| e.objective).sum::<f32>() / fingers.len() as f32;
        Solution {
            found: objective < epsilon && model.check_joints(&joints, 0.0).is_ok(),
            joints,
            iterations,
            retrials,
            objective,
            fingers,
        }
    }
}

/// Fingertip errors of configuration `q` against `grasp`, by forward kinematics.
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

/// The state of one solve, advanced one iteration at a time.
///
/// `M` is how the model is held: `&HandArm` for a one-off solve, `Rc<HandArm>` or `HandArm` for a
/// solver that outlives its caller's borrow (the browser demo).
#[derive(Clone, Debug)]
pub struct Solver<M: Borrow<HandArm>> {
    model: M,
    targets: Vec<Pose>,
    params: Params,
    inv_l2: f32,
    q: Vec<f32>,
    frames: TreeFrames,
    f_k: Vec<f32>,
    f: f32,
    trials: Trials,
    report: StepReport,
    /// Scratch: the fingertip terms of the arm step.
    tips: Vec<Fingertip>,
}

impl<M: Borrow<HandArm>> Solver<M> {
    /// Prepares a solve of `grasp` with `params` from `start`.
    pub fn new(model: M, grasp: &Grasp, params: Params, start: Start) -> Result<Self> {
        params.validate()?;
        let m: &HandArm = model.borrow();
        grasp.check_for(m)?;
        let q = start.configuration(m)?;
        let k = m.finger_count();
        let targets = grasp.targets().to_vec();
        let inv_l2 = 1.0 / (params.weight_l * params.weight_l);
        let mut frames = TreeFrames::default();
        let mut f_k = vec![0.0; k];
        let f = refresh(m, &q, &targets, inv_l2, &mut frames, &mut f_k);
        let trials = Trials::new(&q, f, params.epsilon, params.delta, params.max_iterations);
        Ok(Solver {
            targets,
            params,
            inv_l2,
            frames,
            f_k,
            f,
            report: StepReport {
                iteration: 0,
                trial: 0,
                objective_before: 0.0,
                objective_after: f,
                arm: JointMove::default(),
                fingers: Vec::with_capacity(k),
                check: None,
                restarted: false,
                status: trials.status(),
            },
            trials,
            tips: Vec::with_capacity(k),
            q,
            model,
        })
    }

    /// The model being solved.
    #[must_use]
    pub fn model(&self) -> &HandArm {
        self.model.borrow()
    }

    /// The parameters in use.
    #[must_use]
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The current configuration (radians).
    #[must_use]
    pub fn joints(&self) -> &[f32] {
        &self.q
    }

    /// The frames of the current configuration.
    #[must_use]
    pub fn frames(&self) -> &TreeFrames {
        &self.frames
    }

    /// The target frames.
    #[must_use]
    pub fn targets(&self) -> &[Pose] {
        &self.targets
    }

    /// Mean objective F of the current configuration.
    #[must_use]
    pub fn objective(&self) -> f32 {
        self.f
    }

    /// Per-finger objectives F_k of the current configuration.
    #[must_use]
    pub fn finger_objectives(&self) -> &[f32] {
        &self.f_k
    }

    /// Iterations done.
    #[must_use]
    pub fn iterations(&self) -> u32 {
        self.trials.iterations()
    }

    /// Restarts made.
    #[must_use]
    pub fn retrials(&self) -> u32 {
        self.trials.retrials()
    }

    /// Where the solve stands.
    #[must_use]
    pub fn status(&self) -> Status {
        self.trials.status()
    }

    /// What the last [`Solver::step`] did.
    #[must_use]
    pub fn last_step(&self) -> &StepReport {
        &self.report
    }

    /// Runs one iteration (OptimizeArm, then OptimizeFinger for every finger, then the tests).
    /// Does nothing once the status is no longer [`Status::Running`].
    pub fn step(&mut self) -> &StepReport {
        if self.trials.status() != Status::Running {
            return &self.report;
        }
        let model: &HandArm = self.model.borrow();
        let mode = self.params.limits;
        let kf = self.f_k.len() as f32;
        let before = self.f;

        // OptimizeArm: eq. (15)/(17) summed over the fingers; the best arm joint moves.
        self.tips.clear();
        for k in 0..self.targets.len() {
            self.tips.push(Fingertip::new(
                self.frames.tip(k),
                &self.targets[k],
                self.inv_l2,
            ));
        }
        let mut best: Option<(usize, f32, f32, Harmonic)> = None;
        for j in 0..model.arm_dof() {
            let mut h = Harmonic::default();
            for tip in &self.tips {
                h += tip.harmonic(&self.frames.arm[j]);
            }
            let (lo, hi) = model.limits(j);
            let (u, change) = h.best_step(self.q[j], lo, hi, mode);
            if best.is_none_or(|b| change < b.2) {
                best = Some((j, u, change, h));
            }
        }
        let (j, u, _, h) = best.expect("A ≥ 1");
        let (lo, hi) = model.limits(j);
        let from = self.q[j];
        let sum_before: f32 = self.f_k.iter().sum();
        let curve = h.absolute(from, sum_before);
        self.q[j] = (from + u).clamp(lo, hi);
        if self.q[j] != from {
            self.f = refresh(
                model,
                &self.q,
                &self.targets,
                self.inv_l2,
                &mut self.frames,
                &mut self.f_k,
            );
        }
        self.report.arm = JointMove {
            joint: j,
            from,
            to: self.q[j],
            objective_before: before,
            objective_after: self.f,
            curve: Curve {
                a: curve.a / kf,
                b: curve.b / kf,
                c: curve.c / kf,
            },
        };

        // OptimizeFinger for each finger: eq. (14), the best joint of that finger moves.
        self.report.fingers.clear();
        for k in 0..self.targets.len() {
            let start = model.finger_start(k);
            let n = model.fingers()[k].joints.len();
            let tip = Fingertip::new(self.frames.tip(k), &self.targets[k], self.inv_l2);
            let mut best: Option<(usize, f32, f32, Harmonic)> = None;
            for i in 0..n {
                let h = tip.harmonic(&self.frames.fingers[k][i]);
                let (lo, hi) = model.limits(start + i);
                let (u, change) = h.best_step(self.q[start + i], lo, hi, mode);
                if best.is_none_or(|b| change < b.2) {
                    best = Some((start + i, u, change, h));
                }
            }
            let (j, u, _, h) = best.expect("every finger has joints");
            let (lo, hi) = model.limits(j);
            let from = self.q[j];
            let fk_before = self.f_k[k];
            self.q[j] = (from + u).clamp(lo, hi);
            if self.q[j] != from {
                model.finger_forward_into(
                    &self.q,
                    k,
                    &self.frames.arm,
                    &mut self.frames.fingers[k],
                );
                self.f_k[k] = metric::objective(self.frames.tip(k), &self.targets[k], self.inv_l2);
            }
            self.report.fingers.push(JointMove {
                joint: j,
                from,
                to: self.q[j],
                objective_before: fk_before,
                objective_after: self.f_k[k],
                curve: h.absolute(from, fk_before),
            });
        }
        self.f = mean(&self.f_k);
        self.report.trial = self.trials.retrials();
        // Every tenth iteration the relative decrement test; then found, out of iterations,
        // or a retry from the next start.
        let (check, restart) = self.trials.end_iteration(&self.q, self.f, false);
        self.report.iteration = self.trials.iterations();
        self.report.objective_before = before;
        self.report.objective_after = self.f;
        self.report.check = check;
        self.report.restarted = restart;
        if restart {
            self.q = start_configuration(model, self.trials.next_start());
            self.f = refresh(
                model,
                &self.q,
                &self.targets,
                self.inv_l2,
                &mut self.frames,
                &mut self.f_k,
            );
        }
        self.report.status = self.trials.status();
        &self.report
    }

    /// Steps until found or out of iterations, and reports.
    pub fn run(&mut self) -> Solution {
        while self.trials.status() == Status::Running {
            self.step();
        }
        self.solution()
    }

    /// The answer so far: the current configuration when found, otherwise the best one seen.
    /// `found` is decided by a fresh forward kinematics of the returned joints.
    #[must_use]
    pub fn solution(&self) -> Solution {
        Solution::judge(
            self.model.borrow(),
            &self.targets,
            self.trials.answer(&self.q),
            self.trials.iterations(),
            self.trials.retrials(),
            self.params.weight_l,
            self.params.epsilon,
        )
    }
}

/// FK of the whole tree and every F_k; returns the mean F.
fn refresh(
    model: &HandArm,
    q: &[f32],
    targets: &[Pose],
    inv_l2: f32,
    frames: &mut TreeFrames,
    f_k: &mut [f32],
) -> f32 {
    model.forward_into(q, frames);
    for (k, f) in f_k.iter_mut().enumerate() {
        *f = metric::objective(frames.tip(k), &targets[k], inv_l2);
    }
    mean(f_k)
}

fn mean(v: &[f32]) -> f32 {
    v.iter().sum::<f32>() / v.len() as f32
}

/// StartConfiguration (Section IV-A): arm joints from point `index` of the Halton sequence
/// scaled to their ranges, fingers at mid-range. Index 1 is the default start.
#[must_use]
pub fn start_configuration(model: &HandArm, index: u64) -> Vec<f32> {
    let mut q = model.mid_configuration();
    for (j, x) in halton(index, model.arm_dof()).enumerate() {
        let (lo, hi) = model.limits(j);
        q[j] = (lo + (hi - lo) * x as f32).clamp(lo, hi);
    }
    q
}

/// Solves `grasp` with the paper's method: [`Solver`] run to the end.
pub fn solve(model: &HandArm, grasp: &Grasp, params: Params, start: Start) -> Result<Solution> {
    Ok(Solver::new(model, grasp, params, start)?.run())
}
