//! Reading a URDF's text (urdf-rs) into the importer's own robot: its joints and links in
//! millimetres, with the elements they came from for errors.

use std::collections::HashMap;

use glam::DVec3;

use crate::error::{shown, Error, Result};
use crate::kinematics::spec::{
    CollisionSpec, GeometrySpec, JointKind, OriginSpec, Rigid, ShapeSpec, VisualSpec,
};

/// Metres to millimetres.
pub(super) const MM: f64 = 1000.0;

/// One joint as the importer sees it (every robot's, the hand's renamed on a clash).
#[derive(Clone, Debug)]
pub(super) struct J {
    pub(super) name: String,
    pub(super) kind: urdf_rs::JointType,
    pub(super) parent: String,
    pub(super) child: String,
    pub(super) origin: Rigid,
    pub(super) axis: DVec3,
    pub(super) lower: f64,
    pub(super) upper: f64,
    pub(super) mimic: Option<String>,
}

#[derive(Clone, Debug)]
pub(super) struct L {
    pub(super) name: String,
    pub(super) visuals: Vec<VisualSpec>,
    /// Centre (mm, link frame) and radius (mm) of its first collision sphere.
    pub(super) sphere: Option<(DVec3, f64)>,
    /// Its `<collision>` elements as primitives (mm); meshes as they are named.
    pub(super) collision: Vec<CollisionSpec>,
    pub(super) meshes: Vec<(Rigid, String, DVec3)>,
}

pub(super) struct Robot {
    pub(super) name: String,
    pub(super) links: Vec<L>,
    pub(super) joints: Vec<J>,
}

pub(super) fn origin_of(p: &urdf_rs::Pose) -> Rigid {
    Rigid::from_xyz_rpy(DVec3::from(*p.xyz) * MM, DVec3::from(*p.rpy))
}

pub(super) fn parse(text: &str) -> Result<Robot> {
    super::xml::check(text)?;
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| Error::urdf("robot", format!("cannot read the URDF: {e}")))?;
    // Named colours: the robot's materials and those defined inside a link's visual, which
    // later visuals may name alone (`<material name="black"/>`).
    let inline = robot
        .links
        .iter()
        .flat_map(|l| l.visual.iter().filter_map(|v| v.material.as_ref()));
    let colors: HashMap<&str, [f64; 4]> = robot
        .materials
        .iter()
        .chain(inline)
        .filter_map(|m| Some((m.name.as_str(), m.color.as_ref()?.rgba.0)))
        .collect();
    let links = robot
        .links
        .iter()
        .map(|l| L {
            name: l.name.clone(),
            visuals: l
                .visual
                .iter()
                .filter_map(|v| {
                    let geometry = geometry(&v.geometry)?;
                    let color = v.material.as_ref().and_then(|m| {
                        m.color
                            .as_ref()
                            .map(|c| c.rgba.0)
                            .or_else(|| colors.get(m.name.as_str()).copied())
                    });
                    Some(VisualSpec {
                        origin: OriginSpec::of(&origin_of(&v.origin)),
                        geometry,
                        color,
                    })
                })
                .collect(),
            sphere: l.collision.iter().find_map(|c| match c.geometry {
                urdf_rs::Geometry::Sphere { radius } => {
                    Some((DVec3::from(*c.origin.xyz) * MM, radius * MM))
                }
                _ => None,
            }),
            collision: l
                .collision
                .iter()
                .filter_map(|c| {
                    let origin = OriginSpec::of(&origin_of(&c.origin));
                    let shape = match &c.geometry {
                        urdf_rs::Geometry::Box { size } => ShapeSpec::Box {
                            size: size.0.map(|v| v * MM),
                        },
                        urdf_rs::Geometry::Cylinder { radius, length } => ShapeSpec::Cylinder {
                            radius: radius * MM,
                            length: length * MM,
                        },
                        urdf_rs::Geometry::Capsule { radius, length } => ShapeSpec::Capsule {
                            radius: radius * MM,
                            length: length * MM,
                        },
                        urdf_rs::Geometry::Sphere { radius } => ShapeSpec::Sphere {
                            radius: radius * MM,
                        },
                        urdf_rs::Geometry::Mesh { .. } => return None,
                    };
                    Some(CollisionSpec { origin, shape })
                })
                .collect(),
            meshes: l
                .collision
                .iter()
                .filter_map(|c| match &c.geometry {
                    urdf_rs::Geometry::Mesh { filename, scale } => Some((
                        origin_of(&c.origin),
                        filename.clone(),
                        scale.map_or(DVec3::splat(MM), |s| DVec3::from(s.0) * MM),
                    )),
                    _ => None,
                })
                .collect(),
        })
        .collect();
    let joints = robot
        .joints
        .iter()
        .map(|j| J {
            name: j.name.clone(),
            kind: j.joint_type.clone(),
            parent: j.parent.link.clone(),
            child: j.child.link.clone(),
            origin: origin_of(&j.origin),
            axis: DVec3::from(*j.axis.xyz),
            lower: j.limit.lower,
            upper: j.limit.upper,
            mimic: j.mimic.as_ref().map(|m| m.joint.clone()),
        })
        .collect();
    Ok(Robot {
        name: robot.name,
        links,
        joints,
    })
}

pub(super) fn geometry(g: &urdf_rs::Geometry) -> Option<GeometrySpec> {
    Some(match g {
        urdf_rs::Geometry::Mesh { filename, scale } => GeometrySpec::Mesh {
            file: filename.clone(),
            scale: scale.map_or([MM; 3], |s| s.0.map(|v| v * MM)),
        },
        urdf_rs::Geometry::Box { size } => GeometrySpec::Box {
            size: size.0.map(|v| v * MM),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => GeometrySpec::Cylinder {
            radius: radius * MM,
            length: length * MM,
        },
        urdf_rs::Geometry::Sphere { radius } => GeometrySpec::Sphere {
            radius: radius * MM,
        },
        urdf_rs::Geometry::Capsule { .. } => return None,
    })
}

pub(super) fn joint_at(name: &str) -> String {
    format!("joint \"{name}\"")
}

pub(super) fn link_at(name: &str) -> String {
    format!("link \"{name}\"")
}

pub(super) fn is_moving(kind: &urdf_rs::JointType) -> bool {
    matches!(
        kind,
        urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
    )
}

/// The range of a moving joint (degrees or mm).
pub(super) fn range(j: &J, continuous_range_deg: f64) -> Result<(JointKind, f64, f64)> {
    let at = joint_at(&j.name);
    let r = continuous_range_deg;
    match j.kind {
        urdf_rs::JointType::Continuous => Ok((JointKind::Revolute, -r, r)),
        urdf_rs::JointType::Revolute => {
            if j.lower.is_infinite() || j.upper.is_infinite() {
                return Ok((JointKind::Revolute, -r, r));
            }
            check_limit(&at, j.lower, j.upper)?;
            Ok((
                JointKind::Revolute,
                j.lower.to_degrees(),
                j.upper.to_degrees(),
            ))
        }
        urdf_rs::JointType::Prismatic => {
            if !(j.lower.is_finite() && j.upper.is_finite()) {
                return Err(Error::urdf(
                    at,
                    "a prismatic joint needs finite <limit> lower and upper",
                ));
            }
            check_limit(&at, j.lower, j.upper)?;
            Ok((JointKind::Prismatic, j.lower * MM, j.upper * MM))
        }
        _ => unreachable!("only moving joints have a range"),
    }
}

pub(super) fn check_limit(at: &str, lower: f64, upper: f64) -> Result<()> {
    if !(lower.is_finite() && upper.is_finite()) || lower > upper {
        return Err(Error::urdf(
            at,
            format!(
                "its <limit> lower {} is not ≤ upper {}",
                shown(lower),
                shown(upper)
            ),
        ));
    }
    if lower == upper {
        return Err(Error::urdf(
            at,
            format!(
                "its <limit> gives no range (lower = upper = {}; a missing <limit> reads as 0)",
                shown(lower)
            ),
        ));
    }
    Ok(())
}
