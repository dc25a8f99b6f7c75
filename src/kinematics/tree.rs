//! Reading and checking the JSON forms of a model (`spec.rs`) into a [`HandArm`]:
//! [`HandArm::from_json`], [`HandArmSpec::build`] (the DH form) and [`TreeSpec::build`] (the
//! general form: joints as URDF writes them, an origin, then a rotation about or a translation
//! along an arbitrary axis; `graspik model --urdf` writes it).
//!
//! Building a [`HandArm`] brings every joint to the form of eq. (1). A URDF joint is
//! `O·R(a, q)` with `R(a, q) = C·Rz(q)·Cᵀ` for any rotation `C` taking z to the axis `a`, so a
//! chain `B·O1·R(a1,q1)·O2·R(a2,q2)···E` regroups as
//! `(B·O1·C1)·Rz(q1)·(C1ᵀ·O2·C2)·Rz(q2)···(Cnᵀ·E)`: joint frames whose z axis is the joint's
//! axis, each motion followed by a constant transform. Translations (prismatic joints) regroup
//! the same way with `Tz(q)`. The products are taken in `f64` and rounded once.

use glam::DVec3;

use super::limits::{check_sizes, num, range, MAX_ANGLE_DEG, MAX_LENGTH_MM};
use super::links::check_links;
use super::model::{Contact, DhRow, Finger, HandArm, Joint, Link, Parts};
use super::pose::Pose;
use super::spec::{
    align_z, AxisJointSpec, ContactSpec, DhSpec, HandArmSpec, JointKind, JointSpec, ModelSpec,
    Rigid, TreeSpec,
};
use crate::error::{Error, Result};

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

/// Parses the general form from `text`, already read as the strict JSON value `v`.
pub(crate) fn from_value(v: serde_json::Value, text: &str) -> Result<HandArm> {
    require_shape(&v)?;
    let spec: TreeSpec = typed(
        text,
        " (a DH model has a \"wrist\"; a general model has joints with \"axis\")",
    )?;
    spec.build()
}

/// `text` read as `T`; an error names the field's path and its line and column
/// (`arm[2].alpha at line 7 column 18: invalid type: string "1", expected f64`).
fn typed<T: serde::de::DeserializeOwned>(text: &str, hint: &str) -> Result<T> {
    let mut de = serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let place = format!("line {} column {}", inner.line(), inner.column());
        let message = inner.to_string();
        let reason = message
            .strip_suffix(&format!(" at {place}"))
            .unwrap_or(&message);
        Error::Json {
            at: if path == "." {
                place
            } else {
                format!("{path} ({place})")
            },
            reason: format!("{}{hint}", crate::error::echo_quoted(reason)),
        }
    })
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
                            format!(
                                "a contact sphere needs a positive radius, got {}",
                                crate::error::shown(radius)
                            ),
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
        HandArm::assemble(Parts {
            name: self.name.clone(),
            base: frame0.to_pose(),
            arm,
            fingers,
            names,
            spec: ModelSpec::Tree(self.clone()),
        })
        .within_reach()
    }
}

impl HandArm {
    /// Parses and validates a JSON model (mm, degrees), in DH form (with `"wrist"`) or in the
    /// general form (joints with `"origin"` and `"axis"`, as `graspik model --urdf` writes).
    /// Errors name the field: a duplicated key, an array where an object is documented, a
    /// value out of range.
    pub fn from_json(text: &str) -> Result<HandArm> {
        let v = crate::json::parse_strict(text)?;
        if v.get("wrist").is_none() && v.is_object() {
            return from_value(v, text);
        }
        require_dh_shape(&v)?;
        let spec: HandArmSpec = typed(text, "")?;
        spec.build()
    }
}

/// Objects where the format documents objects (serde alone would read an array by field
/// order: `"wrist": [90, 100, 5]` as α, a, d).
fn require_dh_shape(v: &serde_json::Value) -> Result<()> {
    use crate::json::{expect_object, expect_objects, kind};
    if !v.is_object() {
        return Err(Error::model(
            "",
            format!("a model is a JSON object, got {}", kind(Some(v))),
        ));
    }
    expect_objects(v.get("arm"), "arm")?;
    expect_object(v.get("wrist"), "wrist")?;
    for (k, f) in expect_objects(v.get("fingers"), "fingers")?
        .iter()
        .enumerate()
    {
        expect_object(f.get("wrist"), &format!("fingers[{k}].wrist"))?;
        expect_objects(f.get("joints"), &format!("fingers[{k}].joints"))?;
    }
    Ok(())
}

impl DhSpec {
    fn build(&self, at: &str) -> Result<DhRow> {
        Ok(DhRow {
            alpha: num(self.alpha, &format!("{at}.alpha"), MAX_ANGLE_DEG)?.to_radians(),
            a: num(self.a, &format!("{at}.a"), MAX_LENGTH_MM)?,
            d: num(self.d, &format!("{at}.d"), MAX_LENGTH_MM)?,
            theta_offset: num(self.theta, &format!("{at}.theta"), MAX_ANGLE_DEG)?.to_radians(),
        })
    }
}

impl JointSpec {
    fn build(&self, at: &str, default_name: String) -> Result<Joint> {
        let (min, max) = range(self.min, self.max, at)?;
        let dh = DhSpec {
            alpha: self.alpha,
            a: self.a,
            d: self.d,
            theta: self.theta,
        }
        .build(at)?;
        Ok(Joint {
            name: if self.name.is_empty() {
                default_name
            } else {
                self.name.clone()
            },
            dh: Some(dh),
            link: dh.link(),
            min,
            max,
            is_virtual: false,
        })
    }
}

/// The paper's virtual joints: the last three of every finger of a DH model (Section II-B).
const DH_VIRTUAL_JOINTS: usize = 3;

impl HandArmSpec {
    /// Validates and converts to the solver's model (radians inside).
    pub fn build(&self) -> Result<HandArm> {
        check_sizes(
            self.arm.len() + 1,
            &self
                .fingers
                .iter()
                .map(|f| f.joints.len())
                .collect::<Vec<_>>(),
        )?;
        let mut arm = self
            .arm
            .iter()
            .enumerate()
            .map(|(j, s)| s.build(&format!("arm[{j}]"), format!("θ{}", j + 1)))
            .collect::<Result<Vec<_>>>()?;
        let (wrist_min, wrist_max) = range(self.wrist.min, self.wrist.max, "wrist")?;
        let a = arm.len() + 1;
        arm.push(Joint {
            name: if self.wrist.name.is_empty() {
                format!("θ{a}")
            } else {
                self.wrist.name.clone()
            },
            dh: None,
            link: Link {
                kind: JointKind::Revolute,
                offset: 0.0,
                fixed: Pose::IDENTITY,
            },
            min: wrist_min,
            max: wrist_max,
            is_virtual: false,
        });
        let mut names: Vec<String> = arm.iter().map(|j| j.name.clone()).collect();
        let mut fingers = Vec::with_capacity(self.fingers.len());
        for (k, f) in self.fingers.iter().enumerate() {
            let at = format!("fingers[{k}]");
            if f.joints.is_empty() {
                return Err(Error::model(
                    format!("{at}.joints"),
                    "a finger needs at least one joint (its last frame is the fingertip)",
                ));
            }
            let n = f.joints.len();
            let joints = f
                .joints
                .iter()
                .enumerate()
                .map(|(j, s)| {
                    let mut joint =
                        s.build(&format!("{at}.joints[{j}]"), format!("θ{}", a + j + 1))?;
                    joint.is_virtual = j + DH_VIRTUAL_JOINTS >= n;
                    Ok(joint)
                })
                .collect::<Result<Vec<_>>>()?;
            let wrist = f.wrist.build(&format!("{at}.wrist"))?;
            let name = if f.name.is_empty() {
                format!("finger {}", k + 1)
            } else {
                f.name.clone()
            };
            names.extend(joints.iter().map(|j| format!("{name} {}", j.name)));
            let last = joints.last().and_then(|j| j.dh).expect("checked above");
            let contact = if n >= DH_VIRTUAL_JOINTS && last.a == 0.0 && last.d > 0.0 {
                Contact::Sphere { radius: last.d }
            } else {
                Contact::TipFrame
            };
            fingers.push(Finger {
                name,
                mount: wrist.fixed(),
                mount_offset: wrist.theta_offset,
                wrist_offset: num(f.wrist_offset, &format!("{at}.wrist_offset"), MAX_ANGLE_DEG)?
                    .to_radians(),
                joints,
                tip: String::new(),
                contact,
            });
        }
        let sizes: Vec<usize> = fingers.iter().map(|f| f.joints.len()).collect();
        super::links::check_links(&self.links, &sizes, a)?;
        if let Some(c) = &self.collision {
            c.check()?;
        }
        HandArm::assemble(Parts {
            name: self.name.clone(),
            base: Pose::IDENTITY,
            arm,
            fingers,
            names,
            spec: ModelSpec::Dh(self.clone()),
        })
        .within_reach()
    }
}
