//! Where a finger can put its tracked point, and which way its fingertip's z axis (the contact
//! normal) can point there: a sound voxel table of the finger's real, non-convex workspace,
//! which the rigid-palm certificate's last search ([`super::palm_reach`]) tests rotation
//! cubes against.
//!
//! The hulls and the tip-axis bins ([`super::tip_bins`]) are convex: they hold the curled,
//! wedge-shaped workspace of a finger and everything between its ends. This table keeps the
//! shape. Space around the finger (H, the hull's coordinates) is cut into cubic cells of edge
//! `e`; each cell carries a bit per direction bin (a cube map of 96 bins) that is set when
//! some configuration may put the point in the cell with the tip's z axis in the bin.
//!
//! * The joints that move the point (P) are gridded into about a million boxes, shared out
//!   among the joints in proportion to their range times their lever ([`box_counts`]). Within
//!   a box the point stays within a per-box bound `τ` of its value at the box's centre
//!   ([`Boxes::each`]) and the frame after P turns at most `ω`. A box can point the tip into
//!   bin `b` only if the angle from `Rᵀ·u_b` to the contact joints' directions (a lower bound
//!   from the tip-axis bins' field) is at most `ρ_b + ω`; its bins are set in every cell the
//!   ball of radius `τ` about its point meets.
//! * For each of a few radii `n·e`, a dilated table holds in each cell the bins of every cell
//!   within that distance of it (cell to cell), so that "is there a cell within ρ of x with
//!   one of these bins" is one lookup.
//! * Coarser copies of the table (cells of 2e and 4e, each the union of its eight children)
//!   let the search visit a finger's cells from coarse to fine.
//!
//! Nothing here is sampled: every configuration's point and normal are in the table.

use glam::DVec3;

use super::cube_map::{CubeMap, ANGLE_EPS};
use super::dpose::DPose;
use super::spec::JointKind;
use super::tip_bins::{ChainJoint, FieldCache, TipChain};

/// Cells per face edge of the normals' cube map: 96 bins, one bit each of a `u128`.
const NORMAL_EDGE: usize = 4;
/// At most this many boxes of the P joints.
const P_BOXES: usize = 1_000_000;
/// The cell edge is the finger's extent over this, and not below [`MIN_EDGE`].
const CELLS_ACROSS: f64 = 72.0;
/// The smallest cell edge (mm).
const MIN_EDGE: f64 = 2.0;
/// The dilated tables' radii, in cells.
const RADII: [f64; 7] = [1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0];
/// Levels of the coarse-to-fine copies (edges e, 2e, 4e).
pub(super) const LEVELS: usize = 3;
/// What a radian of a revolute joint's width costs beside its lever (mm) when boxes are
/// shared out: the normals' slack is the sum of the widths.
const NORMAL_LEVER: f64 = 30.0;
/// The side of the cells of unit quaternions whose boxes share one bin test (as in the
/// tip-axis bins).
const GROUP_SIDE: f64 = 0.007_5;

/// Every finger's table (`None`: a finger without one), computed on first use; bounds compare
/// equal whether computed or not.
#[derive(Clone, Debug, Default)]
pub(super) struct Workspaces(pub std::sync::OnceLock<Vec<Option<TipVoxels>>>);

impl PartialEq for Workspaces {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// One finger's voxel table (H less the pivot, mm).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct TipVoxels {
    /// Per bin: its centre direction and angular radius.
    dirs: Vec<(DVec3, f64)>,
    /// The corner of cell (0, 0, 0).
    corner: DVec3,
    edge: f64,
    /// Cells per axis of the finest level (a multiple of 2^(LEVELS−1)).
    dims: [usize; 3],
    /// The distinct bin sets of the tables below, the empty one first.
    palette: Vec<u128>,
    /// Per level: each cell's bins, an index into `palette` (level l has cells of edge
    /// e·2^l).
    levels: Vec<Vec<u16>>,
    /// Per radius of [`RADII`]: the bins of every cell within that distance of each cell.
    near: Vec<Vec<u16>>,
}

impl TipVoxels {
    /// The table of finger `chain`, in coordinates less `pivot`; `None` for a finger with no
    /// joint that moves its tracked point.
    pub(super) fn of(chain: &TipChain, pivot: DVec3, fields: &mut FieldCache) -> Option<TipVoxels> {
        let normals = CubeMap::new(NORMAL_EDGE);
        let dirs: Vec<(DVec3, f64)> = (0..normals.cells())
            .map(|b| (normals.centre(b), normals.radius(b)))
            .collect();
        let (joints, root) = (&chain.joints, chain.root);
        let (p_end, field) = chain.split(fields)?;
        let (lo, hi, kinds) = chain.ranges(p_end);
        let counts = box_counts(root, &joints[..p_end], &lo, &hi, P_BOXES);
        let half: Vec<f64> = (0..p_end)
            .map(|j| 0.5 * (hi[j] - lo[j]) / counts[j] as f64)
            .collect();
        let omega: f64 = (0..p_end)
            .filter(|&j| kinds[j] == JointKind::Revolute)
            .map(|j| half[j])
            .sum::<f64>()
            + ANGLE_EPS;
        let boxes = Boxes {
            root,
            joints: &joints[..p_end],
            lo: &lo,
            half: &half,
            counts: &counts,
        };
        // The grid holds every box's ball.
        let (mut min, mut max) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        boxes.each(|_, frame, tau| {
            let y = frame.pos - pivot;
            min = min.min(y - DVec3::splat(tau));
            max = max.max(y + DVec3::splat(tau));
        });
        if !(min.is_finite() && max.is_finite()) {
            return None;
        }
        let extent = (max - min).max_element();
        let edge = (extent / CELLS_ACROSS).max(MIN_EDGE);
        // A margin of the largest radius and one cell more: a point outside the grid is
        // farther than any radius from every cell set.
        let margin = (RADII[RADII.len() - 1] + 2.0) * edge;
        let corner = min - DVec3::splat(margin);
        let step = 1usize << (LEVELS - 1);
        let span = (max - min) + DVec3::splat(2.0 * margin);
        let dim = |s: f64| ((s / edge).ceil() as usize).div_ceil(step) * step;
        let dims = [dim(span.x), dim(span.y), dim(span.z)];
        let mut fine = vec![0u128; dims[0] * dims[1] * dims[2]];
        let at = |i: usize, j: usize, k: usize| (i * dims[1] + j) * dims[2] + k;
        // Every box's bins, set in every cell its ball meets.
        let slack = omega + 4.0 * libm::asin(GROUP_SIDE) + 1e-6;
        let mut group_of: std::collections::HashMap<[i64; 4], u128> =
            std::collections::HashMap::new();
        boxes.each(|_, frame, tau| {
            let mut k = glam::DQuat::from_mat3(&frame.rot);
            if k.w < 0.0 {
                k = -k;
            }
            let cell = |x: f64| (x / GROUP_SIDE).floor() as i64;
            let key = [cell(k.x), cell(k.y), cell(k.z), cell(k.w)];
            let mask = *group_of.entry(key).or_insert_with(|| {
                let rt = frame.rot.transpose();
                dirs.iter().enumerate().fold(0u128, |m, (b, &(u, r))| {
                    if field.lower(rt * u) <= r + slack {
                        m | (1u128 << b)
                    } else {
                        m
                    }
                })
            });
            if mask == 0 {
                return;
            }
            let y = frame.pos - pivot;
            let lo = ((y - DVec3::splat(tau) - corner) / edge).floor();
            let hi = ((y + DVec3::splat(tau) - corner) / edge).floor();
            for i in lo.x as usize..=hi.x as usize {
                for j in lo.y as usize..=hi.y as usize {
                    for k in lo.z as usize..=hi.z as usize {
                        let cell_lo = corner + DVec3::new(i as f64, j as f64, k as f64) * edge;
                        let nearest = y.clamp(cell_lo, cell_lo + DVec3::splat(edge));
                        if nearest.distance(y) <= tau {
                            fine[at(i, j, k)] |= mask;
                        }
                    }
                }
            }
        });
        let occupied: Vec<(usize, usize, usize, u128)> = (0..dims[0])
            .flat_map(|i| (0..dims[1]).flat_map(move |j| (0..dims[2]).map(move |k| (i, j, k))))
            .filter_map(|(i, j, k)| {
                let m = fine[at(i, j, k)];
                (m != 0).then_some((i, j, k, m))
            })
            .collect();
        // The dilated tables: cell distance e·|max(|Δ| − 1, 0)| ≤ n·e.
        let near: Vec<Vec<u128>> = RADII
            .iter()
            .map(|&n| {
                let reach = n.floor() as i64 + 1;
                let offsets: Vec<(i64, i64, i64)> = (-reach..=reach)
                    .flat_map(|a| {
                        (-reach..=reach).flat_map(move |b| (-reach..=reach).map(move |c| (a, b, c)))
                    })
                    .filter(|&(a, b, c)| {
                        let g = |d: i64| (d.abs() - 1).max(0) as f64;
                        g(a) * g(a) + g(b) * g(b) + g(c) * g(c) <= n * n
                    })
                    .collect();
                let mut table = vec![0u128; fine.len()];
                for &(i, j, k, m) in &occupied {
                    for &(a, b, c) in &offsets {
                        // The margin keeps every offset inside the grid.
                        let (x, y, z) = (i as i64 + a, j as i64 + b, k as i64 + c);
                        table[at(x as usize, y as usize, z as usize)] |= m;
                    }
                }
                table
            })
            .collect();
        let mut levels = vec![fine];
        for l in 1..LEVELS {
            let d = [dims[0] >> l, dims[1] >> l, dims[2] >> l];
            let (pd, prev) = ([d[0] * 2, d[1] * 2, d[2] * 2], &levels[l - 1]);
            let mut coarse = vec![0u128; d[0] * d[1] * d[2]];
            for i in 0..pd[0] {
                for j in 0..pd[1] {
                    for k in 0..pd[2] {
                        coarse[((i / 2) * d[1] + j / 2) * d[2] + k / 2] |=
                            prev[(i * pd[1] + j) * pd[2] + k];
                    }
                }
            }
            levels.push(coarse);
        }
        // The tables as indices into one palette of their distinct bin sets; a finger with
        // more than u16 can index gets no table (the search then leaves it out).
        let mut palette = vec![0u128];
        let mut index_of = std::collections::HashMap::from([(0u128, 0u16)]);
        let mut pack = |table: Vec<u128>| -> Option<Vec<u16>> {
            table
                .into_iter()
                .map(|m| {
                    if let Some(&i) = index_of.get(&m) {
                        return Some(i);
                    }
                    let i = u16::try_from(palette.len()).ok()?;
                    palette.push(m);
                    index_of.insert(m, i);
                    Some(i)
                })
                .collect()
        };
        let levels = levels
            .into_iter()
            .map(&mut pack)
            .collect::<Option<Vec<_>>>()?;
        let near = near
            .into_iter()
            .map(&mut pack)
            .collect::<Option<Vec<_>>>()?;
        Some(TipVoxels {
            palette,
            dirs,
            corner,
            edge,
            dims,
            levels,
            near,
        })
    }

    /// The bins within `gamma` (radians) of direction `v` (unit).
    pub(super) fn bins_near(&self, v: DVec3, gamma: f64) -> u128 {
        self.dirs.iter().enumerate().fold(0u128, |m, (b, &(u, r))| {
            let a = libm::acos(u.dot(v).clamp(-1.0, 1.0));
            if a <= r + gamma + 1e-7 {
                m | (1u128 << b)
            } else {
                m
            }
        })
    }

    /// The bins of every cell within `rho` (mm) of `x`: `None` when `rho` is beyond the
    /// largest radius kept (no bound).
    pub(super) fn near(&self, x: DVec3, rho: f64) -> Option<u128> {
        let n = RADII.iter().position(|&n| n * self.edge >= rho)?;
        let c = ((x - self.corner) / self.edge).floor();
        let inside = |v: f64, d: usize| v >= 0.0 && v < d as f64;
        if !(inside(c.x, self.dims[0]) && inside(c.y, self.dims[1]) && inside(c.z, self.dims[2])) {
            return Some(0);
        }
        let (i, j, k) = (c.x as usize, c.y as usize, c.z as usize);
        Some(self.palette[usize::from(self.near[n][(i * self.dims[1] + j) * self.dims[2] + k])])
    }

    /// The cell edge of `level` (mm).
    pub(super) fn edge(&self, level: usize) -> f64 {
        self.edge * f64::from(1u32 << level)
    }

    /// The cells of `level` with any bin: (index triple, centre, bins).
    pub(super) fn cells(
        &self,
        level: usize,
    ) -> impl Iterator<Item = ([usize; 3], DVec3, u128)> + '_ {
        let d = self.level_dims(level);
        let e = self.edge(level);
        self.levels[level]
            .iter()
            .enumerate()
            .filter(|(_, m)| **m != 0)
            .map(move |(n, &m)| {
                let m = self.palette[usize::from(m)];
                let (i, j, k) = (n / (d[1] * d[2]), (n / d[2]) % d[1], n % d[2]);
                let centre = self.corner + (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * e;
                ([i, j, k], centre, m)
            })
    }

    /// The eight children (at `level − 1`) of cell `ijk` of `level`, those with any bin.
    pub(super) fn children(
        &self,
        level: usize,
        ijk: [usize; 3],
    ) -> impl Iterator<Item = ([usize; 3], DVec3, u128)> + '_ {
        let l = level - 1;
        let d = self.level_dims(l);
        let e = self.edge(l);
        (0..8).filter_map(move |c| {
            let (i, j, k) = (
                2 * ijk[0] + (c & 1),
                2 * ijk[1] + ((c >> 1) & 1),
                2 * ijk[2] + (c >> 2),
            );
            let m = self.palette[usize::from(self.levels[l][(i * d[1] + j) * d[2] + k])];
            (m != 0).then(|| {
                let centre = self.corner + (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * e;
                ([i, j, k], centre, m)
            })
        })
    }

    fn level_dims(&self, level: usize) -> [usize; 3] {
        [
            self.dims[0] >> level,
            self.dims[1] >> level,
            self.dims[2] >> level,
        ]
    }

    /// The bins of the finest cell holding `y`, 0 outside the grid.
    #[cfg(test)]
    pub(super) fn at(&self, y: DVec3) -> u128 {
        let c = ((y - self.corner) / self.edge).floor();
        let inside = |v: f64, d: usize| v >= 0.0 && v < d as f64;
        if !(inside(c.x, self.dims[0]) && inside(c.y, self.dims[1]) && inside(c.z, self.dims[2])) {
            return 0;
        }
        self.palette[usize::from(
            self.levels[0]
                [(c.x as usize * self.dims[1] + c.y as usize) * self.dims[2] + c.z as usize],
        )]
    }

    /// The bin of direction `d`.
    #[cfg(test)]
    pub(super) fn bin(&self, d: DVec3) -> usize {
        CubeMap::new(NORMAL_EDGE).index(d)
    }

    /// Bytes the tables take.
    #[cfg(test)]
    pub(super) fn bytes(&self) -> usize {
        16 * self.palette.len()
            + 2 * (self.levels.iter().map(Vec::len).sum::<usize>()
                + self.near.iter().map(Vec::len).sum::<usize>())
    }
}

/// The boxes of the P joints: `counts[j]` per joint across `[lo_j, lo_j + 2·counts[j]·half_j]`.
struct Boxes<'a> {
    root: DPose,
    joints: &'a [ChainJoint],
    lo: &'a [f64],
    half: &'a [f64],
    counts: &'a [usize],
}

impl Boxes<'_> {
    /// Calls `f` with each box's index along each joint, its frame after the joints at its
    /// centre, and how far (mm) the frame's origin can be from there over the box: backwards
    /// from the last joint, `T_j = T_{j+1} + w_j·(d_j + T_{j+1})` for a revolute joint whose
    /// axis is `d_j` from the point (the point, in the frame the joint turns, is within
    /// `T_{j+1}` of its place at the centre, so within `d_j + T_{j+1}` of the axis),
    /// `T_j = T_{j+1} + w_j` for a prismatic one. The last joint varies fastest, so only the
    /// frames after a changed joint are recomputed.
    fn each(&self, mut f: impl FnMut(&[usize], &DPose, f64)) {
        let n = self.joints.len();
        if n == 0 || self.counts.contains(&0) {
            return;
        }
        let mut frames = vec![self.root; n + 1];
        let mut digits = vec![0usize; n];
        let mut from = 0;
        loop {
            for j in from..n {
                let joint = &self.joints[j];
                let q = self.lo[j] + self.half[j] * (2 * digits[j] + 1) as f64;
                frames[j + 1] = frames[j].mul(&joint.fixed.after(joint.kind, q + joint.offset));
            }
            let y = frames[n].pos;
            let mut t = 0.0;
            for j in (0..n).rev() {
                t += match self.joints[j].kind {
                    JointKind::Prismatic => self.half[j],
                    JointKind::Revolute => {
                        let v = y - frames[j].pos;
                        let a = frames[j].rot.z_axis;
                        self.half[j] * ((v - a * v.dot(a)).length() + t)
                    }
                };
            }
            // Rounding: a micrometre more.
            f(&digits, &frames[n], t * (1.0 + 1e-9) + 1e-3);
            let mut j = n;
            loop {
                if j == 0 {
                    return;
                }
                j -= 1;
                digits[j] += 1;
                if digits[j] < self.counts[j] {
                    break;
                }
                digits[j] = 0;
            }
            from = j;
        }
    }
}

/// Boxes per P joint, at most `budget` in all: in proportion to how much each joint's width
/// costs, its range times (for a revolute joint) the farthest its axis is from the point plus
/// [`NORMAL_LEVER`] for the normals, so that the box bound `Σ w_j·L_j` is least for the
/// budget.
fn box_counts(
    root: DPose,
    joints: &[ChainJoint],
    lo: &[f64],
    hi: &[f64],
    budget: usize,
) -> Vec<usize> {
    let n = joints.len();
    // The lever of joint j: the farthest the point is from its axis over 2,048 random
    // configurations (it only shares the boxes out: any value is sound).
    let mut lever = vec![0.0f64; n];
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    for _ in 0..2_048 {
        let mut f = root;
        let mut axes = Vec::with_capacity(n);
        for (j, joint) in joints.iter().enumerate() {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
            axes.push((f.pos, f.rot.z_axis));
            let q = lo[j] + u * (hi[j] - lo[j]);
            f = f.mul(&joint.fixed.after(joint.kind, q + joint.offset));
        }
        for (j, &(o, a)) in axes.iter().enumerate() {
            let v = f.pos - o;
            lever[j] = lever[j].max((v - a * v.dot(a)).length());
        }
    }
    let cost: Vec<f64> = (0..n)
        .map(|j| {
            let span = (hi[j] - lo[j]).max(0.0);
            match joints[j].kind {
                JointKind::Prismatic => span,
                JointKind::Revolute => span * (lever[j] + NORMAL_LEVER),
            }
        })
        .collect();
    // The largest scale whose counts fit the budget (bisection on it).
    let counts = |k: f64| -> Vec<usize> {
        cost.iter()
            .map(|c| ((k * c).ceil() as usize).clamp(1, budget.max(1)))
            .collect()
    };
    let fits = |c: &[usize]| {
        c.iter()
            .try_fold(1usize, |a, &n| a.checked_mul(n))
            .is_some_and(|t| t <= budget)
    };
    let (mut lo_k, mut hi_k) = (0.0f64, 1.0f64);
    while fits(&counts(hi_k)) && hi_k < 1e12 {
        hi_k *= 2.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo_k + hi_k);
        if fits(&counts(mid)) {
            lo_k = mid;
        } else {
            hi_k = mid;
        }
    }
    counts(lo_k)
}

/// Every box of the grid: its joint values at the centre, its point there and its bound.
#[cfg(test)]
pub(super) fn box_bounds(
    root: DPose,
    joints: &[ChainJoint],
    lo: &[f64],
    half: &[f64],
    counts: &[usize],
) -> Vec<(Vec<f64>, DVec3, f64)> {
    let boxes = Boxes {
        root,
        joints,
        lo,
        half,
        counts,
    };
    let mut out = Vec::new();
    boxes.each(|digits, frame, tau| {
        let q = digits
            .iter()
            .enumerate()
            .map(|(j, &i)| lo[j] + half[j] * (2 * i + 1) as f64)
            .collect();
        out.push((q, frame.pos, tau));
    });
    out
}
