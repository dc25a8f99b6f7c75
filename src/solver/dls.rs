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

use serde::{Deserialize, Serialize};

use super::common::{start_configuration, IkSolver, Solution, Start, Status, Tolerances};
use super::lsq::{check_damping, cholesky_solve, errors, jacobian, ROWS};
use super::retrials::{retrial_accessors, Retrials};
use crate::error::Result;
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
        check_damping(
            "lambda_start",
            self.lambda_start,
            self.lambda_min,
            self.lambda_max,
        )?;
        Ok(())
    }
}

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

    retrial_accessors!();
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::rx90_mai;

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
