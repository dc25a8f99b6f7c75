//! The fast solver's linear algebra: the damped normal equations of a hand-arm tree, an
//! arrowhead (the arm's joints couple with every finger, a finger's only with the arm and
//! itself), solved by eliminating each finger's block (a Schur complement) and then the arm's
//! A × A system, in `f64`, with no allocation. Collision rows, which may couple the arm with
//! one or two fingers, are added to the blocks they touch (the coupling between two fingers
//! is left out: an approximation of JᵀJ that the LM's acceptance test makes safe).

use super::lsq::{
    backward_substitute as backward, cholesky_factor, cholesky_solve,
    forward_substitute as forward, ROWS,
};
use crate::collision::Proximity;
use crate::kinematics::{HandArm, TreeFrames};

/// Scratch of one LM step, allocated once per solve.
#[derive(Clone, Debug)]
pub(super) struct Workspace {
    /// Jacobian columns, 6 rows each: `arm[k][j]` how arm joint j moves fingertip k,
    /// `fingers[k][i]` how finger k's joint i moves its fingertip.
    pub(super) arm: Vec<Vec<[f32; ROWS]>>,
    pub(super) fingers: Vec<Vec<[f32; ROWS]>>,
    /// Right-hand side Jᵀe: the arm's part (then the Schur right-hand side), each finger's.
    pub(super) ga: Vec<f64>,
    pub(super) gf: Vec<Vec<f64>>,
    /// A × A: the arm block, then the Schur complement.
    pub(super) s: Vec<f64>,
    /// Per finger: the Cholesky factor L_k of its block D_k (n_k × n_k), W_k = L_k⁻¹ B_kᵀ
    /// (n_k × A) and z_k = L_k⁻¹ g_k.
    pub(super) d: Vec<Vec<f64>>,
    pub(super) w: Vec<Vec<f64>>,
    pub(super) z: Vec<Vec<f64>>,
    pub(super) rhs: Vec<f64>,
    pub(super) dq: Vec<f64>,
    pub(super) q_try: Vec<f32>,
    pub(super) frames_try: TreeFrames,
    pub(super) err_try: Vec<f32>,
    /// Collision residuals of the current step: each row's Jacobian over every joint
    /// (`n` entries) and its residual.
    pub(super) crow: Vec<f32>,
    pub(super) ce: Vec<f32>,
    pub(super) prox_try: Vec<Proximity>,
}

#[inline]
pub(super) fn dot(x: &[f32; ROWS], y: &[f32; ROWS]) -> f64 {
    f64::from(x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3] + x[4] * y[4] + x[5] * y[5])
}

/// Assembles the damped normal equations from the Jacobian's columns in `w` and solves them
/// through the arrowhead (each finger's block eliminated, then the arm's A × A system) into
/// `w.dq`. Returns false when a block is not positive definite.
pub(super) fn solve_step(model: &HandArm, w: &mut Workspace, lambda: f64) -> bool {
    let a = model.arm_dof();
    let n = model.dof();
    let rows = w.ce.len();
    // Σ over the collision rows of J[r][x]·J[r][y] (none without an environment).
    let extra = |crow: &[f32], x: usize, y: usize| -> f64 {
        let mut v = 0.0;
        for r in 0..rows {
            v += f64::from(crow[r * n + x]) * f64::from(crow[r * n + y]);
        }
        v
    };
    // The arm block, summed over the fingers, damped.
    for ii in 0..a {
        for jj in ii..a {
            let mut v: f64 = w.arm.iter().map(|cols| dot(&cols[ii], &cols[jj])).sum();
            if rows > 0 {
                v += extra(&w.crow, ii, jj);
            }
            w.s[ii * a + jj] = v;
            w.s[jj * a + ii] = v;
        }
        w.s[ii * a + ii] += lambda;
    }
    w.rhs.copy_from_slice(&w.ga);
    // Each finger's block eliminated: S −= B D⁻¹ Bᵀ = WᵀW, rhs −= B D⁻¹ g = Wᵀz, with
    // D = L Lᵀ, W = L⁻¹ Bᵀ, z = L⁻¹ g.
    for k in 0..model.finger_count() {
        let cols = &w.fingers[k];
        let nk = cols.len();
        let (d, wk, zk) = (&mut w.d[k], &mut w.w[k], &mut w.z[k]);
        let fs = model.finger_start(k);
        for ii in 0..nk {
            for jj in ii..nk {
                let mut v = dot(&cols[ii], &cols[jj]);
                if rows > 0 {
                    v += extra(&w.crow, fs + ii, fs + jj);
                }
                d[ii * nk + jj] = v;
                d[jj * nk + ii] = v;
            }
            d[ii * nk + ii] += lambda;
        }
        if !cholesky_factor(d, nk) {
            return false;
        }
        // W = L⁻¹ Bᵀ: Bᵀ (each column one arm joint's coupling), then forward substitution on
        // every column at once, row by row: each column's operations are `forward`'s, in its
        // order, while the columns' divisions overlap instead of waiting on each other.
        for ii in 0..nk {
            for aa in 0..a {
                let mut v = dot(&w.arm[k][aa], &cols[ii]);
                if rows > 0 {
                    v += extra(&w.crow, aa, fs + ii);
                }
                wk[ii * a + aa] = v;
            }
        }
        for ii in 0..nk {
            let (done, row) = wk.split_at_mut(ii * a);
            let l = &d[ii * nk..ii * nk + ii + 1];
            for (aa, x) in row[..a].iter_mut().enumerate() {
                let mut v = *x;
                for (t, lt) in l[..ii].iter().enumerate() {
                    v -= lt * done[t * a + aa];
                }
                *x = v / l[ii];
            }
        }
        zk.copy_from_slice(&w.gf[k]);
        forward(d, zk, nk);
        for ii in 0..a {
            for jj in ii..a {
                let mut v = 0.0;
                for t in 0..nk {
                    v += wk[t * a + ii] * wk[t * a + jj];
                }
                w.s[ii * a + jj] -= v;
                if jj != ii {
                    w.s[jj * a + ii] -= v;
                }
            }
            let mut v = 0.0;
            for t in 0..nk {
                v += wk[t * a + ii] * zk[t];
            }
            w.rhs[ii] -= v;
        }
    }
    if !cholesky_solve(&mut w.s, &w.rhs, &mut w.dq[..a], a) {
        return false;
    }
    // Back to each finger: Lᵀ Δq_k = z − W Δq_arm.
    let (dq_arm, dq_fingers) = w.dq.split_at_mut(a);
    for k in 0..model.finger_count() {
        let start = model.finger_start(k) - a;
        let nk = w.z[k].len();
        let out = &mut dq_fingers[start..start + nk];
        for (ii, v) in out.iter_mut().enumerate() {
            let mut x = w.z[k][ii];
            for (aa, dqa) in dq_arm.iter().enumerate() {
                x -= w.w[k][ii * a + aa] * dqa;
            }
            *v = x;
        }
        backward(&w.d[k], out, nk);
    }
    true
}
