//! A grasp: the desired fingertip frames F(N_k*) of Section II-C, one per finger.
//!
//! The fingertip frame's z axis is the fingertip sphere's outward normal at the contact, so it
//! points *into* the object, opposite the object's surface normal (`shared/paper/NOTES.md`).

use glam::{Mat3, Vec3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::kinematics::{orthonormality_error, orthonormalize, HandArm, Pose};

/// How far from orthonormal a target rotation may be (largest entry of `|RᵀR − I|`) before it
/// is rejected. Accepted rotations are re-orthonormalised.
pub const ROTATION_TOLERANCE: f32 = 1e-3;

/// The desired fingertip frames, one per finger, in the base frame (mm).
#[derive(Clone, Debug, PartialEq)]
pub struct Grasp {
    targets: Vec<Pose>,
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
        Ok(Grasp { targets: out })
    }

    /// The grasp that configuration `q` of `model` realises (forward kinematics).
    #[must_use]
    pub fn from_configuration(model: &HandArm, q: &[f32]) -> Grasp {
        Grasp {
            targets: model.fingertips(q),
        }
    }

    /// The target frames.
    #[must_use]
    pub fn targets(&self) -> &[Pose] {
        &self.targets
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

    /// The JSON form (mm, rotation rows).
    #[must_use]
    pub fn to_spec(&self) -> GraspSpec {
        GraspSpec {
            fingertips: self
                .targets
                .iter()
                .map(|t| FingertipSpec {
                    position: t.pos.to_array().map(f64::from),
                    rotation: t.rotation_rows().map(|r| r.map(f64::from)),
                })
                .collect(),
        }
    }

    /// Parses one grasp `{"fingertips": [...]}`.
    pub fn from_json(text: &str) -> Result<Grasp> {
        let spec: GraspSpec = serde_json::from_str(text).map_err(|e| Error::json(&e))?;
        spec.build()
    }
}

fn check_target(t: &Pose) -> Result<Pose> {
    if !t.pos.is_finite() {
        return Err(Error::grasp(
            "position",
            format!("{:?} has a non-finite coordinate", t.pos.to_array()),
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
    Ok(Pose::new(orthonormalize(t.rot), t.pos))
}

/// JSON form of one fingertip target. Unknown keys are ignored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FingertipSpec {
    /// Contact point (mm).
    pub position: [f64; 3],
    /// Rotation rows `[[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]]`; column 2 is the
    /// fingertip's outward normal (into the object).
    pub rotation: [[f64; 3]; 3],
}

/// JSON form of a grasp. Unknown keys are ignored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspSpec {
    /// One target per finger, in finger order.
    pub fingertips: Vec<FingertipSpec>,
}

impl GraspSpec {
    /// Validates and converts (finite values, rotations within [`ROTATION_TOLERANCE`]).
    pub fn build(&self) -> Result<Grasp> {
        let mut targets = Vec::with_capacity(self.fingertips.len());
        for (k, f) in self.fingertips.iter().enumerate() {
            let at = |field: &str| format!("fingertips[{k}].{field}");
            let mut pos = [0.0f32; 3];
            for (i, &v) in f.position.iter().enumerate() {
                pos[i] = to_f32(v).ok_or_else(|| {
                    Error::grasp(
                        at(&format!("position[{i}]")),
                        format!("{v} is not a finite number of mm"),
                    )
                })?;
            }
            let mut rows = [[0.0f32; 3]; 3];
            for (i, row) in f.rotation.iter().enumerate() {
                for (j, &v) in row.iter().enumerate() {
                    rows[i][j] = to_f32(v).ok_or_else(|| {
                        Error::grasp(
                            at(&format!("rotation[{i}][{j}]")),
                            format!("{v} is not a finite number"),
                        )
                    })?;
                }
            }
            let r = Mat3::from_cols(
                Vec3::from(rows[0]),
                Vec3::from(rows[1]),
                Vec3::from(rows[2]),
            )
            .transpose();
            targets.push(Pose::new(r, Vec3::from(pos)));
        }
        Grasp::new(targets)
    }
}

fn to_f32(v: f64) -> Option<f32> {
    let f = v as f32;
    (v.is_finite() && f.is_finite()).then_some(f)
}

/// A file of grasps: `{"grasps": [{"fingertips": [...]}, ...]}`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GraspFile {
    /// The grasps, each parsed and validated separately by [`parse_grasp_file`].
    pub grasps: Vec<GraspSpec>,
}

/// Parses a grasp file. The outer JSON must be valid; each grasp is then validated on its own so
/// that one bad grasp does not hide the others: the result has one entry per grasp, errors
/// naming `grasps[i]` and the field.
pub fn parse_grasp_file(text: &str) -> Result<Vec<Result<Grasp>>> {
    #[derive(Deserialize)]
    struct Loose {
        grasps: Vec<serde_json::Value>,
    }
    let loose: Loose = serde_json::from_str(text).map_err(|e| Error::json(&e))?;
    Ok(loose
        .grasps
        .into_iter()
        .enumerate()
        .map(|(i, v)| {
            let at = format!("grasps[{i}]");
            let spec: GraspSpec = serde_json::from_value(v).map_err(|e| Error::Json {
                at: at.clone(),
                reason: e.to_string(),
            })?;
            spec.build().map_err(|e| e.within(&at))
        })
        .collect())
}
