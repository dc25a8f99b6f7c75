//! The rigid-palm certificate's test of one rotation of H ([`super::palm_reach`]): for a fixed
//! rotation the fingers' hulls and the wrist's reach say that H's position lies in a few balls
//! and half-spaces, and a weighting of them whose minimum is positive proves them disjoint
//! (weak duality; Frank–Wolfe on the weights).

use glam::{DMat3, DVec3};

use super::palm_data::{PalmBounds, Target};
use super::tip_bins::TipBins;

/// Frank–Wolfe iterations per test.
const ITERATIONS: u32 = 100;

/// What a test of one rotation found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Outcome {
    /// A positive lower bound: no position meets every constraint.
    Disjoint,
    /// A position meets every constraint.
    Meet,
    /// Neither within the iterations.
    Unknown,
}

/// The constraints on H's position for one rotation: balls `(c, r)` and half-spaces
/// `n·p ≤ β` (`|n| = 1`), with Frank–Wolfe on their weights. Each keeps its value at the
/// rotation itself and its lever, so that one rotation serves a cube's grown test and its
/// centre's exact one.
#[derive(Default)]
pub(super) struct Test {
    balls: Vec<(DVec3, f64)>,
    planes: Vec<(DVec3, f64)>,
    /// Per ball and per plane: the radius or β at the rotation, and the lever that grows it.
    ball_base: Vec<(f64, f64)>,
    plane_base: Vec<(f64, f64, f64)>,
    /// The largest violation at the last minimiser (mm).
    pub violation: f64,
}

impl Test {
    /// The constraints for H's rotation `r`, not grown (see [`Test::grow`]). With `gamma`,
    /// each finger's hull is cut by its bins of the directions within `gamma` (radians) of its
    /// target's z axis in H; false when some finger can point its tip in none of them.
    pub(super) fn set(
        &mut self,
        bounds: &PalmBounds,
        fingers: &[Target],
        r: &DMat3,
        wrist: f64,
        cut: Option<(&[Option<TipBins>], f64)>,
    ) -> bool {
        self.balls.clear();
        self.planes.clear();
        self.ball_base.clear();
        self.plane_base.clear();
        // H's origin, `p − R·pivot` with p the pivot's position, within the arm's reach.
        self.balls.push((*r * bounds.pivot, 0.0));
        self.ball_base.push((wrist, bounds.pivot.length()));
        for (k, (hull, t)) in bounds.fingers.iter().zip(fingers).enumerate() {
            let lever = hull.centre.length();
            self.balls.push((t.w - *r * hull.centre, 0.0));
            self.ball_base.push((hull.radius + t.s, lever));
            let reach = lever + hull.radius + t.s;
            let bins = cut.and_then(|(bins, gamma)| Some((bins[k].as_ref()?, gamma)));
            let union =
                match bins.and_then(|(b, gamma)| b.union(r.transpose() * t.z, gamma + t.phi)) {
                    Some(Some(u)) => Some(u),
                    Some(None) => return false,
                    None => None,
                };
            if let Some(u) = union.as_ref().filter(|u| u.radius.is_finite()) {
                self.balls.push((t.w - *r * u.centre, 0.0));
                self.ball_base.push((u.radius + t.s, u.centre.length()));
            }
            for (i, (d, h)) in hull.faces.iter().enumerate() {
                // (R·d)·(w − p) ≤ h: −a·p ≤ h' − a·w.
                let h = union.as_ref().map_or(*h, |u| h.min(u.tops[i]));
                let a = *r * *d;
                self.planes.push((-a, 0.0));
                self.plane_base.push((h + t.s, reach, a.dot(t.w)));
            }
        }
        self.grow(0.0);
        true
    }

    /// Grows each constraint by `grow`·(its lever): the rotations within a cube of the set one.
    pub(super) fn grow(&mut self, grow: f64) {
        for (b, &(r, lever)) in self.balls.iter_mut().zip(&self.ball_base) {
            b.1 = r + grow * lever;
        }
        for (p, &(h, reach, aw)) in self.planes.iter_mut().zip(&self.plane_base) {
            p.1 = h + grow * reach - aw;
        }
    }

    /// A scaled ball's constraint value at `p` (mm near its surface).
    fn ball_value((c, r): (DVec3, f64), p: DVec3) -> f64 {
        ((p - c).length_squared() - r * r) / (2.0 * r)
    }

    /// Frank–Wolfe over every constraint: disjoint, met, or neither within its iterations.
    pub(super) fn solve(&mut self) -> Outcome {
        self.solve_over(true)
    }

    /// Whether the balls alone are proved disjoint: a subset of the constraints, so a proof for
    /// them all, and a test of a handful of constraints instead of dozens.
    pub(super) fn balls_disjoint(&mut self) -> bool {
        self.solve_over(false) == Outcome::Disjoint
    }

    fn solve_over(&mut self, with_planes: bool) -> Outcome {
        // The weighted sum Σν f = S|p|² − v·p + l: S, v, l of the weights, minimised at
        // p = v/2S with value l − |v|²/4S. Start from the wrist's ball alone.
        let (c0, r0) = self.balls[0];
        let mut s = 1.0 / (2.0 * r0);
        let mut v = c0 / r0;
        let mut l = (c0.length_squared() - r0 * r0) / (2.0 * r0);
        for _ in 0..ITERATIONS {
            let p = v / (2.0 * s);
            let dual = l - v.length_squared() / (4.0 * s);
            if dual > 0.0 {
                return Outcome::Disjoint;
            }
            // The most violated constraint: the Frank–Wolfe vertex.
            let mut worst = (f64::NEG_INFINITY, 0.0, DVec3::ZERO, 0.0);
            for &(c, r) in &self.balls {
                let value = Self::ball_value((c, r), p);
                if value > worst.0 {
                    let l_i = (c.length_squared() - r * r) / (2.0 * r);
                    worst = (value, 1.0 / (2.0 * r), c / r, l_i);
                }
            }
            for &(n, beta) in self.planes.iter().filter(|_| with_planes) {
                let value = n.dot(p) - beta;
                if value > worst.0 {
                    worst = (value, 0.0, -n, -beta);
                }
            }
            let (value, s_j, v_j, l_j) = worst;
            self.violation = value;
            if value <= 0.0 {
                return Outcome::Meet;
            }
            // Exact line search of the concave l(γ) − |v(γ)|²/4S(γ) on [0, γ_max].
            let (s1, v1, l1) = (s_j - s, v_j - v, l_j - l);
            let (n0, n1, n2) = (v.length_squared(), v.dot(v1), v1.length_squared());
            let at = |g: f64| {
                let sg = s + g * s1;
                l + g * l1 - (v + g * v1).length_squared() / (4.0 * sg)
            };
            let g_max = if s_j > 0.0 { 1.0 } else { 1.0 - 1e-9 };
            let qa = n2 * s1 - 4.0 * l1 * s1 * s1;
            let qb = 2.0 * n2 * s - 8.0 * l1 * s * s1;
            let qc = 2.0 * n1 * s - n0 * s1 - 4.0 * l1 * s * s;
            let mut best = (0.0, dual);
            let mut consider = |g: f64| {
                if g > 0.0 && g <= g_max {
                    let d = at(g);
                    if d > best.1 {
                        best = (g, d);
                    }
                }
            };
            consider(g_max);
            if qa.abs() > 1e-300 {
                let disc = qb * qb - 4.0 * qa * qc;
                if disc >= 0.0 {
                    let root = disc.sqrt();
                    consider((-qb + root) / (2.0 * qa));
                    consider((-qb - root) / (2.0 * qa));
                }
            } else if qb.abs() > 1e-300 {
                consider(-qc / qb);
            }
            let g = best.0;
            if g == 0.0 {
                return Outcome::Unknown;
            }
            s += g * s1;
            v += g * v1;
            l += g * l1;
        }
        Outcome::Unknown
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_convex_test_agrees_with_brute_force() {
        // Random balls and half-spaces: proved empty only when no grid point meets them all,
        // and a point said to meet them does.
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut empty, mut met) = (0, 0);
        for _ in 0..300 {
            let mut t = Test::default();
            for _ in 0..3 {
                let c = DVec3::new(next(), next(), next()) * 10.0;
                t.balls.push((c, 2.0 + 4.0 * next()));
            }
            for _ in 0..2 {
                let n = DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize();
                t.planes
                    .push((n, n.dot(DVec3::splat(5.0)) + 4.0 * (next() - 0.5)));
            }
            let inside = |p: DVec3| {
                t.balls.iter().all(|(c, r)| p.distance(*c) <= *r)
                    && t.planes.iter().all(|(n, b)| n.dot(p) <= *b)
            };
            let mut any = false;
            for i in 0..=40 {
                for j in 0..=40 {
                    for k in 0..=40 {
                        any |= inside(DVec3::new(f64::from(i), f64::from(j), f64::from(k)) * 0.25);
                    }
                }
            }
            let outcome = t.solve();
            if outcome == Outcome::Disjoint {
                empty += 1;
                assert!(!any, "{:?} {:?} proved empty", t.balls, t.planes);
            }
            if any {
                met += 1;
                assert_ne!(outcome, Outcome::Disjoint);
            }
        }
        assert!(empty > 30 && met > 30, "empty {empty}, met {met}");
    }
}
