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
/// origin to each child joint's origin (a sphere at its origin for a leaf). Checked like any
/// model's (radii positive and finite, the error naming the link).
pub(super) fn add_collision(
    tree: &Tree,
    links: &mut [LinkSpec],
    options: &UrdfOptions,
) -> Result<()> {
    check_link_radius(options.link_radius_mm)?;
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
            let children: Vec<DVec3> = tree
                .children
                .get(&l.name)
                .into_iter()
                .flatten()
                .map(|&j| tree.robot.joints[j].origin.pos)
                .collect();
            if children.is_empty() {
                collision.push(CollisionSpec::segment(
                    DVec3::ZERO,
                    DVec3::ZERO,
                    options.link_radius_mm,
                ));
            }
            for c in children {
                collision.push(CollisionSpec::segment(
                    DVec3::ZERO,
                    c,
                    options.link_radius_mm,
                ));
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
