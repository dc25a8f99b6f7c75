//! The hand-arm tree (Section II-A): K fingers sharing the first A arm joints, every joint a
//! Denavit–Hartenberg row, the last arm joint with one DH row per finger (eq. 16).
//!
//! Internally lengths are millimetres and angles radians (`f32`). The JSON form
//! ([`HandArmSpec`]) uses millimetres and degrees, as the paper's appendix.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::pose::Pose;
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
    /// arithmetic as the forward kinematics ([`DhLink::transform`]).
    #[must_use]
    pub fn transform(&self, theta: f32) -> Pose {
        DhLink::new(self).transform(theta)
    }
}

/// A DH row prepared for the forward kinematics: its offset θ₀ and its constant part
/// `Tz(d)·Tx(a)·Rx(α)`, computed once per model.
#[derive(Clone, Copy, Debug, PartialEq)]
struct DhLink {
    theta_offset: f32,
    fixed: Pose,
}

impl DhLink {
    fn new(row: &DhRow) -> DhLink {
        DhLink {
            theta_offset: row.theta_offset,
            fixed: row.fixed(),
        }
    }

    /// Eq. (1), standard DH: `T = Rz(θ + θ₀)·Tz(d)·Tx(a)·Rx(α)`, the transform from a joint's
    /// frame to the next for joint value `theta` (radians). Every frame of the forward
    /// kinematics is a product of these.
    #[inline]
    fn transform(&self, theta: f32) -> Pose {
        Pose::rz_then(theta + self.theta_offset, &self.fixed)
    }
}

/// A revolute joint: its DH row and its range `[min, max]` (radians; may exceed 2π).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Display name, e.g. `θ7`.
    pub name: String,
    /// The joint's DH row.
    pub dh: DhRow,
    /// Lower limit (radians).
    pub min: f32,
    /// Upper limit (radians).
    pub max: f32,
}

impl Joint {
    /// Middle of the range (radians): the fingers' start value (Section IV-A).
    #[must_use]
    pub fn mid(&self) -> f32 {
        0.5 * (self.min + self.max)
    }
}

/// One finger: its DH row for the last arm joint, the offset δk of eq. (16), and its own joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Finger {
    /// Display name.
    pub name: String,
    /// This finger's DH row for the last arm joint θA (the hand's mounting folded in).
    pub wrist: DhRow,
    /// δk of eq. (16) (radians): finger k sees the last arm joint as `θA + δk`.
    pub wrist_offset: f32,
    /// The finger's own joints θ(A+1) … θN, the last one's frame being the fingertip frame.
    pub joints: Vec<Joint>,
}

/// The whole tree: the shared arm joints θ1 … θ(A−1), the last arm joint θA (one physical
/// joint whose DH row differs per finger) and the fingers.
///
/// Built only from a validated [`HandArmSpec`] (JSON or [`crate::presets`]), so every instance
/// is usable: K ≥ 1, every finger has joints, every number finite, every `min ≤ max`.
#[derive(Clone, Debug, PartialEq)]
pub struct HandArm {
    name: String,
    arm: Vec<Joint>,
    wrist_name: String,
    wrist_min: f32,
    wrist_max: f32,
    fingers: Vec<Finger>,
    spec: HandArmSpec,
    /// Eq. (1) of every arm joint, prepared once.
    links_arm: Vec<DhLink>,
    /// The same for each finger: its θA row first, then its joints.
    links_fingers: Vec<Vec<DhLink>>,
    /// Index tables, so that no lookup inside an iteration scans the fingers: the limits of
    /// every joint-vector entry, each finger's first entry, and `(finger, joint)` of each
    /// finger entry.
    lo: Vec<f32>,
    hi: Vec<f32>,
    starts: Vec<usize>,
    owner: Vec<(usize, usize)>,
}

/// The frames of one configuration: everything the solver and the renderer need.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TreeFrames {
    /// Frames F0 … F(A−1) (base first). `arm[j]`'s z axis is the axis of arm joint j (0-based),
    /// so the last one is the axis of θA.
    pub arm: Vec<Pose>,
    /// For each finger, frames F(A)k … F(N)k: `fingers[k][i]`'s z axis is the axis of the
    /// finger's joint i (0-based) and the last one is the fingertip frame.
    pub fingers: Vec<Vec<Pose>>,
}

impl TreeFrames {
    /// The fingertip frame of finger `k`.
    #[must_use]
    pub fn tip(&self, k: usize) -> &Pose {
        self.fingers[k]
            .last()
            .expect("validated: every finger has joints")
    }
}

impl HandArm {
    /// Display name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Arm joints θ1 … θ(A−1), shared by all fingers.
    #[must_use]
    pub fn arm(&self) -> &[Joint] {
        &self.arm
    }

    /// The fingers (K ≥ 1).
    #[must_use]
    pub fn fingers(&self) -> &[Finger] {
        &self.fingers
    }

    /// A, the number of arm joints (θA included).
    #[must_use]
    pub fn arm_dof(&self) -> usize {
        self.arm.len() + 1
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

    /// Range `(min, max)` of joint-vector entry `i` (radians), θA in finger 1's convention.
    #[must_use]
    #[inline]
    pub fn limits(&self, i: usize) -> (f32, f32) {
        (self.lo[i], self.hi[i])
    }

    /// `(finger, joint within finger)` of joint-vector entry `i ≥ A`.
    #[must_use]
    pub fn finger_joint(&self, i: usize) -> (usize, usize) {
        self.owner[i - self.arm_dof()]
    }

    /// Name of joint-vector entry `i`.
    #[must_use]
    pub fn joint_name(&self, i: usize) -> String {
        let a = self.arm_dof();
        if i + 1 < a {
            return self.arm[i].name.clone();
        }
        if i + 1 == a {
            return self.wrist_name.clone();
        }
        let (k, j) = self.finger_joint(i);
        format!(
            "{} {}",
            self.fingers[k].name, self.fingers[k].joints[j].name
        )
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

    /// Checks a joint vector: right length, finite, inside the limits (with `slack` radians).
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
                return Err(Error::joints(
                    format!("joints[{i}]"),
                    format!(
                        "{} = {:.3}° is outside its range [{:.3}°, {:.3}°]",
                        self.joint_name(i),
                        v.to_degrees(),
                        lo.to_degrees(),
                        hi.to_degrees()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Forward kinematics of every frame into `out` (reusing its storage).
    ///
    /// `q` must have [`HandArm::dof`] entries (radians, θA in finger 1's convention).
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
        out.push(Pose::IDENTITY);
        for (j, link) in self.links_arm.iter().enumerate() {
            let next = out[j].mul(&link.transform(q[j]));
            out.push(next);
        }
    }

    /// Forward kinematics of finger `k`'s frames only, given the arm frames.
    pub fn finger_forward_into(&self, q: &[f32], k: usize, arm: &[Pose], out: &mut Vec<Pose>) {
        let finger = &self.fingers[k];
        let links = &self.links_fingers[k];
        let a = self.arm_dof();
        out.clear();
        // Eq. (16): finger k sees the last arm joint as θA + δk.
        out.push(arm[a - 1].mul(&links[0].transform(q[a - 1] + finger.wrist_offset)));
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
    pub fn to_spec(&self) -> &HandArmSpec {
        &self.spec
    }

    /// The model as pretty JSON (mm, degrees).
    #[must_use]
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.spec).expect("plain data serialises")
    }

    /// Parses and validates a JSON model (mm, degrees). Errors name the field: a duplicated
    /// key, an array where an object is documented, a value out of range.
    pub fn from_json(text: &str) -> Result<HandArm> {
        let v = crate::json::parse_strict(text)?;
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
}

/// Objects where the format documents objects (serde alone would read an array by field
/// order: `"wrist": [90, 100, 5]` as α, a, d).
fn require_shape(v: &serde_json::Value) -> Result<()> {
    use crate::json::kind;
    let object = |v: Option<&serde_json::Value>, at: &str| -> Result<()> {
        match v {
            Some(serde_json::Value::Object(_)) | None => Ok(()),
            other => Err(Error::model(
                at,
                format!("expected an object, got {}", kind(other)),
            )),
        }
    };
    let objects = |v: Option<&serde_json::Value>, at: &str| -> Result<()> {
        match v {
            Some(serde_json::Value::Array(items)) => items
                .iter()
                .enumerate()
                .try_for_each(|(i, x)| object(Some(x), &format!("{at}[{i}]"))),
            None => Ok(()),
            other => Err(Error::model(
                at,
                format!("expected an array, got {}", kind(other)),
            )),
        }
    };
    if !v.is_object() {
        return Err(Error::model(
            "",
            format!("a model is a JSON object, got {}", kind(Some(v))),
        ));
    }
    objects(v.get("arm"), "arm")?;
    object(v.get("wrist"), "wrist")?;
    objects(v.get("fingers"), "fingers")?;
    if let Some(serde_json::Value::Array(fingers)) = v.get("fingers") {
        for (k, f) in fingers.iter().enumerate() {
            object(f.get("wrist"), &format!("fingers[{k}].wrist"))?;
            objects(f.get("joints"), &format!("fingers[{k}].joints"))?;
        }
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

const MAX_LENGTH_MM: f64 = 1.0e6;
const MAX_ANGLE_DEG: f64 = 7200.0;

fn num(v: f64, at: &str, limit: f64) -> Result<f32> {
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
        Ok(Joint {
            name: if self.name.is_empty() {
                default_name
            } else {
                self.name.clone()
            },
            dh: DhSpec {
                alpha: self.alpha,
                a: self.a,
                d: self.d,
                theta: self.theta,
            }
            .build(at)?,
            min,
            max,
        })
    }
}

impl HandArmSpec {
    /// Validates and converts to the solver's model (radians inside).
    pub fn build(&self) -> Result<HandArm> {
        if self.fingers.is_empty() {
            return Err(Error::model("fingers", "a hand needs at least one finger"));
        }
        if self.fingers.len() > MAX_FINGERS {
            return Err(Error::model(
                "fingers",
                format!("at most {MAX_FINGERS} fingers, got {}", self.fingers.len()),
            ));
        }
        if self.arm.len() + 1 > MAX_CHAIN_JOINTS {
            return Err(Error::model(
                "arm",
                format!(
                    "at most {} arm joints, got {}",
                    MAX_CHAIN_JOINTS - 1,
                    self.arm.len()
                ),
            ));
        }
        for (k, f) in self.fingers.iter().enumerate() {
            if f.joints.len() > MAX_CHAIN_JOINTS {
                return Err(Error::model(
                    format!("fingers[{k}].joints"),
                    format!(
                        "at most {MAX_CHAIN_JOINTS} joints a finger, got {}",
                        f.joints.len()
                    ),
                ));
            }
        }
        let dof = self.arm.len() + 1 + self.fingers.iter().map(|f| f.joints.len()).sum::<usize>();
        if dof > MAX_DOF {
            return Err(Error::model(
                "fingers",
                format!("at most {MAX_DOF} joints in all, got {dof}"),
            ));
        }
        let arm = self
            .arm
            .iter()
            .enumerate()
            .map(|(j, s)| s.build(&format!("arm[{j}]"), format!("θ{}", j + 1)))
            .collect::<Result<Vec<_>>>()?;
        let (wrist_min, wrist_max) = range(self.wrist.min, self.wrist.max, "wrist")?;
        let a = arm.len() + 1;
        let mut fingers = Vec::with_capacity(self.fingers.len());
        for (k, f) in self.fingers.iter().enumerate() {
            let at = format!("fingers[{k}]");
            if f.joints.is_empty() {
                return Err(Error::model(
                    format!("{at}.joints"),
                    "a finger needs at least one joint (its last frame is the fingertip)",
                ));
            }
            let joints = f
                .joints
                .iter()
                .enumerate()
                .map(|(j, s)| s.build(&format!("{at}.joints[{j}]"), format!("θ{}", a + j + 1)))
                .collect::<Result<Vec<_>>>()?;
            fingers.push(Finger {
                name: if f.name.is_empty() {
                    format!("finger {}", k + 1)
                } else {
                    f.name.clone()
                },
                wrist: f.wrist.build(&format!("{at}.wrist"))?,
                wrist_offset: num(f.wrist_offset, &format!("{at}.wrist_offset"), MAX_ANGLE_DEG)?
                    .to_radians(),
                joints,
            });
        }
        let links_arm = arm.iter().map(|j| DhLink::new(&j.dh)).collect();
        let links_fingers = fingers
            .iter()
            .map(|f| {
                std::iter::once(DhLink::new(&f.wrist))
                    .chain(f.joints.iter().map(|j| DhLink::new(&j.dh)))
                    .collect()
            })
            .collect();
        let (mut lo, mut hi): (Vec<f32>, Vec<f32>) = arm.iter().map(|j| (j.min, j.max)).unzip();
        lo.push(wrist_min);
        hi.push(wrist_max);
        let (mut starts, mut owner) = (Vec::with_capacity(fingers.len()), Vec::new());
        for (k, f) in fingers.iter().enumerate() {
            starts.push(lo.len());
            for (j, jt) in f.joints.iter().enumerate() {
                lo.push(jt.min);
                hi.push(jt.max);
                owner.push((k, j));
            }
        }
        Ok(HandArm {
            links_arm,
            links_fingers,
            lo,
            hi,
            starts,
            owner,
            name: self.name.clone(),
            arm,
            wrist_name: if self.wrist.name.is_empty() {
                format!("θ{a}")
            } else {
                self.wrist.name.clone()
            },
            wrist_min,
            wrist_max,
            fingers,
            spec: self.clone(),
        })
    }
}
