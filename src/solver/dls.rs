//! The baseline: damped least squares (Levenberg–Marquardt) on the stacked fingertip Jacobian.
//!
//! This is the field's standard method (KDL's `ChainIkSolverPos_LMA`, the first half of
//! TRAC-IK, most browser IK solvers), put on the same model, the same metric and the same success
//! test as the paper's method so that the two can be compared on the same grasps:
//!
//! * Error of fingertip k, 6 rows: position `(p* − p)/L` and rotation `(π/2)·log(R*Rᵀ)` (the
//!   axis-angle vector, in the base frame). `½`-free, its squared norm is `Δ²/L² + (π²/4)φ²`,
//!   the small-angle form of the objective `F_k` of eqs. (9) and (13). K = 4 fingers: 24 rows.
//! * Jacobian, 24 × 34, from the joint axes (origin `o`, unit direction `z`, base frame): a
//!   revolute joint moves fingertip k by `z × (p − o)` and turns it by `z`. Arm joints move every
//!   fingertip, a finger's joints only its own.
//! * Step: `(JᵀJ + λI)Δq = Jᵀe`, solved by Cholesky (34 × 34, `f64`); λ adapted as in
//!   Levenberg–Marquardt (smaller after a step that lowers the error, larger after one that does
//!   not, which is then undone). Joints at a limit that the step would push further out are held
//!   for that step; every step is clamped to the limits.
//! * Restarts: every tenth iteration the relative decrement of the mean F is compared with δ
//!   (the paper's test), and the trial restarts from the next point of the same Halton start
//!   sequence ([`start_configuration`]) when it is below δ or when λ has grown past
//!   [`DlsParams::lambda_max`].
//! * Success: the mean F of eq. (14), by forward kinematics, below ε — the paper's test.
//!
//! An iteration is one linear solve and one forward kinematics (a rejected step counts too).

use std::borrow::Borrow;

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

use super::common::{start_configuration, IkSolver, Solution, Start, Status, Tolerances};
use super::metric;
use super::retrials::Retrials;
use crate::error::{Error, Result};
use crate::grasp::Grasp;
use crate::kinematics::{HandArm, Pose, TreeFrames};

/// Parameters of the damped-least-squares baseline. `Default`: the paper's L, ε, δ and an
/// iteration budget that costs about as much time as the paper's I_max = 25,000.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DlsParams {
    /// L, ε, δ as in the paper; I_max [`DLS_MAX_ITERATIONS`] by default.
    #[serde(flatten)]
    pub tolerances: Tolerances,
    /// λ at the start of each trial.
    pub lambda_start: f32,
    /// λ never goes below this.
    pub lambda_min: f32,
    /// A trial whose λ grows past this is stuck: a retrial.
    pub lambda_max: f32,
}

/// The default iteration budget: one DLS iteration (a 34 × 34 solve and a forward kinematics)
/// costs about 3.5 of the paper's single-joint iterations on the RX90 + MA-I (criterion,
/// README Benchmarks), so 7,000 ≈ the paper's I_max = 25,000 in time.
pub const DLS_MAX_ITERATIONS: u32 = 7_000;

impl Default for DlsParams {
    fn default() -> Self {
        DlsParams::with_tolerances(Tolerances {
            max_iterations: DLS_MAX_ITERATIONS,
            ..Tolerances::default()
        })
    }
}

impl DlsParams {
    /// These tolerances (I_max included) with the default damping.
    #[must_use]
    pub fn with_tolerances(tolerances: Tolerances) -> Self {
        DlsParams {
            tolerances,
            lambda_start: 1e-2,
            lambda_min: 1e-7,
            lambda_max: 1e4,
        }
    }

    /// Checks every parameter's domain.
    pub fn validate(&self) -> Result<()> {
        self.tolerances.validate()?;
        let ok = |v: f32| v.is_finite() && v > 0.0;
        if !(ok(self.lambda_start) && ok(self.lambda_min) && ok(self.lambda_max)) {
            return Err(Error::params(
                "lambda",
                "λ start, min and max must be positive",
            ));
        }
        if !(self.lambda_min <= self.lambda_start && self.lambda_start <= self.lambda_max) {
            return Err(Error::params(
                "lambda",
                format!(
                    "need lambda_min ≤ lambda_start ≤ lambda_max, got {} ≤ {} ≤ {}",
                    self.lambda_min, self.lambda_start, self.lambda_max
                ),
            ));
        }
        Ok(())
    }
}

/// Rows of the error of one fingertip.
const ROWS: usize = 6;

/// The state of one damped-least-squares solve. Scratch memory is allocated once, in
/// [`DlsSolver::new`].
#[derive(Clone, Debug)]
pub struct DlsSolver<M: Borrow<HandArm>> {
    model: M,
    targets: Vec<Pose>,
    params: DlsParams,
    inv_l2: f32,
    /// Current configuration (radians) and its frames, error, Jacobian.
    q: Vec<f32>,
    frames: TreeFrames,
    err: Vec<f32>,
    jac: Vec<f32>,
    /// ½-free squared error `|e|²` and mean F of `q`.
    e2: f32,
    f: f32,
    /// Candidate configuration and its frames and error.
    q_try: Vec<f32>,
    frames_try: TreeFrames,
    err_try: Vec<f32>,
    /// Normal equations (n × n, row-major) and right-hand side, `f64`.
    h: Vec<f64>,
    g: Vec<f64>,
    /// Rows `[r0, r1)` where column i of the Jacobian can be non-zero.
    spans: Vec<(usize, usize)>,
    dq: Vec<f64>,
    lambda: f32,
    retrials: Retrials,
}

impl<M: Borrow<HandArm>> DlsSolver<M> {
    /// Prepares a solve of `grasp` from `start` (a warm start, or the sequence's first point).
    pub fn new(model: M, grasp: &Grasp, params: DlsParams, start: Start) -> Result<Self> {
        params.validate()?;
        let m: &HandArm = model.borrow();
        grasp.check_for(m)?;
        let q = start.configuration(m)?;
        let n = m.dof();
        let rows = ROWS * m.finger_count();
        let targets = grasp.targets().to_vec();
        let inv_l2 = params.tolerances.inv_l2();
        let weight_l = params.tolerances.weight_l;
        // The start's FK, error, F and Jacobian (what `linearize` keeps up to date).
        let mut frames = TreeFrames::default();
        m.forward_into(&q, &mut frames);
        let mut err = vec![0.0; rows];
        let (e2, f) = errors(&frames, &targets, weight_l, inv_l2, &mut err);
        let mut jac = vec![0.0; rows * n];
        jacobian(m, &frames, weight_l, &mut jac);
        Ok(DlsSolver {
            targets,
            params,
            inv_l2,
            q_try: q.clone(),
            retrials: Retrials::new(&q, f, &params.tolerances),
            q,
            frames,
            err,
            jac,
            e2,
            f,
            frames_try: TreeFrames::default(),
            err_try: vec![0.0; rows],
            h: vec![0.0; n * n],
            g: vec![0.0; n],
            spans: (0..n)
                .map(|i| {
                    if i < m.arm_dof() {
                        (0, rows)
                    } else {
                        let k = m.finger_joint(i).0;
                        (ROWS * k, ROWS * (k + 1))
                    }
                })
                .collect(),
            dq: vec![0.0; n],
            lambda: params.lambda_start,
            model,
        })
    }

    /// The current damping λ.
    #[must_use]
    pub fn lambda(&self) -> f32 {
        self.lambda
    }

    /// FK, error, F and Jacobian of the current configuration.
    fn linearize(&mut self) {
        let model: &HandArm = self.model.borrow();
        model.forward_into(&self.q, &mut self.frames);
        let (e2, f) = errors(
            &self.frames,
            &self.targets,
            self.params.tolerances.weight_l,
            self.inv_l2,
            &mut self.err,
        );
        self.e2 = e2;
        self.f = f;
        jacobian(
            model,
            &self.frames,
            self.params.tolerances.weight_l,
            &mut self.jac,
        );
    }
}

impl<M: Borrow<HandArm>> IkSolver for DlsSolver<M> {
    /// One damped step: solve, clamp, evaluate; keep it if it lowers the error.
    /// Does nothing once the status is no longer [`Status::Running`].
    fn step(&mut self) -> Status {
        if self.retrials.status() != Status::Running {
            return self.retrials.status();
        }
        let model: &HandArm = self.model.borrow();
        let n = model.dof();

        // g = Jᵀe, H = JᵀJ + λI (f64 sums), over the rows where both columns can be non-zero:
        // an arm joint's column spans every fingertip's rows, a finger joint's only its own.
        let spans = &self.spans;
        let span = |i: usize| spans[i];
        for i in 0..n {
            let (r0, r1) = span(i);
            let mut gi = 0.0f64;
            for r in r0..r1 {
                gi += f64::from(self.jac[r * n + i]) * f64::from(self.err[r]);
            }
            self.g[i] = gi;
        }
        for i in 0..n {
            let (ri0, ri1) = span(i);
            for j in i..n {
                let (rj0, rj1) = span(j);
                let mut hij = 0.0f64;
                for r in ri0.max(rj0)..ri1.min(rj1) {
                    hij += f64::from(self.jac[r * n + i]) * f64::from(self.jac[r * n + j]);
                }
                self.h[i * n + j] = hij;
                self.h[j * n + i] = hij;
            }
            self.h[i * n + i] += f64::from(self.lambda);
        }
        // Joints at a limit that the descent direction pushes further out are held.
        for i in 0..n {
            let (lo, hi) = model.limits(i);
            let out = (self.q[i] <= lo && self.g[i] < 0.0) || (self.q[i] >= hi && self.g[i] > 0.0);
            if out {
                for j in 0..n {
                    self.h[i * n + j] = 0.0;
                    self.h[j * n + i] = 0.0;
                }
                self.h[i * n + i] = 1.0;
                self.g[i] = 0.0;
            }
        }
        let solved = cholesky_solve(&mut self.h, &self.g, &mut self.dq, n);

        let mut accepted = false;
        if solved {
            for i in 0..n {
                let (lo, hi) = model.limits(i);
                self.q_try[i] = (self.q[i] + self.dq[i] as f32).clamp(lo, hi);
            }
            model.forward_into(&self.q_try, &mut self.frames_try);
            let (e2, f_try) = errors(
                &self.frames_try,
                &self.targets,
                self.params.tolerances.weight_l,
                self.inv_l2,
                &mut self.err_try,
            );
            if e2 < self.e2 {
                accepted = true;
                std::mem::swap(&mut self.q, &mut self.q_try);
                std::mem::swap(&mut self.frames, &mut self.frames_try);
                std::mem::swap(&mut self.err, &mut self.err_try);
                self.e2 = e2;
                self.f = f_try;
                jacobian(
                    model,
                    &self.frames,
                    self.params.tolerances.weight_l,
                    &mut self.jac,
                );
                self.lambda = (self.lambda / 3.0).max(self.params.lambda_min);
            }
        }
        if !accepted {
            self.lambda *= 4.0;
        }
        // The paper's relative-decrement test every tenth iteration; a λ grown past its
        // maximum is a stuck trial too: either starts a retrial.
        let stuck = self.lambda > self.params.lambda_max;
        let (_, new_trial) = self.retrials.end_iteration(&self.q, self.f, stuck);
        if new_trial {
            self.q = start_configuration(self.model.borrow(), self.retrials.next_start());
            self.lambda = self.params.lambda_start;
            self.linearize();
            self.retrials.track_best(&self.q, self.f);
        }
        self.retrials.status()
    }

    fn status(&self) -> Status {
        self.retrials.status()
    }

    fn iterations(&self) -> u32 {
        self.retrials.iterations()
    }

    fn retrials(&self) -> u32 {
        self.retrials.retrials()
    }

    fn joints(&self) -> &[f32] {
        &self.q
    }

    fn objective(&self) -> f32 {
        self.f
    }

    /// The answer so far: the current configuration when found, otherwise the best one seen.
    /// `found` is decided by a fresh forward kinematics of the returned joints (the paper's
    /// test, as for [`super::PaperSolver`]).
    fn solution(&self) -> Solution {
        self.retrials.solution(
            self.model.borrow(),
            &self.targets,
            &self.q,
            &self.params.tolerances,
        )
    }
}

/// Solves `grasp` with the damped-least-squares baseline: [`DlsSolver`] run to the end.
pub fn solve_dls(
    model: &HandArm,
    grasp: &Grasp,
    params: DlsParams,
    start: Start,
) -> Result<Solution> {
    Ok(DlsSolver::new(model, grasp, params, start)?.run())
}

/// The rotation vector ω with `exp([ω]×) = r` (|ω| ≤ π), accurate near the identity.
fn rotation_log(r: glam::Mat3) -> Vec3 {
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
fn errors(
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

/// The stacked Jacobian (rows × dof, row-major) of [`errors`]' rows, up to sign: column i is
/// how fingertip k moves, `z × (p − o)/L`, and turns, `(π/2)·z`, per radian of joint i.
fn jacobian(model: &HandArm, frames: &TreeFrames, weight_l: f32, jac: &mut [f32]) {
    let n = model.dof();
    let a = model.arm_dof();
    let half_pi = std::f32::consts::FRAC_PI_2;
    jac.iter_mut().for_each(|v| *v = 0.0);
    let mut put = |k: usize, col: usize, axis: &Pose, tip: &Pose| {
        let z = axis.z_axis();
        let dp = z.cross(tip.pos - axis.pos) / weight_l;
        let dr = z * half_pi;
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

/// Solves `h x = g` for a symmetric positive-definite `h` (n × n, row-major, overwritten by its
/// Cholesky factor). Returns false when `h` is not positive definite.
fn cholesky_solve(h: &mut [f64], g: &[f64], x: &mut [f64], n: usize) -> bool {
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
    // L y = g, then Lᵀ x = y.
    for i in 0..n {
        let mut s = g[i];
        for k in 0..i {
            s -= h[i * n + k] * x[k];
        }
        x[i] = s / h[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= h[k * n + i] * x[k];
        }
        x[i] = s / h[i * n + i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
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

    #[test]
    fn solves_a_grasp_made_by_forward_kinematics() {
        let model = rx90_mai();
        let mut q = model.mid_configuration();
        q[0] += 0.4;
        q[2] -= 0.3;
        q[4] += 0.2;
        let grasp = Grasp::from_configuration(&model, &q);
        let sol = solve_dls(&model, &grasp, DlsParams::default(), Start::Sequence).unwrap();
        assert!(sol.found, "{sol:?}");
        for e in &sol.fingers {
            assert!(e.position_mm < 1.0 && e.angle_deg < 1.0, "{e:?}");
        }
        model.check_joints(&sol.joints, 0.0).unwrap();
    }

    #[test]
    fn warm_start_at_the_answer_takes_no_iteration() {
        let model = rx90_mai();
        let q = model.mid_configuration();
        let grasp = Grasp::from_configuration(&model, &q);
        let sol = solve_dls(&model, &grasp, DlsParams::default(), Start::From(q)).unwrap();
        assert!(sol.found);
        assert_eq!(sol.iterations, 0);
    }

    #[test]
    fn rejects_bad_parameters() {
        let p = DlsParams {
            lambda_min: -1.0,
            ..DlsParams::default()
        };
        assert!(p.validate().is_err());
        let mut p = DlsParams::default();
        p.tolerances.epsilon = f32::NAN;
        assert!(p.validate().is_err());
    }
}
