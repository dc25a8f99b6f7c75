//! The rigid-palm certificate's data, apart from how it is computed
//! ([`super::finger_hull`], [`super::palm_reach`]): a model caches it.

use glam::{DMat3, DVec3};

use super::dpose::DPose;

/// What the certificate knows of one finger.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct FingerHull {
    /// The tracked point in the fingertip frame (mm).
    pub in_tip: DVec3,
    /// How far the point may be from `in_tip` (mm): a link after it whose axis passes within
    /// a micrometre of it, not exactly through it.
    pub wobble: f64,
    /// `b_k`: a point fixed in H (mm).
    pub centre: DVec3,
    /// The point's distance from `centre` is at most this (mm).
    pub radius: f64,
    /// Faces `(d, h)` with `|d| = 1`: `d·y ≤ h` wherever the point can be (H, mm).
    pub faces: Vec<(DVec3, f64)>,
}

/// What the test knows of one model.
#[derive(Clone, Debug, PartialEq)]
pub struct PalmBounds {
    /// The point of H rotations are taken about (mm, in H); the hulls are relative to it.
    pub(super) pivot: DVec3,
    pub(super) fingers: Vec<FingerHull>,
    /// `W` (mm).
    pub(super) wrist: f64,
    /// `o`: where the reach bounds measure from (mm; [`super::ReachBounds::origin`]).
    pub(super) origin: DVec3,
    /// H when the model has no arm joints (the fingers hang from the base frame).
    pub(super) fixed: Option<DPose>,
    /// Each fingertip's rotation in H at the mid configuration: the rotations the targets
    /// suggest for H are tried first.
    pub(super) tip_rot: Vec<DMat3>,
    pub(super) tips: super::tip_bins::TipSource,
    /// The fingers' voxel tables, computed on first use.
    pub(super) workspaces: super::tip_voxels::Workspaces,
}

/// One finger's target: its tracked point `w` (base origin at 0), its slack, the target's
/// rotation, its z axis and how far (radians) the answer's z axis may be from it.
pub(super) struct Target {
    pub w: DVec3,
    pub s: f64,
    pub rot: DMat3,
    pub z: DVec3,
    pub phi: f64,
}

/// [`PalmBounds`] computed once per model, on first use (a clone carries it; models compare
/// equal whether computed or not).
#[derive(Clone, Debug, Default)]
pub(crate) struct PalmCache(std::sync::OnceLock<PalmBounds>);

impl PalmCache {
    pub(crate) fn get_or_init(&self, f: impl FnOnce() -> PalmBounds) -> &PalmBounds {
        self.0.get_or_init(f)
    }
}

impl PartialEq for PalmCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// What the test found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PalmVerdict {
    /// No pose of the palm satisfies every finger and the wrist: the grasp is unreachable.
    Unreachable {
        /// Rotation cubes tested.
        cells: u32,
        /// Whether it took the second search, with each finger's point coupled to where its
        /// tip's z axis (the contact normal) points.
        normals: bool,
        /// Whether that search tested each finger's voxel table of its real workspace
        /// ([`PalmBounds::certify_workspaces`]).
        workspaces: bool,
    },
    /// Some palm pose satisfies them all: the test proves nothing.
    Possible,
    /// The test gave up (smallest cubes or the cube budget reached): it proves nothing.
    Undecided,
}

/// How far a found answer's fingertip frames may be from their targets: `position_mm` between
/// origins, `chord` = `2·sin(φ/2)` of the angle φ between rotations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slack {
    /// mm.
    pub position_mm: f32,
    /// Dimensionless.
    pub chord: f32,
}
