//! Kinematics layer: DH rows, the hand-arm tree, forward kinematics, reach bounds and the
//! preset.

mod model;
mod pose;
mod preset;
mod reach;

pub use model::{
    DhRow, DhSpec, Finger, FingerSpec, HandArm, HandArmSpec, Joint, JointSpec, TreeFrames,
    WristSpec, MAX_CHAIN_JOINTS, MAX_DOF, MAX_FINGERS,
};
pub use pose::{orthonormality_error, orthonormalize, Pose};
pub use preset::{rx90_mai, rx90_mai_spec};
pub use reach::{OutOfReach, ReachBounds};
