//! The robot's collision bodies: each link with geometry, the frame of the forward kinematics
//! it rides on, the joints that move it, and which finger's fingertip it is.

use glam::Vec3;

use super::distance::contact;
use super::shape::{Primitive, Solid};
use crate::kinematics::{
    default_links, FrameRef, HandArm, JointKind, LinkSpec, ModelSpec, Pose, TreeFrames,
    DEFAULT_LINK_RADIUS_MM,
};

/// One rigid body of the robot: a link's solids, on a frame of [`TreeFrames`].
#[derive(Clone, Debug)]
pub struct Body {
    /// The link's name.
    pub link: String,
    /// The frame it rides on.
    pub frame: FrameRef,
    /// Its solids, placed in that frame (the link's offset folded in).
    pub solids: Vec<Solid>,
    /// The finger whose fingertip link this is (it may touch the grasped object).
    pub tip_of: Option<usize>,
    /// The centre of a ball containing every solid, in the frame (the broad phase's bound).
    pub centre: Vec3,
    /// That ball's radius.
    pub bound: f32,
}

/// Which rigid part of the tree a frame belongs to: an arm frame, the palm (every finger's
/// first frame, rigid with θA's motion) or a finger's frame after its first joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    Arm(usize),
    Palm,
    Finger(usize, usize),
}

fn part(f: &FrameRef) -> Part {
    match f.finger {
        None => Part::Arm(f.index),
        Some(_) if f.index == 0 => Part::Palm,
        Some(k) => Part::Finger(k, f.index),
    }
}

/// Whether frames `a` and `b` are on the same rigid part or on parts one joint apart.
fn adjacent(model: &HandArm, a: &FrameRef, b: &FrameRef) -> bool {
    let parent = |p: Part| -> Option<Part> {
        match p {
            Part::Arm(0) => None,
            Part::Arm(i) => Some(Part::Arm(i - 1)),
            Part::Palm => model.arm_dof().checked_sub(1).map(Part::Arm),
            Part::Finger(k, i) => Some(Part::Finger(k, i - 1)),
        }
    };
    let norm = |p: Part| match p {
        Part::Finger(_, 0) => Part::Palm,
        other => other,
    };
    let (pa, pb) = (part(a), part(b));
    pa == pb || parent(pa).map(norm) == Some(pb) || parent(pb).map(norm) == Some(pa)
}

/// The robot's bodies and the pairs of them checked for self-collision.
#[derive(Clone, Debug)]
pub struct RobotGeometry {
    /// Every link with collision geometry.
    pub bodies: Vec<Body>,
    /// Pairs `(i, j)` of bodies checked against each other: links of different fingers, and
    /// the hand against the arm, without adjacent links and without the pairs already within
    /// 0.5 mm at the model's mid configuration (as MoveIt's setup assistant leaves out pairs
    /// in collision by default).
    pub self_pairs: Vec<(usize, usize)>,
}

impl RobotGeometry {
    /// The collision bodies of `model`: its links' collision elements or, when none of its
    /// links has any, the default capsules ([`default_links`], radius
    /// [`DEFAULT_LINK_RADIUS_MM`]).
    #[must_use]
    pub fn of(model: &HandArm) -> RobotGeometry {
        let links: &[LinkSpec] = match model.to_spec() {
            ModelSpec::Dh(s) => &s.links,
            ModelSpec::Tree(s) => &s.links,
        };
        let derived;
        let links = if links.iter().any(|l| !l.collision.is_empty()) {
            links
        } else {
            derived = match model.to_spec().dh().and_then(|s| s.collision.as_ref()) {
                Some(c) => c.links(model),
                None => default_links(model, DEFAULT_LINK_RADIUS_MM),
            };
            &derived
        };
        let mut bodies: Vec<Body> = links
            .iter()
            .filter(|l| !l.collision.is_empty())
            .map(|l| {
                let offset = l
                    .offset
                    .transform("offset")
                    .map(|r| r.to_pose())
                    .unwrap_or(Pose::IDENTITY);
                let solids: Vec<Solid> = l
                    .collision
                    .iter()
                    .map(|c| {
                        let local = c
                            .origin
                            .transform("origin")
                            .map(|r| r.to_pose())
                            .unwrap_or(Pose::IDENTITY);
                        Solid::new(Primitive::of(&c.shape), offset.mul(&local))
                    })
                    .collect();
                let (centre, bound) = bounding_ball(&solids);
                Body {
                    link: l.name.clone(),
                    frame: l.frame,
                    solids,
                    tip_of: None,
                    centre,
                    bound,
                }
            })
            .collect();
        // Fingertip links: the URDF tip link, or (a DH model) the finger's outermost body.
        for (k, f) in model.fingers().iter().enumerate() {
            let by_name = bodies
                .iter()
                .position(|b| !f.tip.is_empty() && b.link == f.tip);
            let outermost = bodies
                .iter()
                .enumerate()
                .filter(|(_, b)| b.frame.finger == Some(k) && b.frame.index > 0)
                .max_by_key(|(i, b)| (b.frame.index, usize::MAX - i))
                .map(|(i, _)| i);
            if let Some(i) = by_name.or(if f.tip.is_empty() { outermost } else { None }) {
                bodies[i].tip_of = Some(k);
            }
        }
        let mut geometry = RobotGeometry {
            bodies,
            self_pairs: Vec::new(),
        };
        geometry.self_pairs = geometry.derive_self_pairs(model);
        geometry
    }

    /// Links of different fingers and hand–arm pairs, minus adjacent ones and those touching
    /// at the mid configuration.
    fn derive_self_pairs(&self, model: &HandArm) -> Vec<(usize, usize)> {
        let frames = model.forward(&model.mid_configuration());
        let mut out = Vec::new();
        for i in 0..self.bodies.len() {
            for j in i + 1..self.bodies.len() {
                let (a, b) = (&self.bodies[i], &self.bodies[j]);
                let candidate = match (part(&a.frame), part(&b.frame)) {
                    (Part::Finger(k, _), Part::Finger(l, _)) => k != l,
                    (Part::Arm(_), Part::Arm(_)) => false,
                    (Part::Palm, Part::Palm) => false,
                    (Part::Arm(_), _) | (_, Part::Arm(_)) => true,
                    _ => false,
                };
                if !candidate || adjacent(model, &a.frame, &b.frame) {
                    continue;
                }
                let d = body_distance(a, b, &frames);
                if d > 0.5 {
                    out.push((i, j));
                }
            }
        }
        out
    }

    /// How point `p` (world, mm) riding on frame `on` moves with joint `i`, per unit of it:
    /// `z × (p − o)` about a revolute axis, `z` along a prismatic one; zero when joint `i`
    /// does not move that frame.
    #[must_use]
    pub fn point_velocity(
        model: &HandArm,
        frames: &TreeFrames,
        on: &FrameRef,
        i: usize,
        p: Vec3,
    ) -> Vec3 {
        let a = model.arm_dof();
        let axis = if i < a {
            let moves = match on.finger {
                None => i < on.index,
                Some(_) => true,
            };
            if !moves {
                return Vec3::ZERO;
            }
            &frames.arm[i]
        } else {
            let (k, j) = model.finger_joint(i);
            match on.finger {
                Some(f) if f == k && j < on.index => &frames.fingers[k][j],
                _ => return Vec3::ZERO,
            }
        };
        let z = axis.rot.z_axis;
        match model.kind(i) {
            JointKind::Revolute => z.cross(p - axis.pos),
            JointKind::Prismatic => z,
        }
    }
}

/// A ball containing every solid (each within its own bounding ball): centred in the box
/// that holds those balls, its radius the farthest of them from there.
fn bounding_ball(solids: &[Solid]) -> (Vec3, f32) {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for s in solids {
        let r = s.primitive.bound();
        lo = lo.min(s.local.pos - r);
        hi = hi.max(s.local.pos + r);
    }
    let centre = if solids.is_empty() {
        Vec3::ZERO
    } else {
        (lo + hi) * 0.5
    };
    let bound = solids
        .iter()
        .map(|s| (s.local.pos - centre).length() + s.primitive.bound())
        .fold(0.0, f32::max);
    (centre, bound)
}

/// The smallest signed distance between two bodies at `frames` (mm).
fn body_distance(a: &Body, b: &Body, frames: &crate::kinematics::TreeFrames) -> f32 {
    let (fa, fb) = (frames.frame(&a.frame), frames.frame(&b.frame));
    let mut best = f32::INFINITY;
    for sa in &a.solids {
        for sb in &b.solids {
            let (pa, pb) = (fa.mul(&sa.local), fb.mul(&sb.local));
            if let Some(t) = contact(&pa, sa, &pb, sb, f32::INFINITY) {
                best = best.min(t.distance);
            }
        }
    }
    best
}
