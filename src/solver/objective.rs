//! The objective as a function of one joint (Sections III-B to III-D).
//!
//! Every fingertip frame a revolute joint moves is `P·Rz(θ)·S`. Rotating the joint by `u` from
//! its current value turns the fingertip about the joint's axis (origin `o`, unit direction `z`,
//! both in the base frame). With `s = p − o`, `h = p* − o`, `N = R·R*ᵀ` and `w` the axial vector
//! of `N − Nᵀ`, a few lines of Rodrigues' formula give
//!
//! ```text
//! |p(u) − p*|²     = const − 2[(h·s − (z·s)(z·h)) cos u + z·(s × h) sin u]
//! 3 − tr(R*ᵀR(u)) = const − (tr N − zᵀNz) cos u + (z·w) sin u
//! ```
//!
//! so the objective of eqs. (13)–(14), `F = (π²/4)(3 − tr) + Δ²/L²`, is `α cos u + β sin u + γ`.
//! This is eqs. (5)–(14) written with the joint's axis instead of DH entries: it holds for any
//! revolute joint. Arm joints sum the fingers' coefficients (eq. 15). For the last arm joint the
//! physical rotation `u` is the same for every finger, so summing in `u` *is* eq. (17): its
//! offsets δk only appear when the coefficients are written in each finger's absolute angle
//! `θA + δk` ([`Harmonic::absolute`]).
//!
//! Working relative to the current value also keeps `f32` honest: `γ` (hundreds, in units of
//! L²) never has to be subtracted from itself; the change `α(cos u − 1) + β sin u` is exact to a
//! few ulps of α and β.

use glam::{Mat3, Vec3};

use super::metric::PI2_OVER_4;
use crate::kinematics::{JointKind, Pose};

const TAU: f32 = std::f32::consts::TAU;

/// How a joint's optimum is kept inside its range (eqs. 18–20).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitMode {
    /// The exact minimum of `α cos θ + β sin θ` over `[min, max]`: the free minimum or one of
    /// its copies θ* ± 2πn when inside (ranges wider than 360° included), otherwise the limit
    /// with the lower objective.
    #[default]
    Exact,
    /// The paper as printed: the principal value `atan2(−β, −α)` in (−π, π], clamped to the
    /// range by eqs. (19)–(20). Not the constrained minimum; kept to reproduce the paper.
    Paper,
}

/// The objective along one joint, relative to its current value `q`:
/// `F(q + u) = F(q) + a (cos u − 1) + b sin u` for a revolute joint, and
/// `F(q + u) = F(q) + a u² + b u` for a prismatic one (`quadratic`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Harmonic {
    /// Coefficient of cos u (of u² for a prismatic joint).
    pub a: f32,
    /// Coefficient of sin u (of u for a prismatic joint).
    pub b: f32,
    /// A prismatic joint's quadratic rather than a revolute joint's harmonic.
    pub quadratic: bool,
}

/// What every joint's coefficients need of one fingertip and its target, computed once per
/// fingertip pose: the joints differ only by their axis.
#[derive(Clone, Copy, Debug)]
pub struct Fingertip {
    p: Vec3,
    p_star: Vec3,
    /// `N = R·R*ᵀ`.
    n: Mat3,
    /// `tr N`.
    trace: f32,
    /// Axial vector of `N − Nᵀ`.
    w: Vec3,
    inv_l2: f32,
}

impl Fingertip {
    /// Precomputes the terms of fingertip frame `tip` against `target`, `inv_l2` = 1/L².
    #[inline]
    #[must_use]
    pub fn new(tip: &Pose, target: &Pose, inv_l2: f32) -> Fingertip {
        let n = tip.rot * target.rot.transpose();
        // N_ij is column j, row i.
        let w = Vec3::new(
            n.y_axis.z - n.z_axis.y,
            n.z_axis.x - n.x_axis.z,
            n.x_axis.y - n.y_axis.x,
        );
        Fingertip {
            p: tip.pos,
            p_star: target.pos,
            n,
            trace: n.x_axis.x + n.y_axis.y + n.z_axis.z,
            w,
            inv_l2,
        }
    }

    /// The coefficients along the joint whose axis is the z axis of `axis_frame`.
    #[inline]
    #[must_use]
    pub fn harmonic(&self, axis_frame: &Pose) -> Harmonic {
        let z = axis_frame.z_axis();
        let o = axis_frame.pos;
        // Translation, Δ².
        let s = self.p - o;
        let h = self.p_star - o;
        let zs = z.dot(s);
        let zh = z.dot(h);
        let a_t = -2.0 * (h.dot(s) - zs * zh);
        let b_t = -2.0 * z.dot(s.cross(h));
        // Rotation, 3 − tr(R*ᵀR).
        let a_r = -(self.trace - z.dot(self.n * z));
        let b_r = z.dot(self.w);
        Harmonic {
            a: PI2_OVER_4 * a_r + self.inv_l2 * a_t,
            b: PI2_OVER_4 * b_r + self.inv_l2 * b_t,
            quadratic: false,
        }
    }

    /// The coefficients along a prismatic joint sliding along the z axis of `axis_frame`: the
    /// fingertip moves by `u z` and keeps its rotation, so
    /// `|p + u z − p*|² − |p − p*|² = u² + 2u z·(p − p*)`.
    #[inline]
    #[must_use]
    pub fn quadratic(&self, axis_frame: &Pose) -> Harmonic {
        let z = axis_frame.z_axis();
        Harmonic {
            a: self.inv_l2,
            b: 2.0 * self.inv_l2 * z.dot(self.p - self.p_star),
            quadratic: true,
        }
    }

    /// The coefficients along a joint of kind `kind` whose axis is the z axis of `axis_frame`.
    #[inline]
    #[must_use]
    pub fn along(&self, axis_frame: &Pose, kind: JointKind) -> Harmonic {
        match kind {
            JointKind::Revolute => self.harmonic(axis_frame),
            JointKind::Prismatic => self.quadratic(axis_frame),
        }
    }
}

/// The objective along one joint in its absolute value θ: `F(θ) = a cos θ + b sin θ + c`
/// (revolute), or `F(d) = a d² + b d + c` (prismatic, `quadratic`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Curve {
    /// Coefficient of cos θ (of d²).
    pub a: f32,
    /// Coefficient of sin θ (of d).
    pub b: f32,
    /// Constant term.
    pub c: f32,
    /// A prismatic joint's quadratic.
    pub quadratic: bool,
}

impl Curve {
    /// F(θ), θ in radians (or F(d), d in mm).
    #[must_use]
    pub fn eval(&self, theta: f32) -> f32 {
        if self.quadratic {
            return (self.a * theta + self.b) * theta + self.c;
        }
        self.a * libm::cosf(theta) + self.b * libm::sinf(theta) + self.c
    }
}

impl std::ops::AddAssign for Harmonic {
    fn add_assign(&mut self, rhs: Harmonic) {
        self.a += rhs.a;
        self.b += rhs.b;
        self.quadratic = rhs.quadratic;
    }
}

impl Harmonic {
    /// Coefficients of one fingertip's objective along the joint whose axis is the z axis of
    /// `axis_frame` (the DH frame before the joint), `inv_l2` = 1/L² (mm⁻²).
    #[inline]
    #[must_use]
    pub fn of_joint(axis_frame: &Pose, tip: &Pose, target: &Pose, inv_l2: f32) -> Harmonic {
        Fingertip::new(tip, target, inv_l2).harmonic(axis_frame)
    }

    /// `F(q + u) − F(q) = a (cos u − 1) + b sin u`.
    #[inline]
    #[must_use]
    pub fn change(&self, u: f32) -> f32 {
        if self.quadratic {
            return (self.a * u + self.b) * u;
        }
        // cos u − 1 = −2 sin²(u/2), without the cancellation of the direct form at small u.
        let h = libm::sinf(0.5 * u);
        -2.0 * self.a * h * h + self.b * libm::sinf(u)
    }

    /// The curve in the absolute joint value θ, given the current value `q` and `F(q)`.
    #[must_use]
    pub fn absolute(&self, q: f32, f_at_q: f32) -> Curve {
        if self.quadratic {
            // a (θ − q)² + b (θ − q) + F(q).
            return Curve {
                a: self.a,
                b: self.b - 2.0 * self.a * q,
                c: (self.a * q - self.b) * q + f_at_q,
                quadratic: true,
            };
        }
        let (s, c) = libm::sincosf(q);
        Curve {
            a: self.a * c - self.b * s,
            b: self.a * s + self.b * c,
            c: f_at_q - self.a,
            quadratic: false,
        }
    }

    /// The step `u` that minimises the objective over the joint's range `[min, max]` (radians),
    /// the joint being at `q` (inside the range), by `mode`. Returns 0 when the joint does not
    /// affect the objective.
    #[must_use]
    pub fn minimize(&self, q: f32, min: f32, max: f32, mode: LimitMode) -> f32 {
        self.best_step(q, min, max, mode).0
    }

    /// [`Harmonic::minimize`] and the change of the objective it brings, `(u, F(q+u) − F(q))`.
    #[must_use]
    pub fn best_step(&self, q: f32, min: f32, max: f32, mode: LimitMode) -> (f32, f32) {
        if self.a == 0.0 && self.b == 0.0 {
            return (0.0, 0.0);
        }
        if self.quadratic {
            // A convex quadratic (a = Σ 1/L² > 0): its constrained minimum is the free one
            // clamped to the range, in either mode.
            let u = (-self.b / (2.0 * self.a)).clamp(min - q, max - q);
            return (u, self.change(u));
        }
        match mode {
            LimitMode::Exact => self.minimize_exact(min - q, max - q),
            LimitMode::Paper => {
                let curve = self.absolute(q, 0.0);
                // Eq. (18), two-argument form: the stationary point where F'' > 0.
                let theta = libm::atan2f(-curve.b, -curve.a);
                // Eqs. (19)–(20).
                let u = theta.clamp(min, max) - q;
                (u, self.change(u))
            }
        }
    }

    /// Exact minimum of `a cos u + b sin u` over `[lo, hi]` (relative, lo ≤ 0 ≤ hi), and the
    /// change it brings.
    fn minimize_exact(&self, lo: f32, hi: f32) -> (f32, f32) {
        let free = libm::atan2f(-self.b, -self.a);
        // Copies free + 2πn inside [lo, hi]: all equally good; take the one nearest u = 0.
        let n_lo = libm::ceilf((lo - free) / TAU);
        let n_hi = libm::floorf((hi - free) / TAU);
        if n_lo <= n_hi {
            let n_near = libm::roundf(-free / TAU).clamp(n_lo, n_hi);
            // At the free minimum a cos u + b sin u = −r, r = √(a² + b²); at u = 0 it is a.
            // The change −r − a cancels when a ≈ −r (near convergence), so for a < 0 it is
            // written −b²/(r − a).
            let r = libm::sqrtf(self.a * self.a + self.b * self.b);
            let change = if self.a < 0.0 {
                -(self.b * self.b) / (r - self.a)
            } else {
                -(r + self.a)
            };
            return ((free + n_near * TAU).clamp(lo, hi), change);
        }
        // No interior minimum: the objective is monotone between its extremes on [lo, hi], so
        // the constrained minimum is the better limit.
        let (c_lo, c_hi) = (self.change(lo), self.change(hi));
        if c_lo < c_hi {
            (lo, c_lo)
        } else {
            (hi, c_hi)
        }
    }
}
