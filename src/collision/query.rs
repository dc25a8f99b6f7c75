//! Signed distances between the robot's bodies and a scene, with parry3d: which pairs are
//! checked, a broad phase of bounding spheres, and the closest points of the pairs within a
//! margin.

use std::sync::Arc;

use glam::Vec3;

use super::robot::{Body, RobotGeometry};
use super::scene::{Obstacle, Scene};
use super::shape::{from_parry, to_parry, Primitive, Solid};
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
                    format!("must be a number of mm in [0, {MAX_COLLISION_MM}], got {v}"),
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
        tolerances.validate()?;
        let robot = RobotGeometry::of(model);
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
    pub fn proximities(&self, frames: &TreeFrames, margin: f32, out: &mut Vec<Proximity>) {
        out.clear();
        let c = &*self.collider;
        let bodies = &c.robot.bodies;
        for &(b, o) in &c.obstacle_pairs {
            let fixed = &c.scene.obstacles[o].solid;
            near_fixed(&bodies[b], frames, fixed, margin, |p| {
                out.push(Proximity {
                    body: b,
                    other: Other::Obstacle(o),
                    ..p
                });
            });
        }
        if let Some(ob) = &self.object {
            for &b in &self.object_bodies {
                near_fixed(&bodies[b], frames, &ob.solid, margin, |p| {
                    out.push(Proximity {
                        body: b,
                        other: Other::Object,
                        ..p
                    });
                });
            }
        }
        for &(i, j) in &c.self_pairs {
            near_bodies(&bodies[i], &bodies[j], frames, margin, |p| {
                out.push(Proximity {
                    body: i,
                    other: Other::Body(j),
                    ..p
                });
            });
        }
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

/// A body's solid `s` in the world at `frames`.
fn placed(body: &Body, frames: &TreeFrames, s: &Solid) -> Pose {
    frames.frame(&body.frame).mul(&s.local)
}

/// Whether a ball of radius `r` about `centre` is surely farther than `margin` from solid `b`
/// at `pb`, by `b`'s bound.
fn far_ball(centre: Vec3, r: f32, pb: &Pose, b: &Solid, margin: f32) -> bool {
    match b.primitive {
        Primitive::Halfspace => pb.rot.z_axis.dot(centre - pb.pos) - r > margin,
        // A box's bounding sphere is loose (a flat box is mostly far from its corners): the
        // ball's centre's exact distance to it.
        Primitive::Box(h) => box_sdf(pb.inverse().transform_point(centre), h).0 - r > margin,
        _ => (centre - pb.pos).length() - r - b.primitive.bound() > margin,
    }
}

/// Whether two solids at these poses are surely farther apart than `margin` by their bounds.
fn far(pa: &Pose, a: &Solid, pb: &Pose, b: &Solid, margin: f32) -> bool {
    match a.primitive {
        Primitive::Halfspace => far_ball(pb.pos, b.primitive.bound(), pa, a, margin),
        _ => far_ball(pa.pos, a.primitive.bound(), pb, b, margin),
    }
}

/// The contact of two placed solids if closer than `margin`.
fn contact(pa: &Pose, a: &Solid, pb: &Pose, b: &Solid, margin: f32) -> Option<Proximity> {
    let prediction = if margin.is_finite() {
        margin.max(0.0)
    } else {
        f32::MAX
    };
    if let Some(p) = closed_form(pa, a, pb, b) {
        return (p.distance < margin).then_some(p);
    }
    // parry3d 0.31 answers (convex, half-space) as if the half-space were mirrored through
    // the convex shape's frame (tests/collision.rs found it); (half-space, convex) is right,
    // so a half-space always goes first.
    let flip = matches!(b.primitive, Primitive::Halfspace);
    let (p1, s1, p2, s2) = if flip { (pb, b, pa, a) } else { (pa, a, pb, b) };
    let c = parry3d::query::contact(
        &to_parry(p1),
        s1.shape.as_ref(),
        &to_parry(p2),
        s2.shape.as_ref(),
        prediction,
    )
    .ok()
    .flatten()?;
    if c.dist >= margin || c.dist.is_nan() {
        return None;
    }
    let (point, other_point, normal) = if flip {
        (c.point2, c.point1, c.normal2)
    } else {
        (c.point1, c.point2, c.normal1)
    };
    Some(Proximity {
        body: 0,
        other: Other::Object,
        distance: c.dist,
        point: from_parry(point),
        other_point: from_parry(other_point),
        normal: from_parry(normal),
    })
}
fn near_fixed(
    body: &Body,
    frames: &TreeFrames,
    fixed: &Solid,
    margin: f32,
    mut push: impl FnMut(Proximity),
) {
    let frame = *frames.frame(&body.frame);
    if far_ball(frame.pos, body.bound, &fixed.local, fixed, margin) {
        return;
    }
    for s in &body.solids {
        let ps = frame.mul(&s.local);
        if far(&ps, s, &fixed.local, fixed, margin) {
            continue;
        }
        if let Some(p) = contact(&ps, s, &fixed.local, fixed, margin) {
            push(p);
        }
    }
}

fn near_bodies(
    a: &Body,
    b: &Body,
    frames: &TreeFrames,
    margin: f32,
    mut push: impl FnMut(Proximity),
) {
    let (fa, fb) = (frames.frame(&a.frame), frames.frame(&b.frame));
    if (fa.pos - fb.pos).length() - a.bound - b.bound > margin {
        return;
    }
    for sa in &a.solids {
        let pa = fa.mul(&sa.local);
        for sb in &b.solids {
            let pb = fb.mul(&sb.local);
            if far(&pa, sa, &pb, sb, margin) {
                continue;
            }
            if let Some(p) = contact(&pa, sa, &pb, sb, margin) {
                push(p);
            }
        }
    }
}

/// The smallest signed distance between two bodies at their frames (mm).
pub(crate) fn body_distance(a: &Body, fa: &TreeFrames, b: &Body, fb: &TreeFrames) -> f32 {
    let mut best = f32::INFINITY;
    for sa in &a.solids {
        for sb in &b.solids {
            let (pa, pb) = (placed(a, fa, sa), placed(b, fb, sb));
            if let Some(p) = contact(&pa, sa, &pb, sb, f32::INFINITY) {
                best = best.min(p.distance);
            }
        }
    }
    best
}

/// The signed distance (mm) between two solids placed in the world by their `local` poses:
/// negative when they penetrate (minus the depth).
#[must_use]
pub fn signed_distance(a: &Solid, b: &Solid) -> f32 {
    contact(&a.local, a, &b.local, b, f32::INFINITY).map_or(f32::INFINITY, |p| p.distance)
}

/// A sphere's or a capsule's segment in the world: its ends and radius.
fn segment_of(p: &Pose, prim: &Primitive) -> Option<(Vec3, Vec3, f32)> {
    match *prim {
        Primitive::Sphere(r) => Some((p.pos, p.pos, r)),
        Primitive::Capsule(r, h) => {
            let z = p.rot.z_axis * h;
            Some((p.pos - z, p.pos + z, r))
        }
        _ => None,
    }
}

/// The closest points of segments `[p1, q1]` and `[p2, q2]` (Ericson, *Real-Time Collision
/// Detection*, 5.1.9): `(c1, c2)`.
fn closest_on_segments(p1: Vec3, q1: Vec3, p2: Vec3, q2: Vec3) -> (Vec3, Vec3) {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(r));
    let eps = 1e-12;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p1 + d1 * s, p2 + d2 * t)
}

/// The contact of spheres and capsules with each other or with a half-space in closed form
/// (they are most of a robot's geometry; parry3d's general GJK is slower for them). `None`
/// for the other pairs.
fn closed_form(pa: &Pose, a: &Solid, pb: &Pose, b: &Solid) -> Option<Proximity> {
    let (a0, a1, ra) = segment_of(pa, &a.primitive)?;
    let proximity = |distance: f32, point: Vec3, other_point: Vec3, normal: Vec3| Proximity {
        body: 0,
        other: Other::Object,
        distance,
        point,
        other_point,
        normal,
    };
    if let Primitive::Box(h) = b.primitive {
        return Some(segment_box(a0, a1, ra, pb, h, &proximity));
    }
    if let Primitive::Halfspace = b.primitive {
        let n = pb.rot.z_axis;
        let (h0, h1) = (n.dot(a0 - pb.pos), n.dot(a1 - pb.pos));
        let (x, h) = if h1 < h0 { (a1, h1) } else { (a0, h0) };
        return Some(proximity(h - ra, x - n * ra, x - n * h, -n));
    }
    let (b0, b1, rb) = segment_of(pb, &b.primitive)?;
    let (c1, c2) = closest_on_segments(a0, a1, b0, b1);
    let d = c2 - c1;
    let len = d.length();
    let normal = if len > 1e-9 {
        d / len
    } else {
        // Axes crossing: any direction across the first segment.
        (a1 - a0).any_orthonormal_vector()
    };
    Some(proximity(
        len - ra - rb,
        c1 + normal * ra,
        c2 - normal * rb,
        normal,
    ))
}

/// Signed distance from `p` to the box of half-extents `h` centred at the origin (its own
/// frame), with the closest point on its surface and the outward normal there.
fn box_sdf(p: Vec3, h: Vec3) -> (f32, Vec3, Vec3) {
    let q = p.abs() - h;
    if q.max_element() > 0.0 {
        let c = p.clamp(-h, h);
        let d = p - c;
        let len = d.length();
        (len, c, if len > 0.0 { d / len } else { Vec3::X })
    } else {
        let i = if q.x >= q.y && q.x >= q.z {
            0
        } else if q.y >= q.z {
            1
        } else {
            2
        };
        let mut c = p;
        let sign = if p[i] < 0.0 { -1.0 } else { 1.0 };
        c[i] = sign * h[i];
        let mut n = Vec3::ZERO;
        n[i] = sign;
        (q[i], c, n)
    }
}

/// A sphere's or capsule's segment `[a0, a1]` of radius `r` against a box (half-extents `h`)
/// at `pb`: the signed distance function of a convex box is convex along the segment, so a
/// golden-section search finds its minimum (to 10⁻⁵ of the segment's length, 28 steps).
fn segment_box(
    a0: Vec3,
    a1: Vec3,
    r: f32,
    pb: &Pose,
    h: Vec3,
    proximity: &dyn Fn(f32, Vec3, Vec3, Vec3) -> Proximity,
) -> Proximity {
    let inv = pb.inverse();
    let (l0, l1) = (inv.transform_point(a0), inv.transform_point(a1));
    let f = |t: f32| box_sdf(l0.lerp(l1, t), h).0;
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    if (l1 - l0).length_squared() > 0.0 {
        let g = 0.618_034_f32;
        let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        let (mut f1, mut f2) = (f(x1), f(x2));
        for _ in 0..28 {
            if f1 <= f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - g * (hi - lo);
                f1 = f(x1);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + g * (hi - lo);
                f2 = f(x2);
            }
        }
    }
    // The best of the bracket's middle and the two ends (the minimum may sit at an end).
    let t = [0.5 * (lo + hi), 0.0, 1.0]
        .into_iter()
        .min_by(|x, y| f(*x).total_cmp(&f(*y)))
        .expect("three candidates");
    let x = l0.lerp(l1, t);
    let (d, c, n) = box_sdf(x, h);
    let (xw, cw, nw) = (pb.transform_point(x), pb.transform_point(c), pb.rot * n);
    proximity(d - r, xw - nw * r, cw, -nw)
}
