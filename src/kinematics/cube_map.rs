//! A cube map of directions: the unit sphere split by the face of the cube `[−1, 1]³` a ray
//! meets and a grid on that face, each cell with a sound angular radius. The rigid palm's
//! tip-axis bins ([`super::tip_bins`]) are its cells.

use glam::DVec3;

/// Angles added to every bound for rounding (radians).
pub(super) const ANGLE_EPS: f64 = 1e-9;

/// A cube map: the directions split by the face of the cube `[−1, 1]³` their ray meets and a
/// grid of `edge × edge` squares on that face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct CubeMap {
    edge: usize,
}

impl CubeMap {
    pub(super) fn new(edge: usize) -> CubeMap {
        CubeMap { edge: edge.max(1) }
    }

    pub(super) fn cells(&self) -> usize {
        6 * self.edge * self.edge
    }

    /// The cell of direction `d` (any length but 0).
    pub(super) fn index(&self, d: DVec3) -> usize {
        let a = d.abs();
        let axis = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let v = d.to_array();
        let major = v[axis];
        let face = 2 * axis + usize::from(major < 0.0);
        let m = major.abs().max(1e-300);
        let cell = |x: f64| {
            let t = ((x / m + 1.0) * 0.5 * self.edge as f64).floor();
            (t.max(0.0) as usize).min(self.edge - 1)
        };
        self.cell(face, cell(v[(axis + 1) % 3]), cell(v[(axis + 2) % 3]))
    }

    /// The point of the cube's face at grid coordinates `(s, t)` ∈ [0, edge]² of `face`.
    pub(super) fn point(&self, face: usize, s: f64, t: f64) -> DVec3 {
        let axis = face / 2;
        let sign = if face % 2 == 0 { 1.0 } else { -1.0 };
        let mut v = [0.0; 3];
        v[axis] = sign;
        v[(axis + 1) % 3] = -1.0 + 2.0 * s / self.edge as f64;
        v[(axis + 2) % 3] = -1.0 + 2.0 * t / self.edge as f64;
        DVec3::from_array(v).normalize()
    }

    /// The cell at `(i, j)` of `face`: the inverse of [`CubeMap::split`].
    pub(super) fn cell(&self, face: usize, i: usize, j: usize) -> usize {
        (face * self.edge + i) * self.edge + j
    }

    pub(super) fn split(&self, cell: usize) -> (usize, usize, usize) {
        let e = self.edge;
        (cell / (e * e), (cell / e) % e, cell % e)
    }

    /// The cell's centre direction.
    pub(super) fn centre(&self, cell: usize) -> DVec3 {
        let (face, i, j) = self.split(cell);
        self.point(face, i as f64 + 0.5, j as f64 + 0.5)
    }

    /// The largest angle from the cell's centre to any direction in it: its cube-face square
    /// is bounded by great circles, so the farthest points are corners.
    pub(super) fn radius(&self, cell: usize) -> f64 {
        self.block_radius(cell, 1)
    }

    /// The largest angle from the centre of the `size × size` block of cells whose first
    /// cell is `cell` to any direction in the block.
    pub(super) fn block_radius(&self, cell: usize, size: usize) -> f64 {
        let (face, i, j) = self.split(cell);
        let c = self.point(
            face,
            i as f64 + 0.5 * size as f64,
            j as f64 + 0.5 * size as f64,
        );
        let mut r: f64 = 0.0;
        for (di, dj) in [(0, 0), (size, 0), (0, size), (size, size)] {
            let corner = self.point(face, (i + di) as f64, (j + dj) as f64);
            r = r.max(angle(c, corner));
        }
        r + ANGLE_EPS
    }
}

/// The angle between unit vectors (robust near 0 and π).
pub(super) fn angle(a: DVec3, b: DVec3) -> f64 {
    libm::atan2(a.cross(b).length(), a.dot(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cube_map_cell_of_a_direction_contains_it() {
        let map = CubeMap::new(12);
        let mut seed = 3u64;
        let mut next = || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..20_000 {
            let d = DVec3::new(next(), next(), next()).normalize();
            let c = map.index(d);
            assert!(angle(d, map.centre(c)) <= map.radius(c), "{d:?}");
        }
    }
}
