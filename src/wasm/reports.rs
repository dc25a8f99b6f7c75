//! The plain objects that reach JavaScript (degrees, millimetres, camelCase), each with a
//! TypeScript interface generated from its struct (tsify): per-finger errors, the answers to a
//! grasp file and the paper's step reports.

use serde::Serialize;
use tsify::Tsify;

use super::options::status_name;
use crate::io::AnswerLine;
use crate::kinematics::HandArm;
use crate::solver::{Curve, FingerError, JointMove, StepReport};

/// One fingertip's error (mm, degrees).
#[derive(Clone, Copy, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct FingerErrorView {
    /// Distance to the target (mm).
    pub position_mm: f32,
    /// Rotation angle to the target, eq. (8) (degrees).
    pub angle_deg: f32,
    /// The finger's objective F_k.
    pub objective: f32,
}

impl From<&FingerError> for FingerErrorView {
    fn from(e: &FingerError) -> Self {
        FingerErrorView {
            position_mm: e.position_mm,
            angle_deg: e.angle_deg,
            objective: e.objective,
        }
    }
}

/// Where an answer line's error is and what it says.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct AnswerErrorView {
    /// Path into the file, e.g. `grasps[1].fingertips[2].position[1]`.
    pub at: String,
    /// The whole message.
    pub message: String,
}

/// The answer to one grasp of a grasp file: a solve's answer, or the error of a grasp that
/// could not be read or solved (then `found` is false and `error` says why).
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
#[tsify(missing_as_null)]
pub struct GraspAnswer {
    /// Whether forward kinematics of `jointsDeg` meets ε.
    pub found: bool,
    /// The joints (degrees); empty for an error.
    pub joints_deg: Vec<f32>,
    /// Iterations over all trials (0 for an error).
    pub iterations: u32,
    /// Retrials (0 for an error).
    pub retrials: u32,
    /// Mean objective F (`null` for an error).
    pub objective: Option<f32>,
    /// What ended a solve that found nothing: `"iterations"`, `"time"`, `"unreachable"`,
    /// `"collision"` or `"stalled"` (in a scene, the fast solver's retrials stopped improving).
    #[tsify(
        type = "\"iterations\" | \"time\" | \"unreachable\" | \"collision\" | \"stalled\" | null"
    )]
    pub ended: Option<&'static str>,
    /// Why the grasp is unreachable (fingers, distance and bound in mm), when it is.
    pub reason: Option<String>,
    /// With a scene or object: the smallest signed distance over the checked pairs (mm).
    pub clearance_mm: Option<f32>,
    /// With a scene or object: the closest pair, `[link, obstacle or link]`.
    #[tsify(type = "[string, string] | null")]
    pub closest: Option<[String; 2]>,
    /// What was wrong, for a grasp that could not be read or solved.
    pub error: Option<AnswerErrorView>,
}

impl From<AnswerLine> for GraspAnswer {
    /// The answer line of `graspik solve`, as the plain object JavaScript gets.
    fn from(line: AnswerLine) -> Self {
        match line {
            AnswerLine::Solved {
                found,
                joints,
                iterations,
                retrials,
                objective,
                ended,
                reason,
                clearance_mm,
                closest,
                ..
            } => GraspAnswer {
                found,
                joints_deg: joints,
                iterations,
                retrials,
                objective: Some(objective),
                ended,
                reason,
                clearance_mm,
                closest,
                error: None,
            },
            AnswerLine::Failed { error, .. } => GraspAnswer {
                found: false,
                joints_deg: Vec::new(),
                iterations: 0,
                retrials: 0,
                objective: None,
                ended: None,
                reason: None,
                clearance_mm: None,
                closest: None,
                error: Some(AnswerErrorView {
                    at: error.at,
                    message: error.message,
                }),
            },
        }
    }
}

/// The answers to a grasp file, one per grasp, in order.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(transparent)]
#[tsify(missing_as_null)]
pub struct GraspAnswers(pub Vec<GraspAnswer>);

/// Per-finger errors, in finger order.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(transparent)]
pub struct FingerErrors(pub Vec<FingerErrorView>);

/// The curve `F(θ) = a cos θ + b sin θ + c` of one joint's objective over its range.
#[derive(Clone, Copy, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct CurveView {
    /// Coefficient of cos θ.
    pub a: f32,
    /// Coefficient of sin θ.
    pub b: f32,
    /// Constant.
    pub c: f32,
}

impl From<Curve> for CurveView {
    fn from(c: Curve) -> Self {
        CurveView {
            a: c.a,
            b: c.b,
            c: c.c,
        }
    }
}

/// One joint moved by an iteration (degrees).
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct JointMoveView {
    /// Index in the joint vector.
    pub joint: u32,
    /// The joint's name.
    pub name: String,
    /// Value before (degrees).
    pub from_deg: f32,
    /// Value after (degrees).
    pub to_deg: f32,
    /// Objective before: the mean F for the arm's move, the finger's F_k for a finger's.
    pub objective_before: f32,
    /// The same objective after.
    pub objective_after: f32,
    /// That objective along the joint before the move, in the joint's absolute angle.
    pub curve: CurveView,
}

/// The relative-decrement test of an iteration that is a multiple of ten.
#[derive(Clone, Copy, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
#[tsify(missing_as_null)]
pub struct DecrementCheckView {
    /// F ten iterations ago (`null` at the first check of a trial).
    pub previous: Option<f32>,
    /// `(F_ant − F)/F`, when there is an F_ant.
    pub relative: Option<f32>,
    /// Whether it was below δ (a retrial follows).
    pub retrial: bool,
}

/// What one iteration of the paper's method did (degrees).
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
#[tsify(missing_as_null)]
pub struct StepView {
    /// Iterations done so far, this one included.
    pub iteration: u32,
    /// Trial of this iteration: 0 for the first start, t for the t-th retrial.
    pub trial: u32,
    /// Mean objective F before.
    pub objective_before: f32,
    /// Mean objective F after (before any retrial).
    pub objective_after: f32,
    /// The arm joint moved (OptimizeArm; none for a hand without arm joints).
    pub arm: Option<JointMoveView>,
    /// The joint each finger moved (OptimizeFinger), in finger order (none for a finger
    /// without joints).
    pub fingers: Vec<Option<JointMoveView>>,
    /// The decrement test, on every tenth iteration.
    pub check: Option<DecrementCheckView>,
    /// Whether the iteration ended with a retrial.
    pub retrial: bool,
    /// Status after it.
    #[tsify(type = "SolveStatus")]
    pub status: &'static str,
}

pub(crate) fn move_view(model: &HandArm, m: &JointMove) -> JointMoveView {
    JointMoveView {
        joint: m.joint as u32,
        name: model.joint_name(m.joint),
        from_deg: m.from.to_degrees(),
        to_deg: m.to.to_degrees(),
        objective_before: m.objective_before,
        objective_after: m.objective_after,
        curve: m.curve.into(),
    }
}

pub(crate) fn step_view(model: &HandArm, r: &StepReport) -> StepView {
    StepView {
        iteration: r.iteration,
        trial: r.trial,
        objective_before: r.objective_before,
        objective_after: r.objective_after,
        arm: r.arm.as_ref().map(|m| move_view(model, m)),
        fingers: r
            .fingers
            .iter()
            .map(|m| m.as_ref().map(|m| move_view(model, m)))
            .collect(),
        check: r.check.map(|c| DecrementCheckView {
            previous: c.previous,
            relative: c.relative,
            retrial: c.retrial,
        }),
        retrial: r.retrial,
        status: status_name(r.status),
    }
}
