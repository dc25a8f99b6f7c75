//! The least-squares kit of the Jacobian solvers (the DLS baseline and the fast solver): the
//! stacked fingertip error, its Jacobian from the joint axes, the rotation log and a small
//! Cholesky solve.
//!
//! * Error of fingertip k, 6 rows: position `(p* − p)/L` and rotation `(π/2)·log(R*Rᵀ)` (the
//!   axis-angle vector, in the base frame). Its squared norm is `Δ²/L² + (π²/4)φ²`, the
//!   small-angle form of the objective `F_k` of eqs. (9) and (13).
//! * Jacobian, from the joint axes (origin `o`, unit direction `z`, base frame): a revolute
//!   joint moves fingertip k by `z × (p − o)` and turns it by `z`. Arm joints move every
//!   fingertip, a finger's joints only its own.

use glam::{Quat, Vec3};

use super::metric;
use crate::error::{Error, Result};
use crate::kinematics::{HandArm, JointKind, Pose, TreeFrames};

/// Rows of the error of one fingertip.
pub(crate) const ROWS: usize = 6;

/// The rotation vector ω with `exp([ω]×) = r` (|ω| ≤ π), accurate near the identity.
pub(crate) fn rotation_log(r: glam::Mat3) -> Vec3 {
    let mut quat = Quat::from_mat3(&r);
    if quat.w < 0.0 {
        quat = -quat;
    }
    let v = Vec3::new(quat.x, quat.y, quat.z);
    let s = v.length();
    if s < 1e-12 {
        return 2.0 * v;
    }
    v * (2.0 * libm::atan2f(s, quat.w) / s)
}

/// Stacked error (position `(p* − p)/L`, rotation `(π/2)·log(R*Rᵀ)`) into `out`; returns
/// `(|e|², mean F)`.
pub(crate) fn errors(
    frames: &TreeFrames,
    targets: &[Pose],
    weight_l: f32,
    inv_l2: f32,
    out: &mut [f32],
) -> (f32, f32) {
    let half_pi = std::f32::consts::FRAC_PI_2;
    let mut e2 = 0.0;
    let mut f = 0.0;
    for (k, t) in targets.iter().enumerate() {
        let tip = frames.tip(k);
        let dp = (t.pos - tip.pos) / weight_l;
        let w = rotation_log(t.rot * tip.rot.transpose()) * half_pi;
        let e = &mut out[ROWS * k..ROWS * (k + 1)];
        e[..3].copy_from_slice(&dp.to_array());
        e[3..].copy_from_slice(&w.to_array());
        e2 += dp.length_squared() + w.length_squared();
        f += metric::objective(tip, t, inv_l2);
    }
    (e2, f / targets.len() as f32)
}

/// How fingertip point `p` moves, per unit of a joint of kind `kind` whose axis is the z axis
/// of `axis`: `(z × (p − o), z)` (translation, rotation) per radian of a revolute joint,
/// `(z, 0)` per mm of a prismatic one.
#[inline]
pub(crate) fn motion(kind: JointKind, axis: &Pose, p: Vec3) -> (Vec3, Vec3) {
    let z = axis.z_axis();
    match kind {
        JointKind::Revolute => (z.cross(p - axis.pos), z),
        JointKind::Prismatic => (z, Vec3::ZERO),
    }
}

/// The stacked Jacobian (rows × dof, row-major) of [`errors`]' rows, up to sign: column i is
/// how fingertip k moves, `z × (p − o)/L`, and turns, `(π/2)·z`, per radian of joint i (per
/// mm of a prismatic joint: `z/L` and no turn).
pub(crate) fn jacobian(model: &HandArm, frames: &TreeFrames, weight_l: f32, jac: &mut [f32]) {
    let n = model.dof();
    let a = model.arm_dof();
    let half_pi = std::f32::consts::FRAC_PI_2;
    jac.iter_mut().for_each(|v| *v = 0.0);
    let mut put = |k: usize, col: usize, axis: &Pose, tip: &Pose| {
        let (dp, dr) = motion(model.kind(col), axis, tip.pos);
        let dp = dp / weight_l;
        let dr = dr * half_pi;
        let base = ROWS * k;
        for (r, v) in dp.to_array().into_iter().chain(dr.to_array()).enumerate() {
            jac[(base + r) * n + col] = v;
        }
    };
    for k in 0..model.finger_count() {
        let tip = *frames.tip(k);
        for j in 0..a {
            put(k, j, &frames.arm[j], &tip);
        }
        let start = model.finger_start(k);
        for i in 0..model.fingers()[k].joints.len() {
            put(k, start + i, &frames.fingers[k][i], &tip);
        }
    }
}

/// Checks a Levenberg–Marquardt damping schedule: λ's start, floor and ceiling positive,
/// finite and ordered (`floor ≤ start ≤ ceiling`). The error names `lambda`; `name` is the
/// start's field.
pub(crate) fn check_damping(name: &str, start: f32, min: f32, max: f32) -> Result<()> {
    let ok = |v: f32| v.is_finite() && v > 0.0;
    if !(ok(start) && ok(min) && ok(max)) {
        return Err(Error::params(
            "lambda",
            format!("{name}, lambda_min and lambda_max must be positive and finite, got {start}, {min} and {max}"),
        ));
    }
    if !(min <= start && start <= max) {
        return Err(Error::params(
            "lambda",
            format!("need lambda_min ≤ {name} ≤ lambda_max, got {min} ≤ {start} ≤ {max}"),
        ));
    }
    Ok(())
}

/// Solves `h x = g` for a symmetric positive-definite `h` (n × n, row-major, overwritten by its
/// Cholesky factor). Returns false when `h` is not positive definite.
pub(crate) fn cholesky_solve(h: &mut [f64], g: &[f64], x: &mut [f64], n: usize) -> bool {
    if !cholesky_factor(h, n) {
        return false;
    }
    x[..n].copy_from_slice(&g[..n]);
    forward_substitute(h, x, n);
    backward_substitute(h, x, n);
    true
}

/// Factors a symmetric positive-definite `h` (n × n, row-major) in place: its lower triangle
/// becomes L with `h = L Lᵀ`. Returns false when `h` is not positive definite.
pub(crate) fn cholesky_factor(h: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = h[j * n + j];
        for k in 0..j {
            d -= h[j * n + k] * h[j * n + k];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        h[j * n + j] = d;
        for i in j + 1..n {
            let mut s = h[i * n + j];
            for k in 0..j {
                s -= h[i * n + k] * h[j * n + k];
            }
            h[i * n + j] = s / d;
        }
    }
    true
}

/// `L y = x` in place, L the factor of [`cholesky_factor`].
pub(crate) fn forward_substitute(l: &[f64], x: &mut [f64], n: usize) {
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[i * n + k] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
}

/// `Lᵀ y = x` in place.
pub(crate) fn backward_substitute(l: &[f64], x: &mut [f64], n: usize) {
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l[k * n + i] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::Grasp;
    use crate::kinematics::rx90_mai;

    #[test]
    fn cholesky_solves_a_known_system() {
        // h = A Aᵀ + I for a fixed A; check h x = g by multiplying back.
        let n = 5;
        let a: Vec<f64> = (0..n * n).map(|i| ((i * 7 % 11) as f64) - 5.0).collect();
        let mut h = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                h[i * n + j] = (0..n).map(|k| a[i * n + k] * a[j * n + k]).sum::<f64>();
            }
            h[i * n + i] += 1.0;
        }
        let g: Vec<f64> = (0..n).map(|i| i as f64 - 1.5).collect();
        let h0 = h.clone();
        let mut x = vec![0.0; n];
        assert!(cholesky_solve(&mut h, &g, &mut x, n));
        for i in 0..n {
            let r: f64 = (0..n).map(|j| h0[i * n + j] * x[j]).sum();
            assert!((r - g[i]).abs() < 1e-9, "row {i}: {r} vs {}", g[i]);
        }
    }

    #[test]
    fn rotation_log_inverts_the_exponential() {
        for (axis, angle) in [
            (Vec3::X, 1e-4f32),
            (Vec3::new(1.0, 2.0, -0.5).normalize(), 0.7),
            (Vec3::new(-0.3, 0.2, 0.9).normalize(), 3.0),
        ] {
            let r = glam::Mat3::from_axis_angle(axis, angle);
            let w = rotation_log(r);
            assert!((w - axis * angle).length() < 1e-5 * angle.max(1.0), "{w:?}");
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        // The error e(q) moves by −J Δq for a small joint change (e is target − current).
        let model = rx90_mai();
        let q0 = model.mid_configuration();
        let mut q_t = q0.clone();
        for (i, v) in q_t.iter_mut().enumerate() {
            *v += 0.01 * ((i % 5) as f32 - 2.0);
        }
        let grasp = Grasp::from_configuration(&model, &q_t);
        let l = 80.0;
        let frames = model.forward(&q0);
        let n = model.dof();
        let rows = ROWS * model.finger_count();
        let mut jac = vec![0.0; rows * n];
        jacobian(&model, &frames, l, &mut jac);
        let mut e0 = vec![0.0; rows];
        errors(&frames, grasp.targets(), l, 1.0 / (l * l), &mut e0);
        let h = 1e-3f32;
        for i in 0..n {
            let (mut qp, mut qm) = (q0.clone(), q0.clone());
            qp[i] += h;
            qm[i] -= h;
            let (mut ep, mut em) = (vec![0.0; rows], vec![0.0; rows]);
            errors(
                &model.forward(&qp),
                grasp.targets(),
                l,
                1.0 / (l * l),
                &mut ep,
            );
            errors(
                &model.forward(&qm),
                grasp.targets(),
                l,
                1.0 / (l * l),
                &mut em,
            );
            for r in 0..rows {
                let fd = -(ep[r] - em[r]) / (2.0 * h);
                let an = jac[r * n + i];
                // The rotation rows use J_r = z, exact only to first order in the error: the
                // true derivative is (I − ½[ω]×)z (ω unscaled), off by at most ½|e_r|.
                let k = r / ROWS;
                let er = e0[ROWS * k + 3..ROWS * k + 6]
                    .iter()
                    .map(|v| v * v)
                    .sum::<f32>()
                    .sqrt();
                let tol = if r % ROWS < 3 { 2e-3 } else { 0.5 * er + 2e-3 };
                assert!(
                    (fd - an).abs() < tol,
                    "joint {i} row {r}: finite difference {fd}, Jacobian {an}"
                );
            }
        }
    }
}
