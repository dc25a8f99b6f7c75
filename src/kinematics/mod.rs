//! Kinematics layer: DH rows and general joints, the hand-arm tree, forward kinematics, reach
//! bounds and the preset.

mod links;
mod model;
mod pose;
mod preset;
mod reach;
mod tree;
#[cfg(feature = "urdf")]
pub mod urdf;

pub use links::{
    check_link_radius, cover_points, default_links, default_links_with, CollisionSpec,
    DhCollisionSpec, ShapeSpec, DEFAULT_LINK_RADIUS_MM,
};
pub use model::{
    Contact, DhRow, DhSpec, Finger, FingerSpec, HandArm, HandArmSpec, Joint, JointKind, JointSpec,
    Link, ModelSpec, TreeFrames, WristSpec, MAX_CHAIN_JOINTS, MAX_DOF, MAX_FINGERS,
};
pub use pose::{orthonormality_error, orthonormalize, Pose};
pub use preset::{rx90_mai, rx90_mai_spec, RX90_SHOULDER_HEIGHT_MM};
pub use reach::{OutOfReach, ReachBounds};
pub use tree::{
    align_z, AxisJointSpec, ContactSpec, FrameRef, GeometrySpec, LinkSpec, OriginSpec, Rigid,
    TreeFingerSpec, TreeSpec, VisualSpec,
};
