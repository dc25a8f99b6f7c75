//! The general JSON form of a model ([`TreeSpec`]): joints as URDF writes them (an origin,
//! then a rotation about or a translation along an arbitrary axis), a base pose, each finger's
//! mount and end transforms, and what its fingertip frame is. `graspik model --urdf` writes it;
//! [`HandArm::from_json`] reads it.
//!
//! Building a [`HandArm`] brings every joint to the form of eq. (1). A URDF joint is
//! `O·R(a, q)` with `R(a, q) = C·Rz(q)·Cᵀ` for any rotation `C` taking z to the axis `a`, so a
//! chain `B·O1·R(a1,q1)·O2·R(a2,q2)···E` regroups as
//! `(B·O1·C1)·Rz(q1)·(C1ᵀ·O2·C2)·Rz(q2)···(Cnᵀ·E)`: joint frames whose z axis is the joint's
//! axis, each motion followed by a constant transform. Translations (prismatic joints) regroup
//! the same way with `Tz(q)`. The products are taken in `f64` and rounded once.

use glam::{DMat3, DQuat, DVec3};
use serde::{Deserialize, Serialize};

use super::links::{check_links, CollisionSpec};
use super::model::{
    check_sizes, num, Contact, Finger, HandArm, Joint, JointKind, Link, ModelSpec, Parts,
    MAX_ANGLE_DEG, MAX_LENGTH_MM,
};
use super::pose::Pose;
use crate::error::{Error, Result};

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
        // R10 = sin y cos p, R00 = cos y cos p.
        let pitch = (-m.x_axis.z).clamp(-1.0, 1.0).asin();
        let (roll, yaw) = if m.x_axis.z.abs() < 1.0 - 1e-12 {
            (m.y_axis.z.atan2(m.z_axis.z), m.x_axis.y.atan2(m.x_axis.x))
        } else {
            // Gimbal lock: only roll − yaw (or roll + yaw) is defined; put it all in roll.
            ((-m.z_axis.y).atan2(m.y_axis.y), 0.0)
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

/// Objects where the general form documents objects and arrays where it documents arrays, so
/// that the error names the field (`arm: expected an array, got a number`).
fn require_shape(v: &serde_json::Value) -> Result<()> {
    use crate::json::{expect_object as object, expect_objects as objects};
    let joints = |items: &[serde_json::Value], at: &str| -> Result<()> {
        for (i, j) in items.iter().enumerate() {
            object(j.get("origin"), &format!("{at}[{i}].origin"))?;
        }
        Ok(())
    };
    object(v.get("base"), "base")?;
    joints(objects(v.get("arm"), "arm")?, "arm")?;
    for (k, f) in objects(v.get("fingers"), "fingers")?.iter().enumerate() {
        let at = format!("fingers[{k}]");
        object(f.get("mount"), &format!("{at}.mount"))?;
        object(f.get("end"), &format!("{at}.end"))?;
        joints(
            objects(f.get("joints"), &format!("{at}.joints"))?,
            &format!("{at}.joints"),
        )?;
    }
    objects(v.get("links"), "links")?;
    Ok(())
}

/// Parses the general form from a strict JSON value.
pub(crate) fn from_value(v: serde_json::Value) -> Result<HandArm> {
    require_shape(&v)?;
    let spec: TreeSpec = serde_json::from_value(v).map_err(|e| Error::Json {
        at: String::new(),
        reason: format!(
            "{e} (a DH model has a \"wrist\"; a general model has joints with \"axis\")"
        ),
    })?;
    spec.build()
}

/// A checked joint: its axis (unit), origin, kind and range (radians or mm).
struct Checked {
    joint: Joint,
    origin: Rigid,
    axis: DVec3,
}

impl AxisJointSpec {
    fn check(&self, at: &str, default_name: String) -> Result<Checked> {
        let axis = DVec3::from(self.axis);
        for (i, v) in self.axis.iter().enumerate() {
            num(*v, &format!("{at}.axis[{i}]"), MAX_LENGTH_MM)?;
        }
        let Some(unit) = axis.try_normalize().filter(|_| axis.length() > 1e-9) else {
            return Err(Error::model(format!("{at}.axis"), "the axis is zero"));
        };
        let (limit, unit_name) = match self.kind {
            JointKind::Revolute => (MAX_ANGLE_DEG, "°"),
            JointKind::Prismatic => (MAX_LENGTH_MM, " mm"),
        };
        let lo = num(self.min, &format!("{at}.min"), limit)?;
        let hi = num(self.max, &format!("{at}.max"), limit)?;
        if self.min > self.max {
            return Err(Error::model(
                format!("{at}.min"),
                format!(
                    "min {}{unit_name} is greater than max {}{unit_name}",
                    self.min, self.max
                ),
            ));
        }
        let (min, max) = (self.kind.from_unit(lo), self.kind.from_unit(hi));
        Ok(Checked {
            joint: Joint {
                name: if self.name.is_empty() {
                    default_name
                } else {
                    self.name.clone()
                },
                dh: None,
                link: Link {
                    kind: self.kind,
                    offset: 0.0,
                    fixed: Pose::IDENTITY,
                },
                min,
                max,
                is_virtual: self.is_virtual,
            },
            origin: self.origin.transform(&format!("{at}.origin"))?,
            axis: unit,
        })
    }
}

impl TreeSpec {
    /// Validates and converts to the solver's model (radians inside).
    pub fn build(&self) -> Result<HandArm> {
        let finger_joints: Vec<usize> = self.fingers.iter().map(|f| f.joints.len()).collect();
        check_sizes(self.arm.len(), &finger_joints)?;
        let dof = self.arm.len() + finger_joints.iter().sum::<usize>();
        if dof == 0 {
            return Err(Error::model("arm", "the model has no joint to move"));
        }
        let base = self.base.transform("base")?;
        let mut names: Vec<String> = Vec::with_capacity(dof);
        let mut seen = std::collections::HashMap::new();
        let mut named = |name: &str, at: &str| -> Result<()> {
            if let Some(first) = seen.insert(name.to_string(), at.to_string()) {
                return Err(Error::model(
                    format!("{at}.name"),
                    format!("joint name \"{name}\" is also the name of {first}"),
                ));
            }
            names.push(name.to_string());
            Ok(())
        };

        // The arm: F0 = B·O1·C1, then each joint's constant part Cjᵀ·O(j+1)·C(j+1).
        let mut arm: Vec<Joint> = Vec::with_capacity(self.arm.len());
        let mut pending = base;
        let mut frame0 = base;
        for (j, s) in self.arm.iter().enumerate() {
            let at = format!("arm[{j}]");
            let c = s.check(&at, format!("θ{}", j + 1))?;
            named(&c.joint.name, &at)?;
            let align = align_z(c.axis);
            let frame = pending.mul(&c.origin).mul(&Rigid::rotation(align));
            match arm.last_mut() {
                Some(prev) => prev.link.fixed = frame.to_pose(),
                None => frame0 = frame,
            }
            arm.push(c.joint);
            pending = Rigid::rotation(align.transpose());
        }
        // With no arm joints the fingers' mounts are relative to the base frame F0 = B.
        let hand = if arm.is_empty() {
            Rigid::IDENTITY
        } else {
            pending
        };
        let a = arm.len();

        let mut fingers = Vec::with_capacity(self.fingers.len());
        for (k, f) in self.fingers.iter().enumerate() {
            let at = format!("fingers[{k}]");
            let mut pending = hand.mul(&f.mount.transform(&format!("{at}.mount"))?);
            let mut mount: Option<Pose> = None;
            let mut joints: Vec<Joint> = Vec::with_capacity(f.joints.len());
            for (i, s) in f.joints.iter().enumerate() {
                let jat = format!("{at}.joints[{i}]");
                let c = s.check(&jat, format!("θ{}", a + i + 1))?;
                named(&c.joint.name, &jat)?;
                let align = align_z(c.axis);
                let frame = pending.mul(&c.origin).mul(&Rigid::rotation(align));
                match joints.last_mut() {
                    Some(prev) => prev.link.fixed = frame.to_pose(),
                    None => mount = Some(frame.to_pose()),
                }
                joints.push(c.joint);
                pending = Rigid::rotation(align.transpose());
            }
            let end = pending.mul(&f.end.transform(&format!("{at}.end"))?);
            match joints.last_mut() {
                Some(last) => last.link.fixed = end.to_pose(),
                None => mount = Some(end.to_pose()),
            }
            let contact = match f.contact {
                ContactSpec::TipFrame => Contact::TipFrame,
                ContactSpec::Sphere { radius } => {
                    let r = num(
                        radius,
                        &format!("{at}.contact.sphere.radius"),
                        MAX_LENGTH_MM,
                    )?;
                    if r <= 0.0 {
                        return Err(Error::model(
                            format!("{at}.contact.sphere.radius"),
                            format!("a contact sphere needs a positive radius, got {radius}"),
                        ));
                    }
                    Contact::Sphere { radius: r }
                }
            };
            fingers.push(Finger {
                name: if f.name.is_empty() {
                    format!("finger {}", k + 1)
                } else {
                    f.name.clone()
                },
                mount: mount.expect("set above"),
                mount_offset: 0.0,
                wrist_offset: 0.0,
                joints,
                tip: f.tip.clone(),
                contact,
            });
        }
        if !self.joint_names.is_empty() {
            if self.joint_names.len() != names.len() {
                return Err(Error::model(
                    "joint_names",
                    format!(
                        "{} names for {} joints",
                        self.joint_names.len(),
                        names.len()
                    ),
                ));
            }
            if let Some(i) = (0..names.len()).find(|&i| self.joint_names[i] != names[i]) {
                return Err(Error::model(
                    format!("joint_names[{i}]"),
                    format!(
                        "\"{}\" but joint {i} of the joint vector is \"{}\"",
                        self.joint_names[i], names[i]
                    ),
                ));
            }
        }
        if !self.tips.is_empty() {
            let tips: Vec<&str> = self.fingers.iter().map(|f| f.tip.as_str()).collect();
            if self
                .tips
                .iter()
                .map(String::as_str)
                .ne(tips.iter().copied())
            {
                return Err(Error::model(
                    "tips",
                    format!("{:?} but the fingers' tips are {tips:?}", self.tips),
                ));
            }
        }
        let sizes: Vec<usize> = fingers.iter().map(|f: &Finger| f.joints.len()).collect();
        check_links(&self.links, &sizes, a)?;
        Ok(HandArm::assemble(Parts {
            name: self.name.clone(),
            base: frame0.to_pose(),
            arm,
            fingers,
            names,
            spec: ModelSpec::Tree(self.clone()),
        }))
    }
}
