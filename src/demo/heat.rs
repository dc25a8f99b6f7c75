//! "Where can it grasp this?": the reachability map of the page's grasp painted on the table,
//! a flat tile per (x, y) cell, and a click on a tile that moves the box there and solves.
//!
//! The map itself is computed elsewhere (the page's worker runs `Model.reachMap`, the
//! library's map); this layer keeps what the tiles show. A tile aggregates the cell's yaws:
//! found if the grasp was found at some yaw (the first such yaw is the one a click takes),
//! else "collides" if some yaw reaches but collides, else "not found" if some yaw was not
//! found within the budget, else "unreachable" (proved so at every yaw).

use glam::{Mat3, Vec2, Vec3};

use super::draw::{srgb, DrawList, Shape};
use super::{Demo, RunKind};
use crate::kinematics::Pose;
use crate::{Error, Result};

/// A tile's colours (sRGB hex), also the page legend's: found, unreachable, not found,
/// collides.
pub const HEAT_COLORS: [u32; 4] = [0x3fb950, 0x59606b, 0xd29922, 0xf85149];

/// What a tile says.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tile {
    /// Found at yaw `yaw_deg` (the first found).
    Found {
        /// Degrees about the base's z axis, added to the box's yaw.
        yaw_deg: f32,
    },
    /// Proved unreachable at every yaw.
    Unreachable,
    /// Not found within the budget at some yaw, found at none.
    NotFound,
    /// A kinematic answer exists at some yaw, a collision-free one was found at none.
    Collides,
}

/// The painted map: tiles of side `step` centred at `(x, y)` on the plane `z`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeatMap {
    /// The table top's height (mm): the tiles lie on it.
    pub z: f32,
    /// The grid step (mm).
    pub step: f32,
    /// The tiles: centre, what it says, and the map's answer (radians) where found.
    pub tiles: Vec<(Vec2, Tile, Option<Vec<f32>>)>,
    /// What the map was computed for: the grasp in the object frame, the yaws, and the
    /// obstacle's centre when collisions counted (`None`: they did not). The page paints the
    /// map only while the scene is still that one (the grasp turned by one of the yaws).
    pub made_for: Option<MadeFor>,
}

/// A sweep of the page's grasp for its worker ([`Demo::reach_request`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ReachRequest {
    /// The grasp in the map's object frame.
    pub targets: Vec<Pose>,
    /// The box in that frame (a grasp file's object).
    pub object: serde_json::Value,
    /// The table and the obstacle, when collisions count.
    pub scene: Option<serde_json::Value>,
    /// The x axis' ends (mm).
    pub x: (f32, f32),
    /// The y axis' ends (mm).
    pub y: (f32, f32),
    /// The box centre's height (mm): the one z of the map.
    pub z: f32,
    /// The step (mm).
    pub step: f32,
    /// Yaws over 360°.
    pub yaw_steps: u32,
    /// The table top's height (mm), where the tiles lie.
    pub table_z: f32,
    /// The obstacle's centre, when collisions count.
    pub obstacle: Option<Vec3>,
}

/// The scene a map was computed for.
#[derive(Clone, Debug, PartialEq)]
pub struct MadeFor {
    /// The grasp in the map's object frame ([`Demo::grasp_in_object_frame`]).
    pub grasp: Vec<Pose>,
    /// The box centre's height (mm).
    pub box_z: f32,
    /// The yaws (degrees).
    pub yaws: Vec<f32>,
    /// The obstacle's centre, when the map avoided collisions.
    pub obstacle: Option<Vec3>,
}

impl HeatMap {
    /// The tiles of a map's cells: `x`, `y`, the yaws, the status codes (C order over
    /// `[nx, ny, 1, nyaw]`, the codes of `Model.reachMap`: 0 not found, 1 found,
    /// 2 unreachable, 3 collides; 255 not solved yet, left unpainted) and the answers
    /// (radians, `dof` a cell). Errors name the array whose length is wrong.
    #[allow(clippy::too_many_arguments)]
    pub fn of_cells(
        z: f32,
        step: f32,
        x: &[f32],
        y: &[f32],
        yaw_deg: &[f32],
        status: &[u8],
        joints: &[f32],
        dof: usize,
    ) -> Result<HeatMap> {
        let n = x.len() * y.len() * yaw_deg.len();
        if joints.len() != n * dof {
            return Err(Error::params(
                "joints",
                format!(
                    "expected {} values ({n} cells × {dof} joints), got {}",
                    n * dof,
                    joints.len()
                ),
            ));
        }
        if status.len() != n {
            return Err(Error::params(
                "status",
                format!(
                    "expected {n} codes ({} × {} × {} cells), got {}",
                    x.len(),
                    y.len(),
                    yaw_deg.len(),
                    status.len()
                ),
            ));
        }
        if !(z.is_finite() && step.is_finite() && step > 0.0) {
            return Err(Error::params(
                "step",
                "needs a finite z and a positive step",
            ));
        }
        let mut tiles = Vec::new();
        for (ix, &cx) in x.iter().enumerate() {
            for (iy, &cy) in y.iter().enumerate() {
                let first = (ix * y.len() + iy) * yaw_deg.len();
                let codes = &status[first..][..yaw_deg.len()];
                let solved: Vec<(usize, u8)> = codes
                    .iter()
                    .copied()
                    .enumerate()
                    .filter(|&(_, c)| c != 255)
                    .collect();
                if solved.is_empty() {
                    continue;
                }
                let mut answer = None;
                let tile = if let Some(&(i, _)) = solved.iter().find(|&&(_, c)| c == 1) {
                    let q = &joints[(first + i) * dof..][..dof];
                    answer = q.iter().all(|v| v.is_finite()).then(|| q.to_vec());
                    Tile::Found {
                        yaw_deg: yaw_deg[i],
                    }
                } else if solved.iter().any(|&(_, c)| c == 3) {
                    Tile::Collides
                } else if solved.iter().any(|&(_, c)| c == 0) {
                    Tile::NotFound
                } else {
                    Tile::Unreachable
                };
                tiles.push((Vec2::new(cx, cy), tile, answer));
            }
        }
        Ok(HeatMap {
            z,
            step,
            tiles,
            made_for: None,
        })
    }

    /// The tile under the table point `p`, if any.
    #[must_use]
    pub fn tile_at(&self, p: Vec2) -> Option<usize> {
        let h = 0.5 * self.step;
        self.tiles
            .iter()
            .position(|(c, _, _)| (p.x - c.x).abs() <= h && (p.y - c.y).abs() <= h)
    }

    /// How many tiles say each thing: found, unreachable, not found, collides.
    #[must_use]
    pub fn counts(&self) -> [usize; 4] {
        let mut c = [0; 4];
        for (_, t, _) in &self.tiles {
            c[color_index(*t)] += 1;
        }
        c
    }
}

fn color_index(t: Tile) -> usize {
    match t {
        Tile::Found { .. } => 0,
        Tile::Unreachable => 1,
        Tile::NotFound => 2,
        Tile::Collides => 3,
    }
}

/// The tiles, a hair above the table top and a little smaller than the step (the grid shows).
pub fn add_heat(list: &mut DrawList, heat: &HeatMap) {
    let half = 0.45 * heat.step;
    for (c, t, _) in &heat.tiles {
        let rgb = srgb(HEAT_COLORS[color_index(*t)]);
        list.add(
            Shape::Cube,
            Mat3::IDENTITY,
            Vec3::new(half, half, 0.6),
            Vec3::new(c.x, c.y, heat.z + 0.8),
            [rgb[0], rgb[1], rgb[2], 1.15],
        );
    }
}

impl Demo {
    /// Shows `heat` on the table (`None`: none).
    pub fn set_heat(&mut self, heat: Option<HeatMap>) {
        self.heat = heat;
        self.dirty = true;
    }

    /// The map shown, if any and if the scene is still the one it was computed for.
    #[must_use]
    pub fn heat(&self) -> Option<&HeatMap> {
        self.heat.as_ref().filter(|h| self.heat_holds(h))
    }

    /// Whether `h` still describes the scene: the same grasp (turned by one of its yaws), box
    /// height, and obstacle when collisions count.
    fn heat_holds(&self, h: &HeatMap) -> bool {
        let Some(m) = &h.made_for else {
            return true;
        };
        let now = self.grasp_in_object_frame();
        let obstacle = self.world.collisions.then_some(self.world.obstacle.center);
        let near = |a: Vec3, b: Vec3| a.distance(b) < 0.05;
        let same_obstacle = match (m.obstacle, obstacle) {
            (None, None) => true,
            (Some(a), Some(b)) => near(a, b),
            _ => false,
        };
        (self.scene.object.center.z - m.box_z).abs() < 0.05
            && same_obstacle
            && now.len() == m.grasp.len()
            && m.yaws.iter().any(|yaw| {
                let r = Mat3::from_rotation_z(yaw.to_radians());
                now.iter()
                    .zip(&m.grasp)
                    .all(|(a, b)| near(a.pos, r * b.pos) && a.rot.abs_diff_eq(r * b.rot, 1e-3))
            })
    }

    /// The page's grasp in the map's object frame: the box's centre, the base's axes (so that
    /// yaw 0 of a map is the box as it stands): every target frame moved by `−centre`.
    #[must_use]
    pub fn grasp_in_object_frame(&self) -> Vec<Pose> {
        let c = self.scene.object.center;
        self.scene
            .targets()
            .into_iter()
            .map(|t| Pose::new(t.rot, t.pos - c))
            .collect()
    }

    /// The box in that frame, as a grasp file's object (mm, degrees).
    #[must_use]
    pub fn object_in_object_frame(&self) -> serde_json::Value {
        let o = &self.scene.object;
        let (yaw, pitch, roll) = super::euler_zyx(o.rot);
        serde_json::json!({"name": "box", "box": {
            "size_mm": (o.half * 2.0).to_array(),
            "xyz_mm": [0.0, 0.0, 0.0],
            "rpy_deg": [roll, pitch, yaw]}})
    }

    /// What the page's worker needs to sweep the grasp over the table top at the box's
    /// height: `n × n` cells spanning the table, `yaw_steps` yaws, the grasp and the box in
    /// the map's object frame, and the table and the obstacle when collisions count.
    pub fn reach_request(&self, n: u32, yaw_steps: u32) -> Result<ReachRequest> {
        if !(2..=200).contains(&n) || !(1..=36).contains(&yaw_steps) {
            return Err(Error::params(
                "map",
                format!("needs 2 to 200 cells a side and 1 to 36 yaws, got {n} and {yaw_steps}"),
            ));
        }
        let t = &self.world.table;
        let (lo, hi) = (t.center - t.half, t.center + t.half);
        // Cells centred inside the top: the first and last half a step from its edges.
        let step = (hi.x - lo.x).max(hi.y - lo.y) / n as f32;
        let axis = |a: f32, b: f32| {
            let m = 0.5 * (a + b);
            let half = 0.5 * step * (((b - a) / step).floor().max(1.0) - 1.0);
            (m - half, m + half)
        };
        let z = self.scene.object.center.z;
        Ok(ReachRequest {
            targets: self.grasp_in_object_frame(),
            object: self.object_in_object_frame(),
            scene: self.world.collisions.then(|| self.world.scene_json()),
            x: axis(lo.x, hi.x),
            y: axis(lo.y, hi.y),
            z,
            step,
            yaw_steps,
            table_z: hi.z,
            obstacle: self.world.collisions.then_some(self.world.obstacle.center),
        })
    }

    /// Paints the map the worker computed for `request` (its axes, yaws, status codes and
    /// answers in radians, as [`HeatMap::of_cells`] reads them).
    #[allow(clippy::too_many_arguments)]
    pub fn paint_map(
        &mut self,
        request: &ReachRequest,
        x: &[f32],
        y: &[f32],
        yaw_deg: &[f32],
        status: &[u8],
        joints: &[f32],
    ) -> Result<()> {
        let mut heat = HeatMap::of_cells(
            request.table_z,
            request.step,
            x,
            y,
            yaw_deg,
            status,
            joints,
            self.model.dof(),
        )?;
        heat.made_for = Some(MadeFor {
            grasp: request.targets.clone(),
            box_z: request.z,
            yaws: yaw_deg.to_vec(),
            obstacle: request.obstacle,
        });
        self.set_heat(Some(heat));
        Ok(())
    }

    /// The screen position of the first tile of `kind` (0 found, 1 unreachable, 2 not found,
    /// 3 collides) whose centre a click would reach (nothing else in front of it), if any.
    #[must_use]
    pub fn tile_screen(&self, kind: u8) -> Option<Vec2> {
        let heat = self.heat()?;
        heat.tiles.iter().enumerate().find_map(|(i, (c, t, _))| {
            if color_index(*t) != usize::from(kind) {
                return None;
            }
            let px = self.camera.project(Vec3::new(c.x, c.y, heat.z))?;
            let ray = self.camera.ray(px);
            let clear = self.pick_point(px).is_none()
                && self.pick_obstacle(px).is_none()
                && self.scene.object.intersect(&ray).is_none()
                && self.pick_tile(px) == Some(i);
            clear.then_some(px)
        })
    }

    /// The tile under the pointer at `px` (CSS pixels), if a map is shown.
    pub(super) fn pick_tile(&self, px: Vec2) -> Option<usize> {
        let heat = self.heat()?;
        let ray = self.camera.ray(px);
        if ray.dir.z.abs() < 1e-6 {
            return None;
        }
        let t = (heat.z - ray.origin.z) / ray.dir.z;
        (t > 0.0).then(|| heat.tile_at(ray.at(t).truncate()))?
    }

    /// Takes tile `i`: the box moves to its centre (its height kept), turned by the yaw it
    /// was found at, and the fast solver solves the grasp there, warm-started from the map's
    /// answer (a tile not found is solved from scratch by the page's method).
    pub fn take_tile(&mut self, i: usize, now: f64) -> Result<()> {
        let Some((c, tile, answer)) = self.heat().and_then(|h| h.tiles.get(i)).cloned() else {
            return Err(Error::params(
                "tile",
                format!("no tile {i} on the map shown"),
            ));
        };
        self.pose.center = [c.x, c.y, self.pose.center[2]];
        if let Tile::Found { yaw_deg } = tile {
            self.pose.yaw = super::gestures::wrap_deg(self.pose.yaw + yaw_deg);
        }
        self.scene.object.center = Vec3::from(self.pose.center);
        self.scene.object.rot = self.pose.rotation();
        if !self.object_in_view() {
            self.focus(false);
        }
        match answer {
            Some(q) if q.len() == self.model.dof() => {
                self.restart(self.drag_method, crate::Start::From(q), RunKind::Warm, now)
            }
            _ => self.solve(RunKind::Scratch, now),
        }
    }
}
