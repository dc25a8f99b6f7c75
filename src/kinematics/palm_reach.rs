//! The rigid-palm certificate: a sound proof that no configuration reaches a grasp, for grasps
//! inside the distance bounds of [`super::ReachBounds`].
//!
//! Every finger hangs from the hand frame `H = F(A−1)·Rz(θA)` (θA in finger 1's convention),
//! so whatever the joints, with `H = (R, p)`:
//!
//! * the wrist: `|p − o| ≤ W`, `o` where the reach bounds measure from (the base origin, or
//!   the shoulder on the first joint's axis) and `W` the arm's reach to F(A−1) from there (plus
//!   θA's travel for a prismatic θA);
//! * finger k: a point of the finger fixed in its fingertip frame (the centre of its contact
//!   sphere), which the target frame puts at `w_k`, lies at `p + R·y` with `y` in the finger's
//!   hull ([`super::finger_hull`]): within `r_k` of a point `b_k` fixed in H, and on the inner
//!   side of the hull's faces `d·y ≤ h`.
//!
//! For a fixed `R` these say that `p` lies in K + 1 balls and a few dozen half-spaces: a convex
//! set. Every weighting ν of the constraints (`f_i(p) ≤ 0`, balls scaled to mm as
//! `(|p − c|² − r²)/2r`) gives a lower bound of `min_p Σ ν_i f_i(p)` in closed form (weak
//! duality); a positive one proves the set empty. Frank–Wolfe on ν finds one, its vertex at
//! each step the constraint most violated at the current minimiser, which is also a point
//! that meets them all when that violation is not positive.
//!
//! A branch-and-bound over the rotations (Hartley and Kahl, *Global optimization through
//! rotation space search*, IJCV 2009) extends the test to every `R` at once: rotations are
//! rotation vectors in `[−π, π]³`; a cube of half-width `h` lies within the angle `θ = √3·h` of
//! its centre's rotation (the exponential map does not lengthen distances, their Lemma 1), so
//! `R·b_k` lies within `2·sin(θ/2)·|b_k|` of its value at the centre, and growing each finger's
//! ball by that much covers the whole cube. A cube whose grown balls are disjoint is done; the
//! others are split in eight. When every cube is done the grasp is proved unreachable; when
//! the balls meet at some cube's centre rotation the test proves nothing and stops at once
//! (the answer for every reachable grasp, found first from the rotations the targets suggest).

use std::collections::BinaryHeap;

use glam::{DMat3, DQuat, DVec3};

use super::finger_hull::travel;
use super::model::HandArm;
use super::palm_data::{DPose, FingerHull, PalmBounds, PalmVerdict, Slack};
use super::pose::Pose;

/// Cubes per axis of the first level (half-width π/4).
const FIRST_LEVEL: i32 = 4;
/// Splits below the first level: the smallest cube has half-width π/64 (θ ≈ 4.9°).
const MAX_DEPTH: u8 = 5;
/// At most this many cubes are tested before the certificate gives up.
const MAX_CELLS: u32 = 20_000;
/// Frank–Wolfe iterations per test.
const ITERATIONS: u32 = 100;

/// The rotation of rotation vector `w` (libm's trigonometry: the same on every target).
fn rotation(w: DVec3) -> DMat3 {
    let angle = w.length();
    if angle == 0.0 {
        return DMat3::IDENTITY;
    }
    let (s, c) = (libm::sin(0.5 * angle), libm::cos(0.5 * angle));
    let v = w * (s / angle);
    DMat3::from_quat(DQuat::from_xyzw(v.x, v.y, v.z, c))
}

impl PalmBounds {
    /// The bounds of `model`, whose arm keeps F(A−1)'s origin within `arm_mm` of `origin`
    /// ([`super::ReachBounds`]).
    #[must_use]
    pub fn of(model: &HandArm, origin: glam::Vec3, arm_mm: f32) -> PalmBounds {
        let a = model.arm_dof();
        let wrist_kind = model.arm().last().map(|j| j.link.kind);
        let mid = model.mid_configuration();
        let frames = model.forward(&mid);
        let to_hand = model.hand_frame(&frames.arm, &mid).inverse();
        let mut fingers = Vec::new();
        let mut tip_rot = Vec::new();
        for (k, f) in model.fingers().iter().enumerate() {
            // The finger's root in H: its θA link at θA = 0 in finger 1's convention.
            let root = match wrist_kind {
                None => f.mount,
                Some(kind) => kind.then(f.wrist_offset + f.mount_offset, &f.mount),
            };
            fingers.push(FingerHull::of(f, DPose::of(&root)));
            tip_rot.push((to_hand.rot * frames.tip(k).rot).as_dmat3());
        }
        // Rotations are taken about the fingers' mean centre, not H's origin (the wrist): the
        // levers, and so the cubes' margins, are then the hand's size, not the hand's length.
        let pivot = fingers.iter().map(|h| h.centre).sum::<DVec3>() / fingers.len().max(1) as f64;
        for h in &mut fingers {
            h.centre -= pivot;
            for (d, top) in &mut h.faces {
                *top -= d.dot(pivot);
            }
        }
        let last_travel = model.arm().last().map_or(0.0, travel);
        PalmBounds {
            pivot,
            fingers,
            wrist: f64::from(arm_mm + last_travel),
            origin: origin.as_dvec3(),
            fixed: (a == 0).then(|| DPose::of(model.base())),
            tip_rot,
        }
    }

    /// Whether any palm pose lets every finger reach its target (`targets`, one per finger,
    /// base frame) within `slack` and the wrist stay within the arm's reach.
    #[must_use]
    pub fn certify(&self, targets: &[Pose], slack: Slack) -> PalmVerdict {
        let mut test = Test::default();
        let fingers: Vec<Target> = self
            .fingers
            .iter()
            .zip(targets)
            .map(|(hull, t)| {
                let rot = t.rot.as_dmat3();
                let w = t.pos.as_dvec3() - self.origin + rot * hull.in_tip;
                let s = f64::from(slack.position_mm)
                    + f64::from(slack.chord) * hull.in_tip.length()
                    + hull.wobble
                    + 1e-3
                    + 1e-5 * (w.length() + hull.radius);
                Target { w, s, rot }
            })
            .collect();
        if let Some(h) = self.fixed {
            // No arm joint: H is the base frame.
            let inside = self.fingers.iter().zip(&fingers).all(|(hull, t)| {
                let y = h.rot.transpose() * (t.w + self.origin - h.pos) - self.pivot;
                y.distance(hull.centre) <= hull.radius + t.s
                    && hull.faces.iter().all(|(d, top)| d.dot(y) <= top + t.s)
            });
            return if inside {
                PalmVerdict::Possible
            } else {
                PalmVerdict::Unreachable { cells: 1 }
            };
        }
        let wrist = self.wrist * (1.0 + 1e-5) + 1e-3;
        // The rotations the targets suggest: H's rotation if fingertip k were at its target
        // with the finger at mid-range.
        for (k, t) in fingers.iter().enumerate() {
            let r = orthonormal(t.rot * self.tip_rot[k].transpose());
            test.set(self, &fingers, &r, wrist);
            if test.solve() == Outcome::Meet {
                return PalmVerdict::Possible;
            }
        }
        let mut cells = 0u32;
        let mut heap = BinaryHeap::new();
        let h0 = std::f64::consts::PI / f64::from(FIRST_LEVEL);
        let mut queue: Vec<Cube> = Vec::new();
        for i in 0..FIRST_LEVEL {
            for j in 0..FIRST_LEVEL {
                for l in 0..FIRST_LEVEL {
                    let c = |n: i32| -std::f64::consts::PI + h0 * f64::from(2 * n + 1);
                    queue.push(Cube {
                        centre: DVec3::new(c(i), c(j), c(l)),
                        half: h0,
                        depth: 0,
                    });
                }
            }
        }
        loop {
            for cube in queue.drain(..) {
                match self.visit(&cube, &fingers, wrist, &mut test, &mut cells) {
                    Visit::Possible => return PalmVerdict::Possible,
                    Visit::Open(key) => heap.push(Open { key, cube }),
                    Visit::Done => {}
                }
            }
            let Some(Open { cube, .. }) = heap.pop() else {
                return PalmVerdict::Unreachable { cells };
            };
            if cube.depth >= MAX_DEPTH || cells >= MAX_CELLS {
                return PalmVerdict::Undecided;
            }
            let half = 0.5 * cube.half;
            for corner in 0..8 {
                let s = |bit: i32| if corner & bit == 0 { -half } else { half };
                queue.push(Cube {
                    centre: cube.centre + DVec3::new(s(1), s(2), s(4)),
                    half,
                    depth: cube.depth + 1,
                });
            }
        }
    }

    /// Tests one cube: done when its grown constraints exclude every position, possible when
    /// its centre rotation admits one, open otherwise (keyed by the least violation found).
    fn visit(
        &self,
        cube: &Cube,
        fingers: &[Target],
        wrist: f64,
        test: &mut Test,
        cells: &mut u32,
    ) -> Visit {
        // Rotation vectors beyond π repeat rotations inside the π ball.
        let nearest = cube.centre.abs() - DVec3::splat(cube.half);
        if nearest.max(DVec3::ZERO).length() > std::f64::consts::PI {
            return Visit::Done;
        }
        *cells += 1;
        let r = rotation(cube.centre);
        let theta = (3f64.sqrt() * cube.half).min(std::f64::consts::PI);
        test.set(self, fingers, &r, wrist);
        test.grow(2.0 * libm::sin(0.5 * theta));
        if test.solve() == Outcome::Disjoint {
            return Visit::Done;
        }
        test.grow(0.0);
        match test.solve() {
            Outcome::Meet => Visit::Possible,
            _ => Visit::Open(test.violation),
        }
    }
}

/// One finger's target: its tracked point `w` (base origin at 0), its slack, the target's
/// rotation.
struct Target {
    w: DVec3,
    s: f64,
    rot: DMat3,
}

/// Gram–Schmidt on the columns (a target's rotation is orthonormal to f32 rounding).
fn orthonormal(m: DMat3) -> DMat3 {
    let x = m.x_axis.normalize_or(DVec3::X);
    let y = (m.y_axis - x * x.dot(m.y_axis)).normalize_or(x.any_orthonormal_vector());
    DMat3::from_cols(x, y, x.cross(y))
}

#[derive(Clone, Copy, Debug)]
struct Cube {
    centre: DVec3,
    half: f64,
    depth: u8,
}

enum Visit {
    Done,
    Possible,
    Open(f64),
}

/// An open cube, the one nearest to feasible popped first.
struct Open {
    key: f64,
    cube: Cube,
}

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.key.total_cmp(&other.key).is_eq()
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.key.total_cmp(&self.key)
    }
}

/// What a test of one rotation found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Outcome {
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
struct Test {
    balls: Vec<(DVec3, f64)>,
    planes: Vec<(DVec3, f64)>,
    /// Per ball and per plane: the radius or β at the rotation, and the lever that grows it.
    ball_base: Vec<(f64, f64)>,
    plane_base: Vec<(f64, f64, f64)>,
    /// The largest violation at the last minimiser (mm).
    violation: f64,
}

impl Test {
    /// The constraints for H's rotation `r`, not grown (see [`Test::grow`]).
    fn set(&mut self, bounds: &PalmBounds, fingers: &[Target], r: &DMat3, wrist: f64) {
        self.balls.clear();
        self.planes.clear();
        self.ball_base.clear();
        self.plane_base.clear();
        // H's origin, `p − R·pivot` with p the pivot's position, within the arm's reach.
        self.balls.push((*r * bounds.pivot, 0.0));
        self.ball_base.push((wrist, bounds.pivot.length()));
        for (hull, t) in bounds.fingers.iter().zip(fingers) {
            let lever = hull.centre.length();
            self.balls.push((t.w - *r * hull.centre, 0.0));
            self.ball_base.push((hull.radius + t.s, lever));
            let reach = lever + hull.radius + t.s;
            for (d, h) in &hull.faces {
                // (R·d)·(w − p) ≤ h: −a·p ≤ h' − a·w.
                let a = *r * *d;
                self.planes.push((-a, 0.0));
                self.plane_base.push((h + t.s, reach, a.dot(t.w)));
            }
        }
        self.grow(0.0);
    }

    /// Grows each constraint by `grow`·(its lever): the rotations within a cube of the set one.
    fn grow(&mut self, grow: f64) {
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

    fn solve(&mut self) -> Outcome {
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
            for &(n, beta) in &self.planes {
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
