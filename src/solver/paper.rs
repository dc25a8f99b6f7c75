//! The hand-arm inverse kinematics algorithm of Section IV, as a state machine.
//!
//! Each iteration ([`PaperSolver`]'s [`IkSolver::step`]) is the paper's pseudocode:
//! [`OptimizeArm`](PaperSolver::optimize_arm) moves the one arm joint whose optimum lowers the
//! summed objective most, then [`OptimizeFinger`](PaperSolver::optimize_finger) moves the one
//! best joint of every finger, each move a [`move_joint`]; every tenth iteration the relative
//! decrement `(F_ant − F)/F` is compared with δ and, when it is smaller, a retrial starts the
//! arm from the next point of a Halton sequence (fingers at mid-range). [`solve`] runs it to
//! the end.

use std::borrow::Borrow;

use serde::{Deserialize, Serialize};

use super::common::{start_configuration, IkSolver, Solution, Start, Status, Tolerances};
use super::metric;
use super::objective::{Curve, Fingertip, Harmonic, LimitMode};
use super::retrials::{retrial_accessors, DecrementCheck, Retrials};
use crate::error::Result;
use crate::grasp::Grasp;
use crate::kinematics::{HandArm, Pose, TreeFrames};

/// Parameters of the paper's method: the shared [`Tolerances`] and how a joint's optimum is kept
/// inside its range. `Default` is the paper's Section V with the exact constrained minimum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Params {
    /// L, ε, δ, I_max.
    #[serde(flatten)]
    pub tolerances: Tolerances,
    /// How a joint's optimum is kept inside its range.
    pub limits: LimitMode,
}

impl Params {
    /// The paper's parameters with limit mode `limits`.
    #[must_use]
    pub fn with_limits(limits: LimitMode) -> Params {
        Params {
            limits,
            ..Params::default()
        }
    }

    /// Checks every parameter's domain ([`Tolerances::validate`]).
    pub fn validate(&self) -> Result<()> {
        self.tolerances.validate()
    }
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

/// What one iteration did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepReport {
    /// Iterations done so far, this one included (1-based).
    pub iteration: u32,
    /// Trial this iteration belonged to: 0 for the first start, t for the t-th retrial.
    pub trial: u32,
    /// Mean objective F before the iteration.
    pub objective_before: f32,
    /// Mean objective F after it (before any retrial).
    pub objective_after: f32,
    /// The arm joint moved (none when the model has no arm joints).
    pub arm: Option<JointMove>,
    /// The joint each finger moved, in finger order (none for a finger without joints).
    pub fingers: Vec<Option<JointMove>>,
    /// The relative-decrement test, on every tenth iteration.
    pub check: Option<DecrementCheck>,
    /// Whether the iteration ended with a retrial: the configuration is now the next start.
    pub retrial: bool,
    /// Status after the iteration.
    pub status: Status,
}

/// MoveJoint: the joint at `q` with objective curve `h` goes to the minimum of that curve over
/// its range `[lo, hi]`: eq. (18), `θ* = atan2(−b, −a)`, kept inside the range exactly or by the
/// paper's clamp, eqs. (19)–(20), as `mode` says. Returns the new value and the change of the
/// objective it brings (≤ 0 in the exact mode).
#[inline]
#[must_use]
pub fn move_joint(h: &Harmonic, q: f32, lo: f32, hi: f32, mode: LimitMode) -> (f32, f32) {
    let (u, change) = h.best_step(q, lo, hi, mode);
    ((q + u).clamp(lo, hi), change)
}

/// The state of one solve of the paper's method, advanced one iteration at a time
/// ([`IkSolver::step`]; [`PaperSolver::last_step`] tells what the iteration did).
///
/// `M` is how the model is held: `&HandArm` for a one-off solve, `Rc<HandArm>` or `HandArm` for a
/// solver that outlives its caller's borrow (the browser demo).
#[derive(Clone, Debug)]
pub struct PaperSolver<M: Borrow<HandArm>> {
    model: M,
    targets: Vec<Pose>,
    params: Params,
    inv_l2: f32,
    q: Vec<f32>,
    frames: TreeFrames,
    f_k: Vec<f32>,
    f: f32,
    retrials: Retrials,
    report: StepReport,
    /// Scratch: the fingertip terms of the arm step.
    tips: Vec<Fingertip>,
}

impl<M: Borrow<HandArm>> PaperSolver<M> {
    /// Prepares a solve of `grasp` with `params` from `start`.
    pub fn new(model: M, grasp: &Grasp, params: Params, start: Start) -> Result<Self> {
        params.validate()?;
        let m: &HandArm = model.borrow();
        grasp.check_for(m)?;
        let q = start.configuration(m)?;
        let k = m.finger_count();
        let targets = grasp.targets().to_vec();
        let inv_l2 = params.tolerances.inv_l2();
        let mut frames = TreeFrames::default();
        let mut f_k = vec![0.0; k];
        let f = refresh(m, &q, &targets, inv_l2, &mut frames, &mut f_k);
        let retrials = Retrials::new(&q, f, &params.tolerances);
        Ok(PaperSolver {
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
                arm: None,
                fingers: Vec::with_capacity(k),
                check: None,
                retrial: false,
                status: retrials.status(),
            },
            retrials,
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

    /// Per-finger objectives F_k of the current configuration.
    #[must_use]
    pub fn finger_objectives(&self) -> &[f32] {
        &self.f_k
    }

    /// What the last [`IkSolver::step`] did.
    #[must_use]
    pub fn last_step(&self) -> &StepReport {
        &self.report
    }

    /// FK of the whole tree at the current configuration, every F_k and the mean F.
    fn refresh(&mut self) {
        self.f = refresh(
            self.model.borrow(),
            &self.q,
            &self.targets,
            self.inv_l2,
            &mut self.frames,
            &mut self.f_k,
        );
    }

    /// OptimizeArm: the coefficients of every arm joint's curve summed over the fingers, eq.
    /// (15) (for the last arm joint, whose rotation all fingers share, the sum *is* eq. (17));
    /// the joint whose [`move_joint`] lowers the mean objective most moves, and the tree's
    /// frames follow.
    fn optimize_arm(&mut self) -> Option<JointMove> {
        let model: &HandArm = self.model.borrow();
        let mode = self.params.limits;
        let kf = self.f_k.len() as f32;
        let before = self.f;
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
            let kind = model.kind(j);
            for tip in &self.tips {
                h += tip.along(&self.frames.arm[j], kind);
            }
            let (lo, hi) = model.limits(j);
            let (to, change) = move_joint(&h, self.q[j], lo, hi, mode);
            if best.is_none_or(|b| change < b.2) {
                best = Some((j, to, change, h));
            }
        }
        let (j, to, _, h) = best?;
        let from = self.q[j];
        let sum_before: f32 = self.f_k.iter().sum();
        let curve = h.absolute(from, sum_before);
        self.q[j] = to;
        if to != from {
            self.refresh();
        }
        Some(JointMove {
            joint: j,
            from,
            to,
            objective_before: before,
            objective_after: self.f,
            curve: Curve {
                a: curve.a / kf,
                b: curve.b / kf,
                c: curve.c / kf,
                quadratic: curve.quadratic,
            },
        })
    }

    /// OptimizeFinger for finger `k`: every joint of the finger has the curve of eq. (14) in its
    /// own value; the one whose [`move_joint`] lowers F_k most moves, and the finger's frames
    /// follow.
    fn optimize_finger(&mut self, k: usize) -> Option<JointMove> {
        let model: &HandArm = self.model.borrow();
        let mode = self.params.limits;
        let start = model.finger_start(k);
        let tip = Fingertip::new(self.frames.tip(k), &self.targets[k], self.inv_l2);
        let mut best: Option<(usize, f32, f32, Harmonic)> = None;
        for (i, axis) in self.frames.fingers[k]
            .iter()
            .enumerate()
            .take(self.frames.fingers[k].len() - 1)
        {
            let h = tip.along(axis, model.kind(start + i));
            let (lo, hi) = model.limits(start + i);
            let (to, change) = move_joint(&h, self.q[start + i], lo, hi, mode);
            if best.is_none_or(|b| change < b.2) {
                best = Some((start + i, to, change, h));
            }
        }
        let (j, to, _, h) = best?;
        let from = self.q[j];
        let fk_before = self.f_k[k];
        self.q[j] = to;
        if to != from {
            model.finger_forward_into(&self.q, k, &self.frames.arm, &mut self.frames.fingers[k]);
            self.f_k[k] = metric::objective(self.frames.tip(k), &self.targets[k], self.inv_l2);
        }
        Some(JointMove {
            joint: j,
            from,
            to,
            objective_before: fk_before,
            objective_after: self.f_k[k],
            curve: h.absolute(from, fk_before),
        })
    }
}

impl<M: Borrow<HandArm>> IkSolver for PaperSolver<M> {
    /// One iteration: OptimizeArm, then OptimizeFinger for every finger, then the tests of
    /// Section IV (found, out of iterations, every tenth iteration the decrement test and a
    /// possible retrial). Does nothing once the status is no longer [`Status::Running`].
    fn step(&mut self) -> Status {
        if self.retrials.status() != Status::Running {
            return self.retrials.status();
        }
        let before = self.f;
        self.report.arm = self.optimize_arm();
        self.report.fingers.clear();
        for k in 0..self.targets.len() {
            let m = self.optimize_finger(k);
            self.report.fingers.push(m);
        }
        self.f = mean(&self.f_k);
        self.report.trial = self.retrials.retrials();
        let (check, new_trial) = self.retrials.end_iteration(&self.q, self.f, false);
        self.report.iteration = self.retrials.iterations();
        self.report.objective_before = before;
        self.report.objective_after = self.f;
        self.report.check = check;
        self.report.retrial = new_trial;
        if new_trial {
            self.q = start_configuration(self.model.borrow(), self.retrials.next_start());
            self.refresh();
        }
        self.report.status = self.retrials.status();
        self.report.status
    }

    retrial_accessors!();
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

/// Solves `grasp` with the paper's method: [`PaperSolver`] run to the end.
pub fn solve(model: &HandArm, grasp: &Grasp, params: Params, start: Start) -> Result<Solution> {
    Ok(PaperSolver::new(model, grasp, params, start)?.run())
}
