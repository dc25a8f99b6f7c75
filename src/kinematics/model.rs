//! The hand-arm tree (Section II-A): K fingers sharing the first A arm joints, the last arm
//! joint θA carrying every finger through its own constant transform (eq. 16).
//!
//! Every joint is stored in the form of eq. (1): a motion about (revolute) or along
//! (prismatic) the z axis of the joint's frame, then a constant transform to the next joint's
//! frame. A DH row is that with the constant part `Tz(d)·Tx(a)·Rx(α)`; a URDF joint (origin,
//! then a motion about an arbitrary axis) is brought to it by choosing each joint's frame with
//! z along its axis (`tree.rs`). The solver only ever sees joint frames whose z axis is
//! the joint's axis.
//!
//! Internally lengths are millimetres and angles radians (`f32`). The JSON forms
//! ([`super::HandArmSpec`], DH; [`super::TreeSpec`], general; `spec.rs`) use millimetres and
//! degrees; `tree.rs` builds this model from either.

use glam::Vec3;

use super::palm_data::PalmCache;
use super::pose::Pose;
use super::spec::{FrameRef, JointKind, ModelSpec};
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

    pub(super) fn link(&self) -> Link {
        Link {
            kind: JointKind::Revolute,
            offset: self.theta_offset,
            fixed: self.fixed(),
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
    /// The rigid-palm certificate's bounds, computed on first use.
    palm: PalmCache,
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
    pub fn frame(&self, f: &FrameRef) -> &Pose {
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
            palm: PalmCache::default(),
        }
    }

    pub(crate) fn palm_cache(&self) -> &PalmCache {
        &self.palm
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
}
