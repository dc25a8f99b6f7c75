//! What surrounds the grasp on the page: the table the box stands on and one obstacle beside
//! it, both boxes, checked for collisions against the robot's collision geometry
//! ([`crate::collision`]) together with the grasped box (only the fingertips may touch it).
//!
//! With collisions on, solves avoid them (the fast solver) or are judged by them (the paper's
//! method and DLS: a colliding answer is not found); with them off, solves ignore them. Either
//! way every frame is checked, so the page can show which links collide and the clearance.

use std::sync::Arc;

use glam::{Mat3, Vec3};
use serde_json::json;

use super::camera::OrbitCamera;
use super::scene::{euler_zyx, scene_at, BoxObject, GraspScene};
use crate::collision::{Collider, CollisionTolerances, Environment, Obstacle, Other, Scene};
use crate::kinematics::{HandArm, TreeFrames};
use crate::solver::sampling::SplitMix64;
use crate::{Error, Method, Params, Result, Start};

/// The table's name, as the closest pair names it.
pub const TABLE: &str = "table";
/// The obstacle's name.
pub const OBSTACLE: &str = "obstacle";
/// The grasped box's name.
pub const OBJECT: &str = "box";

/// How far the table reaches past the box on every side (mm).
const TABLE_MARGIN_MM: f32 = 220.0;

/// The table, the obstacle, whether solves avoid collisions, and the collider of the model in
/// that scene (rebuilt when the obstacle or the table moves).
#[derive(Clone, Debug)]
pub struct World {
    /// The table: a box from the floor up to the grasped box's bottom.
    pub table: BoxObject,
    /// An obstacle standing on the table that the user can move.
    pub obstacle: BoxObject,
    /// Whether solves take collisions into account.
    pub collisions: bool,
    /// Whether the page draws the collision geometry instead of the robot's links.
    pub show_geometry: bool,
    collider: Arc<Collider>,
}

/// What the configuration shown collides with.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Contacts {
    /// The smallest signed distance over every checked pair (mm; infinite when none).
    pub clearance_mm: f32,
    /// The link and the other side of the closest pair.
    pub closest: Option<[String; 2]>,
    /// Bodies (indices into the robot's collision geometry) closer than the allowed
    /// penetration to something: the links drawn red.
    pub colliding: Vec<usize>,
    /// Their link names, each once.
    pub colliding_links: Vec<String>,
}

/// A box obstacle of `b` named `name`.
fn box_obstacle(name: &str, b: &BoxObject) -> Result<Obstacle> {
    let (yaw, pitch, roll) = euler_zyx(b.rot);
    Obstacle::from_value(
        &json!({"name": name, "box": {
            "size_mm": (b.half * 2.0).to_array(),
            "xyz_mm": b.center.to_array(),
            "rpy_deg": [roll, pitch, yaw]}}),
        name,
        false,
    )
}

/// The lowest point of a box (mm).
fn bottom(b: &BoxObject) -> f32 {
    b.center.z - (b.rot.transpose() * Vec3::Z).abs().dot(b.half)
}

impl World {
    /// The table under `scene`'s box (its top at the box's bottom, its feet on `floor_z`)
    /// and an obstacle on it beside the box, away from the robot's base; collisions on.
    pub fn around(model: &HandArm, scene: &GraspScene, floor_z: f32) -> Result<World> {
        World::around_in(model, None, scene, floor_z)
    }

    /// [`World::around`], the robot's geometry taken from `robot` (a collider of the same
    /// model) when given instead of derived again.
    fn around_in(
        model: &HandArm,
        robot: Option<&Collider>,
        scene: &GraspScene,
        floor_z: f32,
    ) -> Result<World> {
        let o = &scene.object;
        let top = bottom(o);
        let reach = (o.rot.transpose() * Vec3::X)
            .abs()
            .dot(o.half)
            .max((o.rot.transpose() * Vec3::Y).abs().dot(o.half));
        let half_xy = reach + TABLE_MARGIN_MM;
        let floor = floor_z.min(top - 20.0);
        let table = BoxObject {
            center: Vec3::new(o.center.x, o.center.y, 0.5 * (top + floor)),
            rot: Mat3::IDENTITY,
            half: Vec3::new(half_xy, half_xy, 0.5 * (top - floor)),
        };
        // The obstacle: a post beside the box as the opening view sees it (across the line
        // of sight, so that it hides neither the box nor the hand), on the side away from
        // the robot's base (where the arm does not come from), at the table's edge.
        let eye = OrbitCamera::opening(o.center, floor_z).eye();
        let sight = Vec3::new(o.center.x - eye.x, o.center.y - eye.y, 0.0).normalize_or(Vec3::X);
        let across = Vec3::new(sight.y, -sight.x, 0.0);
        let post_half = Vec3::new(35.0, 35.0, o.half.max_element().clamp(60.0, 200.0));
        let reach_out = half_xy - post_half.x - 10.0;
        let flat = |p: Vec3| Vec3::new(p.x, p.y, 0.0).length();
        let (a, b) = (o.center + across * reach_out, o.center - across * reach_out);
        let spot = if flat(a) >= flat(b) { a } else { b };
        let obstacle = BoxObject {
            center: Vec3::new(spot.x, spot.y, top + post_half.z),
            rot: Mat3::IDENTITY,
            half: post_half,
        };
        let scene = World::scene_of(&table, &obstacle)?;
        let collider = Arc::new(match robot {
            Some(c) => c.in_scene(scene)?,
            None => Collider::new(model, scene, CollisionTolerances::default())?,
        });
        Ok(World {
            table,
            obstacle,
            collisions: true,
            show_geometry: false,
            collider,
        })
    }

    /// The scene of the table and the obstacle.
    fn scene_of(table: &BoxObject, obstacle: &BoxObject) -> Result<Scene> {
        Ok(Scene {
            obstacles: vec![
                box_obstacle(TABLE, table)?,
                box_obstacle(OBSTACLE, obstacle)?,
            ],
            allow: Vec::new(),
        })
    }

    /// The table and the obstacle as a scene file's JSON (what the page's worker solves in).
    #[must_use]
    pub fn scene_json(&self) -> serde_json::Value {
        let b = |name: &str, o: &BoxObject| {
            let (yaw, pitch, roll) = euler_zyx(o.rot);
            json!({"name": name, "box": {
                "size_mm": (o.half * 2.0).to_array(),
                "xyz_mm": o.center.to_array(),
                "rpy_deg": [roll, pitch, yaw]}})
        };
        json!({"obstacles": [b(TABLE, &self.table), b(OBSTACLE, &self.obstacle)]})
    }

    /// The collider again after the table or the obstacle moved (the robot's geometry kept).
    fn rescene(&mut self) -> Result<()> {
        let scene = World::scene_of(&self.table, &self.obstacle)?;
        self.collider = Arc::new(self.collider.in_scene(scene)?);
        Ok(())
    }

    /// The collider (the robot's geometry, the table and the obstacle).
    #[must_use]
    pub fn collider(&self) -> &Arc<Collider> {
        &self.collider
    }

    /// The collider solves use: `None` with collisions off.
    #[must_use]
    pub fn solve_collider(&self) -> Option<&Arc<Collider>> {
        self.collisions.then_some(&self.collider)
    }

    /// The grasped box as an obstacle only the fingertips may touch.
    pub fn object(scene: &GraspScene) -> Result<Obstacle> {
        box_obstacle(OBJECT, &scene.object)
    }

    /// The collision environment of `scene`'s grasp: the collider and the box.
    pub fn environment(&self, scene: &GraspScene) -> Result<Environment> {
        Ok(Environment::new(
            self.collider.clone(),
            Some(World::object(scene)?),
        ))
    }

    /// Moves the table's top to the box's bottom (the box stands on it) and keeps the
    /// obstacle standing on the table.
    pub fn follow(&mut self, scene: &GraspScene) -> Result<()> {
        let top = bottom(&scene.object);
        let floor = self.table.center.z - self.table.half.z;
        let floor = floor.min(top - 20.0);
        if (self.table.center.z + self.table.half.z - top).abs() < 1e-3 {
            return Ok(());
        }
        self.table.center.z = 0.5 * (top + floor);
        self.table.half.z = 0.5 * (top - floor);
        self.obstacle.center.z = top + self.obstacle.half.z;
        self.rescene()
    }

    /// Puts the obstacle's centre at `(x, y)` (mm), still standing on the table.
    pub fn move_obstacle(&mut self, x: f32, y: f32) -> Result<()> {
        if !x.is_finite() || !y.is_finite() || x.abs() > 1.0e5 || y.abs() > 1.0e5 {
            return Err(Error::grasp(
                "obstacle",
                "the obstacle's position needs finite numbers within 100 m",
            ));
        }
        self.obstacle.center.x = x;
        self.obstacle.center.y = y;
        self.rescene()
    }

    /// What the configuration `frames` collides with, in `env` (this world with the grasped
    /// box): a body is colliding when it is closer to something than the allowed penetration,
    /// the same rule as a found answer's.
    #[must_use]
    pub fn contacts(env: &Environment, frames: &TreeFrames) -> Contacts {
        let mut all = Vec::new();
        env.proximities(frames, f32::INFINITY, &mut all);
        let limit = env.tolerances().required_mm();
        let best = all.iter().min_by(|a, b| a.distance.total_cmp(&b.distance));
        let mut colliding: Vec<usize> = Vec::new();
        for p in all.iter().filter(|p| p.distance < limit) {
            colliding.push(p.body);
            if let Other::Body(j) = p.other {
                colliding.push(j);
            }
        }
        colliding.sort_unstable();
        colliding.dedup();
        let bodies = &env.collider().robot().bodies;
        let mut colliding_links: Vec<String> = Vec::new();
        for &b in &colliding {
            if !colliding_links.contains(&bodies[b].link) {
                colliding_links.push(bodies[b].link.clone());
            }
        }
        Contacts {
            clearance_mm: best.map_or(f32::INFINITY, |p| p.distance),
            closest: best.map(|p| env.names(p)),
            colliding,
            colliding_links,
        }
    }
}

/// Configurations tried for an imported robot's opening scene.
const OPENING_TRIES: usize = 400;
/// Clear candidates solved at most before the clearest is taken as it is.
const OPENING_SOLVES: usize = 16;
/// How far apart two grasp points of an opening scene are at least (mm).
const POINTS_APART_MM: f32 = 12.0;

/// An imported robot's opening scene, made from the robot itself.
#[derive(Clone, Debug)]
pub struct Opening {
    /// The box and its grasp points.
    pub scene: GraspScene,
    /// The configuration the box was placed around: the solve's warm start.
    pub start: Vec<f32>,
    /// Why the scene may not be graspable without collisions, when no clear one was found.
    pub note: Option<String>,
}

/// The opening scene of `model`: a box placed around the fingertips of a configuration
/// (the mid configuration first, then seeded random ones, virtual joints at mid-range) such
/// that the grasp points are apart, the box is above the floor, and that configuration is
/// clear of the table under the box, the obstacle, the box (only the fingertips touch it) and
/// itself, and the page's first solve (the fast solver warm from it) finds the grasp without
/// collisions. When none of the tries does, the clearest is used and `note` says so.
#[must_use]
pub fn opening_scene(model: &HandArm, floor_z: f32) -> Opening {
    let mut rng = SplitMix64::new(1);
    let mid = model.mid_configuration();
    let mut best: Option<(f32, GraspScene, Vec<f32>)> = None;
    let mut solves = 0;
    // The robot's geometry, derived on the first try and reused by the others.
    let mut robot: Option<Collider> = None;
    for i in 0..OPENING_TRIES {
        let mut q = mid.clone();
        if i > 0 {
            for (j, v) in q.iter_mut().enumerate() {
                if !model.is_virtual(j) {
                    let (lo, hi) = model.limits(j);
                    *v = rng.range(lo, hi);
                }
            }
        }
        let scene = scene_at(model, &q);
        let targets = scene.targets();
        let apart = targets.iter().enumerate().all(|(a, p)| {
            targets[a + 1..]
                .iter()
                .all(|r| (p.pos - r.pos).length() >= POINTS_APART_MM)
        });
        if !apart || bottom(&scene.object) < floor_z + 10.0 {
            continue;
        }
        let Ok(world) = World::around_in(model, robot.as_ref(), &scene, floor_z) else {
            continue;
        };
        if robot.is_none() {
            robot = Some(Collider::clone(&world.collider));
        }
        let Ok(env) = world.environment(&scene) else {
            continue;
        };
        let c = env.clearance(&model.forward(&q)).min_mm;
        if c >= env.tolerances().clearance_mm + 2.0 && solves < OPENING_SOLVES {
            // The page's own first solve (the fast solver, warm from `q`, in this world):
            // deterministic, so a scene it finds here opens solved.
            solves += 1;
            let found = scene.grasp().ok().and_then(|g| {
                let g = g.with_object(env.object().cloned());
                super::page_config(Method::Fast, &Params::default())
                    .solve_in(
                        model,
                        &g,
                        Start::From(q.clone()),
                        Some(&world.collider),
                        None,
                    )
                    .ok()
            });
            if found.is_some_and(|s| s.found) {
                return Opening {
                    scene,
                    start: q,
                    note: None,
                };
            }
        }
        if best.as_ref().is_none_or(|b| c > b.0) {
            best = Some((c, scene, q));
        }
    }
    let (scene, start) = match best {
        Some((_, s, q)) => (s, q),
        None => (scene_at(model, &mid), mid),
    };
    Opening {
        scene,
        start,
        note: Some(format!(
            "no box around this robot's fingertips that it grasps without collisions was found \
             in {OPENING_TRIES} configurations tried: the opening grasp may collide or fail"
        )),
    }
}
