//! Sound reach bounds of a hand-arm tree, computed once from its links (no sampling): a grasp
//! outside them has no solution, whatever the joint values.
//!
//! Every link `Rz(θ)·F` moves the frame's origin by `Rz(θ)·p_F` in the previous frame: a
//! vector of length `|p_F|` whatever θ (for a DH row `√(a² + d²)`); a prismatic link
//! `Tz(q)·F` by at most `|p_F| + max |q|`. So by the triangle inequality, with `base` the origin
//! of the first joint's frame F0 and `o` the origin of frame F(A−1) (the frame the fingers hang
//! from):
//!
//! * `|o − base| ≤ R_arm = Σ |p_F|` over the shared arm links;
//! * `|tip_k − o| ≤ R_k = Σ |p_F|` over finger k's links (its θA link included);
//! * hence `|tip_k − base| ≤ R_arm + R_k` and `|tip_j − tip_k| ≤ R_j + R_k`.
//!
//! These are necessary conditions only: a grasp inside them may still be unreachable. The
//! rigid-palm certificate ([`PalmBounds`]) proves more grasps unreachable: the fingers' roots
//! sit rigidly on one palm, whose pose it searches exhaustively. What it cannot prove, the
//! solvers' budgets then decide.
//!
//! Every test allows the fingertips the position error that "found" allows (`slack_mm`: with
//! the mean objective below ε, one fingertip may be `L·√(K·ε)` from its target).

use glam::Vec3;

use super::finger_hull::{link_reach, travel};
use super::limits::MAX_LENGTH_MM;
use super::model::HandArm;
use super::palm_data::{PalmBounds, PalmVerdict};
use super::pose::Pose;
use super::spec::JointKind;
use crate::error::{shown, Error, Result};

impl HandArm {
    /// The rigid-palm certificate's view of this model (computed on first use).
    #[must_use]
    pub fn palm_bounds(&self) -> &PalmBounds {
        self.palm_cache().get_or_init(|| {
            let b = ReachBounds::of(self);
            PalmBounds::of(self, b.origin, b.arm_mm)
        })
    }

    /// The model, if every position it can reach lies within the coordinates grasps are
    /// accepted in (±[`crate::grasp::MAX_POSITION_MM`], the same bound as a model's lengths):
    /// its grasps made by forward kinematics are then
    /// always valid input, and `f32` keeps its frames to a hundredth of a millimetre.
    pub(crate) fn within_reach(self) -> Result<HandArm> {
        let b = ReachBounds::of(&self);
        let far = b.origin.length() + b.arm_mm + b.finger_mm.iter().copied().fold(0.0, f32::max);
        if far.is_finite() && f64::from(far) <= MAX_LENGTH_MM {
            return Ok(self);
        }
        Err(Error::model(
            "",
            format!(
                "its fingertips may reach {} mm from the base frame's origin (the sum of its link lengths); \
                 positions are accepted within ±{MAX_LENGTH_MM:.0e} mm",
                shown(f64::from(far))
            ),
        ))
    }
}

impl PalmVerdict {
    /// The reason to give when this verdict proves a grasp unreachable.
    #[must_use]
    pub fn proof(self) -> Option<OutOfReach> {
        match self {
            PalmVerdict::Unreachable {
                cells,
                normals,
                workspaces,
            } => Some(OutOfReach::Palm {
                cells,
                normals,
                workspaces,
            }),
            PalmVerdict::Possible | PalmVerdict::Undecided => None,
        }
    }
}

/// Slack for rounding when comparing a distance with a bound: relative and absolute (mm).
const SLACK_REL: f32 = 1e-5;
const SLACK_MM: f32 = 1e-3;

/// The bounds of one model.
#[derive(Clone, Debug, PartialEq)]
pub struct ReachBounds {
    /// Where distances from the base are measured (mm): the origin of frame F0, or, when the
    /// first arm joint is revolute, the point of its axis level with the next frame's origin.
    pub origin: Vec3,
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
    /// No pose of the palm puts every fingertip within its finger's reach with the wrist within
    /// the arm's: proved by [`PalmBounds::certify`] over this many rotation cubes.
    Palm {
        /// Rotation cubes tested.
        cells: u32,
        /// Whether the proof needed the fingers' contact normals (the tip-axis bins).
        normals: bool,
        /// Whether it took the fingers' voxel tables of their real workspaces
        /// ([`PalmBounds::certify_workspaces`]).
        workspaces: bool,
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
                "fingertip {} is {distance_mm:.0} mm from the base (its shoulder point); the arm and that finger reach at most {bound_mm:.0} mm",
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
            OutOfReach::Palm {
                cells,
                normals,
                workspaces,
            } => write!(
                f,
                "no pose of the palm puts every fingertip within its finger's reach with the wrist \
                 within the arm's (proved over {cells} cells of palm orientations{})",
                if *workspaces {
                    ", each fingertip in its finger's workspace with its target's contact normal"
                } else if *normals {
                    ", each fingertip with its target's contact normal"
                } else {
                    ""
                }
            ),
        }
    }
}

fn exceeds(distance: f32, bound: f32) -> bool {
    distance > bound * (1.0 + SLACK_REL) + SLACK_MM
}

/// The error of θA's link for finger k beyond its constant part: a prismatic θA moves it by
/// `θA + δk + θ₀` (mm), a revolute one not at all.
fn wrist_travel(model: &HandArm, k: usize) -> f32 {
    let f = &model.fingers()[k];
    model.arm().last().map_or(0.0, |j| {
        if travel(j) == 0.0 {
            0.0
        } else {
            travel(j) + (f.wrist_offset + f.mount_offset).abs()
        }
    })
}

impl ReachBounds {
    /// The bounds of `model`.
    #[must_use]
    pub fn of(model: &HandArm) -> ReachBounds {
        let a = model.arm_dof();
        let links = &model.arm()[..a.saturating_sub(1)];
        // A first revolute joint keeps the next frame's origin at the height `p.z` on its
        // axis, `|p.xy|` from it (the RX90's shoulder): distances are measured from there.
        let (origin, first) = match links.first() {
            Some(j) if j.link.kind == JointKind::Revolute => {
                let p = j.link.fixed.pos;
                let b = model.base();
                (
                    b.pos + b.rot * Vec3::new(0.0, 0.0, p.z),
                    p.truncate().length(),
                )
            }
            Some(j) => (model.base().pos, link_reach(j)),
            None => (model.base().pos, 0.0),
        };
        let arm_mm = first + links.iter().skip(1).map(link_reach).sum::<f32>();
        ReachBounds {
            origin,
            arm_mm,
            finger_mm: model
                .fingers()
                .iter()
                .enumerate()
                .map(|(k, f)| {
                    f.mount.pos.length()
                        + wrist_travel(model, k)
                        + f.joints.iter().map(link_reach).sum::<f32>()
                })
                .collect(),
        }
    }

    /// The first distance bound the targets break, each fingertip allowed `slack_mm`: first
    /// each fingertip's distance from the base, then each pair's distance.
    #[must_use]
    pub fn check(&self, targets: &[Pose], slack_mm: f32) -> Option<OutOfReach> {
        for (k, t) in targets.iter().enumerate() {
            let bound = self.arm_mm + self.finger_mm[k] + slack_mm;
            let distance = (t.pos - self.origin).length();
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
                let bound = self.finger_mm[j] + self.finger_mm[k] + 2.0 * slack_mm;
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
