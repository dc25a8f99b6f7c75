//! Rigid transforms in `f32`, scalar on every target.
//!
//! [`Pose`] is a rotation ([`Mat3`]) and a translation ([`Vec3`]) in millimetres. glam's `Mat3` and
//! `Vec3` are the scalar (non-SIMD) types, so the same sums are done in the same order natively
//! and in wasm; together with [`libm`] for the trigonometry this makes the solver bit-for-bit
//! deterministic across targets.

use glam::{Mat3, Vec3};

/// A homogeneous transform `[R p; 0 1]`: rotation `rot`, translation `pos` (mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Rotation part, columns are the frame's x, y, z axes in the parent frame.
    pub rot: Mat3,
    /// Origin of the frame in the parent frame (mm).
    pub pos: Vec3,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Pose = Pose {
        rot: Mat3::IDENTITY,
        pos: Vec3::ZERO,
    };

    /// A pose from a rotation and a translation (mm).
    #[must_use]
    pub const fn new(rot: Mat3, pos: Vec3) -> Self {
        Pose { rot, pos }
    }

    /// Composition `self · rhs` (apply `rhs` first, in `self`'s frame).
    #[inline]
    #[must_use]
    pub fn mul(&self, rhs: &Pose) -> Pose {
        Pose {
            rot: self.rot * rhs.rot,
            pos: self.rot * rhs.pos + self.pos,
        }
    }

    /// The inverse transform `[Rᵀ −Rᵀp; 0 1]`. `rot` must be a rotation.
    #[inline]
    #[must_use]
    pub fn inverse(&self) -> Pose {
        let rt = self.rot.transpose();
        Pose {
            rot: rt,
            pos: -(rt * self.pos),
        }
    }

    /// Maps a point of this frame to the parent frame.
    #[inline]
    #[must_use]
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        self.rot * p + self.pos
    }

    /// The frame's z axis (a joint axis in DH frames).
    #[inline]
    #[must_use]
    pub fn z_axis(&self) -> Vec3 {
        self.rot.z_axis
    }

    /// Rotation about z by `angle` (radians), computed with `libm`.
    #[must_use]
    pub fn rot_z(angle: f32) -> Mat3 {
        let (s, c) = libm::sincosf(angle);
        Mat3::from_cols(Vec3::new(c, s, 0.0), Vec3::new(-s, c, 0.0), Vec3::Z)
    }

    /// Rotation about x by `angle` (radians), computed with `libm`.
    #[must_use]
    pub fn rot_x(angle: f32) -> Mat3 {
        let (s, c) = libm::sincosf(angle);
        Mat3::from_cols(Vec3::X, Vec3::new(0.0, c, s), Vec3::new(0.0, -s, c))
    }

    /// `Rz(angle)·fixed`: a DH joint's transform from its constant part `Tz(d)·Tx(a)·Rx(α)`
    /// (angle in radians). Rotating about z only mixes the first two rows. `libm::sincosf`
    /// gives `sinf`'s and `cosf`'s values bit for bit (all 2³² f32 compared, libm 0.2.16)
    /// from one range reduction.
    #[inline]
    #[must_use]
    pub fn rz_then(angle: f32, fixed: &Pose) -> Pose {
        let (s, c) = libm::sincosf(angle);
        let rz = |v: Vec3| Vec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z);
        Pose {
            rot: Mat3::from_cols(
                rz(fixed.rot.x_axis),
                rz(fixed.rot.y_axis),
                rz(fixed.rot.z_axis),
            ),
            pos: rz(fixed.pos),
        }
    }

    /// `Tz(d)·fixed`: a prismatic joint's transform from its constant part (d in mm).
    #[inline]
    #[must_use]
    pub fn tz_then(d: f32, fixed: &Pose) -> Pose {
        Pose {
            rot: fixed.rot,
            pos: Vec3::new(fixed.pos.x, fixed.pos.y, fixed.pos.z + d),
        }
    }

    /// The rotation as rows (`rows[i][j]` = R_ij), the layout of the JSON grasp format.
    #[must_use]
    pub fn rotation_rows(&self) -> [[f32; 3]; 3] {
        let r = self.rot.transpose();
        [
            r.x_axis.to_array(),
            r.y_axis.to_array(),
            r.z_axis.to_array(),
        ]
    }

    /// A pose from rotation rows (`rows[i][j]` = R_ij) and a position (mm).
    #[must_use]
    pub fn from_rows(rows: [[f32; 3]; 3], pos: [f32; 3]) -> Pose {
        let r = Mat3::from_cols(
            Vec3::from(rows[0]),
            Vec3::from(rows[1]),
            Vec3::from(rows[2]),
        );
        Pose {
            rot: r.transpose(),
            pos: Vec3::from(pos),
        }
    }
}

/// The closest rotation to a nearly orthonormal `m` (Gram–Schmidt on x then y, z = x × y).
///
/// Used after input validation so that the metric sees an exact rotation.
#[must_use]
pub fn orthonormalize(m: Mat3) -> Mat3 {
    let x = m.x_axis.normalize();
    let y = (m.y_axis - x * x.dot(m.y_axis)).normalize();
    let z = x.cross(y);
    Mat3::from_cols(x, y, z)
}

/// How far `m` is from a rotation: the largest entry of `|mᵀm − I|`, and its determinant.
#[must_use]
pub fn orthonormality_error(m: Mat3) -> (f32, f32) {
    let e = m.transpose() * m - Mat3::IDENTITY;
    let worst = e.to_cols_array().iter().fold(0.0f32, |w, v| w.max(v.abs()));
    (worst, m.determinant())
}
