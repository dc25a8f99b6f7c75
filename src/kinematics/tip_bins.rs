//! Where a finger can put its tracked point *given where its fingertip frame's z axis points*:
//! the coupling of contact point and contact normal that the rigid-palm certificate
//! ([`super::palm_reach`]) adds to each finger's hull.
//!
//! The directions of H are split into the cells of a cube map (bins). For each bin, a sound
//! outer bound of the tracked point over every configuration whose fingertip z axis lies in
//! the bin: a ball and the support values of the hull's face directions. The finger's joints
//! split in three: those that move the point (P), those after it that only turn the tip (O:
//! the contact joints that pick the point on the sphere), and trailing joints about the tip's
//! z axis (θ13, the roll about the normal), which the z axis ignores.
//!
//! * The directions the O joints give, in the frame after P, are sampled on a grid of
//!   half-widths `w`: every one lies within `Σw` of a sample. A finer cube map stores, for
//!   each of its cells, a lower bound of the angle from any direction in the cell to that set.
//! * P is gridded into boxes of half-widths `w'`. Within a box the point moves at most
//!   `τ = Σ ρ_j·w'_j` from its value at the centre and the frame after P turns at most
//!   `ω = Σ w'_j` (revolute joints). A box can point the tip into bin `b` (centre `u_b`,
//!   angular radius `ρ_b`) only if, with `R` the frame's rotation at the box's centre, the
//!   set's angle from `Rᵀ·u_b` is at most `ρ_b + ω`; such a box adds its centre's point grown
//!   by `τ` to the bin.
//!
//! A bin no box reaches is a direction the finger can never point its tip to.

use glam::DVec3;

use super::cube_map::{angle, CubeMap, ANGLE_EPS};
use super::dpose::DPose;
use super::spec::JointKind;

/// Cells per face edge of the bins' cube map (864 bins, each within about 7° of its centre).
const BIN_EDGE: usize = 12;
/// The bins are tested in blocks of `BLOCK × BLOCK` (a block's bound first).
const BLOCK: usize = 3;
/// Cells per face edge of the direction set's distance table (each within about 2.2°).
const FIELD_EDGE: usize = 30;
/// At most this many samples of the O joints.
const O_SAMPLES: usize = 2_048;
/// At most this many boxes of the P joints.
const P_BOXES: usize = 40_000;
/// The side of the cells of unit quaternions whose boxes are tested as one (their rotations
/// within 4·asin(s) ≈ 1.7° of each other).
const GROUP_SIDE: f64 = 0.007_5;

/// One joint of a finger as the bins see it (radians or mm, f64).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct ChainJoint {
    pub kind: JointKind,
    pub offset: f64,
    pub min: f64,
    pub max: f64,
    /// The constant transform after its motion.
    pub fixed: DPose,
    /// The length its link can carry a point ([`super::finger_hull`]'s `link_reach`).
    pub reach: f64,
}

/// A finger as the bins see it: its joints, its θA link at θA = 0 (H) and the frame whose
/// origin is its tracked point.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct TipChain {
    pub joints: Vec<ChainJoint>,
    pub root: DPose,
    pub tracked: usize,
}

impl TipChain {
    /// Where P ends (after the last joint with a link that carries the point), and the field
    /// of the O joints after it, up to trailing joints whose motion leaves the tip's z axis
    /// where it is; `None` when no joint moves the point.
    pub(super) fn split<'f>(&self, fields: &'f mut FieldCache) -> Option<(usize, &'f Field)> {
        let joints = &self.joints;
        let p_end = self.p_end()?;
        let mut o_end = joints.len();
        let mut roll_wobble = 0.0;
        while o_end > p_end {
            let z = joints[o_end - 1].fixed.rot * DVec3::Z;
            let off = angle(z, DVec3::Z);
            if off > 1e-6 {
                break;
            }
            roll_wobble += 2.0 * off;
            o_end -= 1;
        }
        Some((p_end, fields.get(&joints[p_end..o_end], roll_wobble)))
    }

    /// Where P ends: after the last joint with a link that carries the point (`None` when no
    /// joint moves it).
    pub(super) fn p_end(&self) -> Option<usize> {
        (0..self.tracked)
            .rev()
            .find(|&j| self.joints[j].reach > 0.0)
            .map(|j| j + 1)
    }

    /// The first `p_end` joints' lower and upper limits and kinds.
    pub(super) fn ranges(&self, p_end: usize) -> (Vec<f64>, Vec<f64>, Vec<JointKind>) {
        let p = &self.joints[..p_end];
        (
            p.iter().map(|j| j.min).collect(),
            p.iter().map(|j| j.max).collect(),
            p.iter().map(|j| j.kind).collect(),
        )
    }
}

/// The fingers' chains and their bins, computed on first use: only a grasp the plain test
/// leaves undecided needs them.
#[derive(Clone, Debug)]
pub(super) struct TipSource {
    pub fingers: Vec<TipChain>,
    pub bins: std::sync::OnceLock<Vec<Option<TipBins>>>,
}

impl PartialEq for TipSource {
    fn eq(&self, other: &Self) -> bool {
        self.fingers == other.fingers
    }
}

/// What one bin, or the union of several, bounds: the tracked point (H, mm) lies within
/// `radius` of `centre` (unbounded where the faces have no orthogonal axes) and
/// `d·y ≤ tops[i]` for the hull's face directions `d`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Bin {
    pub centre: DVec3,
    pub radius: f64,
    pub tops: Vec<f64>,
}

/// A finger's bins, and for each bin and each of [`LEVELS`] the union of the bins a cap of
/// that radius about any direction in the bin can meet.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct TipBins {
    map: CubeMap,
    /// Per bin: `None` where no configuration points the tip's z axis.
    pub bins: Vec<Option<Bin>>,
    /// Per level, then per bin: the union (`None`: no bin there is reachable).
    unions: Vec<Option<Bin>>,
}

/// The cap radii (radians) unions are kept for: the rigid palm's cubes of depth 5, 4, 3 and
/// 2 (√3·π/2^(d+2)) plus 0.5° for the target's own slack.
pub(super) const LEVELS: [f64; 4] = [0.051_3, 0.093_8, 0.178_8, 0.349_0];

impl TipBins {
    /// The bins of finger `chain` for the face directions `faces` (H); `None` for a finger
    /// with no faces or no joint that moves its tracked point.
    pub(super) fn of(
        chain: &TipChain,
        faces: &[DVec3],
        fields: &mut FieldCache,
    ) -> Option<TipBins> {
        if faces.is_empty() {
            return None;
        }
        let map = CubeMap::new(BIN_EDGE);
        let dirs: Vec<(DVec3, f64)> = (0..map.cells())
            .map(|b| (map.centre(b), map.radius(b)))
            .collect();
        let (joints, root) = (&chain.joints, chain.root);
        let (p_end, field) = chain.split(fields)?;
        // P's boxes.
        let (lo, hi, kinds) = chain.ranges(p_end);
        let counts = grid_counts(&lo, &hi, &kinds, P_BOXES);
        let half: Vec<f64> = (0..p_end)
            .map(|j| 0.5 * (hi[j] - lo[j]) / counts[j] as f64)
            .collect();
        let rho: Vec<f64> = (0..p_end)
            .map(|j| match kinds[j] {
                JointKind::Prismatic => 1.0,
                JointKind::Revolute => joints[j..p_end].iter().map(|l| l.reach).sum(),
            })
            .collect();
        let tau: f64 = rho.iter().zip(&half).map(|(r, w)| r * w).sum::<f64>() + 1e-6;
        let omega: f64 = (0..p_end)
            .filter(|&j| kinds[j] == JointKind::Revolute)
            .map(|j| half[j])
            .sum::<f64>()
            + ANGLE_EPS;
        // Blocks of bins, each with the bound of its whole block.
        let blocks: Vec<(usize, DVec3, f64)> = (0..6)
            .flat_map(|face| {
                (0..BIN_EDGE.div_ceil(BLOCK)).flat_map(move |bi| {
                    (0..BIN_EDGE.div_ceil(BLOCK)).map(move |bj| (face, bi * BLOCK, bj * BLOCK))
                })
            })
            .map(|(face, i, j)| {
                let first = map.cell(face, i, j);
                let size = BLOCK.min(BIN_EDGE - i).min(BIN_EDGE - j);
                let centre = map.point(
                    face,
                    i as f64 + 0.5 * size as f64,
                    j as f64 + 0.5 * size as f64,
                );
                (first, centre, map.block_radius(first, size))
            })
            .collect();
        // Boxes whose frames turn alike are tested as one group: unit quaternions in one cell
        // of side s are within 2s of each other, so their rotations within 4·asin(s) (the
        // angle between rotations q, q' is 4·asin(|q − q'|/2)); the group's first box's test,
        // with that much more slack, holds for all. (No acos or atan2 here: the same groups
        // natively and in wasm.)
        let mut groups: Vec<(glam::DMat3, Vec<f64>)> = Vec::new();
        let mut group_of: std::collections::BTreeMap<[i64; 4], usize> =
            std::collections::BTreeMap::new();
        let mut q = vec![0.0; p_end];
        let boxes: usize = counts.iter().product();
        for index in 0..boxes {
            let mut rest = index;
            for j in 0..p_end {
                let i = rest % counts[j];
                rest /= counts[j];
                q[j] = lo[j] + half[j] * (2 * i + 1) as f64;
            }
            let frame = chain_frame(root, &joints[..p_end], &q);
            let mut k = glam::DQuat::from_mat3(&frame.rot);
            if k.w < 0.0 {
                k = -k;
            }
            let cell = |x: f64| (x / GROUP_SIDE).floor() as i64;
            let key = [cell(k.x), cell(k.y), cell(k.z), cell(k.w)];
            let g = *group_of.entry(key).or_insert_with(|| {
                groups.push((frame.rot, vec![f64::NEG_INFINITY; faces.len()]));
                groups.len() - 1
            });
            for (top, d) in groups[g].1.iter_mut().zip(faces) {
                *top = top.max(d.dot(frame.pos));
            }
        }
        // 1e-6 more for the f32 links' rotations being orthonormal only to rounding.
        let slack = omega + 4.0 * libm::asin(GROUP_SIDE) + 1e-6;
        let mut acc: Vec<Option<Vec<f64>>> = vec![None; map.cells()];
        for (rot, values) in &groups {
            let rt = rot.transpose();
            for &(first, centre, radius) in &blocks {
                if field.lower(rt * centre) > radius + slack {
                    continue;
                }
                let (face, i0, j0) = map.split(first);
                for i in i0..(i0 + BLOCK).min(BIN_EDGE) {
                    for j in j0..(j0 + BLOCK).min(BIN_EDGE) {
                        let b = map.cell(face, i, j);
                        let (u, r) = dirs[b];
                        if field.lower(rt * u) > r + slack {
                            continue;
                        }
                        let tops =
                            acc[b].get_or_insert_with(|| vec![f64::NEG_INFINITY; faces.len()]);
                        for (top, v) in tops.iter_mut().zip(values) {
                            *top = top.max(*v);
                        }
                    }
                }
            }
        }
        let axes = orthogonal_axes(faces);
        let bins: Vec<Option<Bin>> = acc
            .into_iter()
            .map(|tops| Some(Bin::of(axes.as_ref(), tops?, tau, faces)))
            .collect();
        let mut unions = Vec::with_capacity(LEVELS.len() * bins.len());
        let trig: Vec<(f64, f64)> = dirs
            .iter()
            .map(|&(_, r)| (libm::cos(r), libm::sin(r)))
            .collect();
        for level in LEVELS {
            for &(c, r) in &dirs {
                // Every bin within `level` of a direction in this bin is within
                // a = level + r + r' of its centre: c·c' ≥ cos a (a < π), with
                // cos a = cos(level + r)·cos r' − sin(level + r)·sin r'.
                let (cl, sl) = (libm::cos(level + r), libm::sin(level + r));
                let members = dirs.iter().zip(&trig).zip(&bins).filter_map(
                    |((&(c2, r2), &(cr, sr)), bin)| {
                        let near = level + r + r2 >= std::f64::consts::PI
                            || c.dot(c2) >= cl * cr - sl * sr - 1e-12;
                        bin.as_ref().filter(|_| near)
                    },
                );
                unions.push(Bin::union(members, axes.as_ref(), faces));
            }
        }
        Some(TipBins { map, bins, unions })
    }

    /// What the finger's point may be when its tip's z axis is within `gamma` (radians) of
    /// direction `u` (H): `Some(None)` when it can point it nowhere there, `None` when `gamma`
    /// is beyond the levels kept (no bound).
    pub(super) fn union(&self, u: DVec3, gamma: f64) -> Option<Option<&Bin>> {
        let level = LEVELS.iter().position(|&l| gamma <= l)?;
        Some(self.unions[level * self.bins.len() + self.map.index(u)].as_ref())
    }

    /// The bin of direction `d`.
    #[cfg(test)]
    pub(super) fn map_index(&self, d: DVec3) -> usize {
        self.map.index(d)
    }

    /// Moves every bound by `−pivot` (the hull's coordinates).
    pub(super) fn shift(&mut self, pivot: DVec3, faces: &[DVec3]) {
        for bin in self.bins.iter_mut().chain(&mut self.unions).flatten() {
            bin.centre -= pivot;
            for (t, d) in bin.tops.iter_mut().zip(faces) {
                *t -= d.dot(pivot);
            }
        }
    }
}

impl Bin {
    /// The bin from its face supports (at boxes' centres) grown by `tau`; the ball is
    /// centred in the box of three orthogonal pairs of opposite faces (`axes`), or
    /// unbounded when the faces have none.
    fn of(axes: Option<&[(usize, usize); 3]>, tops: Vec<f64>, tau: f64, faces: &[DVec3]) -> Bin {
        let tops: Vec<f64> = tops.into_iter().map(|t| t + tau).collect();
        let Some(axes) = axes else {
            return Bin {
                centre: DVec3::ZERO,
                radius: f64::INFINITY,
                tops,
            };
        };
        let mut centre = DVec3::ZERO;
        let mut half2 = 0.0;
        for &(plus, minus) in axes {
            let (hi, lo) = (tops[plus], -tops[minus]);
            centre += faces[plus] * 0.5 * (hi + lo);
            half2 += 0.25 * (hi - lo) * (hi - lo);
        }
        Bin {
            centre,
            radius: half2.sqrt(),
            tops,
        }
    }
}

impl Bin {
    /// The union of `members`: the largest of each face's tops, and the smaller of two balls
    /// holding it: the one about the box of the orthogonal axes' faces and the one about the
    /// bins' mean holding their balls.
    fn union<'a>(
        members: impl Iterator<Item = &'a Bin>,
        axes: Option<&[(usize, usize); 3]>,
        faces: &[DVec3],
    ) -> Option<Bin> {
        let members: Vec<&Bin> = members.collect();
        let mut tops = members.first()?.tops.clone();
        for b in &members[1..] {
            for (t, v) in tops.iter_mut().zip(&b.tops) {
                *t = t.max(*v);
            }
        }
        let boxed = Bin::of(axes, tops.clone(), 0.0, faces);
        let mean = members.iter().map(|b| b.centre).sum::<DVec3>() / members.len() as f64;
        let around = members
            .iter()
            .map(|b| b.centre.distance(mean) + b.radius)
            .fold(0.0, f64::max);
        let (centre, radius) = if boxed.radius <= around {
            (boxed.centre, boxed.radius)
        } else {
            (mean, around)
        };
        Some(Bin {
            centre,
            radius,
            tops,
        })
    }
}

/// Three mutually orthogonal face directions, each with its opposite: (index, opposite's).
fn orthogonal_axes(faces: &[DVec3]) -> Option<[(usize, usize); 3]> {
    let opposite = |i: usize| faces.iter().position(|d| d.dot(faces[i]) < -1.0 + 1e-12);
    let n = faces.len();
    for i in 0..n {
        for j in i + 1..n {
            if faces[i].dot(faces[j]).abs() > 1e-12 {
                continue;
            }
            for k in j + 1..n {
                if faces[i].dot(faces[k]).abs() > 1e-12 || faces[j].dot(faces[k]).abs() > 1e-12 {
                    continue;
                }
                if let (Some(a), Some(b), Some(c)) = (opposite(i), opposite(j), opposite(k)) {
                    return Some([(i, a), (j, b), (k, c)]);
                }
            }
        }
    }
    None
}

/// The frame after `joints` (all of them) from `root`, for values `q`.
pub(super) fn chain_frame(root: DPose, joints: &[ChainJoint], q: &[f64]) -> DPose {
    let mut f = root;
    for (j, &v) in joints.iter().zip(q) {
        f = f.mul(&j.fixed.after(j.kind, v + j.offset));
    }
    f
}

/// Per joint, how many grid boxes (at most `budget` in all): revolute joints get boxes of one
/// common angular width, prismatic ones of 10 mm (at most 16).
pub(super) fn grid_counts(
    lo: &[f64],
    hi: &[f64],
    kinds: &[JointKind],
    budget: usize,
) -> Vec<usize> {
    let count = |w: f64| -> Vec<usize> {
        lo.iter()
            .zip(hi)
            .zip(kinds)
            .map(|((l, h), k)| {
                let span = (h - l).max(0.0);
                let n = match k {
                    JointKind::Revolute => (span / (2.0 * w)).ceil(),
                    JointKind::Prismatic => (span / 10.0).ceil().min(16.0),
                };
                (n as usize).max(1)
            })
            .collect()
    };
    let mut w = 0.25f64.to_radians();
    loop {
        let c = count(w);
        let total = c.iter().try_fold(1usize, |a, &n| a.checked_mul(n));
        if total.is_some_and(|t| t <= budget) {
            return c;
        }
        let revolute_done = c
            .iter()
            .zip(kinds)
            .all(|(&n, k)| n == 1 || *k == JointKind::Prismatic);
        if revolute_done {
            // Prismatic joints alone exceed the budget: one box each.
            return vec![1; c.len()];
        }
        w *= 1.1;
    }
}

/// The fields already computed, by the O joints they are of (fingers alike share one).
#[derive(Default)]
pub(super) struct FieldCache(Vec<(Vec<ChainJoint>, f64, Field)>);

impl FieldCache {
    pub(super) fn get(&mut self, o: &[ChainJoint], wobble: f64) -> &Field {
        let at = match self.0.iter().position(|(k, w, _)| k == o && *w == wobble) {
            Some(at) => at,
            None => {
                self.0.push((o.to_vec(), wobble, Field::of(o, wobble)));
                self.0.len() - 1
            }
        };
        &self.0[at].2
    }
}

/// A lower bound of the angle from any direction to the set of directions the O joints give
/// the tip's z axis, in the frame after P.
pub(super) struct Field {
    map: CubeMap,
    lower: Vec<f64>,
}

impl Field {
    /// The field of the O joints `o` (their first frame as the frame after P), `wobble`
    /// (radians) more for trailing joints about nearly the z axis.
    pub(super) fn of(o: &[ChainJoint], wobble: f64) -> Field {
        let lo: Vec<f64> = o.iter().map(|j| j.min).collect();
        let hi: Vec<f64> = o.iter().map(|j| j.max).collect();
        // Prismatic joints never turn the axis: one sample each.
        let kinds: Vec<JointKind> = o.iter().map(|j| j.kind).collect();
        let counts: Vec<usize> = grid_counts(&lo, &hi, &kinds, O_SAMPLES)
            .into_iter()
            .zip(&kinds)
            .map(|(n, k)| if *k == JointKind::Prismatic { 1 } else { n })
            .collect();
        let half: Vec<f64> = (0..o.len())
            .map(|j| 0.5 * (hi[j] - lo[j]) / counts[j] as f64)
            .collect();
        let slack: f64 = (0..o.len())
            .filter(|&j| kinds[j] == JointKind::Revolute)
            .map(|j| half[j])
            .sum::<f64>()
            + wobble
            + ANGLE_EPS;
        let total: usize = counts.iter().product();
        let mut q = vec![0.0; o.len()];
        let samples: Vec<DVec3> = (0..total)
            .map(|index| {
                let mut rest = index;
                for j in 0..o.len() {
                    let i = rest % counts[j];
                    rest /= counts[j];
                    q[j] = lo[j] + half[j] * (2 * i + 1) as f64;
                }
                let frame = chain_frame(
                    DPose {
                        rot: glam::DMat3::IDENTITY,
                        pos: DVec3::ZERO,
                    },
                    o,
                    &q,
                );
                frame.rot * DVec3::Z
            })
            .collect();
        let map = CubeMap::new(FIELD_EDGE);
        let lower = (0..map.cells())
            .map(|c| {
                let u = map.centre(c);
                let best = samples
                    .iter()
                    .map(|s| s.dot(u))
                    .fold(f64::NEG_INFINITY, f64::max);
                // acos near 1 is good to ~1e-8 rad; 1e-6 more covers it.
                let nearest = libm::acos(best.clamp(-1.0, 1.0)) - 1e-6;
                (nearest - map.radius(c) - slack).max(0.0)
            })
            .collect();
        Field { map, lower }
    }

    /// A lower bound of the angle from `d` (any length but 0) to the set.
    pub(super) fn lower(&self, d: DVec3) -> f64 {
        self.lower[self.map.index(d)]
    }
}
