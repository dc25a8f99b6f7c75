//! The links' collision geometry as data (mm): the primitives a link is made of, placed in the
//! link's frame, and the capsules a link without geometry of its own gets. The model carries
//! these for the collision layer ([`crate::collision`]) and the page; the kinematics and the
//! solvers never read them.

use glam::{DMat3, DVec3};

use super::limits::MAX_LENGTH_MM;
use super::model::HandArm;
use super::spec::{
    CollisionSpec, DhCollisionSpec, FrameRef, LinkSpec, OriginSpec, Rigid, ShapeSpec, MAX_SHAPE_MM,
};
use crate::error::{Error, Result};

/// Checks a link list against a model: every link rides on a frame the model has, offsets and
/// collision elements are valid. Errors name `links[i]`.
pub(crate) fn check_links(
    links: &[LinkSpec],
    model_fingers: &[usize],
    arm_dof: usize,
) -> Result<()> {
    let mut names = std::collections::HashSet::new();
    for (i, l) in links.iter().enumerate() {
        let ok = match l.frame.finger {
            None => l.frame.index < arm_dof.max(1),
            Some(k) => k < model_fingers.len() && l.frame.index <= model_fingers[k],
        };
        if !ok {
            return Err(Error::model(
                format!("links[{i}].frame"),
                format!(
                    "link \"{}\" rides on a frame the model does not have (after editing \
                     the joints, remove \"links\" to get capsules along the new ones)",
                    l.name
                ),
            ));
        }
        if l.name.is_empty() {
            return Err(Error::model(
                format!("links[{i}].name"),
                "a link needs a name",
            ));
        }
        if !names.insert(l.name.as_str()) {
            return Err(Error::model(
                format!("links[{i}].name"),
                format!("link name \"{}\" is given twice", l.name),
            ));
        }
        l.offset.transform(&format!("links[{i}].offset"))?;
        for (c, e) in l.collision.iter().enumerate() {
            e.check(&format!("links[{i}].collision[{c}]"))?;
        }
    }
    Ok(())
}

/// The links of a model with no link list (a DH model's JSON, or a general one without
/// `links`): one link per real joint, riding rigidly on the frame after its motion, made of
/// capsules of radius `radius` along the joint's constant transform (for a DH row, along `d`
/// then along `a`); the link of the last arm joint (the hand's palm) reaches to every finger's
/// first joint. Virtual contact joints get no link; a fingertip contact sphere is added to the
/// last real joint's link of its finger. Names: `base`, then the joints' names
/// ([`HandArm::joint_names`]).
#[must_use]
pub fn default_links(model: &HandArm, radius: f64) -> Vec<LinkSpec> {
    default_links_with(model, &|_| radius, None)
}

/// [`default_links`] with a radius per link, by the name of the joint that moves it (its own
/// name in its finger: `θ7`, not `finger 1 θ7`; `base` for the base), and, with `base_height`
/// (mm), the base as a column of the base's radius from that far below the first joint's
/// frame up to it.
#[must_use]
pub fn default_links_with(
    model: &HandArm,
    radius_of: &dyn Fn(&str) -> f64,
    base_height: Option<f64>,
) -> Vec<LinkSpec> {
    let zero = vec![0.0; model.dof()];
    let frames = model.forward(&zero);
    let a = model.arm_dof();
    let world = |f: &FrameRef| Rigid::from_pose(frames.frame(f));
    let mut out = Vec::new();
    // A link riding on `on`, made of the polyline `points` (world frame, at q = 0).
    let mut push = |name: String,
                    radius: f64,
                    on: FrameRef,
                    points: &[Vec<DVec3>],
                    extra: Vec<CollisionSpec>| {
        let inv = world(&on).inverse();
        let mut collision: Vec<CollisionSpec> = Vec::new();
        for line in points {
            let local: Vec<DVec3> = line.iter().map(|p| inv.rot * *p + inv.pos).collect();
            for w in local.windows(2) {
                if (w[1] - w[0]).length() > 1e-6 || line.len() == 2 && collision.is_empty() {
                    collision.push(CollisionSpec::segment(w[0], w[1], radius));
                }
            }
        }
        collision.extend(extra);
        if !collision.is_empty() {
            out.push(LinkSpec {
                name,
                frame: on,
                offset: OriginSpec::default(),
                visuals: Vec::new(),
                collision,
            });
        }
    };
    // The points along a joint's constant part `fixed` from the moving frame `moving` (world):
    // for a DH row origin → Tz(d) → Tz(d)·Tx(a); otherwise origin → the next frame.
    let along = |moving: &Rigid, dh: Option<&super::model::DhRow>, next: &Rigid| -> Vec<DVec3> {
        match dh {
            Some(r) => {
                let p = |x: f64, z: f64| moving.rot * DVec3::new(x, 0.0, z) + moving.pos;
                vec![
                    p(0.0, 0.0),
                    p(0.0, f64::from(r.d)),
                    p(f64::from(r.a), f64::from(r.d)),
                ]
            }
            None => vec![moving.pos, next.pos],
        }
    };
    let arm_frame = |index: usize| FrameRef {
        finger: None,
        index,
    };
    let finger_frame = |k: usize, index: usize| FrameRef {
        finger: Some(k),
        index,
    };
    // The base: a sphere at the first joint's frame (nothing in the model says more).
    push(
        "base".into(),
        radius_of("base"),
        arm_frame(0),
        &[vec![world(&arm_frame(0)).pos, world(&arm_frame(0)).pos]],
        Vec::new(),
    );
    for j in 0..a {
        let joint = &model.arm()[j];
        let axis = world(&arm_frame(j));
        let moving = axis.mul(&Rigid::from_pose(
            &joint
                .link
                .kind
                .then(0.0 + joint.link.offset, &super::pose::Pose::IDENTITY),
        ));
        if j + 1 < a {
            let next = world(&arm_frame(j + 1));
            push(
                model.joint_names()[j].clone(),
                radius_of(&joint.name),
                arm_frame(j + 1),
                &[along(&moving, joint.dh.as_ref(), &next)],
                Vec::new(),
            );
        } else {
            // The palm: from θA's moving frame to every finger's first frame.
            let lines: Vec<Vec<DVec3>> = model
                .fingers()
                .iter()
                .enumerate()
                .map(|(k, f)| {
                    let next = world(&finger_frame(k, 0));
                    match &joint.dh {
                        Some(_) => {
                            // The finger's own θA row: Rz(δk) then Tz(d)·Tx(a).
                            let m = Rigid::from_pose(&f.mount);
                            let turned = moving.mul(&Rigid::rotation(DMat3::from_rotation_z(
                                f64::from(f.wrist_offset + f.mount_offset),
                            )));
                            let d = turned.rot * DVec3::new(0.0, 0.0, m.pos.z) + turned.pos;
                            vec![moving.pos, d, next.pos]
                        }
                        None => vec![moving.pos, next.pos],
                    }
                })
                .collect();
            push(
                model.joint_names()[j].clone(),
                radius_of(&joint.name),
                finger_frame(0, 0),
                &lines,
                Vec::new(),
            );
        }
    }
    for (k, f) in model.fingers().iter().enumerate() {
        let real = f.joints.iter().take_while(|j| !j.is_virtual).count();
        for i in 0..real {
            let joint = &f.joints[i];
            let axis = world(&finger_frame(k, i));
            let moving = axis.mul(&Rigid::from_pose(
                &joint
                    .link
                    .kind
                    .then(joint.link.offset, &super::pose::Pose::IDENTITY),
            ));
            let next = world(&finger_frame(k, i + 1));
            let mut extra = Vec::new();
            if i + 1 == real {
                if let super::model::Contact::Sphere { radius: r } = f.contact {
                    extra.push(CollisionSpec {
                        origin: OriginSpec::default(),
                        shape: ShapeSpec::Sphere {
                            radius: f64::from(r),
                        },
                    });
                }
            }
            push(
                model.joint_names()[model.finger_start(k) + i].clone(),
                radius_of(&joint.name),
                finger_frame(k, i + 1),
                &[along(&moving, joint.dh.as_ref(), &next)],
                extra,
            );
        }
    }
    if let (Some(h), Some(base)) = (base_height, out.iter_mut().find(|l| l.name == "base")) {
        let r = radius_of("base");
        base.collision = vec![CollisionSpec::segment(
            DVec3::new(0.0, 0.0, (r - h).min(0.0)),
            DVec3::ZERO,
            r,
        )];
    }
    out
}

impl DhCollisionSpec {
    /// The links it describes for `model`.
    #[must_use]
    pub fn links(&self, model: &HandArm) -> Vec<LinkSpec> {
        default_links_with(
            model,
            &|name| self.radii_mm.get(name).copied().unwrap_or(self.radius_mm),
            self.base_height_mm,
        )
    }
}

/// Checks that a length is a number of mm within the model's bounds (for `--link-radius`).
pub fn check_link_radius(radius: f64) -> Result<()> {
    if radius.is_finite() && radius > 0.0 && radius <= MAX_SHAPE_MM.min(MAX_LENGTH_MM) {
        Ok(())
    } else {
        Err(Error::params(
            "link_radius",
            format!(
                "the link radius must be a number of mm in (0, {MAX_SHAPE_MM:.0e}], got {}",
                crate::error::shown(radius)
            ),
        ))
    }
}

/// At most `n` spheres `(centre, radius)` that together contain every point of `points`
/// (mm): the points are cut into `n` slabs of equal width along the longest edge of their
/// bounding box, and each slab's points get the sphere about their own box's centre whose
/// radius is the farthest of them (rounded up by 10⁻⁶ of it, so that the f32 shapes built
/// from it still contain them). Conservative by construction: every point is in its slab's
/// sphere. Empty slabs give no sphere; no points give none.
#[must_use]
pub fn cover_points(points: &[DVec3], n: usize) -> Vec<(DVec3, f64)> {
    let Some(first) = points.first() else {
        return Vec::new();
    };
    let (lo, hi) = points
        .iter()
        .fold((*first, *first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    let extent = hi - lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let n = n.max(1);
    let width = extent[axis] / n as f64;
    let mut slabs: Vec<Vec<DVec3>> = vec![Vec::new(); n];
    for p in points {
        let i = if width > 0.0 {
            (((p[axis] - lo[axis]) / width) as usize).min(n - 1)
        } else {
            0
        };
        slabs[i].push(*p);
    }
    slabs
        .into_iter()
        .filter(|s| !s.is_empty())
        .map(|s| {
            let (a, b) = s
                .iter()
                .fold((s[0], s[0]), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
            let centre = 0.5 * (a + b);
            let r = s.iter().map(|p| (*p - centre).length()).fold(0.0, f64::max);
            (centre, r * (1.0 + 1e-6) + 1e-6)
        })
        .collect()
}
