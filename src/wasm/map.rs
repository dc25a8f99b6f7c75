//! `Model.reachMap`: a grasp reachability map over object poses, the computation of
//! `graspik reach` ([`crate::map`]: the same cells, order, warm starts and classification,
//! then the same second pass over its slabs, [`Flood::within`]), solved a few cells at a time
//! so that a page, or its worker, paints the map as it fills.
//!
//! ```js
//! const run = model.reachMap(targetsInObjectFrame, { x: [300, 700], y: [-200, 200],
//!   z: [100, 100], stepMm: 20, yawSteps: 4 }, new SolveOptions(), box);
//! while (!run.finished) paint(run.step(64), run.status());   // flat indices just solved
//! ```

use std::rc::Rc;
use std::sync::Arc;

use serde::Deserialize;
use tsify::Tsify;
use wasm_bindgen::prelude::*;

use super::args::{floats, known_keys, whole};
use super::bindings::{grasp_from_flat, js, object_of, Model};
use super::options::{js_clock, SolveOptions};
use crate::collision::Collider;
use crate::kinematics::HandArm;
use crate::map::{Arrays, Flood, Grid, ReachMap, Retry, Sweep, Swept};
use crate::solver::SolverConfig;
use crate::Grasp;

/// The object poses of a map (mm, degrees): the object's frame at every `(x, y, z)` of the
/// box `x × y × z` on a grid of `stepMm`, turned by `yawSteps` yaws spread over 360° about
/// the base's z axis.
#[derive(Clone, Debug, Deserialize, Tsify)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct MapGrid {
    /// `[from, to]` (mm).
    pub x: [f32; 2],
    /// `[from, to]` (mm).
    pub y: [f32; 2],
    /// `[from, to]` (mm).
    pub z: [f32; 2],
    /// The grid step (mm).
    pub step_mm: f32,
    /// Yaws (default 1: the object as given).
    #[tsify(optional)]
    #[serde(default)]
    pub yaw_steps: Option<u32>,
    /// Solve only slabs `[first, end)` (slab `s` is height `s / yawSteps`, yaw
    /// `s % yawSteps`), so that several workers can share one map, each its own slabs (default
    /// every slab). The other cells stay unsolved (status 0).
    #[tsify(optional)]
    #[serde(default)]
    pub slabs: Option<[u32; 2]>,
    /// The iteration budget of a cell after one that nothing reached on its slab (at least 1;
    /// default the method's), as `graspik reach --miss-iterations`.
    #[tsify(optional)]
    #[serde(default)]
    pub miss_iterations: Option<u32>,
    /// Whether the second pass retries a cell from cells turned about the base's z axis too
    /// (default true; false is `graspik reach --no-turns`).
    #[tsify(optional)]
    #[serde(default)]
    pub turns: Option<bool>,
    /// The iterations of the second pass's cold retries (default 1000; 0: none), as
    /// `graspik reach --seed-iterations`.
    #[tsify(optional)]
    #[serde(default)]
    pub seed_iterations: Option<u32>,
}

#[wasm_bindgen]
impl Model {
    /// A reachability map of the grasp `targets` (flat fingertip frames, 12 floats a finger,
    /// given in the object's frame) over the object poses of `grid`, solved with `options`
    /// (its method, tolerances, time budget per cell and scene) and `object` (the grasped
    /// object in its own frame, moved with it: collision-free answers only). Nothing is solved
    /// until `step`.
    #[wasm_bindgen(js_name = reachMap)]
    pub fn reach_map(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Float32Array | number[]")] targets: JsValue,
        #[wasm_bindgen(unchecked_param_type = "MapGrid")] grid: JsValue,
        options: &SolveOptions,
        #[wasm_bindgen(unchecked_optional_param_type = "ObstacleSpec | null")] object: Option<
            JsValue,
        >,
    ) -> Result<ReachMapRun, JsValue> {
        let targets = floats(&targets, "Model.reachMap: targets")?;
        let grasp = grasp_from_flat(&self.inner, &targets).map_err(js)?;
        known_keys(
            &grid,
            &[
                "x",
                "y",
                "z",
                "stepMm",
                "yawSteps",
                "slabs",
                "missIterations",
                "turns",
                "seedIterations",
            ],
            "Model.reachMap: grid",
        )?;
        let g: MapGrid = serde_wasm_bindgen::from_value(grid)
            .map_err(|e| JsError::new(&format!("Model.reachMap: grid: {e}")))?;
        let grid = Grid::new(
            (g.x[0], g.x[1]),
            (g.y[0], g.y[1]),
            (g.z[0], g.z[1]),
            g.step_mm,
            g.yaw_steps.unwrap_or(1),
        )
        .map_err(|e| js(e.within("Model.reachMap: grid")))?;
        let all = grid.slabs();
        let (first, end) = match g.slabs {
            None => (0, all),
            Some([first, end]) if first < end && end as usize <= all => {
                (first as usize, end as usize)
            }
            Some([first, end]) => {
                return Err(JsError::new(&format!(
                    "Model.reachMap: grid.slabs: [{first}, {end}] is not a range of the grid's \
                     {all} slabs (first < end <= {all})"
                ))
                .into())
            }
        };
        if g.miss_iterations == Some(0) {
            return Err(JsError::new(
                "Model.reachMap: grid.missIterations: must be at least 1 (or left out: the \
                 method's budget)",
            )
            .into());
        }
        let object = object_of(object)?;
        let collider = self.collider(options, object.is_some()).map_err(js)?;
        let cells = grid.cells();
        let dof = self.inner.dof();
        Ok(ReachMapRun {
            model: Rc::clone(&self.inner),
            grasp: grasp.with_object(object),
            grid,
            config: options.config(),
            collider,
            budget_ms: options.budget_ms(),
            miss_iterations: g.miss_iterations,
            turns: g.turns.unwrap_or(true),
            seed_iterations: g.seed_iterations.unwrap_or(crate::map::SEED_ITERATIONS),
            sweep: Sweep::slab(first),
            first,
            end,
            arrays: Arrays::empty(cells, dof),
            flood: None,
            round: Vec::new(),
            retried: 0,
            found_by_retry: 0,
            cold_retried: 0,
            found_by_cold_retry: 0,
            flooded: false,
        })
    }
}

/// A reachability map being solved: `step` it until `finished`, reading the arrays as they
/// fill (C order over `shape` = `[nx, ny, nz, nyaw]`, as `graspik reach`'s `.npz`).
#[wasm_bindgen]
pub struct ReachMapRun {
    model: Rc<HandArm>,
    grasp: Grasp,
    grid: Grid,
    config: SolverConfig,
    collider: Option<Arc<Collider>>,
    budget_ms: Option<f64>,
    miss_iterations: Option<u32>,
    /// Whether its second pass turns ([`ReachMap::turns`]).
    turns: bool,
    /// Its cold retries' iterations ([`ReachMap::seed_iterations`]).
    seed_iterations: u32,
    sweep: Sweep,
    /// The slabs it solves: `[first, end)`.
    first: usize,
    end: usize,
    /// The cells so far (radians), as `graspik reach` gathers them.
    arrays: Arrays,
    /// The second pass over its slabs, once the sweep is over ([`Flood::within`]), and the
    /// retries of its round still to solve (last first).
    flood: Option<Flood>,
    round: Vec<Retry>,
    retried: u32,
    found_by_retry: u32,
    cold_retried: u32,
    found_by_cold_retry: u32,
    /// Whether the second pass is over.
    flooded: bool,
}

#[wasm_bindgen]
impl ReachMapRun {
    /// Solves up to `n` more cells; returns their flat indices, in the order solved.
    pub fn step(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number")] n: JsValue,
    ) -> Result<Vec<u32>, JsValue> {
        let n = whole(&n, "ReachMapRun.step: n", 0.0, 1e9)? as usize;
        let map = ReachMap {
            collider: self.collider.clone(),
            budget_ms: self.budget_ms,
            miss_iterations: self.miss_iterations,
            turns: self.turns,
            seed_iterations: self.seed_iterations,
            ..ReachMap::new(&self.model, &self.grasp, &self.grid, self.config, js_clock)
        };
        let dof = self.model.dof();
        let mut out = Vec::new();
        while out.len() < n && self.sweep.slab < self.end {
            let Some(Swept { at, cell }) = self.sweep.next_cell(&map).map_err(js)? else {
                break;
            };
            let i = self.grid.index(at[0], at[1], at[2], at[3]);
            self.arrays.put(i, dof, &cell);
            out.push(i as u32);
        }
        // Then the second pass, as `graspik reach` runs it, over these slabs: a retry a step.
        while out.len() < n && self.sweep.slab >= self.end && !self.flooded {
            let flood = self.flood.get_or_insert_with(|| {
                map.flood_within(&self.arrays.status, (self.first, self.end))
            });
            if self.round.is_empty() {
                self.round = flood.round(&self.grid, &self.arrays);
                self.round.reverse();
                if self.round.is_empty() {
                    self.flooded = true;
                    break;
                }
            }
            let retry = self.round.pop().expect("a retry");
            let done = map.retry(&retry).map_err(js)?;
            let found = u32::from(done.joints.is_some());
            if retry.cold {
                self.cold_retried += 1;
                self.found_by_cold_retry += found;
            } else {
                self.retried += 1;
                self.found_by_retry += found;
            }
            flood.apply(&self.grid, &mut self.arrays, &[done]);
            out.push(retry.cell as u32);
        }
        Ok(out)
    }

    /// Whether every cell of its slabs is solved and the second pass is over.
    #[wasm_bindgen(getter)]
    pub fn finished(&self) -> bool {
        self.sweep.slab >= self.end && self.flooded
    }

    /// Retries of the second pass so far from found neighbours (a cell's from one round).
    #[wasm_bindgen(getter)]
    pub fn retried(&self) -> u32 {
        self.retried
    }

    /// Cells of the second pass found so far from a neighbour: not found by the sweep.
    #[wasm_bindgen(getter, js_name = foundByRetry)]
    pub fn found_by_retry(&self) -> u32 {
        self.found_by_retry
    }

    /// Cold retries of the second pass so far ([`ReachMap::seed_iterations`]): cells among
    /// found ones solved again from the method's own starts, each once.
    #[wasm_bindgen(getter, js_name = coldRetried)]
    pub fn cold_retried(&self) -> u32 {
        self.cold_retried
    }

    /// Cells of the second pass found so far by a cold retry.
    #[wasm_bindgen(getter, js_name = foundByColdRetry)]
    pub fn found_by_cold_retry(&self) -> u32 {
        self.found_by_cold_retry
    }

    /// Cells solved so far (of its slabs).
    #[wasm_bindgen(getter)]
    pub fn solved(&self) -> u32 {
        let [nx, ny, _, _] = self.grid.shape();
        let slab = self.sweep.slab.min(self.end);
        ((slab - self.first) * nx * ny + self.sweep.done) as u32
    }

    /// The cells it solves: its slabs' cells.
    #[wasm_bindgen(getter)]
    pub fn cells(&self) -> u32 {
        let [nx, ny, _, _] = self.grid.shape();
        ((self.end - self.first) * nx * ny) as u32
    }

    /// `[nx, ny, nz, nyaw]`.
    pub fn shape(&self) -> Vec<u32> {
        self.grid.shape().iter().map(|&n| n as u32).collect()
    }

    /// The x axis (mm).
    pub fn x(&self) -> Vec<f32> {
        self.grid.x.clone()
    }

    /// The y axis (mm).
    pub fn y(&self) -> Vec<f32> {
        self.grid.y.clone()
    }

    /// The z axis (mm).
    pub fn z(&self) -> Vec<f32> {
        self.grid.z.clone()
    }

    /// The yaws (degrees).
    #[wasm_bindgen(js_name = yawDeg)]
    pub fn yaw_deg(&self) -> Vec<f32> {
        self.grid.yaw_deg.clone()
    }

    /// Each cell's status: 0 not found (or not solved yet), 1 found, 2 unreachable (proved
    /// before iterating or during the solve), 3 reaches but collides.
    pub fn status(&self) -> Vec<u8> {
        self.arrays.status.clone()
    }

    /// Iterations per cell.
    pub fn iterations(&self) -> Vec<u32> {
        self.arrays.iterations.clone()
    }

    /// Microseconds per cell.
    pub fn micros(&self) -> Vec<f32> {
        self.arrays.micros.clone()
    }

    /// Joints per cell (degrees; mm for a prismatic joint), `dof` a cell, NaN where not found.
    #[wasm_bindgen(js_name = jointsDeg)]
    pub fn joints_deg(&self) -> Vec<f32> {
        let dof = self.model.dof().max(1);
        self.arrays
            .joints
            .chunks(dof)
            .flat_map(|q| self.model.to_units(q))
            .collect()
    }

    /// One cell's joints (degrees; mm for a prismatic joint), NaN where not found.
    #[wasm_bindgen(js_name = cellJointsDeg)]
    pub fn cell_joints_deg(
        &self,
        #[wasm_bindgen(unchecked_param_type = "number")] i: JsValue,
    ) -> Result<Vec<f32>, JsValue> {
        let cells = self.grid.cells();
        let i = whole(&i, "ReachMapRun.cellJointsDeg: i", 0.0, cells as f64 - 1.0)? as usize;
        let dof = self.model.dof();
        Ok(self
            .model
            .to_units(&self.arrays.joints[i * dof..(i + 1) * dof]))
    }

    /// How many cells have each status so far (`[not found, found, unreachable, collides]`;
    /// cells not solved yet count as not found).
    pub fn counts(&self) -> Vec<u32> {
        self.arrays.counts().iter().map(|&c| c as u32).collect()
    }
}
