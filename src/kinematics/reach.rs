//! Sound reach bounds of a hand-arm tree, computed once from its DH rows (no sampling): a grasp
//! outside them has no solution, whatever the joint values.
//!
//! Every DH transform `Rz(θ)·Tz(d)·Tx(a)·Rx(α)` moves the frame's origin by
//! `Rz(θ)·(a, 0, d)` in the previous frame: a vector of length `√(a² + d²)` whatever θ. So by the
//! triangle inequality, with `o` the origin of frame F(A−1) (the frame the fingers hang from):
//!
//! * `|o − base| ≤ R_arm = Σ √(a² + d²)` over the shared arm rows;
//! * `|tip_k − o| ≤ R_k = Σ √(a² + d²)` over finger k's rows (its θA row included);
//! * hence `|tip_k − base| ≤ R_arm + R_k` and `|tip_j − tip_k| ≤ R_j + R_k`.
//!
//! These are necessary conditions only: a grasp inside them may still be unreachable (the joint
//! limits, the orientations), which the solvers' budgets then decide.

use glam::Vec3;

use super::model::HandArm;
use super::pose::Pose;

/// Slack for rounding when comparing a distance with a bound: relative and absolute (mm).
const SLACK_REL: f32 = 1e-5;
const SLACK_MM: f32 = 1e-3;

/// The bounds of one model.
#[derive(Clone, Debug, PartialEq)]
pub struct ReachBounds {
    /// `R_arm` (mm): how far the fingers' common frame can be from the base.
    pub arm_mm: f32,
    /// `R_k` (mm): how far fingertip k can be from that frame.
    pub finger_mm: Vec<f32>,
}

/// Why a grasp is out of reach, in mm.
#[derive(Clone, Debug, PartialEq)]
pub enum OutOfReach {
    /// A fingertip farther from the base than the arm and its finger reach together.
    FromBase {
        /// The finger (0-based).
        finger: usize,
        /// Its target's distance from the base (mm).
        distance_mm: f32,
        /// `R_arm + R_k` (mm).
        bound_mm: f32,
    },
    /// Two fingertips farther apart than the two fingers span.
    Apart {
        /// The fingers (0-based), first < second.
        fingers: (usize, usize),
        /// Their targets' distance (mm).
        distance_mm: f32,
        /// `R_j + R_k` (mm).
        bound_mm: f32,
    },
}

impl std::fmt::Display for OutOfReach {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OutOfReach::FromBase {
                finger,
                distance_mm,
                bound_mm,
            } => write!(
                f,
                "fingertip {} is {distance_mm:.0} mm from the base; the arm and that finger reach at most {bound_mm:.0} mm",
                finger + 1
            ),
            OutOfReach::Apart {
                fingers: (j, k),
                distance_mm,
                bound_mm,
            } => write!(
                f,
                "fingertips {} and {} are {distance_mm:.0} mm apart; the hand spans at most {bound_mm:.0} mm between them",
                j + 1,
                k + 1
            ),
        }
    }
}

fn row_reach(a: f32, d: f32) -> f32 {
    (a * a + d * d).sqrt()
}

fn exceeds(distance: f32, bound: f32) -> bool {
    distance > bound * (1.0 + SLACK_REL) + SLACK_MM
}

impl ReachBounds {
    /// The bounds of `model`.
    #[must_use]
    pub fn of(model: &HandArm) -> ReachBounds {
        ReachBounds {
            arm_mm: model.arm().iter().map(|j| row_reach(j.dh.a, j.dh.d)).sum(),
            finger_mm: model
                .fingers()
                .iter()
                .map(|f| {
                    row_reach(f.wrist.a, f.wrist.d)
                        + f.joints
                            .iter()
                            .map(|j| row_reach(j.dh.a, j.dh.d))
                            .sum::<f32>()
                })
                .collect(),
        }
    }

    /// The first bound the target frames break (one per finger, base frame, mm), if any:
    /// first each fingertip's distance from the base, then each pair's distance.
    #[must_use]
    pub fn check(&self, targets: &[Pose]) -> Option<OutOfReach> {
        for (k, t) in targets.iter().enumerate() {
            let bound = self.arm_mm + self.finger_mm[k];
            let distance = t.pos.length();
            if exceeds(distance, bound) {
                return Some(OutOfReach::FromBase {
                    finger: k,
                    distance_mm: distance,
                    bound_mm: bound,
                });
            }
        }
        for j in 0..targets.len() {
            for k in j + 1..targets.len() {
                let bound = self.finger_mm[j] + self.finger_mm[k];
                let distance = Vec3::distance(targets[j].pos, targets[k].pos);
                if exceeds(distance, bound) {
                    return Some(OutOfReach::Apart {
                        fingers: (j, k),
                        distance_mm: distance,
                        bound_mm: bound,
                    });
                }
            }
        }
        None
    }
}
