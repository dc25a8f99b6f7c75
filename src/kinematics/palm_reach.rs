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
//!
//! A grasp that search leaves undecided is searched again with each finger's point coupled to
//! its target's contact normal ([`super::tip_bins`]): in every cube within 19.5° of its centre,
//! a finger's hull is cut to where its point can be while its tip's z axis is within the
//! cube's angle of the target's (in H), and a cube in which some finger cannot point its tip
//! there at all is done. The centre tests stay uncoupled, so "possible" is said as soon as
//! the positions alone allow; this pass goes one split deeper.
//!
//! [`PalmBounds::certify_workspaces`] searches instead, for every grasp the first search does
//! not prove, with the bins and each finger's voxel table of its real, non-convex workspace
//! ([`super::palm_voxels`]); a centre is then "possible" only when the tables allow it too.

use std::collections::BinaryHeap;

use glam::{DMat3, DQuat, DVec3};

use super::dpose::DPose;
use super::finger_hull::{link_reach, tracked_point, travel};
use super::model::{Finger, HandArm};
use super::palm_convex::{Outcome, Test};
use super::palm_data::{FingerHull, PalmBounds, PalmVerdict, Slack, Target};
use super::palm_voxels::Voxels;
use super::pose::Pose;
use super::tip_bins::{ChainJoint, FieldCache, TipBins, TipChain, TipSource};
use super::tip_voxels::{TipVoxels, Workspaces};

/// Cubes per axis of the first level (half-width π/4).
const FIRST_LEVEL: i32 = 4;
/// Splits below the first level: the smallest cube has half-width π/128 (θ ≈ 2.4°).
const MAX_DEPTH: u8 = 5;
/// The search with the tip-axis bins goes one split deeper (θ ≈ 1.2°): its tests stay
/// informative there.
const COUPLED_DEPTH: u8 = MAX_DEPTH + 1;
/// The search with the fingers' voxel tables goes two splits deeper (θ ≈ 0.6°), and may
/// test more cubes: its tests cut most of them.
const VOXEL_DEPTH: u8 = MAX_DEPTH + 2;
const VOXEL_CELLS: u32 = 100_000;
/// At most this many cubes are tested before the certificate gives up.
const MAX_CELLS: u32 = 20_000;
/// Cubes within this angle (radians, 19.5°: depth 2 and deeper) of their centre use the
/// fingers' tip-axis bins; larger ones meet nearly every bin, which would cost more than it
/// cuts.
const BINS_BELOW: f64 = 0.341;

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
        let mut tips = Vec::new();
        let mut tip_rot = Vec::new();
        for (k, f) in model.fingers().iter().enumerate() {
            // The finger's root in H: its θA link at θA = 0 in finger 1's convention.
            let root = match wrist_kind {
                None => f.mount,
                Some(kind) => kind.then(f.wrist_offset + f.mount_offset, &f.mount),
            };
            fingers.push(FingerHull::of(f, DPose::of(&root)));
            tips.push(tip_chain(f, DPose::of(&root)));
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
            tips: TipSource {
                fingers: tips,
                bins: std::sync::OnceLock::new(),
            },
            workspaces: Workspaces::default(),
        }
    }

    /// Each finger's tip-axis bins, in the hulls' coordinates (computed on first use).
    fn tip_bins(&self) -> &[Option<TipBins>] {
        self.tips.bins.get_or_init(|| {
            let mut fields = FieldCache::default();
            self.tips
                .fingers
                .iter()
                .zip(&self.fingers)
                .map(|(chain, hull)| {
                    let directions: Vec<DVec3> = hull.faces.iter().map(|(d, _)| *d).collect();
                    let mut bins = TipBins::of(chain, &directions, &mut fields)?;
                    bins.shift(self.pivot, &directions);
                    Some(bins)
                })
                .collect()
        })
    }

    /// Each finger's voxel table, in the hulls' coordinates (computed on first use).
    fn tip_voxels(&self) -> &[Option<TipVoxels>] {
        self.workspaces.0.get_or_init(|| {
            let mut fields = FieldCache::default();
            self.tips
                .fingers
                .iter()
                .map(|chain| TipVoxels::of(chain, self.pivot, &mut fields))
                .collect()
        })
    }

    /// Whether any palm pose lets every finger reach its target (`targets`, one per finger,
    /// base frame) within `slack` and the wrist stay within the arm's reach.
    #[must_use]
    pub fn certify(&self, targets: &[Pose], slack: Slack) -> PalmVerdict {
        self.certify_with(targets, slack, true)
    }

    /// [`PalmBounds::certify`], the second search with the contact normals only when
    /// `normals`.
    #[must_use]
    pub fn certify_with(&self, targets: &[Pose], slack: Slack, normals: bool) -> PalmVerdict {
        let fingers = self.targets(targets, slack);
        if let Some(h) = self.fixed {
            // No arm joint: H is the base frame.
            let inside = |bins: Option<&[Option<TipBins>]>| {
                self.fingers
                    .iter()
                    .zip(&fingers)
                    .enumerate()
                    .all(|(k, (hull, t))| {
                        let y = h.rot.transpose() * (t.w + self.origin - h.pos) - self.pivot;
                        let cut = bins
                            .and_then(|b| b[k].as_ref())
                            .and_then(|b| b.union(h.rot.transpose() * t.z, t.phi));
                        let in_bins = cut.is_none_or(|u| {
                            u.is_some_and(|u| {
                                y.distance(u.centre) <= u.radius + t.s
                                    && hull
                                        .faces
                                        .iter()
                                        .zip(&u.tops)
                                        .all(|((d, _), top)| d.dot(y) <= top + t.s)
                            })
                        });
                        in_bins
                            && y.distance(hull.centre) <= hull.radius + t.s
                            && hull.faces.iter().all(|(d, top)| d.dot(y) <= top + t.s)
                    })
            };
            return if !inside(None) {
                PalmVerdict::Unreachable {
                    cells: 1,
                    normals: false,
                    workspaces: false,
                }
            } else if normals && !inside(Some(self.tip_bins())) {
                PalmVerdict::Unreachable {
                    cells: 1,
                    normals: true,
                    workspaces: false,
                }
            } else {
                PalmVerdict::Possible
            };
        }
        let wrist = self.wrist_reach();
        // The positions alone first; a grasp they leave undecided is searched again with each
        // finger's point coupled to where its tip's z axis points.
        match self.search(&fingers, wrist, None) {
            PalmVerdict::Undecided if normals => {
                let cut = Cut {
                    bins: self.tip_bins(),
                    voxels: None,
                };
                self.search(&fingers, wrist, Some(&cut))
            }
            verdict => verdict,
        }
    }

    /// [`PalmBounds::certify`], then, for a grasp the rigid palm does not prove unreachable
    /// (possible or undecided), a search with each finger's point and contact normal in its
    /// real, non-convex workspace ([`super::tip_voxels`]): proves more grasps, at the price of
    /// building the fingers' tables on first use (0.7–0.8 s a MA-I finger natively) and of
    /// tens of ms a grasp. Never rejects a grasp the solvers could find.
    #[must_use]
    pub fn certify_workspaces(&self, targets: &[Pose], slack: Slack) -> PalmVerdict {
        if self.fixed.is_some() {
            return self.certify_with(targets, slack, true);
        }
        let fingers = self.targets(targets, slack);
        let wrist = self.wrist_reach();
        match self.search(&fingers, wrist, None) {
            proved @ PalmVerdict::Unreachable { .. } => proved,
            _ => {
                let cut = Cut {
                    bins: self.tip_bins(),
                    voxels: Some(Voxels::new(self.tip_voxels(), &fingers)),
                };
                self.search(&fingers, wrist, Some(&cut))
            }
        }
    }

    /// The wrist's reach with rounding slack (mm).
    fn wrist_reach(&self) -> f64 {
        self.wrist * (1.0 + 1e-5) + 1e-3
    }

    /// Each finger's target for `targets` (base frame) and `slack`.
    fn targets(&self, targets: &[Pose], slack: Slack) -> Vec<Target> {
        self.fingers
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
                // The angle the found answer's tip may turn from the target, plus f32 rounding.
                let phi = 2.0 * libm::asin((0.5 * f64::from(slack.chord)).min(1.0)) + 1e-4;
                let z = rot.z_axis.normalize_or(DVec3::Z);
                Target { w, s, rot, z, phi }
            })
            .collect()
    }

    /// The branch-and-bound over H's rotations, the cubes' tests cut by `bins` when given.
    fn search(&self, fingers: &[Target], wrist: f64, cut: Option<&Cut>) -> PalmVerdict {
        let mut test = Test::default();
        // The rotations the targets suggest: H's rotation if fingertip k were at its target
        // with the finger at mid-range.
        for (k, t) in fingers.iter().enumerate() {
            let r = orthonormal(t.rot * self.tip_rot[k].transpose());
            test.set(self, fingers, &r, wrist, None);
            let voxels = cut.and_then(|c| c.voxels.as_ref());
            if test.solve() == Outcome::Meet
                && voxels.is_none_or(|v| !v.exclude(self, fingers, &r, 0.0, wrist))
            {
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
                match self.visit(&cube, fingers, wrist, cut, &mut test, &mut cells) {
                    Visit::Possible => return PalmVerdict::Possible,
                    Visit::Open(key) => heap.push(Open { key, cube }),
                    Visit::Done => {}
                }
            }
            let Some(Open { cube, .. }) = heap.pop() else {
                return PalmVerdict::Unreachable {
                    cells,
                    normals: cut.is_some(),
                    workspaces: cut.is_some_and(|c| c.voxels.is_some()),
                };
            };
            let (depth, budget) = match cut {
                Some(Cut {
                    voxels: Some(_), ..
                }) => (VOXEL_DEPTH, VOXEL_CELLS),
                Some(_) => (COUPLED_DEPTH, MAX_CELLS),
                None => (MAX_DEPTH, MAX_CELLS),
            };
            if cube.depth >= depth || cells >= budget {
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
        cut: Option<&Cut>,
        test: &mut Test,
        cells: &mut u32,
    ) -> Visit {
        let bins = cut.map(|c| c.bins);
        // Rotation vectors beyond π repeat rotations inside the π ball.
        let nearest = cube.centre.abs() - DVec3::splat(cube.half);
        if nearest.max(DVec3::ZERO).length() > std::f64::consts::PI {
            return Visit::Done;
        }
        *cells += 1;
        let r = rotation(cube.centre);
        let theta = (3f64.sqrt() * cube.half).min(std::f64::consts::PI);
        // The cube's test couples each finger's point with where its tip's z axis points; the
        // centre's does not, so that "possible" comes as soon as the positions alone allow.
        let bin_cut = bins.filter(|_| theta <= BINS_BELOW).map(|b| (b, theta));
        if !test.set(self, fingers, &r, wrist, bin_cut) {
            return Visit::Done;
        }
        test.grow(2.0 * libm::sin(0.5 * theta));
        // The balls alone first (the wrist's and each finger's, a handful): a cube they rule
        // out needs no test of the dozens of faces.
        if test.balls_disjoint() || test.solve() == Outcome::Disjoint {
            return Visit::Done;
        }
        let voxels = cut.and_then(|c| c.voxels.as_ref());
        if voxels.is_some_and(|v| v.exclude(self, fingers, &r, theta, wrist)) {
            return Visit::Done;
        }
        if bin_cut.is_some() {
            test.set(self, fingers, &r, wrist, None);
        } else {
            test.grow(0.0);
        }
        match test.solve() {
            Outcome::Meet if voxels.is_none_or(|v| !v.exclude(self, fingers, &r, 0.0, wrist)) => {
                Visit::Possible
            }
            _ => Visit::Open(test.violation),
        }
    }
}

/// Finger `f` as the tip-axis bins see it, its θA link at θA = 0 being `root` (H).
pub(super) fn tip_chain(f: &Finger, root: DPose) -> TipChain {
    let fixed: Vec<DPose> = f.joints.iter().map(|j| DPose::of(&j.link.fixed)).collect();
    let (tracked, _, _) = tracked_point(&f.joints, &fixed);
    TipChain {
        joints: f
            .joints
            .iter()
            .zip(fixed)
            .map(|(j, fixed)| ChainJoint {
                kind: j.link.kind,
                offset: f64::from(j.link.offset),
                min: f64::from(j.min),
                max: f64::from(j.max),
                fixed,
                reach: f64::from(link_reach(j)),
            })
            .collect(),
        root,
        tracked,
    }
}

/// What the second search adds to the first: the tip-axis bins and the voxel tables.
struct Cut<'a> {
    bins: &'a [Option<TipBins>],
    voxels: Option<Voxels<'a>>,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tip_axis_bins_never_cut_the_cubes_holding_a_reachable_grasps_palm() {
        // Forward kinematics of random configurations: at every depth the bins are used, the
        // rotation cube that holds the true palm rotation passes the binned, grown test.
        use std::f64::consts::PI;
        let mut models = vec![crate::kinematics::rx90_mai()];
        #[cfg(feature = "urdf")]
        {
            use crate::kinematics::urdf::{from_urdf_mounted, Mount, UrdfOptions};
            let allegro = from_urdf_mounted(
                include_str!("../../robots/ur5/ur5.urdf"),
                include_str!("../../robots/allegro_hand_right/allegro_hand_description_right.urdf"),
                &Mount {
                    link: "ee_link".into(),
                    xyz_mm: [0.0, 0.0, 95.0],
                    rpy_deg: [0.0; 3],
                },
                &UrdfOptions::default(),
            )
            .and_then(|s| s.build())
            .expect("the UR5 + Allegro");
            models.push(allegro);
        }
        let none = Slack {
            position_mm: 0.0,
            chord: 0.0,
        };
        let mut seed = 5u64;
        let mut test = Test::default();
        let mut checked = 0;
        for model in &models {
            let bounds = model.palm_bounds();
            let bins = bounds.tip_bins();
            assert!(bins.iter().all(Option::is_some), "{}", model.name());
            let wrist = bounds.wrist_reach();
            for _ in 0..3_000 {
                let q: Vec<f32> = (0..model.dof())
                    .map(|j| {
                        seed = seed
                            .wrapping_mul(6_364_136_223_846_793_005)
                            .wrapping_add(1_442_695_040_888_963_407);
                        let u = (seed >> 40) as f32 / (1u32 << 24) as f32;
                        let (lo, hi) = model.limits(j);
                        (lo + u * (hi - lo)).clamp(lo, hi)
                    })
                    .collect();
                let fingers = bounds.targets(&model.fingertips(&q), none);
                let frames = model.forward(&q);
                let h = model.hand_frame(&frames.arm, &q).rot.as_dmat3();
                let (axis, angle) = DQuat::from_mat3(&orthonormal(h)).to_axis_angle();
                let w = axis * angle;
                for depth in 0..=COUPLED_DEPTH {
                    let half = PI / f64::from(FIRST_LEVEL) / f64::from(1u32 << depth);
                    let theta = 3f64.sqrt() * half;
                    if theta > BINS_BELOW {
                        continue;
                    }
                    let c = |x: f64| -PI + half * (2.0 * ((x + PI) / (2.0 * half)).floor() + 1.0);
                    let r = rotation(DVec3::new(c(w.x), c(w.y), c(w.z)));
                    assert!(
                        test.set(bounds, &fingers, &r, wrist, Some((bins, theta))),
                        "a finger's bins exclude its own tip axis: {q:?}"
                    );
                    test.grow(2.0 * libm::sin(0.5 * theta));
                    assert_ne!(test.solve(), Outcome::Disjoint, "depth {depth}: {q:?}");
                    checked += 1;
                }
            }
        }
        assert!(checked >= 3_000 * 4 * models.len(), "{checked}");
    }
}
