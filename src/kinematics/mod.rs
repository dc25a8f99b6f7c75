//! Kinematics layer: DH rows and general joints, the hand-arm tree, forward kinematics, reach
//! bounds and the preset.

mod cube_map;
mod dpose;
mod finger_hull;
mod limits;
mod links;
mod model;
mod palm_convex;
mod palm_data;
mod palm_reach;
mod palm_voxels;
mod pose;
mod preset;
mod reach;
mod spec;
mod tip_bins;
#[cfg(test)]
mod tip_tests;
mod tip_voxels;
mod tree;
#[cfg(feature = "urdf")]
pub mod urdf;

pub(crate) use limits::MAX_LENGTH_MM;
pub use limits::{MAX_CHAIN_JOINTS, MAX_DOF, MAX_FINGERS};
pub use links::{check_link_radius, cover_points, default_links, default_links_with};
pub use model::{Contact, DhRow, Finger, HandArm, Joint, Link, TreeFrames};
pub use palm_data::{PalmBounds, PalmVerdict, Slack};
pub use pose::{orthonormality_error, orthonormalize, Pose};
pub use preset::{rx90_mai, rx90_mai_spec, RX90_SHOULDER_HEIGHT_MM};
pub use reach::{OutOfReach, ReachBounds};
pub use spec::{
    align_z, AxisJointSpec, CollisionSpec, ContactSpec, DhCollisionSpec, DhSpec, FingerSpec,
    FrameRef, GeometrySpec, HandArmSpec, JointKind, JointSpec, LinkSpec, ModelSpec, OriginSpec,
    Rigid, ShapeSpec, TreeFingerSpec, TreeSpec, VisualSpec, WristSpec, DEFAULT_LINK_RADIUS_MM,
};
