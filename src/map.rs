//! Grasp reachability maps: one grasp, its fingertip frames (and its object) given in the
//! object's frame, swept over object poses on a grid — the object's frame at (x, y, z) in the
//! base frame, turned by a yaw about the base's z axis — and solved cell by cell.
//!
//! Every cell is classified ([`CellStatus`]): found (by forward kinematics, and clear of the
//! scene when there is one), unreachable by the reach bounds (a certificate: no configuration
//! takes it), reaches but collides (a kinematic answer exists, no collision-free one was
//! found), or not found within the budget. The cells of one slab (a height and a yaw) are
//! solved along a serpentine over x and y, each warm-started from the last cell found before
//! it, so that most cells cost a few iterations; slabs are independent, so that threads can
//! split them and the map is the same for any number of threads. A second pass ([`Flood`])
//! then retries every cell not found from each neighbour that was found, round after round,
//! and cold (from the method's own starts) those deep among found cells when the warm retries
//! are spent.
//! The command line (`graspik reach`) runs the slabs and the rounds on threads and writes the
//! map as `.npz`.

use std::sync::Arc;

use glam::{DMat3, Mat3, Vec3};
use serde_json::Value;

use crate::collision::{Collider, Obstacle};
use crate::error::{Error, Result};
use crate::grasp::Grasp;
use crate::kinematics::{HandArm, Pose};
use crate::solver::{Deadline, Ending, SolverConfig, Start};

mod flood;
mod turns;
pub use flood::{
    Flood, Retried, Retry, RETRY_ITERATIONS, SEED_ITERATIONS, SEED_NEIGHBOURS, SEED_STRIDE,
    SEED_YIELD,
};
pub use turns::{turns_about_base_z, Turns};

/// The most cells a map may have.
pub const MAX_CELLS: usize = 50_000_000;

/// What a cell's solve gave; the `u8` codes of the map's `status` array.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum CellStatus {
    /// Not found within the budget (iterations or time).
    NotFound = 0,
    /// Found: the fingertips meet ε (and, with a scene, no checked pair penetrates).
    Found = 1,
    /// Certified unreachable: by the distance bounds before any iteration, or by the rigid
    /// palm's certificate during a solve ([`crate::kinematics::PalmBounds`]).
    Unreachable = 2,
    /// A kinematic answer exists, but no collision-free one was found (with a scene).
    Collides = 3,
}

/// One cell's answer.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Its classification.
    pub status: CellStatus,
    /// Iterations of its solves (the collision-aware one, plus the kinematic one that tells
    /// "collides" from "not found").
    pub iterations: u32,
    /// Wall time of its solves (µs, by the clock given).
    pub micros: f32,
    /// The configuration found (radians, mm for a prismatic joint), when found.
    pub joints: Option<Vec<f32>>,
}

/// The grid of object poses: its axes (mm, and degrees for the yaw).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// The object frame's x positions (mm).
    pub x: Vec<f32>,
    /// Its y positions (mm).
    pub y: Vec<f32>,
    /// Its z positions (mm).
    pub z: Vec<f32>,
    /// Its yaws about the base's z axis (degrees).
    pub yaw_deg: Vec<f32>,
}

impl Grid {
    /// The axes `from, from + step, …` up to `to` (inclusive, within rounding) for x, y and z,
    /// and `yaw_steps` yaws spread over 360° from 0. Errors name the axis.
    pub fn new(
        x: (f32, f32),
        y: (f32, f32),
        z: (f32, f32),
        step_mm: f32,
        yaw_steps: u32,
    ) -> Result<Grid> {
        if !(step_mm.is_finite() && step_mm > 0.0) {
            return Err(Error::params(
                "step",
                format!("must be a positive number of mm, got {step_mm}"),
            ));
        }
        if yaw_steps == 0 || yaw_steps > 3600 {
            return Err(Error::params(
                "yaw_steps",
                format!("must be from 1 to 3600, got {yaw_steps}"),
            ));
        }
        // The steps of each axis, counted (and the cells) before anything is allocated.
        let count = |name: &str, (a, b): (f32, f32)| -> Result<usize> {
            if !(a.is_finite() && b.is_finite() && a.abs() <= 1e5 && b.abs() <= 1e5) {
                return Err(Error::params(
                    name,
                    format!("must be finite mm within ±100000, got {a}:{b}"),
                ));
            }
            if b < a {
                return Err(Error::params(
                    name,
                    format!("must go up (A ≤ B), got {a}:{b}"),
                ));
            }
            let n =
                ((f64::from(b) - f64::from(a)) / f64::from(step_mm) + 1e-6).floor() as usize + 1;
            if n > MAX_CELLS {
                return Err(Error::params(name, format!("{n} steps is too many")));
            }
            Ok(n)
        };
        let (nx, ny, nz) = (count("x", x)?, count("y", y)?, count("z", z)?);
        // Each count is at most MAX_CELLS, so the product fits a u128.
        let cells = [nx, ny, nz, yaw_steps as usize]
            .iter()
            .fold(1u128, |p, &n| p * n as u128);
        if cells > MAX_CELLS as u128 {
            return Err(Error::params(
                "grid",
                format!(
                    "{cells} cells is more than {MAX_CELLS}: use a larger step or a smaller box"
                ),
            ));
        }
        let axis = |a: f32, n: usize| (0..n).map(|i| a + i as f32 * step_mm).collect();
        let grid = Grid {
            x: axis(x.0, nx),
            y: axis(y.0, ny),
            z: axis(z.0, nz),
            yaw_deg: (0..yaw_steps)
                .map(|i| 360.0 * i as f32 / yaw_steps as f32)
                .collect(),
        };
        Ok(grid)
    }

    /// `[nx, ny, nz, nyaw]`.
    #[must_use]
    pub fn shape(&self) -> [usize; 4] {
        [self.x.len(), self.y.len(), self.z.len(), self.yaw_deg.len()]
    }

    /// The number of cells.
    #[must_use]
    pub fn cells(&self) -> usize {
        self.shape().iter().product()
    }

    /// The slabs (a height and a yaw each): `nz · nyaw`.
    #[must_use]
    pub fn slabs(&self) -> usize {
        self.z.len() * self.yaw_deg.len()
    }

    /// The flat index (C order over `[nx, ny, nz, nyaw]`) of a cell.
    #[must_use]
    pub fn index(&self, ix: usize, iy: usize, iz: usize, iyaw: usize) -> usize {
        let [_, ny, nz, nyaw] = self.shape();
        ((ix * ny + iy) * nz + iz) * nyaw + iyaw
    }

    /// `[ix, iy, iz, iyaw]` of flat index `i` (the inverse of [`Grid::index`]).
    #[must_use]
    pub fn at(&self, i: usize) -> [usize; 4] {
        let [_, ny, nz, nyaw] = self.shape();
        let (iyaw, rest) = (i % nyaw, i / nyaw);
        let (iz, rest) = (rest % nz, rest / nz);
        [rest / ny, rest % ny, iz, iyaw]
    }

    /// The pose of the object's frame at a cell.
    #[must_use]
    pub fn pose(&self, ix: usize, iy: usize, iz: usize, iyaw: usize) -> Pose {
        Pose::new(
            Mat3::from_rotation_z(self.yaw_deg[iyaw].to_radians()),
            Vec3::new(self.x[ix], self.y[iy], self.z[iz]),
        )
    }
}

/// `grasp` (given in its object's frame) with its object's frame at `at`: every target and
/// the object moved. Errors when the moved object is out of the scene's bounds.
pub fn place(grasp: &Grasp, at: &Pose) -> Result<Grasp> {
    let targets = grasp.targets().iter().map(|t| at.mul(t)).collect();
    let object = grasp.object().map(|o| moved(o, at)).transpose()?;
    Ok(Grasp::new(targets)?.with_object(object))
}

/// `o` moved by `at` (its spec rewritten: `xyz_mm` and `rpy_deg`, or a capsule's ends).
fn moved(o: &Obstacle, at: &Pose) -> Result<Obstacle> {
    let mut spec = o.spec.clone();
    let point = |v: &Value| -> Option<Vec3> {
        let a = v.as_array()?;
        let f = |i: usize| a.get(i).and_then(Value::as_f64).map(|x| x as f32);
        Some(Vec3::new(f(0)?, f(1)?, f(2)?))
    };
    let to_json = |p: Vec3| serde_json::json!([p.x, p.y, p.z]);
    let placed = ["sphere", "box", "cylinder"]
        .into_iter()
        .find(|k| spec.get(*k).is_some());
    if let Some(body) = placed
        .and_then(|k| spec.get_mut(k))
        .and_then(Value::as_object_mut)
    {
        let xyz = body.get("xyz_mm").and_then(point).unwrap_or(Vec3::ZERO);
        body.insert("xyz_mm".into(), to_json(at.rot * xyz + at.pos));
        if placed != Some("sphere") {
            let rpy = body.get("rpy_deg").and_then(point).unwrap_or(Vec3::ZERO);
            let r = rpy.as_dvec3() * std::f64::consts::PI / 180.0;
            let rot = at.rot.as_dmat3()
                * DMat3::from_rotation_z(r.z)
                * DMat3::from_rotation_y(r.y)
                * DMat3::from_rotation_x(r.x);
            body.insert("rpy_deg".into(), to_json(rpy_of(&rot).as_vec3()));
        }
    } else if let Some(body) = spec.get_mut("capsule").and_then(Value::as_object_mut) {
        for key in ["from_mm", "to_mm"] {
            let p = body.get(key).and_then(point).unwrap_or(Vec3::ZERO);
            body.insert(key.into(), to_json(at.rot * p + at.pos));
        }
    }
    Obstacle::from_value(&spec, "object", false)
}

/// URDF's roll, pitch, yaw (degrees) of `r = Rz(yaw) Ry(pitch) Rx(roll)`.
fn rpy_of(r: &DMat3) -> glam::DVec3 {
    let (c0, c1, c2) = (r.x_axis, r.y_axis, r.z_axis);
    let pitch = (-c0.z).clamp(-1.0, 1.0).asin();
    let (roll, yaw) = if c0.z.abs() < 1.0 - 1e-12 {
        (c1.z.atan2(c2.z), c0.y.atan2(c0.x))
    } else {
        (0.0, (-c1.x).atan2(c1.y))
    };
    glam::DVec3::new(roll, pitch, yaw) * (180.0 / std::f64::consts::PI)
}

/// What a map solves with: the model, the grasp in its object's frame, the grid, the method,
/// an optional scene's collider and a time budget per cell on a clock (ms).
pub struct ReachMap<'a> {
    /// The robot.
    pub model: &'a HandArm,
    /// The grasp, in its object's frame.
    pub grasp: &'a Grasp,
    /// The object poses.
    pub grid: &'a Grid,
    /// The method and its tolerances.
    pub config: SolverConfig,
    /// The scene, when the answers must be collision-free.
    pub collider: Option<Arc<Collider>>,
    /// The budget per cell (ms), if any.
    pub budget_ms: Option<f64>,
    /// The clock (ms) that times the cells and their budgets.
    pub clock: fn() -> f64,
    /// Whether a cell after one not found is tested by the fast solver's rigid-palm
    /// certificate too. Off, such a cell is not: few of them are proved (the certificate
    /// proves cells beside ones it or the distance bounds proved) and the test of the rest is
    /// a third of a fast map's time; a cell after a found one is tested after
    /// `certify_after` iterations, one after an unreachable one after its first.
    pub certify_every_cell: bool,
    /// The iteration budget of a cell after one that nothing reached (not found or
    /// unreachable) on its serpentine, from 1 to the method's (`None`: the method's). Such a
    /// cell is most likely out of reach too, and a cell that is not is mostly found within a
    /// few iterations of its warm start or later by the second pass, from a found neighbour
    /// with [`RETRY_ITERATIONS`] like every warm retry ([`ReachMap::retry`]). A slab's cells
    /// before its first found one get it too, with no warm start: below about 10 iterations
    /// they seldom converge, and with 3 the RX90 + MA-I's 50 mm map of the README finds no
    /// cell at all (with 10, as many as with 30).
    pub miss_iterations: Option<u32>,
    /// Whether the second pass retries a cell from its images turned about the base's z axis
    /// by steps of the yaw too, where the arm allows it ([`Turns`]).
    pub turns: bool,
    /// The iterations of the second pass's cold retries ([`Flood`]; 0: none), whatever the
    /// method's budget: a cell retried cold sits among found ones, so a longer solve of it is
    /// more often worth it than one of the first pass.
    pub seed_iterations: u32,
}

impl<'a> ReachMap<'a> {
    /// The map of `grasp` (in its object's frame) over `grid` with `config`, timed by
    /// `clock`: no scene, no time budget per cell, the certificate's default rule and the
    /// method's budget after a miss, the second pass turning where it can and retrying cold
    /// with [`SEED_ITERATIONS`]. Change a field to change one of them.
    #[must_use]
    pub fn new(
        model: &'a HandArm,
        grasp: &'a Grasp,
        grid: &'a Grid,
        config: SolverConfig,
        clock: fn() -> f64,
    ) -> ReachMap<'a> {
        ReachMap {
            model,
            grasp,
            grid,
            config,
            collider: None,
            budget_ms: None,
            clock,
            certify_every_cell: false,
            miss_iterations: None,
            turns: true,
            seed_iterations: SEED_ITERATIONS,
        }
    }
}

impl ReachMap<'_> {
    /// The cells of slab `s` (height `s / nyaw`, yaw `s % nyaw`), in the order `(ix, iy)`
    /// (row-major), solved along a serpentine, each warm-started from the last found one.
    pub fn slab(&self, s: usize) -> Result<Vec<Cell>> {
        let [nx, ny, _, _] = self.grid.shape();
        let mut cells: Vec<Option<Cell>> = vec![None; nx * ny];
        let mut sweep = Sweep::slab(s);
        while let Some(Swept { at, cell }) = sweep.next_cell(self)? {
            cells[at[0] * ny + at[1]] = Some(cell);
            if sweep.slab != s {
                break;
            }
        }
        Ok(cells
            .into_iter()
            .map(|c| c.expect("every cell solved"))
            .collect())
    }

    /// One cell: solved (in the scene, when there is one) from `warm` or the sequence; a cell
    /// not found in the scene is solved again without it to tell "collides" from "not found".
    pub fn cell(&self, grasp: &Grasp, warm: Option<Vec<f32>>) -> Result<Cell> {
        self.cell_after(grasp, warm, None)
    }

    /// [`ReachMap::cell`] for a cell that follows `previous` on its serpentine. With a scene,
    /// a cell after one that nothing reached (not found or unreachable) is solved without the
    /// scene first, so that where nothing reaches a cell costs one budget, not two; only when
    /// that solve reaches is it solved in the scene (from the same start). Elsewhere the scene
    /// solve comes first, started from the last clear answer. Without a scene `previous`
    /// changes nothing.
    pub fn cell_after(
        &self,
        grasp: &Grasp,
        warm: Option<Vec<f32>>,
        previous: Option<CellStatus>,
    ) -> Result<Cell> {
        let t0 = (self.clock)();
        let nothing_reached = matches!(
            previous,
            Some(CellStatus::NotFound | CellStatus::Unreachable)
        );
        // After a cell nothing reached this one most likely is out of reach too: the fast
        // solver's certificate runs after its first iteration, not after `certify_after`
        // (what it proves is the same, sooner), or, after a cell not found and unless every
        // cell is to be tested, not at all.
        let mut config = match self.config {
            SolverConfig::Fast(mut f) if nothing_reached && f.certify_after > 0 => {
                let skip = previous == Some(CellStatus::NotFound) && !self.certify_every_cell;
                f.certify_after = if skip { 0 } else { 1 };
                SolverConfig::Fast(f)
            }
            c => c,
        };
        if let Some(n) = self.miss_iterations.filter(|_| nothing_reached) {
            let budget = config.tolerances().max_iterations;
            config = config.with_max_iterations(n.clamp(1, budget.max(1)));
        }
        let start = || warm.clone().map_or(Start::Sequence, Start::From);
        let deadline = || {
            self.budget_ms
                .map(|ms| Deadline::after_ms(ms, self.clock))
                .transpose()
        };
        let in_scene = || {
            config.solve_in(
                self.model,
                grasp,
                start(),
                self.collider.as_ref(),
                deadline()?.as_ref(),
            )
        };
        let plain = || {
            config.solve_within(
                self.model,
                &grasp.clone().with_object(None),
                start(),
                deadline()?.as_ref(),
            )
        };
        let missed = |sol: &crate::Solution| {
            if matches!(sol.ended, Ending::Unreachable(_)) {
                CellStatus::Unreachable
            } else {
                CellStatus::NotFound
            }
        };
        let (status, iterations, joints) = if self.collider.is_some() && nothing_reached {
            let kinematic = plain()?;
            if kinematic.found {
                let sol = in_scene()?;
                let iterations = kinematic.iterations + sol.iterations;
                if sol.found {
                    (CellStatus::Found, iterations, Some(sol.joints))
                } else {
                    (CellStatus::Collides, iterations, None)
                }
            } else {
                (missed(&kinematic), kinematic.iterations, None)
            }
        } else {
            let sol = in_scene()?;
            if sol.found {
                (CellStatus::Found, sol.iterations, Some(sol.joints))
            } else if self.collider.is_none() || missed(&sol) == CellStatus::Unreachable {
                (missed(&sol), sol.iterations, None)
            } else {
                let kinematic = plain()?;
                let iterations = sol.iterations + kinematic.iterations;
                if kinematic.found {
                    (CellStatus::Collides, iterations, None)
                } else {
                    (missed(&kinematic), iterations, None)
                }
            }
        };
        Ok(Cell {
            status,
            iterations,
            micros: (((self.clock)() - t0) * 1000.0) as f32,
            joints,
        })
    }

    /// Every slab in order, on this thread (the command line runs them on threads).
    pub fn run(&self) -> Result<Vec<Vec<Cell>>> {
        (0..self.grid.slabs()).map(|s| self.slab(s)).collect()
    }
}

/// A map solved a cell at a time, in the order [`ReachMap::slab`] solves it (slab after slab,
/// each along its serpentine, warm-started from the last cell found in it): what a page
/// painting the map as it fills, or any caller that wants to stop and go on, steps through.
#[derive(Clone, Debug, Default)]
pub struct Sweep {
    /// The slab being solved.
    pub slab: usize,
    /// Cells of it solved so far.
    pub done: usize,
    warm: Option<Vec<f32>>,
    /// The status of the slab's last cell solved.
    previous: Option<CellStatus>,
}

impl Sweep {
    /// A sweep from the first cell of slab `s`.
    #[must_use]
    pub fn slab(s: usize) -> Sweep {
        Sweep {
            slab: s,
            done: 0,
            warm: None,
            previous: None,
        }
    }

    /// Solves the next cell, or `None` after the last slab.
    pub fn next_cell(&mut self, map: &ReachMap) -> Result<Option<Swept>> {
        let [nx, ny, _, nyaw] = map.grid.shape();
        if self.slab >= map.grid.slabs() || nx * ny == 0 {
            return Ok(None);
        }
        let (iz, iyaw) = (self.slab / nyaw, self.slab % nyaw);
        let (ix, k) = (self.done / ny, self.done % ny);
        let iy = if ix % 2 == 0 { k } else { ny - 1 - k };
        let grasp = place(map.grasp, &map.grid.pose(ix, iy, iz, iyaw))?;
        let cell = map.cell_after(&grasp, self.warm.clone(), self.previous)?;
        self.previous = Some(cell.status);
        if let Some(q) = &cell.joints {
            self.warm = Some(q.clone());
        }
        self.done += 1;
        if self.done == nx * ny {
            *self = Sweep::slab(self.slab + 1);
        }
        Ok(Some(Swept {
            at: [ix, iy, iz, iyaw],
            cell,
        }))
    }
}

/// A cell a [`Sweep`] solved: where it is on the grid and what it gave.
#[derive(Clone, Debug, PartialEq)]
pub struct Swept {
    /// `[ix, iy, iz, iyaw]`.
    pub at: [usize; 4],
    /// What its solve gave.
    pub cell: Cell,
}

/// The map's arrays from its slabs' cells (as [`ReachMap::slab`] gives them, slab order):
/// `status`, `iterations`, `micros` over `[nx, ny, nz, nyaw]` and `joints` over
/// `[nx, ny, nz, nyaw, dof]` (NaN where not found), C order.
#[derive(Clone, Debug, PartialEq)]
pub struct Arrays {
    /// [`CellStatus`] codes.
    pub status: Vec<u8>,
    /// Iterations per cell.
    pub iterations: Vec<u32>,
    /// Microseconds per cell.
    pub micros: Vec<f32>,
    /// Joints per cell (radians), NaN where not found.
    pub joints: Vec<f32>,
}

impl Arrays {
    /// Gathers `slabs` (slab `s` = height `s / nyaw`, yaw `s % nyaw`, cells `(ix, iy)`).
    #[must_use]
    pub fn gather(grid: &Grid, dof: usize, slabs: &[Vec<Cell>]) -> Arrays {
        let mut a = Arrays::empty(grid.cells(), dof);
        let [_, ny, _, nyaw] = grid.shape();
        for (s, cells) in slabs.iter().enumerate() {
            let (iz, iyaw) = (s / nyaw, s % nyaw);
            for (k, c) in cells.iter().enumerate() {
                a.put(grid.index(k / ny, k % ny, iz, iyaw), dof, c);
            }
        }
        a
    }

    /// The arrays of `cells` cells not solved yet: status 0 (not found), NaN joints.
    #[must_use]
    pub fn empty(cells: usize, dof: usize) -> Arrays {
        Arrays {
            status: vec![0; cells],
            iterations: vec![0; cells],
            micros: vec![0.0; cells],
            joints: vec![f32::NAN; cells * dof],
        }
    }

    /// Joints per cell (the model's degrees of freedom).
    #[must_use]
    pub fn dof(&self) -> usize {
        self.joints.len() / self.status.len().max(1)
    }

    /// Writes cell `c` at flat index `i`.
    pub fn put(&mut self, i: usize, dof: usize, c: &Cell) {
        self.status[i] = c.status as u8;
        self.iterations[i] = c.iterations;
        self.micros[i] = c.micros;
        if let Some(q) = &c.joints {
            self.joints[i * dof..(i + 1) * dof].copy_from_slice(q);
        }
    }

    /// How many cells have each status, by code.
    #[must_use]
    pub fn counts(&self) -> [usize; 4] {
        let mut c = [0; 4];
        for &s in &self.status {
            c[usize::from(s)] += 1;
        }
        c
    }
}
