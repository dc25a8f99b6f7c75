//! The hand-arm tree (Section II-A): K fingers sharing the first A arm joints, the last arm
//! joint θA carrying every finger through its own constant transform (eq. 16).
//!
//! Every joint is stored in the form of eq. (1): a motion about (revolute) or along
//! (prismatic) the z axis of the joint's frame, then a constant transform to the next joint's
//! frame. A DH row is that with the constant part `Tz(d)·Tx(a)·Rx(α)`; a URDF joint (origin,
//! then a motion about an arbitrary axis) is brought to it by choosing each joint's frame with
//! z along its axis ([`super::tree`]). The solver only ever sees joint frames whose z axis is
//! the joint's axis.
//!
//! Internally lengths are millimetres and angles radians (`f32`). The JSON forms
//! ([`HandArmSpec`], DH; [`TreeSpec`], general) use millimetres and degrees.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::pose::Pose;
use super::tree::TreeSpec;
use crate::error::{Error, Result};

/// One Denavit–Hartenberg row, eq. (1): `T = Rz(θ + θ₀)·Tz(d)·Tx(a)·Rx(α)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DhRow {
    /// Twist α (radians).
    pub alpha: f32,
    /// Link length a (mm).
    pub a: f32,
    /// Link offset d (mm).
    pub d: f32,
    /// Constant offset θ₀ added to the joint value (radians).
    pub theta_offset: f32,
}

impl DhRow {
    /// The part of eq. (1) after the joint rotation: `Tz(d)·Tx(a)·Rx(α)`.
    #[must_use]
    pub fn fixed(&self) -> Pose {
        Pose::new(Pose::rot_x(self.alpha), Vec3::new(self.a, 0.0, self.d))
    }

    /// Eq. (1) for joint value `theta` (radians): `Rz(θ + θ₀)·Tz(d)·Tx(a)·Rx(α)`; the same
    /// arithmetic as the forward kinematics ([`Link::transform`]).
    #[must_use]
    pub fn transform(&self, theta: f32) -> Pose {
        self.link().transform(theta)
    }

    fn link(&self) -> Link {
        Link {
            kind: JointKind::Revolute,
            offset: self.theta_offset,
            fixed: self.fixed(),
        }
    }
}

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

/// One link of the forward kinematics in the form of eq. (1): the joint's motion along the z
/// axis of its frame by `q + offset`, then the constant transform `fixed` to the next frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// Rotation or translation.
    pub kind: JointKind,
    /// Constant offset added to the joint value (θ₀ of a DH row).
    pub offset: f32,
    /// The constant transform after the motion.
    pub fixed: Pose,
}

impl Link {
    /// Eq. (1): `Rz(q + offset)·fixed` (revolute) or `Tz(q + offset)·fixed` (prismatic), the
    /// transform from a joint's frame to the next for joint value `q`. Every frame of the
    /// forward kinematics is a product of these.
    #[inline]
    #[must_use]
    pub fn transform(&self, q: f32) -> Pose {
        self.kind.then(q + self.offset, &self.fixed)
    }
}

/// A joint: how it moves, the constant transform after it and its range `[min, max]`
/// (radians or mm; a revolute range may exceed 2π).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Display name, e.g. `θ7` or a URDF joint's name.
    pub name: String,
    /// The joint's DH row, for a model given in DH form.
    pub dh: Option<DhRow>,
    /// Its link: how it moves (`link.kind`) and the constant part after it (identity for the
    /// last arm joint, whose constant part differs per finger: [`Finger::mount`]).
    pub link: Link,
    /// Lower limit (radians or mm).
    pub min: f32,
    /// Upper limit (radians or mm).
    pub max: f32,
    /// A virtual joint of a fingertip contact (Section II-B): the contact point on the
    /// fingertip sphere or the roll about its normal, not a motor.
    pub is_virtual: bool,
}

impl Joint {
    /// Middle of the range (radians): the fingers' start value (Section IV-A).
    #[must_use]
    pub fn mid(&self) -> f32 {
        0.5 * (self.min + self.max)
    }
}

/// Where a fingertip's target frame sits on the finger.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Contact {
    /// The target is the tip frame itself (a tip link without a contact sphere).
    TipFrame,
    /// A contact frame on a fingertip sphere of this radius (mm): the last three joints of
    /// the finger are virtual, picking the point on the sphere and the roll about the normal;
    /// the tip frame's z axis is the sphere's outward normal there.
    Sphere {
        /// Radius (mm).
        radius: f32,
    },
}

/// One finger: the constant transform after the last arm joint, the offset δk of eq. (16),
/// and its own joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Finger {
    /// Display name.
    pub name: String,
    /// The constant transform from the last arm joint's motion to this finger's first joint
    /// frame (its fingertip frame if it has no joints): for a DH model, this finger's row for
    /// θA, `Tz(d)·Tx(a)·Rx(α)`. With no arm joints, from the base frame.
    pub mount: Pose,
    /// θ₀ of that DH row (radians; 0 for a general model).
    pub mount_offset: f32,
    /// δk of eq. (16) (radians): finger k sees the last arm joint as `θA + δk`.
    pub wrist_offset: f32,
    /// The finger's own joints θ(A+1) … θN, the last one's frame being the fingertip frame.
    pub joints: Vec<Joint>,
    /// The URDF link whose frame (or contact sphere) is the fingertip, if imported.
    pub tip: String,
    /// What the fingertip frame is.
    pub contact: Contact,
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

/// The whole tree: the arm joints θ1 … θA (θA one physical joint carrying every finger
/// through its own constant transform) and the fingers.
///
/// Built only from a validated [`HandArmSpec`] or [`TreeSpec`] (JSON, URDF or
/// [`crate::presets`]), so every instance is usable: K ≥ 1, every number finite, every
/// `min ≤ max`, at least one joint.
#[derive(Clone, Debug, PartialEq)]
pub struct HandArm {
    name: String,
    /// Frame F0 of the first arm joint in the base frame (identity for a DH model); with no
    /// arm joints, the frame the fingers are mounted on.
    base: Pose,
    arm: Vec<Joint>,
    fingers: Vec<Finger>,
    spec: ModelSpec,
    /// Eq. (1) of every arm joint but the last, prepared once.
    links_arm: Vec<Link>,
    /// The same for each finger: its θA link (kind of θA, constant part [`Finger::mount`])
    /// first, then its joints.
    links_fingers: Vec<Vec<Link>>,
    /// Index tables, so that no lookup inside an iteration scans the fingers: the limits, kind
    /// and name of every joint-vector entry, each finger's first entry, and `(finger, joint)`
    /// of each finger entry.
    lo: Vec<f32>,
    hi: Vec<f32>,
    kinds: Vec<JointKind>,
    virtuals: Vec<bool>,
    names: Vec<String>,
    starts: Vec<usize>,
    owner: Vec<(usize, usize)>,
}

/// The frames of one configuration: everything the solver and the renderer need.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TreeFrames {
    /// Frames F0 … F(A−1) (base first). `arm[j]`'s z axis is the axis of arm joint j (0-based),
    /// so the last one is the axis of θA. With no arm joints, the one frame the fingers are
    /// mounted on.
    pub arm: Vec<Pose>,
    /// For each finger, frames F(A)k … F(N)k: `fingers[k][i]`'s z axis is the axis of the
    /// finger's joint i (0-based) and the last one is the fingertip frame.
    pub fingers: Vec<Vec<Pose>>,
}

impl TreeFrames {
    /// Frame `f`: `arm[index]`, or `fingers[finger][index]`.
    #[must_use]
    pub fn frame(&self, f: &super::tree::FrameRef) -> &Pose {
        match f.finger {
            None => &self.arm[f.index],
            Some(k) => &self.fingers[k][f.index],
        }
    }

    /// The fingertip frame of finger `k`.
    #[must_use]
    pub fn tip(&self, k: usize) -> &Pose {
        self.fingers[k]
            .last()
            .expect("every finger has its mount frame")
    }
}

/// What [`HandArm::assemble`] needs: the joints in the form of eq. (1).
pub(crate) struct Parts {
    pub name: String,
    pub base: Pose,
    /// Every arm joint, θA last (its `link.fixed` unused: the fingers' mounts replace it).
    pub arm: Vec<Joint>,
    pub fingers: Vec<Finger>,
    /// The name of every joint-vector entry.
    pub names: Vec<String>,
    pub spec: ModelSpec,
}

impl HandArm {
    /// Builds the index tables of a validated model.
    pub(crate) fn assemble(parts: Parts) -> HandArm {
        let Parts {
            name,
            base,
            arm,
            fingers,
            names,
            spec,
        } = parts;
        let a = arm.len();
        let links_arm = arm
            .iter()
            .take(a.saturating_sub(1))
            .map(|j| j.link)
            .collect();
        let wrist_kind = arm.last().map_or(JointKind::Revolute, |j| j.link.kind);
        let links_fingers = fingers
            .iter()
            .map(|f| {
                std::iter::once(Link {
                    kind: wrist_kind,
                    offset: f.mount_offset,
                    fixed: f.mount,
                })
                .chain(f.joints.iter().map(|j| j.link))
                .collect()
            })
            .collect();
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        let (mut kinds, mut virtuals) = (Vec::new(), Vec::new());
        for j in &arm {
            lo.push(j.min);
            hi.push(j.max);
            kinds.push(j.link.kind);
            virtuals.push(j.is_virtual);
        }
        let (mut starts, mut owner) = (Vec::with_capacity(fingers.len()), Vec::new());
        for (k, f) in fingers.iter().enumerate() {
            starts.push(lo.len());
            for (j, jt) in f.joints.iter().enumerate() {
                lo.push(jt.min);
                hi.push(jt.max);
                kinds.push(jt.link.kind);
                virtuals.push(jt.is_virtual);
                owner.push((k, j));
            }
        }
        debug_assert_eq!(names.len(), lo.len());
        HandArm {
            name,
            base,
            arm,
            fingers,
            spec,
            links_arm,
            links_fingers,
            lo,
            hi,
            kinds,
            virtuals,
            names,
            starts,
            owner,
        }
    }

    /// Display name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Arm joints θ1 … θA, shared by all fingers (θA last).
    #[must_use]
    pub fn arm(&self) -> &[Joint] {
        &self.arm
    }

    /// The fingers (K ≥ 1).
    #[must_use]
    pub fn fingers(&self) -> &[Finger] {
        &self.fingers
    }

    /// Frame F0 of the first arm joint (the fingers' mounting frame when the arm has no joints)
    /// in the base frame.
    #[must_use]
    pub fn base(&self) -> &Pose {
        &self.base
    }

    /// A, the number of arm joints (θA included; 0 for a hand on a fixed base).
    #[must_use]
    pub fn arm_dof(&self) -> usize {
        self.arm.len()
    }

    /// K, the number of fingers.
    #[must_use]
    pub fn finger_count(&self) -> usize {
        self.fingers.len()
    }

    /// Length of the joint vector: A + Σ Fk (34 for the RX90 + MA-I).
    #[must_use]
    pub fn dof(&self) -> usize {
        self.lo.len()
    }

    /// Index in the joint vector of finger `k`'s first joint.
    #[must_use]
    pub fn finger_start(&self, k: usize) -> usize {
        self.starts[k]
    }

    /// Range `(min, max)` of joint-vector entry `i` (radians or mm), θA in finger 1's
    /// convention.
    #[must_use]
    #[inline]
    pub fn limits(&self, i: usize) -> (f32, f32) {
        (self.lo[i], self.hi[i])
    }

    /// Whether joint-vector entry `i` rotates or translates.
    #[must_use]
    #[inline]
    pub fn kind(&self, i: usize) -> JointKind {
        self.kinds[i]
    }

    /// Whether joint-vector entry `i` is a virtual joint of a fingertip contact.
    #[must_use]
    pub fn is_virtual(&self, i: usize) -> bool {
        self.virtuals[i]
    }

    /// `(finger, joint within finger)` of joint-vector entry `i ≥ A`.
    #[must_use]
    pub fn finger_joint(&self, i: usize) -> (usize, usize) {
        self.owner[i - self.arm_dof()]
    }

    /// Name of joint-vector entry `i`.
    #[must_use]
    pub fn joint_name(&self, i: usize) -> String {
        self.names[i].clone()
    }

    /// The names of the whole joint vector, in its order.
    #[must_use]
    pub fn joint_names(&self) -> &[String] {
        &self.names
    }

    /// A joint vector in the interfaces' units: degrees for a revolute joint, mm for a
    /// prismatic one.
    #[must_use]
    pub fn to_units(&self, q: &[f32]) -> Vec<f32> {
        q.iter()
            .zip(&self.kinds)
            .map(|(&v, k)| k.to_unit(v))
            .collect()
    }

    /// The inverse of [`HandArm::to_units`]: degrees (revolute) or mm (prismatic) to the
    /// solver's radians and mm. Extra entries (a wrong length) are converted as angles.
    #[must_use]
    pub fn from_units(&self, v: &[f32]) -> Vec<f32> {
        v.iter()
            .enumerate()
            .map(|(i, &x)| self.kinds.get(i).map_or(x.to_radians(), |k| k.from_unit(x)))
            .collect()
    }

    /// One joint-vector value in the interfaces' units (degrees or mm).
    #[must_use]
    pub fn to_unit(&self, i: usize, v: f32) -> f32 {
        self.kinds[i].to_unit(v)
    }

    /// The middle of every range: arm and fingers at mid-range.
    #[must_use]
    pub fn mid_configuration(&self) -> Vec<f32> {
        (0..self.dof())
            .map(|i| {
                let (lo, hi) = self.limits(i);
                0.5 * (lo + hi)
            })
            .collect()
    }

    /// Checks a joint vector: right length, finite, inside the limits (with `slack` radians,
    /// or mm for a prismatic joint).
    pub fn check_joints(&self, q: &[f32], slack: f32) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::joints(
                "joints",
                format!("expected {} values, got {}", self.dof(), q.len()),
            ));
        }
        for (i, &v) in q.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::joints(
                    format!("joints[{i}]"),
                    format!("{} is {v}", self.joint_name(i)),
                ));
            }
            let (lo, hi) = self.limits(i);
            if v < lo - slack || v > hi + slack {
                let text = match self.kind(i) {
                    JointKind::Revolute => format!(
                        "{} = {:.3}° is outside its range [{:.3}°, {:.3}°]",
                        self.joint_name(i),
                        v.to_degrees(),
                        lo.to_degrees(),
                        hi.to_degrees()
                    ),
                    JointKind::Prismatic => format!(
                        "{} = {v:.3} mm is outside its range [{lo:.3} mm, {hi:.3} mm]",
                        self.joint_name(i),
                    ),
                };
                return Err(Error::joints(format!("joints[{i}]"), text));
            }
        }
        Ok(())
    }

    /// Forward kinematics of every frame into `out` (reusing its storage).
    ///
    /// `q` must have [`HandArm::dof`] entries (radians or mm, θA in finger 1's convention).
    pub fn forward_into(&self, q: &[f32], out: &mut TreeFrames) {
        debug_assert_eq!(q.len(), self.dof());
        self.arm_forward_into(q, &mut out.arm);
        out.fingers.resize_with(self.fingers.len(), Vec::new);
        for k in 0..self.fingers.len() {
            self.finger_forward_into(q, k, &out.arm, &mut out.fingers[k]);
        }
    }

    /// Forward kinematics of the arm's frames F0 … F(A−1) only (`q`'s first A − 1 entries are
    /// read), into `out`.
    pub fn arm_forward_into(&self, q: &[f32], out: &mut Vec<Pose>) {
        out.clear();
        out.push(self.base);
        for (j, link) in self.links_arm.iter().enumerate() {
            let next = out[j].mul(&link.transform(q[j]));
            out.push(next);
        }
    }

    /// The frame every finger is carried by: `F(A−1)` moved by θA (`Rz(θA)` or `Tz(θA)`, θA
    /// in finger 1's convention), or the base frame when the arm has no joints.
    #[must_use]
    pub fn hand_frame(&self, arm: &[Pose], q: &[f32]) -> Pose {
        let a = self.arm_dof();
        if a == 0 {
            return arm[0];
        }
        arm[a - 1].mul(&self.arm[a - 1].link.kind.then(q[a - 1], &Pose::IDENTITY))
    }

    /// Forward kinematics of finger `k`'s frames only, given the arm frames.
    pub fn finger_forward_into(&self, q: &[f32], k: usize, arm: &[Pose], out: &mut Vec<Pose>) {
        let finger = &self.fingers[k];
        let links = &self.links_fingers[k];
        let a = self.arm_dof();
        out.clear();
        if a == 0 {
            out.push(arm[0].mul(&links[0].fixed));
        } else {
            // Eq. (16): finger k sees the last arm joint as θA + δk.
            out.push(arm[a - 1].mul(&links[0].transform(q[a - 1] + finger.wrist_offset)));
        }
        let start = self.starts[k];
        for (j, link) in links[1..].iter().enumerate() {
            let next = out[j].mul(&link.transform(q[start + j]));
            out.push(next);
        }
    }

    /// Forward kinematics of every frame.
    #[must_use]
    pub fn forward(&self, q: &[f32]) -> TreeFrames {
        let mut out = TreeFrames::default();
        self.forward_into(q, &mut out);
        out
    }

    /// The K fingertip frames of configuration `q`.
    #[must_use]
    pub fn fingertips(&self, q: &[f32]) -> Vec<Pose> {
        let frames = self.forward(q);
        (0..self.fingers.len()).map(|k| *frames.tip(k)).collect()
    }

    /// The JSON form of this model (mm, degrees), exactly as it was read.
    #[must_use]
    pub fn to_spec(&self) -> &ModelSpec {
        &self.spec
    }

    /// The model as pretty JSON (mm, degrees).
    #[must_use]
    pub fn to_json(&self) -> String {
        crate::json::to_pretty(&self.spec)
    }

    /// Parses and validates a JSON model (mm, degrees), in DH form (with `"wrist"`) or in the
    /// general form (joints with `"origin"` and `"axis"`, as `graspik model --urdf` writes).
    /// Errors name the field: a duplicated key, an array where an object is documented, a
    /// value out of range.
    pub fn from_json(text: &str) -> Result<HandArm> {
        let v = crate::json::parse_strict(text)?;
        if v.get("wrist").is_none() && v.is_object() {
            return super::tree::from_value(v);
        }
        require_shape(&v)?;
        let spec: HandArmSpec = serde_json::from_value(v).map_err(|e| Error::Json {
            at: String::new(),
            reason: e.to_string(),
        })?;
        spec.build()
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
    pub links: Vec<super::tree::LinkSpec>,
    /// The collision description along the rows (radii per joint, the base column), used
    /// when `links` gives no geometry.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collision: Option<super::links::DhCollisionSpec>,
}

/// Objects where the format documents objects (serde alone would read an array by field
/// order: `"wrist": [90, 100, 5]` as α, a, d).
fn require_shape(v: &serde_json::Value) -> Result<()> {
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

/// The most joints a model may have in all, and per chain: bounds on the work of one
/// iteration (DLS solves a dof × dof system).
pub const MAX_DOF: usize = 256;
/// See [`MAX_DOF`].
pub const MAX_FINGERS: usize = 32;
/// See [`MAX_DOF`].
pub const MAX_CHAIN_JOINTS: usize = 64;

pub(crate) const MAX_LENGTH_MM: f64 = 1.0e6;
pub(crate) const MAX_ANGLE_DEG: f64 = 7200.0;

pub(crate) fn num(v: f64, at: &str, limit: f64) -> Result<f32> {
    if !v.is_finite() {
        return Err(Error::model(at, format!("{v} is not a finite number")));
    }
    if v.abs() > limit {
        return Err(Error::model(
            at,
            format!("{v} is out of the accepted range ±{limit}"),
        ));
    }
    Ok(v as f32)
}

fn range(min: f64, max: f64, at: &str) -> Result<(f32, f32)> {
    let lo = num(min, &format!("{at}.min"), MAX_ANGLE_DEG)?;
    let hi = num(max, &format!("{at}.max"), MAX_ANGLE_DEG)?;
    if min > max {
        return Err(Error::model(
            format!("{at}.min"),
            format!("min {min}° is greater than max {max}°"),
        ));
    }
    Ok((lo.to_radians(), hi.to_radians()))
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

/// The bounds on a model's size: at least one finger and at most [`MAX_FINGERS`], at most
/// [`MAX_CHAIN_JOINTS`] arm joints (θA included) and joints a finger, at most [`MAX_DOF`] in all.
pub(crate) fn check_sizes(arm_dof: usize, finger_joints: &[usize]) -> Result<()> {
    if finger_joints.is_empty() {
        return Err(Error::model("fingers", "a hand needs at least one finger"));
    }
    if finger_joints.len() > MAX_FINGERS {
        return Err(Error::model(
            "fingers",
            format!("at most {MAX_FINGERS} fingers, got {}", finger_joints.len()),
        ));
    }
    if arm_dof > MAX_CHAIN_JOINTS {
        return Err(Error::model(
            "arm",
            format!("at most {MAX_CHAIN_JOINTS} arm joints (θA included), got {arm_dof}"),
        ));
    }
    if let Some(k) = finger_joints.iter().position(|&n| n > MAX_CHAIN_JOINTS) {
        return Err(Error::model(
            format!("fingers[{k}].joints"),
            format!(
                "at most {MAX_CHAIN_JOINTS} joints a finger, got {}",
                finger_joints[k]
            ),
        ));
    }
    let dof = arm_dof + finger_joints.iter().sum::<usize>();
    if dof > MAX_DOF {
        return Err(Error::model(
            "fingers",
            format!("at most {MAX_DOF} joints in all, got {dof}"),
        ));
    }
    Ok(())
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
        Ok(HandArm::assemble(Parts {
            name: self.name.clone(),
            base: Pose::IDENTITY,
            arm,
            fingers,
            names,
            spec: ModelSpec::Dh(self.clone()),
        }))
    }
}
