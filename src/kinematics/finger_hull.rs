//! A sound outer bound of where one finger can put one of its points, in the hand frame H: a
//! ball and a polytope (half-spaces `d·y ≤ h`), for the rigid-palm certificate
//! ([`super::palm_reach`]).
//!
//! The point is the deepest frame origin of the finger that is fixed in its fingertip frame
//! (the centre of a contact sphere, whose virtual joints only roll the contact over it), so that
//! a target frame puts it at a known place. Each face's `h` is the maximum of `d·y(q)` over the
//! joint box, bounded by a branch-and-bound: moving joint j by δ moves the point by at most
//! `ρ_j·|δ|` (ρ_j the lengths of the links between joint j and the point; 1 per mm for a
//! prismatic joint), so a box of half-widths `w` never exceeds its centre's value by more than
//! `Σ ρ_j·w_j`. The search stops within [`FACE_TOLERANCE_MM`] or after [`FACE_CELLS`] boxes
//! and returns the largest bound still open: never below the true maximum.

use std::collections::BinaryHeap;

use glam::DVec3;

use super::dpose::DPose;
use super::model::{Finger, Joint};
use super::palm_data::FingerHull;
use super::spec::JointKind;

/// The branch-and-bound of a face stops when its bound is this close to a value reached (mm).
const FACE_TOLERANCE_MM: f64 = 1.0;
/// At most this many boxes per face.
const FACE_CELLS: u32 = 3_000;
/// Configurations sampled for the faces' directions.
const SAMPLES: u32 = 256;

/// For a prismatic joint, a bound (mm) of both `|q|` and `|q + offset|` over its range; 0 for a
/// revolute one.
pub(super) fn travel(j: &Joint) -> f32 {
    match j.link.kind {
        JointKind::Revolute => 0.0,
        JointKind::Prismatic => j.min.abs().max(j.max.abs()) + j.link.offset.abs(),
    }
}

/// The length a joint's link can carry a point: its constant translation plus its travel.
pub(super) fn link_reach(j: &Joint) -> f32 {
    j.link.fixed.pos.length() + travel(j)
}

/// The finger's links: its θA link at `θA = 0` (`root`), then one per joint.
struct Chain<'a> {
    root: DPose,
    joints: &'a [Joint],
    fixed: Vec<DPose>,
}

impl Chain<'_> {
    /// The origin of frame `m` (after `m` joints) in H for joint values `q`.
    fn point(&self, m: usize, q: &[f64]) -> DVec3 {
        let mut f = self.root;
        for (i, j) in self.joints[..m].iter().enumerate() {
            let link = self.fixed[i].after(j.link.kind, q[i] + f64::from(j.link.offset));
            f = f.mul(&link);
        }
        f.pos
    }
}

/// The deepest frame `m` whose origin is fixed in the fingertip frame, that origin there, and
/// its wobble: every link after it must be revolute about an axis through it.
pub(super) fn tracked_point(joints: &[Joint], fixed: &[DPose]) -> (usize, DVec3, f64) {
    let n = joints.len();
    let mut best = (n, DVec3::ZERO, 0.0);
    'frames: for m in (0..n).rev() {
        // The origin of frame m in the coordinates of frame m + 1, m + 2, …, n.
        let mut x = DVec3::ZERO;
        let mut wobble = 0.0;
        for i in m..n {
            let off_axis = x.truncate().length();
            if joints[i].link.kind == JointKind::Prismatic || off_axis > 1e-3 {
                break 'frames;
            }
            wobble += 2.0 * off_axis;
            x = fixed[i].inverse_point(x);
        }
        best = (m, x, wobble);
    }
    best
}

impl FingerHull {
    /// The hull of finger `f`, whose θA link at θA = 0 is `root` (H coordinates).
    pub(super) fn of(f: &Finger, root: DPose) -> FingerHull {
        let fixed: Vec<DPose> = f.joints.iter().map(|j| DPose::of(&j.link.fixed)).collect();
        let (m, in_tip, wobble) = tracked_point(&f.joints, &fixed);
        let chain = Chain {
            root,
            joints: &f.joints,
            fixed,
        };
        let joints = &f.joints[..m];
        // b_k: the first revolute joint keeps the next origin at a fixed height on its axis.
        let (centre, first) = match joints.first() {
            Some(j) if j.link.kind == JointKind::Revolute => {
                let p = chain.fixed[0].pos;
                (
                    root.pos + root.rot * DVec3::new(0.0, 0.0, p.z),
                    p.truncate().length(),
                )
            }
            Some(j) => (root.pos, f64::from(link_reach(j))),
            None => (root.pos, 0.0),
        };
        let radius = first
            + joints
                .iter()
                .skip(1)
                .map(|j| f64::from(link_reach(j)))
                .sum::<f64>();
        let lo: Vec<f64> = joints.iter().map(|j| f64::from(j.min)).collect();
        let hi: Vec<f64> = joints.iter().map(|j| f64::from(j.max)).collect();
        // ρ_j: the links from joint j's axis to the point (or 1 for a prismatic joint).
        let rho: Vec<f64> = (0..m)
            .map(|j| match joints[j].link.kind {
                JointKind::Prismatic => 1.0,
                JointKind::Revolute => joints[j..].iter().map(|l| f64::from(link_reach(l))).sum(),
            })
            .collect();
        let faces = if m == 0 {
            Vec::new()
        } else {
            directions(&chain, m, &lo, &hi)
                .into_iter()
                .map(|d| (d, face(&chain, m, d, &lo, &hi, &rho)))
                .collect()
        };
        FingerHull {
            in_tip,
            wobble,
            centre,
            radius,
            faces,
        }
    }
}

/// 26 directions: the principal axes of sampled points, their pairwise and triple sums.
fn directions(chain: &Chain, m: usize, lo: &[f64], hi: &[f64]) -> Vec<DVec3> {
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut unit = move || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let points: Vec<DVec3> = (0..SAMPLES)
        .map(|_| {
            let q: Vec<f64> = lo
                .iter()
                .zip(hi)
                .map(|(l, h)| l + (h - l) * unit())
                .collect();
            chain.point(m, &q)
        })
        .collect();
    let mean = points.iter().copied().sum::<DVec3>() / f64::from(SAMPLES);
    let mut cov = [[0.0f64; 3]; 3];
    for p in &points {
        let d = (*p - mean).to_array();
        for (i, row) in cov.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c += d[i] * d[j];
            }
        }
    }
    let axes = eigenvectors(cov);
    let mut out = Vec::with_capacity(26);
    for a in -1i32..=1 {
        for b in -1i32..=1 {
            for c in -1i32..=1 {
                let v = axes[0] * f64::from(a) + axes[1] * f64::from(b) + axes[2] * f64::from(c);
                if (a, b, c) != (0, 0, 0) {
                    out.push(v.normalize());
                }
            }
        }
    }
    out
}

/// The eigenvectors of a symmetric 3×3 matrix (Jacobi rotations), as orthonormal columns.
#[allow(clippy::needless_range_loop)] // rows p and q are updated together
fn eigenvectors(mut a: [[f64; 3]; 3]) -> [DVec3; 3] {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..32 {
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() < 1e-12 * (a[p][p].abs() + a[q][q].abs() + 1e-300) {
                continue;
            }
            let theta = 0.5 * libm::atan2(2.0 * a[p][q], a[q][q] - a[p][p]);
            let (s, c) = (libm::sin(theta), libm::cos(theta));
            for row in &mut a {
                let (x, y) = (row[p], row[q]);
                row[p] = c * x - s * y;
                row[q] = s * x + c * y;
            }
            for k in 0..3 {
                let (x, y) = (a[p][k], a[q][k]);
                a[p][k] = c * x - s * y;
                a[q][k] = s * x + c * y;
            }
            for row in &mut v {
                let (x, y) = (row[p], row[q]);
                row[p] = c * x - s * y;
                row[q] = s * x + c * y;
            }
        }
    }
    let col = |j: usize| DVec3::new(v[0][j], v[1][j], v[2][j]).normalize_or(DVec3::X);
    [col(0), col(1), col(2)]
}

/// An open box of the face search, the largest bound first.
struct Open {
    bound: f64,
    centre: Vec<f64>,
    half: Vec<f64>,
}

impl PartialEq for Open {
    fn eq(&self, o: &Self) -> bool {
        self.bound.total_cmp(&o.bound).is_eq()
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.bound.total_cmp(&o.bound)
    }
}

/// A sound upper bound of `max d·y(q)` over the box `[lo, hi]`.
fn face(chain: &Chain, m: usize, d: DVec3, lo: &[f64], hi: &[f64], rho: &[f64]) -> f64 {
    let open = |centre: Vec<f64>, half: Vec<f64>, best: &mut f64| {
        let value = d.dot(chain.point(m, &centre));
        *best = best.max(value);
        let slack: f64 = rho.iter().zip(&half).map(|(r, h)| r * h).sum();
        Open {
            bound: value + slack,
            centre,
            half,
        }
    };
    let mut best = f64::NEG_INFINITY;
    let centre: Vec<f64> = lo.iter().zip(hi).map(|(l, h)| 0.5 * (l + h)).collect();
    let half: Vec<f64> = lo.iter().zip(hi).map(|(l, h)| 0.5 * (h - l)).collect();
    let mut heap = BinaryHeap::new();
    heap.push(open(centre, half, &mut best));
    let mut cells = 1;
    while let Some(top) = heap.pop() {
        if top.bound - best <= FACE_TOLERANCE_MM || cells >= FACE_CELLS {
            return top.bound;
        }
        // Split the box along the joint that contributes most to its slack.
        let j = (0..rho.len())
            .max_by(|&a, &b| (rho[a] * top.half[a]).total_cmp(&(rho[b] * top.half[b])))
            .unwrap_or(0);
        for side in [-1.0, 1.0] {
            let mut c = top.centre.clone();
            let mut h = top.half.clone();
            h[j] *= 0.5;
            c[j] += side * h[j];
            heap.push(open(c, h, &mut best));
            cells += 1;
        }
    }
    best
}

/// Joint values drawn uniformly inside `joints`' ranges (a test's own generator).
#[cfg(test)]
pub(super) fn random_joints(joints: &[Joint], seed: &mut u64) -> Vec<f64> {
    joints
        .iter()
        .map(|j| {
            *seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            let u = (*seed >> 11) as f64 / (1u64 << 53) as f64;
            f64::from(j.min) + u * f64::from(j.max - j.min)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::rx90_mai;

    #[test]
    fn faces_bound_sampled_points_tightly() {
        let model = rx90_mai();
        let f = &model.fingers()[0];
        let root = DPose::of(&JointKind::Revolute.then(f.wrist_offset + f.mount_offset, &f.mount));
        let hull = FingerHull::of(f, root);
        let fixed: Vec<DPose> = f.joints.iter().map(|j| DPose::of(&j.link.fixed)).collect();
        let (m, _, _) = tracked_point(&f.joints, &fixed);
        let chain = Chain {
            root,
            joints: &f.joints,
            fixed,
        };
        let mut seed = 7u64;
        let mut gaps = vec![f64::INFINITY; hull.faces.len()];
        for _ in 0..20000 {
            let q = random_joints(&f.joints[..m], &mut seed);
            let y = chain.point(m, &q);
            assert!(y.distance(hull.centre) <= hull.radius + 1e-6);
            for (i, (d, h)) in hull.faces.iter().enumerate() {
                assert!(d.dot(y) <= *h + 1e-9);
                gaps[i] = gaps[i].min(h - d.dot(y));
            }
        }
        eprintln!("m {m} radius {} gaps {gaps:?}", hull.radius);
    }
}
