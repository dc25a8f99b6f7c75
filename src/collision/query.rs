//! Signed distances between the robot's bodies and a scene, with parry3d: which pairs are
//! checked, a broad phase of bounding spheres, and the closest points of the pairs within a
//! margin.

use std::sync::Arc;

use glam::Vec3;

use super::distance::{contact, far, far_ball, Touch};
use super::robot::{Body, RobotGeometry};
use super::scene::{Obstacle, Scene};
use super::shape::Solid;
use crate::error::{Error, Result};
use crate::kinematics::{HandArm, Pose, TreeFrames};

/// The largest penetration or clearance accepted (mm).
pub const MAX_COLLISION_MM: f32 = 1.0e3;

/// What "collision-free" means: no checked pair closer than `clearance_mm − penetration_mm`
/// (with the defaults, no pair penetrating by more than 1 mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionTolerances {
    /// The penetration tolerated (mm, ≥ 0). Default 1, as the grasp-dataset pipelines
    /// (DexGraspNet, BODex) reject grasps penetrating the object by more than 1 mm.
    pub penetration_mm: f32,
    /// The clearance asked for (mm, ≥ 0). Default 0.
    pub clearance_mm: f32,
}

impl Default for CollisionTolerances {
    fn default() -> Self {
        CollisionTolerances {
            penetration_mm: 1.0,
            clearance_mm: 0.0,
        }
    }
}

impl CollisionTolerances {
    /// The smallest signed distance (mm) a collision-free configuration may have.
    #[must_use]
    pub fn required_mm(&self) -> f32 {
        self.clearance_mm - self.penetration_mm
    }

    /// Checks both values: finite numbers of mm in [0, 10³]; the error names the field.
    pub fn validate(&self) -> Result<()> {
        for (v, name) in [
            (self.penetration_mm, "penetration_mm"),
            (self.clearance_mm, "clearance_mm"),
        ] {
            if !(v.is_finite() && (0.0..=MAX_COLLISION_MM).contains(&v)) {
                return Err(Error::params(
                    name,
                    format!(
                        "must be a number of mm in [0, {MAX_COLLISION_MM}], got {}",
                        crate::error::shown(f64::from(v))
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The other side of a checked pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Other {
    /// An obstacle of the scene, by index.
    Obstacle(usize),
    /// The grasped object.
    Object,
    /// Another body of the robot, by index.
    Body(usize),
}

/// A checked pair within the margin, at one configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proximity {
    /// The robot's body (index into [`RobotGeometry::bodies`]).
    pub body: usize,
    /// What it is close to.
    pub other: Other,
    /// Signed distance (mm): negative when they penetrate.
    pub distance: f32,
    /// The closest (or deepest) point on the body (world, mm).
    pub point: Vec3,
    /// The closest point on the other side (world, mm).
    pub other_point: Vec3,
    /// Unit normal from the body towards the other side: moving `point` along it lowers the
    /// distance.
    pub normal: Vec3,
}

/// The smallest signed distance over every checked pair and the pair that has it.
#[derive(Clone, Debug, PartialEq)]
pub struct Clearance {
    /// Smallest signed distance (mm); infinite when nothing is checked.
    pub min_mm: f32,
    /// The link and the obstacle, object or link of the closest pair.
    pub closest: Option<[String; 2]>,
}

/// A robot's collision geometry with a scene and the tolerances: prepared once per model and
/// scene, shared by every solve ([`Environment`] adds each grasp's object).
#[derive(Clone, Debug)]
pub struct Collider {
    robot: RobotGeometry,
    scene: Scene,
    tolerances: CollisionTolerances,
    /// Body–obstacle pairs checked (the allowed ones left out).
    obstacle_pairs: Vec<(usize, usize)>,
    /// Body–body pairs checked.
    self_pairs: Vec<(usize, usize)>,
}

impl Collider {
    /// The collider of `model` in `scene`. Every name in `scene.allow` must be a link of the
    /// model or an obstacle (the error names `allow[i]`).
    pub fn new(model: &HandArm, scene: Scene, tolerances: CollisionTolerances) -> Result<Collider> {
        Collider::with_robot(RobotGeometry::of(model), scene, tolerances)
    }

    /// This collider's robot in another scene, same tolerances: the robot's geometry (and
    /// its self-collision pairs, derived at the mid configuration) is not derived again.
    pub fn in_scene(&self, scene: Scene) -> Result<Collider> {
        Collider::with_robot(self.robot.clone(), scene, self.tolerances)
    }

    fn with_robot(
        robot: RobotGeometry,
        scene: Scene,
        tolerances: CollisionTolerances,
    ) -> Result<Collider> {
        tolerances.validate()?;
        for (i, [a, b]) in scene.allow.iter().enumerate() {
            for name in [a, b] {
                let known = robot.bodies.iter().any(|x| &x.link == name)
                    || scene.obstacles.iter().any(|o| &o.name == name)
                    || name == "object";
                if !known {
                    return Err(Error::scene(
                        format!("allow[{i}]"),
                        format!(
                            "\"{name}\" is neither a link with collision geometry nor an obstacle"
                        ),
                    ));
                }
            }
        }
        let mut obstacle_pairs = Vec::new();
        for (b, body) in robot.bodies.iter().enumerate() {
            for (o, ob) in scene.obstacles.iter().enumerate() {
                if !scene.allows(&body.link, &ob.name) {
                    obstacle_pairs.push((b, o));
                }
            }
        }
        let self_pairs = robot
            .self_pairs
            .iter()
            .copied()
            .filter(|&(i, j)| !scene.allows(&robot.bodies[i].link, &robot.bodies[j].link))
            .collect();
        Ok(Collider {
            robot,
            scene,
            tolerances,
            obstacle_pairs,
            self_pairs,
        })
    }

    /// The robot's bodies.
    #[must_use]
    pub fn robot(&self) -> &RobotGeometry {
        &self.robot
    }

    /// The scene.
    #[must_use]
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The tolerances.
    #[must_use]
    pub fn tolerances(&self) -> &CollisionTolerances {
        &self.tolerances
    }

    /// The body–obstacle pairs checked.
    #[must_use]
    pub fn obstacle_pairs(&self) -> &[(usize, usize)] {
        &self.obstacle_pairs
    }

    /// The body–body pairs checked.
    #[must_use]
    pub fn self_pairs(&self) -> &[(usize, usize)] {
        &self.self_pairs
    }
}

/// What one solve is checked against: a collider and the grasp's object, if any.
#[derive(Clone, Debug)]
pub struct Environment {
    collider: Arc<Collider>,
    object: Option<Obstacle>,
    /// Bodies checked against the object: every body but the fingertip links (and the
    /// allowed ones).
    object_bodies: Vec<usize>,
}

impl Environment {
    /// `collider` with the grasped `object`.
    #[must_use]
    pub fn new(collider: Arc<Collider>, object: Option<Obstacle>) -> Environment {
        let object_bodies = match &object {
            None => Vec::new(),
            Some(o) => collider
                .robot
                .bodies
                .iter()
                .enumerate()
                .filter(|(_, b)| {
                    b.tip_of.is_none()
                        && !collider.scene.allows(&b.link, &o.name)
                        && !collider.scene.allows(&b.link, "object")
                })
                .map(|(i, _)| i)
                .collect(),
        };
        Environment {
            collider,
            object,
            object_bodies,
        }
    }

    /// The collider.
    #[must_use]
    pub fn collider(&self) -> &Collider {
        &self.collider
    }

    /// The grasped object.
    #[must_use]
    pub fn object(&self) -> Option<&Obstacle> {
        self.object.as_ref()
    }

    /// The tolerances.
    #[must_use]
    pub fn tolerances(&self) -> &CollisionTolerances {
        &self.collider.tolerances
    }

    /// Every checked pair of solids closer than `margin` (mm) at `frames`, into `out`
    /// (cleared first), in a fixed order: body–obstacle, body–object, body–body.
    ///
    /// The broad phase is conservative: a pair is left out only when the bounding balls
    /// (of a body, then of each solid) prove it farther than `margin`, so the pairs found and
    /// their distances are those of checking every pair exactly.
    pub fn proximities(&self, frames: &TreeFrames, margin: f32, out: &mut Vec<Proximity>) {
        out.clear();
        let c = &*self.collider;
        PLACED.with_borrow_mut(|placed| {
            let bodies = &c.robot.bodies;
            placed.place(bodies, frames);
            let placed = &*placed;
            for &(b, o) in &c.obstacle_pairs {
                let fixed = &c.scene.obstacles[o].solid;
                near_fixed(bodies, placed, b, fixed, margin, |p| {
                    out.push(p.with(b, Other::Obstacle(o)));
                });
            }
            if let Some(ob) = &self.object {
                for &b in &self.object_bodies {
                    near_fixed(bodies, placed, b, &ob.solid, margin, |p| {
                        out.push(p.with(b, Other::Object));
                    });
                }
            }
            for &(i, j) in &c.self_pairs {
                if placed.apart(i, j, bodies, margin) {
                    continue;
                }
                near_bodies(bodies, placed, i, j, margin, |p| {
                    out.push(p.with(i, Other::Body(j)));
                });
            }
        });
    }

    /// The exact clearance at `frames`: the smallest signed distance over every checked pair.
    #[must_use]
    pub fn clearance(&self, frames: &TreeFrames) -> Clearance {
        let mut all = Vec::new();
        self.proximities(frames, f32::INFINITY, &mut all);
        let best = all.iter().min_by(|a, b| a.distance.total_cmp(&b.distance));
        Clearance {
            min_mm: best.map_or(f32::INFINITY, |p| p.distance),
            closest: best.map(|p| self.names(p)),
        }
    }

    /// The two names of a pair: the link and the obstacle, object or link.
    #[must_use]
    pub fn names(&self, p: &Proximity) -> [String; 2] {
        let c = &*self.collider;
        let other = match p.other {
            Other::Obstacle(o) => c.scene.obstacles[o].name.clone(),
            Other::Object => self
                .object
                .as_ref()
                .map_or("object".into(), |o| o.name.clone()),
            Other::Body(j) => c.robot.bodies[j].link.clone(),
        };
        [c.robot.bodies[p.body].link.clone(), other]
    }
}

/// The robot's solids placed in the world at one configuration: computed once per
/// [`Environment::proximities`], not once per pair.
#[derive(Default)]
struct Placed {
    /// Per body: its bounding ball's centre (world).
    centres: Vec<Vec3>,
    /// Body `b`'s solids' world poses are `poses[first[b]..first[b + 1]]`.
    first: Vec<usize>,
    poses: Vec<Pose>,
}

impl Placed {
    fn place(&mut self, bodies: &[Body], frames: &TreeFrames) {
        self.centres.clear();
        self.first.clear();
        self.poses.clear();
        for body in bodies {
            let frame = frames.frame(&body.frame);
            self.centres.push(frame.transform_point(body.centre));
            self.first.push(self.poses.len());
            self.poses
                .extend(body.solids.iter().map(|s| frame.mul(&s.local)));
        }
        self.first.push(self.poses.len());
    }

    /// Whether bodies `i` and `j` are farther apart than `margin` by their bounding balls
    /// (squared distances: no square root for the many pairs it rules out).
    #[inline]
    fn apart(&self, i: usize, j: usize, bodies: &[Body], margin: f32) -> bool {
        let reach = bodies[i].bound + bodies[j].bound + margin;
        reach >= 0.0 && (self.centres[i] - self.centres[j]).length_squared() > reach * reach
    }

    fn poses(&self, b: usize) -> &[Pose] {
        &self.poses[self.first[b]..self.first[b + 1]]
    }
}

std::thread_local! {
    /// Scratch of [`Environment::proximities`] (no allocation after the first calls).
    static PLACED: std::cell::RefCell<Placed> = std::cell::RefCell::default();
}

impl Touch {
    fn with(self, body: usize, other: Other) -> Proximity {
        Proximity {
            body,
            other,
            distance: self.distance,
            point: self.point,
            other_point: self.other_point,
            normal: self.normal,
        }
    }
}

fn near_fixed(
    bodies: &[Body],
    placed: &Placed,
    b: usize,
    fixed: &Solid,
    margin: f32,
    mut push: impl FnMut(Touch),
) {
    let body = &bodies[b];
    if far_ball(placed.centres[b], body.bound, &fixed.local, fixed, margin) {
        return;
    }
    for (s, ps) in body.solids.iter().zip(placed.poses(b)) {
        if far(ps, s, &fixed.local, fixed, margin) {
            continue;
        }
        if let Some(p) = contact(ps, s, &fixed.local, fixed, margin) {
            push(p);
        }
    }
}

fn near_bodies(
    bodies: &[Body],
    placed: &Placed,
    i: usize,
    j: usize,
    margin: f32,
    mut push: impl FnMut(Touch),
) {
    let (a, b) = (&bodies[i], &bodies[j]);
    for (sa, pa) in a.solids.iter().zip(placed.poses(i)) {
        for (sb, pb) in b.solids.iter().zip(placed.poses(j)) {
            if far(pa, sa, pb, sb, margin) {
                continue;
            }
            if let Some(p) = contact(pa, sa, pb, sb, margin) {
                push(p);
            }
        }
    }
}
