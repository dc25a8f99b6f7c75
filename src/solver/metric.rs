//! The distance between two frames (Section III-A).
//!
//! Eq. (2): `dist = √(φ² + Δ²/L²)` with φ the rotation angle from one frame to the other (eq. 8)
//! and Δ the distance between the origins. The solver minimises the *squared* distance with φ²
//! replaced by eq. (9), `φ² ≈ (π²/4)(3 − tr(Φ₁⁻¹Φ₂))`, which is linear in cos θ and sin θ of any
//! single joint.
//!
//! `3 − tr(R*ᵀR)` is computed as `½‖R − R*‖²_F` (equal for rotations): near the solution the
//! trace is ≈ 3 and the direct form would lose every significant digit in `f32`.

use crate::kinematics::Pose;
use glam::Mat3;

/// π²/4, the weight of eq. (9).
pub const PI2_OVER_4: f32 = std::f32::consts::PI * std::f32::consts::PI / 4.0;

/// `‖R − R*‖²_F`.
#[inline]
fn frobenius_gap(r: &Mat3, r_star: &Mat3) -> f32 {
    let dx = r.x_axis - r_star.x_axis;
    let dy = r.y_axis - r_star.y_axis;
    let dz = r.z_axis - r_star.z_axis;
    dx.dot(dx) + dy.dot(dy) + dz.dot(dz)
}

/// `3 − tr(R*ᵀR)`, the rotational term of eq. (9) before the π²/4 weight.
#[inline]
#[must_use]
pub fn trace_gap(r: &Mat3, r_star: &Mat3) -> f32 {
    0.5 * frobenius_gap(r, r_star)
}

/// The solver's objective for one fingertip, eqs. (9) and (13): `(π²/4)(3 − tr) + Δ²/L²`
/// (dimensionless; `inv_l2` = 1/L² in mm⁻²).
#[inline]
#[must_use]
pub fn objective(tip: &Pose, target: &Pose, inv_l2: f32) -> f32 {
    let dp = tip.pos - target.pos;
    PI2_OVER_4 * trace_gap(&tip.rot, &target.rot) + dp.dot(dp) * inv_l2
}

/// Eq. (8): the exact angle φ (radians, in [0, π]) of the rotation from `target` to `tip`,
/// computed as `2·asin(‖R − R*‖/(2√2))`, accurate near zero where `acos` is not.
#[must_use]
pub fn angle(tip: &Pose, target: &Pose) -> f32 {
    let s = libm::sqrtf(frobenius_gap(&tip.rot, &target.rot)) / (2.0 * std::f32::consts::SQRT_2);
    2.0 * libm::asinf(s.min(1.0))
}

/// Δ, the distance between the two origins (mm).
#[must_use]
pub fn position_error(tip: &Pose, target: &Pose) -> f32 {
    (tip.pos - target.pos).length()
}

/// Eq. (2) with the exact angle of eq. (8): `√(φ² + Δ²/L²)`, `l` in mm.
#[must_use]
pub fn distance(tip: &Pose, target: &Pose, l: f32) -> f32 {
    let phi = angle(tip, target);
    let d = position_error(tip, target) / l;
    libm::sqrtf(phi * phi + d * d)
}
