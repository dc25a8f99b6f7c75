//! Collision primitives (f32, mm) and their parry3d shapes.

use glam::{Quat, Vec3};
use parry3d::shape::SharedShape;

use crate::kinematics::{Pose, ShapeSpec};

/// A convex primitive centred on its frame (a cylinder's and a capsule's axis is z), or a
/// half-space: the solid `z ≤ 0` of its frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// A sphere of this radius (mm).
    Sphere(f32),
    /// A box of these half-extents (mm).
    Box(Vec3),
    /// A cylinder along z: radius and half length (mm).
    Cylinder(f32, f32),
    /// A capsule along z: radius and half the segment's length (mm).
    Capsule(f32, f32),
    /// The half-space z ≤ 0.
    Halfspace,
}

impl Primitive {
    /// The primitive of a model's collision element.
    #[must_use]
    pub fn of(spec: &ShapeSpec) -> Primitive {
        match spec {
            ShapeSpec::Sphere { radius } => Primitive::Sphere(*radius as f32),
            ShapeSpec::Box { size } => Primitive::Box(Vec3::from(size.map(|v| 0.5 * v as f32))),
            ShapeSpec::Cylinder { radius, length } => {
                Primitive::Cylinder(*radius as f32, 0.5 * *length as f32)
            }
            ShapeSpec::Capsule { radius, length } => {
                Primitive::Capsule(*radius as f32, 0.5 * *length as f32)
            }
        }
    }

    /// The radius of a sphere about the frame's origin that contains it (infinite for a
    /// half-space): the broad phase's bound.
    #[must_use]
    pub fn bound(&self) -> f32 {
        match *self {
            Primitive::Sphere(r) => r,
            Primitive::Box(h) => h.length(),
            Primitive::Cylinder(r, h) => (r * r + h * h).sqrt(),
            Primitive::Capsule(r, h) => r + h,
            Primitive::Halfspace => f32::INFINITY,
        }
    }

    /// The parry3d shape.
    #[must_use]
    pub fn shape(&self) -> SharedShape {
        use parry3d::math::Vector;
        match *self {
            Primitive::Sphere(r) => SharedShape::ball(r),
            Primitive::Box(h) => SharedShape::cuboid(h.x, h.y, h.z),
            Primitive::Cylinder(r, h) => SharedShape::cylinder(h, r).rotated_to_z(),
            Primitive::Capsule(r, h) => {
                SharedShape::capsule(Vector::new(0.0, 0.0, -h), Vector::new(0.0, 0.0, h), r)
            }
            Primitive::Halfspace => SharedShape::halfspace(Vector::new(0.0, 0.0, 1.0)),
        }
    }
}

/// parry3d's cylinder is along y; ours along z (as URDF's): the shape is wrapped in a compound
/// rotated by 90° about x.
trait ToZ {
    fn rotated_to_z(self) -> SharedShape;
}

impl ToZ for SharedShape {
    fn rotated_to_z(self) -> SharedShape {
        let turn = parry3d::math::Pose::from_rotation(parry3d::math::Rot3::from_rotation_x(
            std::f32::consts::FRAC_PI_2,
        ));
        SharedShape::compound(vec![(turn, self)])
    }
}

/// A primitive placed in a frame: `local` is its pose in that frame.
#[derive(Clone, Debug)]
pub struct Solid {
    /// What it is.
    pub primitive: Primitive,
    /// Its pose in its body's frame.
    pub local: Pose,
    /// parry3d's shape of it, built once.
    pub(crate) shape: SharedShape,
}

impl Solid {
    /// `primitive` at `local`.
    #[must_use]
    pub fn new(primitive: Primitive, local: Pose) -> Solid {
        let shape = primitive.shape();
        Solid {
            primitive,
            local,
            shape,
        }
    }
}

/// parry3d's pose of one of ours.
#[must_use]
pub(crate) fn to_parry(p: &Pose) -> parry3d::math::Pose {
    let q = Quat::from_mat3(&p.rot);
    parry3d::math::Pose::from_parts(
        parry3d::math::Vector::new(p.pos.x, p.pos.y, p.pos.z),
        parry3d::math::Rot3::from_xyzw(q.x, q.y, q.z, q.w).normalize(),
    )
}

/// A glam 0.34 vector of a parry3d one.
#[must_use]
pub(crate) fn from_parry(v: parry3d::math::Vector) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}
