//! The JSON forms of a model as data (mm, degrees): the DH form ([`HandArmSpec`], the paper's
//! appendix), the general form ([`TreeSpec`], joints as URDF writes them) and the links'
//! collision geometry ([`CollisionSpec`]). Reading and checking them into a [`super::HandArm`]
//! is `tree.rs`'s; the runtime model keeps the spec it was built from.

use glam::{DMat3, DQuat, DVec3};
use serde::{Deserialize, Serialize};

use super::limits::{num, MAX_ANGLE_DEG, MAX_LENGTH_MM};
use super::pose::Pose;
use crate::error::{shown, Error, Result};

/// How a joint moves along the z axis of its frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// A rotation about the axis (radians inside, degrees in JSON).
    #[default]
    Revolute,
    /// A translation along the axis (mm).
    Prismatic,
}

impl JointKind {
    /// The motion by `q` (radians or mm) along the z axis, then `fixed`: `Rz(q)·fixed` or
    /// `Tz(q)·fixed`.
    #[inline]
    #[must_use]
    pub fn then(self, q: f32, fixed: &Pose) -> Pose {
        match self {
            JointKind::Revolute => Pose::rz_then(q, fixed),
            JointKind::Prismatic => Pose::tz_then(q, fixed),
        }
    }

    /// A value of this kind in the interfaces' units: degrees (revolute) or mm (prismatic).
    #[must_use]
    pub fn to_unit(self, v: f32) -> f32 {
        match self {
            JointKind::Revolute => v.to_degrees(),
            JointKind::Prismatic => v,
        }
    }

    /// The inverse of [`JointKind::to_unit`].
    #[must_use]
    pub fn from_unit(self, v: f32) -> f32 {
        match self {
            JointKind::Revolute => v.to_radians(),
            JointKind::Prismatic => v,
        }
    }
}

/// The JSON form a model was read from.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ModelSpec {
    /// Denavit–Hartenberg rows, the paper's appendix form.
    Dh(HandArmSpec),
    /// General joints (origin, axis), the form URDF imports give.
    Tree(TreeSpec),
}

impl ModelSpec {
    /// The DH form, if the model was given in it.
    #[must_use]
    pub fn dh(&self) -> Option<&HandArmSpec> {
        match self {
            ModelSpec::Dh(s) => Some(s),
            ModelSpec::Tree(_) => None,
        }
    }

    /// The general form, if the model was given in it.
    #[must_use]
    pub fn tree(&self) -> Option<&TreeSpec> {
        match self {
            ModelSpec::Dh(_) => None,
            ModelSpec::Tree(s) => Some(s),
        }
    }
}

/// JSON form of a DH row (degrees, mm).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DhSpec {
    /// α (degrees).
    pub alpha: f64,
    /// a (mm).
    pub a: f64,
    /// d (mm).
    pub d: f64,
    /// θ offset (degrees), 0 when absent.
    #[serde(default)]
    pub theta: f64,
}

/// JSON form of a joint: DH row and range (degrees).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Display name.
    #[serde(default)]
    pub name: String,
    /// α (degrees).
    pub alpha: f64,
    /// a (mm).
    pub a: f64,
    /// d (mm).
    pub d: f64,
    /// θ offset (degrees), 0 when absent.
    #[serde(default)]
    pub theta: f64,
    /// Lower limit (degrees).
    pub min: f64,
    /// Upper limit (degrees).
    pub max: f64,
}

/// JSON form of the last arm joint: only its range (finger 1's convention) and name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WristSpec {
    /// Display name.
    #[serde(default)]
    pub name: String,
    /// Lower limit (degrees).
    pub min: f64,
    /// Upper limit (degrees).
    pub max: f64,
}

/// JSON form of a finger.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FingerSpec {
    /// Display name.
    #[serde(default)]
    pub name: String,
    /// This finger's DH row for the last arm joint.
    pub wrist: DhSpec,
    /// δk of eq. (16) (degrees).
    #[serde(default)]
    pub wrist_offset: f64,
    /// The finger's joints; the last frame is the fingertip frame.
    pub joints: Vec<JointSpec>,
}

/// JSON form of a hand-arm model (mm, degrees).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandArmSpec {
    /// Display name.
    #[serde(default)]
    pub name: String,
    /// Shared arm joints θ1 … θ(A−1).
    pub arm: Vec<JointSpec>,
    /// The last arm joint θA (its DH rows are in the fingers).
    pub wrist: WristSpec,
    /// The fingers.
    pub fingers: Vec<FingerSpec>,
    /// The links' collision geometry (frames as in the general form's `links`); none given:
    /// the collision layer makes capsules along the DH rows ([`super::links::default_links`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub links: Vec<LinkSpec>,
    /// The collision description along the rows (radii per joint, the base column), used
    /// when `links` gives no geometry.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collision: Option<DhCollisionSpec>,
}

/// A constant transform as URDF writes it: translation `xyz` (mm), then the rotation of
/// fixed-axis roll, pitch, yaw `rpy` (degrees): `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OriginSpec {
    /// Translation (mm).
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (degrees).
    #[serde(default)]
    pub rpy: [f64; 3],
}

impl OriginSpec {
    /// No translation, no rotation.
    #[must_use]
    pub fn is_identity(&self) -> bool {
        self.xyz == [0.0; 3] && self.rpy == [0.0; 3]
    }

    /// The transform, checked: finite, lengths within ±1e6 mm, angles within ±7200°.
    pub fn transform(&self, at: &str) -> Result<Rigid> {
        for (i, v) in self.xyz.iter().enumerate() {
            num(*v, &format!("{at}.xyz[{i}]"), MAX_LENGTH_MM)?;
        }
        for (i, v) in self.rpy.iter().enumerate() {
            num(*v, &format!("{at}.rpy[{i}]"), MAX_ANGLE_DEG)?;
        }
        Ok(Rigid::from_xyz_rpy(
            DVec3::from(self.xyz),
            DVec3::from(self.rpy.map(f64::to_radians)),
        ))
    }

    /// The origin of a rigid transform (mm, degrees).
    #[must_use]
    pub fn of(t: &Rigid) -> OriginSpec {
        let m = t.rot;
        // R = Rz(y)·Ry(p)·Rx(r): R20 = −sin p, R21 = cos p sin r, R22 = cos p cos r,
        // R10 = sin y cos p, R00 = cos y cos p. libm, not std: the same bits natively and in
        // wasm (std's f64 asin and atan2 are the platform's).
        let pitch = libm::asin((-m.x_axis.z).clamp(-1.0, 1.0));
        let (roll, yaw) = if m.x_axis.z.abs() < 1.0 - 1e-12 {
            (
                libm::atan2(m.y_axis.z, m.z_axis.z),
                libm::atan2(m.x_axis.y, m.x_axis.x),
            )
        } else {
            // Gimbal lock: only roll − yaw (or roll + yaw) is defined; put it all in roll.
            (libm::atan2(-m.z_axis.y, m.y_axis.y), 0.0)
        };
        let clean = |v: f64| if v.abs() < 1e-12 { 0.0 } else { v };
        OriginSpec {
            xyz: t.pos.to_array().map(clean),
            rpy: [roll, pitch, yaw].map(|a| clean(a.to_degrees())),
        }
    }
}

/// A rigid transform in `f64` (mm), for building models.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rigid {
    /// Rotation.
    pub rot: DMat3,
    /// Translation (mm).
    pub pos: DVec3,
}

impl Rigid {
    /// The identity.
    pub const IDENTITY: Rigid = Rigid {
        rot: DMat3::IDENTITY,
        pos: DVec3::ZERO,
    };

    /// A rotation only.
    #[must_use]
    pub fn rotation(rot: DMat3) -> Rigid {
        Rigid {
            rot,
            pos: DVec3::ZERO,
        }
    }

    /// URDF's origin: translation `xyz`, rotation `Rz(yaw)·Ry(pitch)·Rx(roll)` (radians).
    #[must_use]
    pub fn from_xyz_rpy(xyz: DVec3, rpy: DVec3) -> Rigid {
        Rigid {
            rot: DMat3::from_rotation_z(rpy.z)
                * DMat3::from_rotation_y(rpy.y)
                * DMat3::from_rotation_x(rpy.x),
            pos: xyz,
        }
    }

    /// `self · rhs`.
    #[must_use]
    pub fn mul(&self, rhs: &Rigid) -> Rigid {
        Rigid {
            rot: self.rot * rhs.rot,
            pos: self.rot * rhs.pos + self.pos,
        }
    }

    /// The inverse.
    #[must_use]
    pub fn inverse(&self) -> Rigid {
        let rt = self.rot.transpose();
        Rigid {
            rot: rt,
            pos: -(rt * self.pos),
        }
    }

    /// Rounded to the solver's `f32` pose.
    #[must_use]
    pub fn to_pose(&self) -> Pose {
        Pose::new(self.rot.as_mat3(), self.pos.as_vec3())
    }

    /// From an `f32` pose.
    #[must_use]
    pub fn from_pose(p: &Pose) -> Rigid {
        Rigid {
            rot: p.rot.as_dmat3(),
            pos: p.pos.as_dvec3(),
        }
    }
}

/// A rotation taking z to the unit vector `axis`: the identity for z itself, so that joints
/// about z keep their frame.
#[must_use]
pub fn align_z(axis: DVec3) -> DMat3 {
    if axis == DVec3::Z {
        DMat3::IDENTITY
    } else {
        DMat3::from_quat(DQuat::from_rotation_arc(DVec3::Z, axis))
    }
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// A joint in the general form: origin (from the previous joint's moving frame, or the chain's
/// start), then a rotation about (revolute) or translation along (prismatic) `axis`, given in
/// the frame after the origin. The range is in degrees (revolute) or mm (prismatic).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisJointSpec {
    /// Name (a URDF joint's name; unique in the model).
    #[serde(default)]
    pub name: String,
    /// `"revolute"` (default) or `"prismatic"`.
    #[serde(rename = "type", default)]
    pub kind: JointKind,
    /// Constant transform before the motion.
    #[serde(default, skip_serializing_if = "OriginSpec::is_identity")]
    pub origin: OriginSpec,
    /// The axis (any non-zero vector; normalised).
    pub axis: [f64; 3],
    /// Lower limit (degrees or mm).
    pub min: f64,
    /// Upper limit (degrees or mm).
    pub max: f64,
    /// A virtual joint of a fingertip contact (not a motor).
    #[serde(default, rename = "virtual", skip_serializing_if = "is_false")]
    pub is_virtual: bool,
}

/// What a finger's fingertip frame is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ContactSpec {
    /// The tip link's frame itself.
    #[default]
    TipFrame,
    /// A contact frame on the tip link's collision sphere: the finger's last three joints are
    /// the virtual contact joints and its `end` is the sphere's radius along z.
    Sphere {
        /// Radius (mm).
        radius: f64,
    },
}

/// A finger in the general form.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TreeFingerSpec {
    /// Display name.
    #[serde(default)]
    pub name: String,
    /// The URDF link of the fingertip.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub tip: String,
    /// Constant transform from the last arm joint's moving frame (the base frame if the arm has
    /// no joints) to the start of the finger's first joint.
    #[serde(default, skip_serializing_if = "OriginSpec::is_identity")]
    pub mount: OriginSpec,
    /// The finger's joints.
    pub joints: Vec<AxisJointSpec>,
    /// Constant transform from the last joint's moving frame to the fingertip frame.
    #[serde(default, skip_serializing_if = "OriginSpec::is_identity")]
    pub end: OriginSpec,
    /// What the fingertip frame is.
    #[serde(default)]
    pub contact: ContactSpec,
}

/// Which frame of [`crate::kinematics::TreeFrames`] a link rides on: `arm[index]` or, with
/// `finger`, `fingers[finger][index]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameRef {
    /// The finger, or none for an arm frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finger: Option<usize>,
    /// The frame's index in its chain.
    pub index: usize,
}

/// The shape of a visual element (mm).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum GeometrySpec {
    /// A mesh file (STL), by the name the URDF gives (`package://…` or relative) and a scale
    /// to mm (1000 for a mesh in metres).
    Mesh {
        /// The file name as written in the URDF.
        file: String,
        /// Scale from the file's units to mm, per axis.
        scale: [f64; 3],
    },
    /// A box of this size.
    Box {
        /// Edge lengths (mm).
        size: [f64; 3],
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius (mm).
        radius: f64,
        /// Length (mm).
        length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius (mm).
        radius: f64,
    },
}

/// One visual element of a link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VisualSpec {
    /// Placement in the link's frame.
    #[serde(default, skip_serializing_if = "OriginSpec::is_identity")]
    pub origin: OriginSpec,
    /// Its shape.
    pub geometry: GeometrySpec,
    /// Colour (linear RGBA in 0..1), when the URDF gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<[f64; 4]>,
}

/// A link: the frame it rides on, its offset from that frame, its visual elements and its
/// collision geometry. The solvers never read these; the collision layer reads the geometry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// The link's name.
    pub name: String,
    /// The frame it rides on.
    pub frame: FrameRef,
    /// Its frame relative to that one.
    #[serde(default, skip_serializing_if = "OriginSpec::is_identity")]
    pub offset: OriginSpec,
    /// Its visual elements.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub visuals: Vec<VisualSpec>,
    /// Its collision geometry (mm, in the link's frame), for the collision layer.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub collision: Vec<CollisionSpec>,
}

/// JSON form of a model with general joints (mm, degrees).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TreeSpec {
    /// Display name.
    #[serde(default)]
    pub name: String,
    /// Where the chain starts in the base frame.
    #[serde(default, skip_serializing_if = "OriginSpec::is_identity")]
    pub base: OriginSpec,
    /// The arm joints every fingertip shares, θ1 … θA (may be empty: a hand on a fixed base).
    pub arm: Vec<AxisJointSpec>,
    /// The fingers.
    pub fingers: Vec<TreeFingerSpec>,
    /// Every joint's name in the order of the solver's joint vector (written for readers;
    /// checked against the joints when read).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub joint_names: Vec<String>,
    /// The fingertip links in finger order (written for readers; checked when read).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tips: Vec<String>,
    /// The links, for display.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub links: Vec<LinkSpec>,
}

/// The default radius (mm) of the capsule a link without collision geometry gets: about the
/// half-width of a 100 mm industrial arm link (a UR5's upper arm is 90–120 mm wide).
pub const DEFAULT_LINK_RADIUS_MM: f64 = 45.0;

/// The largest radius or edge accepted (mm).
pub const MAX_SHAPE_MM: f64 = 1.0e5;

/// A collision primitive (mm), centred on its element's origin; a cylinder's and a capsule's
/// axis is z. A capsule's `length` is that of its segment (the caps add `radius` at each end).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// A sphere.
    Sphere {
        /// Radius (mm).
        radius: f64,
    },
    /// A box of these edge lengths.
    Box {
        /// Edge lengths (mm).
        size: [f64; 3],
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius (mm).
        radius: f64,
        /// Length (mm).
        length: f64,
    },
    /// A capsule along z: a segment of this length swept by a sphere of this radius.
    Capsule {
        /// Radius (mm).
        radius: f64,
        /// Length of the segment (mm).
        length: f64,
    },
}

impl ShapeSpec {
    /// Checks every size: finite, radii and edges in (0, 10⁵] mm, lengths in [0, 10⁵] mm
    /// (a cylinder's in (0, 10⁵]). The error names the field under `at`.
    pub fn check(&self, at: &str) -> Result<()> {
        let positive = |v: f64, field: &str| -> Result<()> {
            num(v, &format!("{at}.{field}"), MAX_SHAPE_MM)?;
            if v > 0.0 {
                Ok(())
            } else {
                Err(Error::model(
                    format!("{at}.{field}"),
                    format!("must be a positive number of mm, got {}", shown(v)),
                ))
            }
        };
        match self {
            ShapeSpec::Sphere { radius } => positive(*radius, "sphere.radius"),
            ShapeSpec::Box { size } => {
                for (i, v) in size.iter().enumerate() {
                    positive(*v, &format!("box.size[{i}]"))?;
                }
                Ok(())
            }
            ShapeSpec::Cylinder { radius, length } => {
                positive(*radius, "cylinder.radius")?;
                positive(*length, "cylinder.length")
            }
            ShapeSpec::Capsule { radius, length } => {
                positive(*radius, "capsule.radius")?;
                num(*length, &format!("{at}.capsule.length"), MAX_SHAPE_MM)?;
                if *length < 0.0 {
                    return Err(Error::model(
                        format!("{at}.capsule.length"),
                        format!("must be a number of mm ≥ 0, got {}", shown(*length)),
                    ));
                }
                Ok(())
            }
        }
    }
}

/// One collision element of a link: a primitive placed in the link's frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CollisionSpec {
    /// Placement in the link's frame.
    #[serde(default, skip_serializing_if = "OriginSpec::is_identity")]
    pub origin: OriginSpec,
    /// Its shape.
    pub shape: ShapeSpec,
}

impl CollisionSpec {
    /// A capsule of radius `radius` (mm) from `from` to `to` (mm, the link's frame); a sphere
    /// where the two points meet.
    #[must_use]
    pub fn segment(from: DVec3, to: DVec3, radius: f64) -> CollisionSpec {
        let d = to - from;
        let length = d.length();
        if length < 1e-6 {
            return CollisionSpec {
                origin: OriginSpec::of(&Rigid {
                    rot: DMat3::IDENTITY,
                    pos: from,
                }),
                shape: ShapeSpec::Sphere { radius },
            };
        }
        let place = Rigid {
            rot: align_z(d / length),
            pos: 0.5 * (from + to),
        };
        CollisionSpec {
            origin: OriginSpec::of(&place),
            shape: ShapeSpec::Capsule { radius, length },
        }
    }

    /// Checks the placement and the shape; errors under `at`.
    pub fn check(&self, at: &str) -> Result<()> {
        self.origin.transform(&format!("{at}.origin"))?;
        self.shape.check(at)
    }
}

/// The collision description of a DH model: capsules along its rows, of `radius_mm` or of the
/// radius given for the joint that moves the link (by its own name, `θ7` for every finger's
/// θ7; `base` for the base), and the base as a column `base_height_mm` high below the first
/// joint's frame. Derived from the rows when the model is built, so it follows every edit of
/// them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DhCollisionSpec {
    /// The radius of every link not named in `radii_mm` (mm).
    #[serde(default = "default_radius")]
    pub radius_mm: f64,
    /// Radii by joint name (mm).
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub radii_mm: std::collections::BTreeMap<String, f64>,
    /// The height of the base column below the first joint's frame (mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_height_mm: Option<f64>,
}

fn default_radius() -> f64 {
    DEFAULT_LINK_RADIUS_MM
}

impl DhCollisionSpec {
    /// Checks every number (radii in (0, 10⁵] mm, the base height in [0, 10⁵] mm); errors at
    /// `collision.…`.
    pub fn check(&self) -> Result<()> {
        let radius = |v: f64, at: &str| -> Result<()> {
            if v.is_finite() && v > 0.0 && v <= MAX_SHAPE_MM {
                Ok(())
            } else {
                Err(Error::model(
                    at,
                    format!(
                        "a radius must be a number of mm in (0, {MAX_SHAPE_MM:.0e}], got {}",
                        shown(v)
                    ),
                ))
            }
        };
        radius(self.radius_mm, "collision.radius_mm")?;
        for (name, v) in &self.radii_mm {
            radius(*v, &format!("collision.radii_mm.{name}"))?;
        }
        if let Some(h) = self.base_height_mm {
            if !(h.is_finite() && (0.0..=MAX_SHAPE_MM).contains(&h)) {
                return Err(Error::model(
                    "collision.base_height_mm",
                    format!(
                        "must be a number of mm in [0, {MAX_SHAPE_MM:.0e}], got {}",
                        shown(h)
                    ),
                ));
            }
        }
        Ok(())
    }
}
