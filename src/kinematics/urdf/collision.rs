//! The links' collision geometry from a URDF: `<collision>` primitives as given, collision
//! meshes as covering spheres, capsules for a link without either.

use glam::{DMat3, DVec3};

use super::read::parse;
use super::{Tree, UrdfOptions};
use crate::error::{Error, Result};
use crate::kinematics::links::{check_link_radius, cover_points};
use crate::kinematics::spec::{CollisionSpec, LinkSpec, OriginSpec, Rigid, ShapeSpec};

/// The links' collision geometry: their `<collision>` primitives, their collision meshes as
/// covering spheres, and for a link with neither, capsules of `options.link_radius_mm` from its
/// origin to each child joint's origin (a sphere at its origin for a leaf); a finger's link
/// (past the finger's first joint) at most [`FINGER_RADIUS_FRACTION`] of the capsule's length
/// thick (of its own joint's offset for a leaf). A fingertip leaf without geometry, fixed to
/// its parent, gets the segment from its parent's origin to itself (the parent then has none
/// to it): the finger's last phalanx is its fingertip, which may touch the grasped object. Checked like any
/// model's (radii positive and finite, the error naming the link).
pub(super) fn add_collision(
    tree: &Tree,
    links: &mut [LinkSpec],
    options: &UrdfOptions,
    tips: &[String],
) -> Result<()> {
    check_link_radius(options.link_radius_mm)?;
    let bare = |name: &str| {
        let link = &tree.robot.links[tree.link[name]];
        link.collision.is_empty()
            && link
                .meshes
                .iter()
                .all(|(_, file, _)| !options.collision_meshes.contains_key(file))
    };
    // A fingertip leaf without geometry, fixed to its parent: the parent's last segment (to
    // the tip) becomes the fingertip's own body, the part that may touch the grasped object.
    let tip_segment = |name: &str| -> Option<DVec3> {
        let &j = tree.parent.get(name)?;
        let joint = &tree.robot.joints[j];
        let leaf = tree.children.get(name).is_none_or(Vec::is_empty);
        (tips.iter().any(|t| t == name)
            && leaf
            && bare(name)
            && matches!(joint.kind, urdf_rs::JointType::Fixed))
        .then(|| joint.origin.rot.transpose() * -joint.origin.pos)
    };
    for l in links.iter_mut() {
        let link = &tree.robot.links[tree.link[&l.name]];
        let mut collision = link.collision.clone();
        for (origin, file, scale) in &link.meshes {
            if let Some(vertices) = options.collision_meshes.get(file) {
                let points: Vec<DVec3> = vertices
                    .iter()
                    .map(|v| origin.rot * (DVec3::from(v.map(f64::from)) * *scale) + origin.pos)
                    .collect();
                for (centre, radius) in cover_points(&points, COVER_SPHERES) {
                    collision.push(CollisionSpec {
                        origin: OriginSpec::of(&Rigid {
                            rot: DMat3::IDENTITY,
                            pos: centre,
                        }),
                        shape: ShapeSpec::Sphere {
                            radius: radius.max(1e-3),
                        },
                    });
                }
            }
        }
        // A bare root frame (URDF's `world`: no geometry, no visual) is no body.
        if collision.is_empty() && l.visuals.is_empty() && !tree.parent.contains_key(&l.name) {
            continue;
        }
        if collision.is_empty() {
            // Segments to each child, but not to a fingertip that carries its own (below).
            let children: Vec<DVec3> = tree
                .children
                .get(&l.name)
                .into_iter()
                .flatten()
                .filter(|&&j| tip_segment(&tree.robot.joints[j].child).is_none())
                .map(|&j| tree.robot.joints[j].origin.pos)
                .collect();
            let leaf = tree.children.get(&l.name).is_none_or(Vec::is_empty);
            // A finger's link (past its first joint) is as thick as a fraction of its length:
            // fingers lie side by side and close on an object, which capsules of an arm's
            // radius would make impossible. Arm links and the palm keep the full radius.
            let finger = l.frame.finger.is_some() && l.frame.index > 0;
            let radius = |length: f64| {
                if finger {
                    options
                        .link_radius_mm
                        .min(FINGER_RADIUS_FRACTION * length)
                        .max(1.0)
                } else {
                    options.link_radius_mm
                }
            };
            if let Some(parent_origin) = tip_segment(&l.name) {
                collision.push(CollisionSpec::segment(
                    parent_origin,
                    DVec3::ZERO,
                    radius(parent_origin.length()),
                ));
            } else if leaf {
                // A leaf: a sphere at its origin, sized by its own joint's offset.
                let length = tree
                    .parent
                    .get(&l.name)
                    .map_or(0.0, |&j| tree.robot.joints[j].origin.pos.length());
                collision.push(CollisionSpec::segment(
                    DVec3::ZERO,
                    DVec3::ZERO,
                    radius(length),
                ));
            }
            for c in children {
                collision.push(CollisionSpec::segment(DVec3::ZERO, c, radius(c.length())));
            }
        }
        for (i, c) in collision.iter().enumerate() {
            c.check(&format!("collision[{i}]"))
                .map_err(|e| Error::urdf(format!("link \"{}\"", l.name), e.to_string()))?;
        }
        l.collision = collision;
    }
    Ok(())
}

/// A finger link without collision geometry gets capsules of radius at most this fraction of
/// their length (a human phalanx is about 40 mm long and 10 mm in radius).
pub const FINGER_RADIUS_FRACTION: f64 = 0.25;

/// Spheres per collision mesh.
const COVER_SPHERES: usize = 6;

/// The file names (as written) of the `<collision>` meshes of a URDF, in order, each once: what
/// [`UrdfOptions::collision_meshes`] may be given the vertices of.
pub fn collision_mesh_files(text: &str) -> Result<Vec<String>> {
    let robot = parse(text)?;
    let mut out: Vec<String> = Vec::new();
    for l in &robot.links {
        for (_, file, _) in &l.meshes {
            if !out.contains(file) {
                out.push(file.clone());
            }
        }
    }
    Ok(out)
}
