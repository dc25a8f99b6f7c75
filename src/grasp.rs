//! A grasp: the desired fingertip frames F(N_k*) of Section II-C, one per finger. Reading and
//! writing grasps as JSON is [`crate::io`]'s.
//!
//! The fingertip frame's z axis is the fingertip sphere's outward normal at the contact, so it
//! points *into* the object, opposite the object's surface normal (`shared/paper/NOTES.md`).

use crate::collision::Obstacle;
use crate::error::{Error, Result};
use crate::kinematics::{orthonormality_error, orthonormalize, HandArm, Pose};

/// How far from orthonormal a target rotation may be (largest entry of `|RᵀR − I|`) before it
/// is rejected. Accepted rotations are re-orthonormalised.
pub const ROTATION_TOLERANCE: f32 = 1e-3;

/// A rotation this close to orthonormal (largest entry of `|RᵀR − I|`) is a rotation to `f32`
/// rounding: it is kept as it is.
const EXACT_ROTATION: f32 = 1e-6;

/// The largest coordinate accepted for a target (mm): 100 m, far beyond any robot. `f32`'s
/// step there is 0.008 mm, so forward kinematics stays well inside the default tolerance
/// (at 10⁶ mm a step of 0.06 mm let a "found" answer sit 0.4 mm from its target). Models are
/// held to it too: every position a model can reach lies within it ([`crate::HandArm`]).
pub const MAX_POSITION_MM: f32 = crate::kinematics::MAX_LENGTH_MM as f32;

/// The desired fingertip frames, one per finger, in the base frame (mm).
#[derive(Clone, Debug, PartialEq)]
pub struct Grasp {
    targets: Vec<Pose>,
    /// The grasped object, which only the fingertip links may touch.
    object: Option<Obstacle>,
}

impl Grasp {
    /// A grasp from one target frame per finger; checks finiteness and rotations.
    pub fn new(targets: Vec<Pose>) -> Result<Grasp> {
        if targets.is_empty() {
            return Err(Error::grasp(
                "fingertips",
                "a grasp needs at least one fingertip",
            ));
        }
        let mut out = Vec::with_capacity(targets.len());
        for (k, t) in targets.iter().enumerate() {
            out.push(check_target(t).map_err(|e| e.within(&format!("fingertips[{k}]")))?);
        }
        Ok(Grasp {
            targets: out,
            object: None,
        })
    }

    /// The grasp that configuration `q` of `model` realises (forward kinematics).
    #[must_use]
    pub fn from_configuration(model: &HandArm, q: &[f32]) -> Grasp {
        Grasp {
            targets: model.fingertips(q),
            object: None,
        }
    }

    /// The target frames.
    #[must_use]
    pub fn targets(&self) -> &[Pose] {
        &self.targets
    }

    /// This grasp with the grasped `object` (checked against every link but the
    /// fingertips' in a collision-aware solve).
    #[must_use]
    pub fn with_object(mut self, object: Option<Obstacle>) -> Grasp {
        self.object = object;
        self
    }

    /// The grasped object, if the grasp carries one.
    #[must_use]
    pub fn object(&self) -> Option<&Obstacle> {
        self.object.as_ref()
    }

    /// Checks that the grasp has one target per finger of `model`.
    pub fn check_for(&self, model: &HandArm) -> Result<()> {
        if self.targets.len() != model.finger_count() {
            return Err(Error::grasp(
                "fingertips",
                format!(
                    "the model has {} fingers but the grasp gives {} fingertips",
                    model.finger_count(),
                    self.targets.len()
                ),
            ));
        }
        Ok(())
    }
}

fn check_target(t: &Pose) -> Result<Pose> {
    if !t.pos.is_finite() {
        return Err(Error::grasp(
            "position",
            format!("{:?} has a non-finite coordinate", t.pos.to_array()),
        ));
    }
    if t.pos.abs().max_element() > MAX_POSITION_MM {
        return Err(Error::grasp(
            "position",
            format!(
                "{:?} is beyond the accepted range ±{MAX_POSITION_MM:.0e} mm",
                t.pos.to_array()
            ),
        ));
    }
    if !t.rot.is_finite() {
        return Err(Error::grasp("rotation", "has a non-finite entry"));
    }
    let (err, det) = orthonormality_error(t.rot);
    if err > ROTATION_TOLERANCE || det <= 0.0 {
        return Err(Error::grasp(
            "rotation",
            format!(
                "is not a rotation matrix (|RᵀR − I| reaches {err:.2e}, det = {det:.4}; tolerance {ROTATION_TOLERANCE:.0e})"
            ),
        ));
    }
    // A rotation already exact to f32 rounding is kept as given, so that writing a grasp and
    // reading it back gives the very same grasp; a looser one is made orthonormal.
    let rot = if err <= EXACT_ROTATION {
        t.rot
    } else {
        orthonormalize(t.rot)
    };
    Ok(Pose::new(rot, t.pos))
}
