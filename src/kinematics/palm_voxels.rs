//! The rigid palm's test of one rotation cube against the fingers' voxel tables of their real
//! workspaces ([`super::tip_voxels`]), for the last search of [`super::palm_reach`].

use glam::{DMat3, DVec3};

use super::palm_data::{PalmBounds, Target};
use super::tip_voxels::{TipVoxels, LEVELS};

/// The fingers' voxel tables and the finger whose cells the test visits (the anchor).
pub(super) struct Voxels<'a> {
    tables: &'a [Option<TipVoxels>],
    anchor: Option<usize>,
}

impl<'a> Voxels<'a> {
    /// The anchor is the finger with a table nearest, at its farthest, to the others' targets.
    pub(super) fn new(tables: &'a [Option<TipVoxels>], fingers: &[Target]) -> Voxels<'a> {
        let anchor = (0..fingers.len().min(tables.len()))
            .filter(|&a| tables[a].is_some())
            .map(|a| {
                let far = fingers
                    .iter()
                    .map(|t| t.w.distance(fingers[a].w))
                    .fold(0.0, f64::max);
                (a, far)
            })
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .map(|(a, _)| a);
        Voxels { tables, anchor }
    }

    /// Whether no rotation within `theta` (radians) of `r` lets every finger with a table put
    /// its point in one of its cells, its tip's z axis in one of the cell's bins, with the
    /// wrist within reach. The anchor's point `y_a` fixes H's position; finger k's point is
    /// then `y_a + Rᵀ·(w_k − w_a)`, within `|e| + δ·|w_k − w_a|` of `c + R₀ᵀ·(w_k − w_a)` for
    /// a cell of centre `c` holding `y_a = c + e` (δ = 2·sin(θ/2)), and H's origin
    /// `w_a − R·(y_a + pivot)` within `|e| + δ·|c + pivot|` of its value at `R₀` and `c`.
    pub(super) fn exclude(
        &self,
        bounds: &PalmBounds,
        fingers: &[Target],
        r: &DMat3,
        theta: f64,
        wrist: f64,
    ) -> bool {
        let Some(a) = self.anchor else {
            return false;
        };
        let Some(anchor) = &self.tables[a] else {
            return false;
        };
        let delta = 2.0 * libm::sin(0.5 * theta.min(std::f64::consts::PI));
        let rt = r.transpose();
        let ta = &fingers[a];
        let mask_a = anchor.bins_near((rt * ta.z).normalize_or(DVec3::Z), theta + ta.phi);
        if mask_a == 0 {
            return true;
        }
        // The other fingers: table, R₀ᵀ·(w_k − w_a), its lever, the slack, the bins.
        let mut others: Vec<(&TipVoxels, DVec3, f64, f64, u128)> = Vec::new();
        for (k, (t, table)) in fingers.iter().zip(self.tables).enumerate() {
            let Some(table) = table.as_ref().filter(|_| k != a) else {
                continue;
            };
            let mask = table.bins_near((rt * t.z).normalize_or(DVec3::Z), theta + t.phi);
            if mask == 0 {
                return true;
            }
            let d = t.w - ta.w;
            others.push((table, rt * d, delta * d.length(), t.s + ta.s, mask));
        }
        let pass = |centre: DVec3, bins: u128, level: usize| {
            if bins & mask_a == 0 {
                return false;
            }
            let half = 0.5 * 3f64.sqrt() * anchor.edge(level);
            let arm = centre + bounds.pivot;
            if ta.w.distance(*r * arm) > wrist + ta.s + delta * arm.length() + half {
                return false;
            }
            others.iter().all(|&(table, e, lever, s, mask)| {
                table
                    .near(centre + e, half + lever + s)
                    .is_none_or(|m| m & mask != 0)
            })
        };
        let top = LEVELS - 1;
        let mut stack: Vec<([usize; 3], usize)> = Vec::new();
        for (ijk, centre, bins) in anchor.cells(top) {
            if !pass(centre, bins, top) {
                continue;
            }
            stack.push((ijk, top));
            while let Some((ijk, level)) = stack.pop() {
                if level == 0 {
                    return false;
                }
                for (child, centre, bins) in anchor.children(level, ijk) {
                    if pass(centre, bins, level - 1) {
                        stack.push((child, level - 1));
                    }
                }
            }
        }
        true
    }
}
