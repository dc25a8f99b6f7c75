//! The turns of a map: for an arm whose first joint turns the whole tree about the base's z
//! axis, a cell turned about that axis is the same problem with that joint turned.
//!
//! Turning the object's frame by Rz(Δ) about the base's z axis turns every fingertip target
//! with it; the first joint moved by Δ turns the whole tree the same way. So where Δ is a
//! step of the map's yaws, the answer of the cell nearest to cell `i` turned by Δ
//! ([`Grid::turned`]), with its first joint moved back by Δ, takes cell `i` exactly when the
//! turn lands on a cell (a quarter or a half turn of a grid symmetric about the axis) and
//! else within half a step of it, as a neighbour's would. The serpentine reaches the cells of
//! such an orbit from different directions, and where one found an answer the others often
//! missed (the UR5 + Allegro's outer shell): the second pass retries each cell from its found
//! images' answers, turned back, as from its neighbours'. Every answer is checked by forward
//! kinematics at its own cell, as any retry's; the turn is only a start.

use std::f32::consts::TAU;

use glam::Vec3;

use super::Grid;
use crate::kinematics::{HandArm, JointKind};

/// Grid values this close (mm, degrees) are the same.
const SAME: f32 = 1e-2;

/// The most turns a cell is retried from: the yaw steps nearest to 45°, 90°, … 315°.
pub const MAX_TURNS: usize = 7;

/// How a model's answers turn with the grid: the turns (yaw steps of the grid) and the first
/// joint's range.
#[derive(Clone, Debug, PartialEq)]
pub struct Turns {
    /// Each turn as the yaw steps it spans (1 to nyaw − 1), at most [`MAX_TURNS`].
    pub steps: Vec<usize>,
    /// The first joint's range (radians).
    limits: (f32, f32),
}

/// Whether the model's first joint turns the whole tree about the base frame's z axis: a
/// revolute arm joint, and a base frame whose z axis is the map frame's z axis (the joint
/// turns about its frame's z axis through its origin, and its frame is the base frame).
#[must_use]
pub fn turns_about_base_z(model: &HandArm) -> bool {
    let base = model.base();
    model.arm_dof() >= 1
        && model.kind(0) == JointKind::Revolute
        && !model.is_virtual(0)
        && (base.rot * Vec3::Z).dot(Vec3::Z) >= 1.0 - 1e-6
        && base.pos.x.abs() <= SAME
        && base.pos.y.abs() <= SAME
}

impl Turns {
    /// The turns of `model` on `grid`: `None` when the model's first joint does not turn
    /// about the base's z axis, or the grid's yaws are not evenly spread over 360° (as
    /// [`Grid::new`] spreads them) or are only one.
    #[must_use]
    pub fn of(model: &HandArm, grid: &Grid) -> Option<Turns> {
        let n = grid.yaw_deg.len();
        let even = (0..n).all(|i| {
            let d = (grid.yaw_deg[i] - grid.yaw_deg[0] - 360.0 * i as f32 / n as f32).abs();
            d <= SAME
        });
        if !turns_about_base_z(model) || !even || n < 2 {
            return None;
        }
        let mut steps: Vec<usize> = (1..=MAX_TURNS)
            .map(|j| ((j * n) as f64 / (MAX_TURNS + 1) as f64).round() as usize)
            .filter(|&m| (1..n).contains(&m))
            .collect();
        steps.dedup();
        Some(Turns {
            steps,
            limits: model.limits(0),
        })
    }

    /// `q` (the answer of the cell [`Grid::turned`] gives for cell `i` and `m` yaw steps) made
    /// a start for cell `i`: its first joint moved back by the turn, and by a whole turn more
    /// where that brings it into its range. `None` when no such value is in range.
    #[must_use]
    pub fn start(&self, grid: &Grid, q: &[f32], m: usize) -> Option<Vec<f32>> {
        let turn = (360.0 * m as f32 / grid.yaw_deg.len() as f32).to_radians();
        let v = q[0] - turn;
        let (lo, hi) = self.limits;
        let v = [v, v + TAU, v - TAU]
            .into_iter()
            .find(|w| (lo..=hi).contains(w))?;
        let mut out = q.to_vec();
        out[0] = v;
        Some(out)
    }
}

/// The index of `axis`'s value nearest `v` and its distance (the first of equals).
fn closest(axis: &[f32], v: f32) -> Option<(usize, f32)> {
    axis.iter()
        .map(|a| (a - v).abs())
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The index of `axis`'s value nearest `v`, when `v` is within half a step of it (within
/// [`SAME`] for an axis of one value).
fn nearest(axis: &[f32], v: f32) -> Option<usize> {
    let n = axis.len();
    let half = if n > 1 {
        0.5 * (axis[n - 1] - axis[0]).abs() / (n - 1) as f32
    } else {
        0.0
    };
    let (k, d) = closest(axis, v)?;
    (d <= half + SAME).then_some(k)
}

impl Grid {
    /// The cell nearest to cell `i` turned by `m` yaw steps about the base's z axis (its
    /// position turned by m·360°/nyaw, its yaw m steps on), when the turned position lies
    /// within half a step of it along x and y; it is exactly the turned cell for a quarter
    /// or a half turn of a grid whose x and y are one axis symmetric about 0.
    #[must_use]
    pub fn turned(&self, i: usize, m: usize) -> Option<usize> {
        let [ix, iy, iz, iyaw] = self.at(i);
        let nyaw = self.yaw_deg.len();
        let turn = (360.0 * m as f32 / nyaw as f32).to_radians();
        let (s, c) = turn.sin_cos();
        let (x, y) = (self.x[ix], self.y[iy]);
        let jx = nearest(&self.x, c * x - s * y)?;
        let jy = nearest(&self.y, s * x + c * y)?;
        Some(self.index(jx, jy, iz, (iyaw + m) % nyaw))
    }

    /// Every cell `i` with [`Grid::turned`]`(i, m) == Some(c)`: the cells that may start from
    /// cell `c`'s answer turned back by `m` yaw steps. Turning to the nearest cell is not one
    /// to one (a 45° turn of a square grid), so these are found among the 3 × 3 cells around
    /// the one nearest cell `c` turned back: a cell `i` turned lies within half a step of `c`
    /// along x and y, so `i` lies within 0.71 of a step of `c` turned back along each, and
    /// within 1.21 steps of that nearest cell (an evenly spaced grid, as [`Grid::new`]'s).
    #[must_use]
    pub fn turned_from(&self, c: usize, m: usize) -> Vec<usize> {
        let [cx, cy, iz, iyaw] = self.at(c);
        let [nx, ny, _, nyaw] = self.shape();
        let back = -(360.0 * m as f32 / nyaw as f32).to_radians();
        let (s, co) = back.sin_cos();
        let (x, y) = (self.x[cx], self.y[cy]);
        let (Some((kx, _)), Some((ky, _))) = (
            closest(&self.x, co * x - s * y),
            closest(&self.y, s * x + co * y),
        ) else {
            return Vec::new();
        };
        let yaw = (iyaw + nyaw - m % nyaw) % nyaw;
        let mut out = Vec::new();
        for ix in kx.saturating_sub(1)..(kx + 2).min(nx) {
            for iy in ky.saturating_sub(1)..(ky + 2).min(ny) {
                let i = self.index(ix, iy, iz, yaw);
                if self.turned(i, m) == Some(c) {
                    out.push(i);
                }
            }
        }
        out
    }
}
