//! A rigid transform in `f64`, for the rigid palm's bounds ([`super::palm_reach`]).

use glam::{DMat3, DVec3};

use super::pose::Pose;
use super::spec::JointKind;

/// A rigid transform in `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct DPose {
    pub rot: DMat3,
    pub pos: DVec3,
}

impl DPose {
    pub(super) fn of(p: &Pose) -> DPose {
        DPose {
            rot: p.rot.as_dmat3(),
            pos: p.pos.as_dvec3(),
        }
    }

    pub(super) fn mul(&self, rhs: &DPose) -> DPose {
        DPose {
            rot: self.rot * rhs.rot,
            pos: self.rot * rhs.pos + self.pos,
        }
    }

    pub(super) fn inverse_point(&self, p: DVec3) -> DVec3 {
        self.rot.transpose() * (p - self.pos)
    }

    /// `Rz(q)·self` or `Tz(q)·self`.
    pub(super) fn after(&self, kind: JointKind, q: f64) -> DPose {
        match kind {
            JointKind::Revolute => {
                let (s, c) = (libm::sin(q), libm::cos(q));
                let rz = |v: DVec3| DVec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z);
                DPose {
                    rot: DMat3::from_cols(
                        rz(self.rot.x_axis),
                        rz(self.rot.y_axis),
                        rz(self.rot.z_axis),
                    ),
                    pos: rz(self.pos),
                }
            }
            JointKind::Prismatic => DPose {
                rot: self.rot,
                pos: self.pos + DVec3::new(0.0, 0.0, q),
            },
        }
    }
}
