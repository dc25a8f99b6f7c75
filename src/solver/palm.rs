//! Starts taken from the grasp itself, for any model with three fingers or more: where would
//! the palm have to be for the fingertips, in a natural finger posture, to sit on their targets?
//!
//! 1. The hand frame `H = F(A−1)·Rz(θA)` (θA in finger 1's convention) carries every finger
//!    rigidly for given finger joints. With the fingers at mid-range, the fingertips (and a
//!    point along each fingertip's z axis, so that the normals count too) are fixed points in H.
//! 2. Horn's quaternion method fits the rigid motion taking those points to the targets (and
//!    points along the targets' z axes): the palm pose that best matches the grasp.
//! 3. The arm alone (A joints, 6 error rows) is solved for that palm pose by damped least
//!    squares from a few starts; the best arm configurations, fingers at mid-range, are the
//!    grasp's starts. They land in the right arm branch far more often than a sequence point.

use glam::{DQuat, DVec3, Mat3, Quat, Vec3};

use super::common::start_configuration;
use super::lsq::{cholesky_solve, motion, rotation_log};
use crate::kinematics::{HandArm, Pose};

/// How far along a fingertip's z axis (the contact normal) the second point of each finger is
/// taken (mm): it makes the fit respect the normals' directions.
const NORMAL_ARM_MM: f32 = 40.0;
/// Arm starts tried for the palm pose: mid-range, then this many points of the start sequence.
const ARM_STARTS: u64 = 8;
/// Iterations of each arm solve.
const ARM_ITERATIONS: u32 = 15;
/// At most this many grasp starts are returned.
const MAX_STARTS: usize = 3;

/// Starts for the grasp `targets`: arm configurations that put the palm where the fitted pose
/// says, fingers at mid-range, best first. Empty for hands of fewer than three fingers.
#[must_use]
pub fn grasp_starts(model: &HandArm, targets: &[Pose], weight_l: f32) -> Vec<Vec<f32>> {
    let Some((palm, mid)) = fitted_palm(model, targets) else {
        return Vec::new();
    };
    arm_starts(model, &palm, &mid, weight_l)
        .into_iter()
        .take(MAX_STARTS)
        .map(|(_, q)| q)
        .collect()
}

/// The palm pose fitted to `targets` with the fingers at mid-range, and that mid-range
/// configuration; `None` for hands of fewer than three fingers or targets that fix no pose.
fn fitted_palm(model: &HandArm, targets: &[Pose]) -> Option<(Pose, Vec<f32>)> {
    let k = model.finger_count();
    if k < 3 || targets.len() != k || model.arm_dof() == 0 {
        return None;
    }
    let mid = model.mid_configuration();
    let frames = model.forward(&mid);
    let to_hand = model.hand_frame(&frames.arm, &mid).inverse();
    let mut local = Vec::with_capacity(2 * k);
    let mut world = Vec::with_capacity(2 * k);
    for (f, t) in targets.iter().enumerate() {
        let tip = frames.tip(f);
        for s in [0.0, NORMAL_ARM_MM] {
            let p = tip.pos + tip.z_axis() * s;
            local.push(to_hand.rot * p + to_hand.pos);
            world.push(t.pos + t.z_axis() * s);
        }
    }
    fit_rigid(&local, &world).map(|palm| (palm, mid))
}

/// Arm configurations (fingers as in `mid`) that put the hand frame at `palm`, from mid-range
/// and [`ARM_STARTS`] points of the start sequence, distinct branches only, best first with
/// their squared errors.
fn arm_starts(model: &HandArm, palm: &Pose, mid: &[f32], weight_l: f32) -> Vec<(f32, Vec<f32>)> {
    let a = model.arm_dof();
    let mut found: Vec<(f32, Vec<f32>)> = Vec::new();
    for index in 0..=ARM_STARTS {
        let mut q = if index == 0 {
            mid.to_vec()
        } else {
            start_configuration(model, index)
        };
        q[a..].copy_from_slice(&mid[a..]);
        let e2 = solve_arm(model, palm, weight_l, &mut q, ARM_ITERATIONS);
        if e2.is_finite()
            && !found
                .iter()
                .any(|(_, p)| p.iter().zip(&q).take(a).all(|(x, y)| (x - y).abs() < 0.2))
        {
            found.push((e2, q));
        }
    }
    found.sort_by(|x, y| x.0.total_cmp(&y.0));
    found
}

/// The other arm branches of configuration `q`: arm configurations that put the hand frame
/// where `q` has it (to 1 mm), the fingers as in `q`, each unlike `q`'s arm and each other.
/// With the fingertips where `q` has them, only the arm's links move: a kinematic answer
/// whose elbow or forearm goes through the table often has a branch that does not.
#[must_use]
pub fn arm_branches(model: &HandArm, q: &[f32], weight_l: f32) -> Vec<Vec<f32>> {
    let a = model.arm_dof();
    if a == 0 {
        return Vec::new();
    }
    let frames = model.forward(q);
    let palm = model.hand_frame(&frames.arm, q);
    let tolerance = (1.0 / weight_l).powi(2);
    arm_starts(model, &palm, q, weight_l)
        .into_iter()
        .filter(|(e2, b)| {
            *e2 < tolerance && !b.iter().zip(q).take(a).all(|(x, y)| (x - y).abs() < 0.2)
        })
        .map(|(_, b)| b)
        .collect()
}

/// The rigid motion `x ↦ R x + p` that best takes `from` onto `to` (least squares), by Horn's
/// quaternion method; `None` when the points do not fix a rotation.
fn fit_rigid(from: &[Vec3], to: &[Vec3]) -> Option<Pose> {
    let n = from.len() as f64;
    let cf = from.iter().map(|v| v.as_dvec3()).sum::<DVec3>() / n;
    let ct = to.iter().map(|v| v.as_dvec3()).sum::<DVec3>() / n;
    let mut s = [[0.0f64; 3]; 3];
    for (a, b) in from.iter().zip(to) {
        let (a, b) = (a.as_dvec3() - cf, b.as_dvec3() - ct);
        let (a, b) = (a.to_array(), b.to_array());
        for (i, ai) in a.iter().enumerate() {
            for (j, bj) in b.iter().enumerate() {
                s[i][j] += ai * bj;
            }
        }
    }
    let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = s;
    let mut m = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let (values, vectors) = jacobi_eigen(&mut m);
    let best = (0..4).max_by(|&i, &j| values[i].total_cmp(&values[j]))?;
    let mut sorted = values;
    sorted.sort_by(f64::total_cmp);
    if !(sorted[3] - sorted[2]).is_finite()
        || sorted[3] - sorted[2] < 1e-9 * sorted[3].abs().max(1.0)
    {
        return None;
    }
    let v = [
        vectors[0][best],
        vectors[1][best],
        vectors[2][best],
        vectors[3][best],
    ];
    let q = DQuat::from_xyzw(v[1], v[2], v[3], v[0]).normalize();
    let rot = Mat3::from_quat(Quat::from_xyzw(
        q.x as f32, q.y as f32, q.z as f32, q.w as f32,
    ));
    let pos = (ct - q * cf).as_vec3();
    (rot.is_finite() && pos.is_finite()).then(|| Pose::new(rot, pos))
}

/// Eigenvalues and eigenvectors (columns) of a symmetric 4 × 4 matrix by cyclic Jacobi
/// rotations (destroys `m`).
#[allow(clippy::needless_range_loop)] // the rotations read as the algebra writes them
fn jacobi_eigen(m: &mut [[f64; 4]; 4]) -> ([f64; 4], [[f64; 4]; 4]) {
    let mut v = [[0.0f64; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _ in 0..50 {
        let off: f64 = (0..4)
            .flat_map(|i| (0..4).map(move |j| (i, j)))
            .filter(|(i, j)| i != j)
            .map(|(i, j)| m[i][j] * m[i][j])
            .sum();
        if off < 1e-30 {
            break;
        }
        for p in 0..3 {
            for q in p + 1..4 {
                if m[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..4 {
                    let (mkp, mkq) = (m[k][p], m[k][q]);
                    m[k][p] = c * mkp - s * mkq;
                    m[k][q] = s * mkp + c * mkq;
                }
                for k in 0..4 {
                    let (mpk, mqk) = (m[p][k], m[q][k]);
                    m[p][k] = c * mpk - s * mqk;
                    m[q][k] = s * mpk + c * mqk;
                }
                for row in &mut v {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ([m[0][0], m[1][1], m[2][2], m[3][3]], v)
}

/// Damped least squares on the arm's joints (the first A of `q`, changed in place) so that the
/// hand frame reaches `palm`; returns the final squared error (position over L, rotation
/// weighted π/2, as the fingertips' errors).
pub(crate) fn solve_arm(
    model: &HandArm,
    palm: &Pose,
    weight_l: f32,
    q: &mut [f32],
    iterations: u32,
) -> f32 {
    let a = model.arm_dof();
    let half_pi = std::f32::consts::FRAC_PI_2;
    let mut arm = Vec::with_capacity(a);
    let error = |arm: &[Pose], q: &[f32]| {
        let h = model.hand_frame(arm, q);
        let dp = (palm.pos - h.pos) / weight_l;
        let w = rotation_log(palm.rot * h.rot.transpose()) * half_pi;
        (h, [dp.x, dp.y, dp.z, w.x, w.y, w.z])
    };
    let e2 = |e: &[f32; 6]| e.iter().map(|v| v * v).sum::<f32>();
    model.arm_forward_into(q, &mut arm);
    let (mut h, mut e) = error(&arm, q);
    let mut lambda = 1e-2f64;
    let mut jac = vec![[0.0f32; 6]; a];
    let mut normal = vec![0.0f64; a * a];
    let mut g = vec![0.0f64; a];
    let mut dq = vec![0.0f64; a];
    let mut trial = q.to_vec();
    for _ in 0..iterations {
        if e2(&e) < 1e-6 {
            break;
        }
        for (j, col) in jac.iter_mut().enumerate() {
            let (dp, dr) = motion(model.kind(j), &arm[j], h.pos);
            let dp = dp / weight_l;
            let dr = dr * half_pi;
            *col = [dp.x, dp.y, dp.z, dr.x, dr.y, dr.z];
        }
        for i in 0..a {
            g[i] = (0..6).map(|r| f64::from(jac[i][r]) * f64::from(e[r])).sum();
            for j in 0..a {
                normal[i * a + j] = (0..6)
                    .map(|r| f64::from(jac[i][r]) * f64::from(jac[j][r]))
                    .sum::<f64>()
                    + if i == j { lambda } else { 0.0 };
            }
        }
        if !cholesky_solve(&mut normal, &g, &mut dq, a) {
            lambda *= 4.0;
            continue;
        }
        for j in 0..a {
            let (lo, hi) = model.limits(j);
            trial[j] = (q[j] + dq[j] as f32).clamp(lo, hi);
        }
        model.arm_forward_into(&trial, &mut arm);
        let (h2, e_new) = error(&arm, &trial);
        if e2(&e_new) < e2(&e) {
            q[..a].copy_from_slice(&trial[..a]);
            h = h2;
            e = e_new;
            lambda = (lambda / 3.0).max(1e-9);
        } else {
            lambda *= 4.0;
            model.arm_forward_into(q, &mut arm);
        }
    }
    e2(&e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::rx90_mai;
    use crate::solver::sampling::SplitMix64;

    /// Random configurations inside the limits and their fingertips.
    fn random_grasps(model: &HandArm, seed: u64, n: usize) -> Vec<(Vec<f32>, Vec<Pose>)> {
        let mut rng = SplitMix64::new(seed);
        (0..n)
            .map(|_| {
                let q: Vec<f32> = (0..model.dof())
                    .map(|i| {
                        let (lo, hi) = model.limits(i);
                        rng.range(lo, hi)
                    })
                    .collect();
                let tips = model.fingertips(&q);
                (q, tips)
            })
            .collect()
    }

    #[test]
    fn the_fit_recovers_a_rigid_motion() {
        let pts: Vec<Vec3> = [
            [0.0, 0.0, 0.0],
            [100.0, 0.0, 10.0],
            [0.0, 80.0, -20.0],
            [30.0, 40.0, 90.0],
        ]
        .iter()
        .map(|p| Vec3::from(*p))
        .collect();
        let rot = Mat3::from_axis_angle(Vec3::new(0.3, -0.5, 0.8).normalize(), 2.1);
        let pos = Vec3::new(400.0, -120.0, 650.0);
        let moved: Vec<Vec3> = pts.iter().map(|p| rot * *p + pos).collect();
        let fit = fit_rigid(&pts, &moved).unwrap();
        assert!((fit.pos - pos).length() < 1e-3, "{:?}", fit.pos);
        assert!(
            (fit.rot - rot).abs_diff_eq(Mat3::ZERO, 1e-5),
            "{:?}",
            fit.rot
        );
        // Collinear points do not fix a rotation.
        let line: Vec<Vec3> = (0..4).map(|i| Vec3::X * i as f32).collect();
        assert!(fit_rigid(&line, &line).is_none());
    }

    #[test]
    fn the_arm_reaches_a_palm_pose_it_can_reach() {
        // The palm pose of a random configuration: the arm solve, given enough iterations,
        // gets there from one of a few starts (the grasp starts use fewer: a start need not
        // be exact).
        let model = rx90_mai();
        for (q, _) in random_grasps(&model, 5, 10) {
            let frames = model.forward(&q);
            let palm = model.hand_frame(&frames.arm, &q);
            let best = (1..=8)
                .map(|i| {
                    let mut s = start_configuration(&model, i);
                    solve_arm(&model, &palm, 80.0, &mut s, 100)
                })
                .fold(f32::INFINITY, f32::min);
            assert!(best < 1e-3, "palm pose error {best}");
        }
    }

    #[test]
    fn grasp_starts_are_inside_the_limits() {
        let model = rx90_mai();
        for (_, targets) in random_grasps(&model, 9, 10) {
            let starts = grasp_starts(&model, &targets, 80.0);
            assert!(!starts.is_empty());
            for s in starts {
                model.check_joints(&s, 0.0).unwrap();
            }
        }
    }

    #[test]
    fn other_arm_branches_keep_the_fingertips_where_they_are() {
        // FK of each branch: the same fingertips (the hand where q has it), another arm.
        let model = rx90_mai();
        let mut with_branches = 0;
        let grasps = random_grasps(&model, 21, 12);
        for (q, tips) in &grasps {
            let branches = arm_branches(&model, q, 80.0);
            with_branches += usize::from(!branches.is_empty());
            for b in &branches {
                model.check_joints(b, 0.0).unwrap();
                let arm_change = b
                    .iter()
                    .zip(q)
                    .take(6)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f32::max);
                assert!(arm_change >= 0.2, "a branch {arm_change} rad from q's arm");
                assert_eq!(&b[6..], &q[6..], "the fingers as in q");
                for (t, u) in model.fingertips(b).iter().zip(tips) {
                    assert!(
                        (t.pos - u.pos).length() < 1.5,
                        "a fingertip {} mm off",
                        (t.pos - u.pos).length()
                    );
                    assert!(rotation_log(t.rot * u.rot.transpose()).length() < 0.02);
                }
            }
        }
        assert!(
            with_branches * 2 >= grasps.len(),
            "{with_branches} of {} have another branch",
            grasps.len()
        );
    }
}
