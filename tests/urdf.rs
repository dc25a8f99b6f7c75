//! URDF import (`graspik::kinematics::urdf`) against an independent reading of the URDF text:
//! a small XML scanner and an `f64` forward kinematics written here (origins, axes, Rodrigues
//! rotations, metres to mm), never the importer's code. The real UR5 and Allegro descriptions
//! alone and mounted, fingertip contact spheres and solves on them, malformed inputs, the range
//! of continuous joints, the JSON round trip, and an arm on a prismatic rail.

#![cfg(all(feature = "urdf", not(target_arch = "wasm32")))]

use std::collections::{BTreeSet, HashMap};
use std::panic::{catch_unwind, AssertUnwindSafe};

use glam::{DMat3, DVec3};
use graspik::experiment::random_configuration;
use graspik::kinematics::urdf::{from_urdf, from_urdf_mounted, Mount, UrdfOptions};
use graspik::kinematics::{Contact, JointKind, TreeSpec};
use graspik::solver::sampling::SplitMix64;
use graspik::{Error, Grasp, HandArm, Method, Pose, Start};

const UR5: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/ur5/ur5.urdf"));
const ALLEGRO: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/allegro_hand_right/allegro_hand_description_right.urdf"
));
const ALLEGRO_TIPS: [&str; 4] = [
    "link_3.0_tip",
    "link_7.0_tip",
    "link_11.0_tip",
    "link_15.0_tip",
];

/// Fingertip position tolerance against the reference (mm).
const POS_TOL_MM: f64 = 1e-3;
/// Fingertip rotation tolerance against the reference (rad).
const ROT_TOL_RAD: f64 = 1e-5;
/// Random configurations per forward-kinematics comparison.
const SAMPLES: usize = 1000;

// ---------------------------------------------------------------------------------------------
// An independent URDF reader: string scanning, just enough for joints and collision spheres.

/// `text` without its `<!-- … -->` comments.
fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find("<!--") {
        out.push_str(&rest[..i]);
        rest = rest[i..].find("-->").map_or("", |j| &rest[i + j + 3..]);
    }
    out.push_str(rest);
    out
}

/// Every `<tag …>` element of `text`: its opening tag and its contents up to `</tag>` (empty for
/// `<tag …/>`). Elements of one name are not nested in the descriptions read here.
fn elements<'a>(text: &'a str, tag: &str) -> Vec<(&'a str, &'a str)> {
    let open = format!("<{tag}");
    let close = format!("</{tag}>");
    let mut out = Vec::new();
    let mut at = 0;
    while let Some(i) = text[at..].find(&open) {
        let start = at + i;
        let after = start + open.len();
        if !text[after..]
            .chars()
            .next()
            .is_some_and(|c| c.is_whitespace() || c == '>' || c == '/')
        {
            at = after; // `<jointfoo`, not `<joint`
            continue;
        }
        let end = after + text[after..].find('>').expect("an opening tag ends");
        let head = &text[start..=end];
        if head.ends_with("/>") {
            out.push((head, ""));
            at = end + 1;
        } else {
            let stop = end + 1 + text[end + 1..].find(&close).expect("the element is closed");
            out.push((head, &text[end + 1..stop]));
            at = stop + close.len();
        }
    }
    out
}

/// The value of attribute `name` of the opening tag `head`.
fn attribute(head: &str, name: &str) -> Option<String> {
    let key = format!("{name}=");
    let mut at = 0;
    while let Some(i) = head[at..].find(&key) {
        let start = at + i;
        at = start + key.len();
        if !head[..start].ends_with(char::is_whitespace) {
            continue; // `xyz=` inside `rpyxyz=`
        }
        let rest = &head[at..];
        let quote = rest.chars().next()?;
        let len = rest[1..].find(quote)?;
        return Some(rest[1..1 + len].to_string());
    }
    None
}

/// Attribute `attr` of the first `<tag>` element in `body`.
fn child_attribute(body: &str, tag: &str, attr: &str) -> Option<String> {
    elements(body, tag)
        .first()
        .and_then(|(head, _)| attribute(head, attr))
}

/// Three numbers.
fn vector(text: &str) -> DVec3 {
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|s| s.parse().unwrap_or_else(|_| panic!("not a number: {s:?}")))
        .collect();
    assert_eq!(v.len(), 3, "three numbers in {text:?}");
    DVec3::new(v[0], v[1], v[2])
}

/// A URDF joint as read here (metres, radians).
#[derive(Clone, Debug)]
struct RefJoint {
    name: String,
    kind: String,
    parent: String,
    child: String,
    xyz: DVec3,
    rpy: DVec3,
    axis: DVec3,
}

/// A URDF robot as read here.
struct RefRobot {
    name: String,
    joints: Vec<RefJoint>,
    /// The description without comments, for the links.
    text: String,
}

impl RefRobot {
    fn read(text: &str) -> RefRobot {
        let text = strip_comments(text);
        let name = attribute(elements(&text, "robot")[0].0, "name").expect("a robot name");
        let joints = elements(&text, "joint")
            .into_iter()
            // A `<joint>` without a type is a transmission's reference, not a joint.
            .filter_map(|(head, body)| {
                let kind = attribute(head, "type")?;
                let origin = |a: &str| {
                    child_attribute(body, "origin", a).map_or(DVec3::ZERO, |s| vector(&s))
                };
                Some(RefJoint {
                    name: attribute(head, "name").expect("a joint name"),
                    kind,
                    parent: child_attribute(body, "parent", "link").expect("a parent link"),
                    child: child_attribute(body, "child", "link").expect("a child link"),
                    xyz: origin("xyz"),
                    rpy: origin("rpy"),
                    axis: child_attribute(body, "axis", "xyz").map_or(DVec3::X, |s| vector(&s)),
                })
            })
            .collect();
        RefRobot { name, joints, text }
    }

    fn has_joint(&self, name: &str) -> bool {
        self.joints.iter().any(|j| j.name == name)
    }

    fn link_names(&self) -> Vec<String> {
        elements(&self.text, "link")
            .iter()
            .map(|(head, _)| attribute(head, "name").expect("a link name"))
            .collect()
    }

    fn has_link(&self, name: &str) -> bool {
        self.link_names().iter().any(|l| l == name)
    }

    /// The one link that is no joint's child.
    fn root(&self) -> String {
        let roots: Vec<String> = self
            .link_names()
            .into_iter()
            .filter(|l| !self.joints.iter().any(|j| &j.child == l))
            .collect();
        assert_eq!(
            roots.len(),
            1,
            "{}: one root link, got {roots:?}",
            self.name
        );
        roots[0].clone()
    }

    /// The joints from `from` down to `link`, `from`'s first.
    fn chain(&self, from: &str, link: &str) -> Vec<&RefJoint> {
        let mut out = Vec::new();
        let mut at = link.to_string();
        while at != from {
            let j = self
                .joints
                .iter()
                .find(|j| j.child == at)
                .unwrap_or_else(|| {
                    panic!("{}: link \"{link}\" is not below \"{from}\"", self.name)
                });
            out.push(j);
            at = j.parent.clone();
        }
        out.reverse();
        out
    }

    /// The names of the moving joints from `from` down to `link`.
    fn moving_chain(&self, from: &str, link: &str) -> Vec<String> {
        self.chain(from, link)
            .into_iter()
            .filter(|j| j.kind != "fixed")
            .map(|j| j.name.clone())
            .collect()
    }

    /// The frame of `link` in `from`'s frame: the product of `T(origin)·Motion(axis, q)` down the
    /// chain, `value` giving each moving joint's value (radians, or mm).
    fn pose(&self, from: &str, link: &str, value: &dyn Fn(&str) -> f64) -> Tf {
        self.chain(from, link).iter().fold(Tf::IDENTITY, |t, j| {
            let origin = Tf {
                r: rpy_matrix(j.rpy),
                p: j.xyz * 1000.0,
            };
            let q = if j.kind == "fixed" {
                0.0
            } else {
                value(&j.name)
            };
            t.mul(&origin).mul(&motion(j, q))
        })
    }

    /// The centre (mm, link frame) and radius (mm) of `link`'s first collision sphere.
    fn sphere(&self, link: &str) -> Option<(DVec3, f64)> {
        let (_, body) = elements(&self.text, "link")
            .into_iter()
            .find(|(head, _)| attribute(head, "name").as_deref() == Some(link))?;
        elements(body, "collision").into_iter().find_map(|(_, c)| {
            let radius: f64 = child_attribute(c, "sphere", "radius")?.parse().ok()?;
            let centre = child_attribute(c, "origin", "xyz").map_or(DVec3::ZERO, |s| vector(&s));
            Some((centre * 1000.0, radius * 1000.0))
        })
    }
}

// ---------------------------------------------------------------------------------------------
// f64 rigid transforms, written out.

#[derive(Clone, Copy, Debug)]
struct Tf {
    r: DMat3,
    /// mm
    p: DVec3,
}

impl Tf {
    const IDENTITY: Tf = Tf {
        r: DMat3::IDENTITY,
        p: DVec3::ZERO,
    };

    fn mul(&self, o: &Tf) -> Tf {
        Tf {
            r: self.r * o.r,
            p: self.r * o.p + self.p,
        }
    }

    /// URDF's origin: translation `xyz_mm`, then fixed-axis roll, pitch, yaw (radians).
    fn origin(xyz_mm: [f64; 3], rpy: [f64; 3]) -> Tf {
        Tf {
            r: rpy_matrix(DVec3::from(rpy)),
            p: DVec3::from(xyz_mm),
        }
    }
}

/// `Rz(yaw)·Ry(pitch)·Rx(roll)`, entry by entry.
fn rpy_matrix(rpy: DVec3) -> DMat3 {
    let (sr, cr) = rpy.x.sin_cos();
    let (sp, cp) = rpy.y.sin_cos();
    let (sy, cy) = rpy.z.sin_cos();
    DMat3::from_cols(
        DVec3::new(cy * cp, sy * cp, -sp),
        DVec3::new(cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr),
        DVec3::new(cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr),
    )
}

/// Rodrigues: the rotation by `angle` about the unit vector `k`, `c·I + s·[k]× + (1 − c)·k·kᵀ`.
fn rodrigues(k: DVec3, angle: f64) -> DMat3 {
    let (s, c) = angle.sin_cos();
    let col = |e: DVec3| e * c + k.cross(e) * s + k * (k.dot(e) * (1.0 - c));
    DMat3::from_cols(col(DVec3::X), col(DVec3::Y), col(DVec3::Z))
}

/// A joint's motion for value `q` (radians, or mm along the axis).
fn motion(j: &RefJoint, q: f64) -> Tf {
    let axis = j.axis.normalize();
    match j.kind.as_str() {
        "revolute" | "continuous" => Tf {
            r: rodrigues(axis, q),
            p: DVec3::ZERO,
        },
        "prismatic" => Tf {
            r: DMat3::IDENTITY,
            p: axis * q,
        },
        "fixed" => Tf::IDENTITY,
        other => panic!("joint \"{}\": type {other} is not read here", j.name),
    }
}

/// Position (mm) and rotation (rad, the angle of `R_modelᵀ·R_ref`) errors of a model pose
/// against a reference frame, in f64.
fn pose_error(model: &Pose, reference: &Tf) -> (f64, f64) {
    let p = model.pos.as_dvec3();
    let m = model.rot.as_dmat3().transpose() * reference.r;
    // sin θ · axis from the skew part, cos θ from the trace: accurate near zero.
    let v = DVec3::new(
        m.y_axis.z - m.z_axis.y,
        m.z_axis.x - m.x_axis.z,
        m.x_axis.y - m.y_axis.x,
    ) * 0.5;
    let cos = 0.5 * (m.x_axis.x + m.y_axis.y + m.z_axis.z - 1.0);
    ((p - reference.p).length(), v.length().atan2(cos))
}

/// The angle between two directions (rad).
fn angle_between(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

// ---------------------------------------------------------------------------------------------
// The reference model: one robot, or an arm with a hand mounted on one of its links.

enum Reference {
    /// A robot from a root link (its own root, or the one the import chose).
    Alone(RefRobot, String),
    Mounted {
        arm: RefRobot,
        hand: RefRobot,
        link: String,
        mount: Tf,
    },
}

impl Reference {
    fn alone(text: &str) -> Reference {
        let robot = RefRobot::read(text);
        let root = robot.root();
        Reference::Alone(robot, root)
    }

    fn rooted(text: &str, root: &str) -> Reference {
        Reference::Alone(RefRobot::read(text), root.to_string())
    }

    fn mounted(arm: &str, hand: &str, mount: &Mount) -> Reference {
        Reference::Mounted {
            arm: RefRobot::read(arm),
            hand: RefRobot::read(hand),
            link: mount.link.clone(),
            mount: Tf::origin(mount.xyz_mm, mount.rpy_deg.map(f64::to_radians)),
        }
    }

    /// The model's name of a hand joint: its own, or `<hand>/<name>` when the arm has one of
    /// that name.
    fn hand_joint_name(arm: &RefRobot, hand: &RefRobot, name: &str) -> String {
        if arm.has_joint(name) {
            format!("{}/{name}", hand.name)
        } else {
            name.to_string()
        }
    }

    /// Where tip link `tip` (the model's name) is: in the hand (with its own name) or the arm.
    fn locate<'r>(&'r self, tip: &str) -> (&'r RefRobot, String, bool) {
        match self {
            Reference::Alone(r, _) => (r, tip.to_string(), false),
            Reference::Mounted { arm, hand, .. } => {
                let prefix = format!("{}/", hand.name);
                match tip.strip_prefix(&prefix) {
                    Some(own) if arm.has_link(own) && hand.has_link(own) => {
                        (hand, own.to_string(), true)
                    }
                    _ if hand.has_link(tip) && !arm.has_link(tip) => (hand, tip.to_string(), true),
                    _ => (arm, tip.to_string(), false),
                }
            }
        }
    }

    /// The world frame of tip link `tip` (the model's name) for joint values by the model's
    /// joint names.
    fn tip(&self, tip: &str, q: &HashMap<String, f64>) -> Tf {
        let value = |name: &str| -> f64 {
            *q.get(name).unwrap_or_else(|| {
                panic!("the model has no joint \"{name}\" on the chain to \"{tip}\"")
            })
        };
        match self {
            Reference::Alone(r, root) => r.pose(root, tip, &value),
            Reference::Mounted {
                arm,
                hand,
                link,
                mount,
            } => {
                let to_mount = arm.pose(&arm.root(), link, &value);
                let (robot, own, in_hand) = self.locate(tip);
                if !in_hand {
                    return robot.pose(&arm.root(), &own, &value);
                }
                let hand_value = |n: &str| value(&Self::hand_joint_name(arm, hand, n));
                to_mount
                    .mul(mount)
                    .mul(&hand.pose(&hand.root(), &own, &hand_value))
            }
        }
    }

    /// The model's names of the moving joints from the root to tip link `tip`, root first.
    fn chain_names(&self, tip: &str) -> Vec<String> {
        match self {
            Reference::Alone(r, root) => r.moving_chain(root, tip),
            Reference::Mounted {
                arm, hand, link, ..
            } => {
                let (_, own, in_hand) = self.locate(tip);
                if !in_hand {
                    return arm.moving_chain(&arm.root(), &own);
                }
                let mut names = arm.moving_chain(&arm.root(), link);
                names.extend(
                    hand.moving_chain(&hand.root(), &own)
                        .iter()
                        .map(|n| Self::hand_joint_name(arm, hand, n)),
                );
                names
            }
        }
    }

    /// The collision sphere of tip link `tip` (the model's name).
    fn sphere(&self, tip: &str) -> Option<(DVec3, f64)> {
        let (robot, own, _) = self.locate(tip);
        robot.sphere(&own)
    }
}

// ---------------------------------------------------------------------------------------------
// Helpers.

fn options_without_spheres() -> UrdfOptions {
    UrdfOptions {
        contact_spheres: false,
        ..UrdfOptions::default()
    }
}

fn wrist_mount() -> Mount {
    Mount {
        link: "ee_link".into(),
        xyz_mm: [0.0, 0.0, 0.0],
        rpy_deg: [0.0, 90.0, 0.0],
    }
}

fn build(spec: &TreeSpec) -> HandArm {
    spec.build().expect("the imported spec builds")
}

/// The real joints' values of `q` by name (radians, or mm).
fn joint_values(model: &HandArm, q: &[f32]) -> HashMap<String, f64> {
    (0..model.dof())
        .filter(|&i| !model.is_virtual(i))
        .map(|i| (model.joint_names()[i].clone(), f64::from(q[i])))
        .collect()
}

/// The model's real joints for finger `k`, in joint-vector order: the arm's, then its own.
fn real_chain(model: &HandArm, k: usize) -> Vec<String> {
    let own = model.finger_start(k)..model.finger_start(k) + model.fingers()[k].joints.len();
    (0..model.arm_dof())
        .chain(own)
        .filter(|&i| !model.is_virtual(i))
        .map(|i| model.joint_names()[i].clone())
        .collect()
}

/// Checks that each finger's real joints are the moving URDF joints from the root to its tip,
/// in order, and that `n` random configurations put every fingertip where the reference puts
/// the tip link (within [`POS_TOL_MM`], [`ROT_TOL_RAD`]). Returns the worst errors.
fn check_fk(
    label: &str,
    model: &HandArm,
    reference: &Reference,
    seed: u64,
    n: usize,
) -> (f64, f64) {
    for (k, f) in model.fingers().iter().enumerate() {
        assert_eq!(
            real_chain(model, k),
            reference.chain_names(&f.tip),
            "{label}: finger {k} (tip \"{}\"): the arm's and its own real joints must be the URDF chain's moving joints",
            f.tip
        );
    }
    let mut rng = SplitMix64::new(seed);
    let (mut worst_mm, mut worst_rad) = (0.0f64, 0.0f64);
    let (mut where_mm, mut where_rad) = (String::new(), String::new());
    for s in 0..n {
        let q = random_configuration(model, &mut rng);
        let values = joint_values(model, &q);
        for (k, tip) in model.fingertips(&q).iter().enumerate() {
            let name = &model.fingers()[k].tip;
            let (mm, rad) = pose_error(tip, &reference.tip(name, &values));
            if mm > worst_mm {
                worst_mm = mm;
                where_mm = format!("sample {s}, tip \"{name}\", q = {q:?}");
            }
            if rad > worst_rad {
                worst_rad = rad;
                where_rad = format!("sample {s}, tip \"{name}\", q = {q:?}");
            }
        }
    }
    println!("{label}: worst fingertip error over {n} configurations: {worst_mm:.3e} mm, {worst_rad:.3e} rad");
    assert!(
        worst_mm <= POS_TOL_MM,
        "{label}: fingertip position off the reference by {worst_mm:.3e} mm at {where_mm}"
    );
    assert!(
        worst_rad <= ROT_TOL_RAD,
        "{label}: fingertip rotation off the reference by {worst_rad:.3e} rad at {where_rad}"
    );
    (worst_mm, worst_rad)
}

/// For configuration `q`: every fingertip frame lies on its tip link's collision sphere (centre
/// and radius from the reference), its z axis along the outward normal. Returns the worst radial
/// (mm) and normal (rad) errors.
fn sphere_errors(model: &HandArm, reference: &Reference, q: &[f32]) -> (f64, f64) {
    let values = joint_values(model, q);
    let mut worst = (0.0f64, 0.0f64);
    for (k, tip) in model.fingertips(q).iter().enumerate() {
        let name = &model.fingers()[k].tip;
        let (centre, radius) = reference.sphere(name).expect("the tip link has a sphere");
        let link = reference.tip(name, &values);
        let c = link.r * centre + link.p;
        let d = tip.pos.as_dvec3() - c;
        let radial = (d.length() - radius).abs();
        let normal = angle_between(tip.z_axis().as_dvec3(), d / radius);
        worst = (worst.0.max(radial), worst.1.max(normal));
    }
    worst
}

/// `options`' import of `text`, or the error; a panic fails with `case` named.
fn import(case: &str, text: &str, options: &UrdfOptions) -> graspik::Result<TreeSpec> {
    catch_unwind(AssertUnwindSafe(|| from_urdf(text, options)))
        .unwrap_or_else(|_| panic!("{case}: the importer panicked"))
}

/// Asserts that importing `text` is an `Error::Urdf` at `at` whose reason has every one of
/// `words`.
fn assert_urdf_error(case: &str, text: &str, options: &UrdfOptions, at: &str, words: &[&str]) {
    let e = match import(case, text, options) {
        Ok(spec) => panic!(
            "{case}: imported, but it must be an error (joints {:?})",
            spec.joint_names
        ),
        Err(e) => e,
    };
    let Error::Urdf { reason, .. } = &e else {
        panic!("{case}: an Error::Urdf, got {e:?}");
    };
    assert_eq!(e.at(), at, "{case}: where ({e})");
    for w in words {
        assert!(
            reason.contains(w),
            "{case}: the reason should mention {w:?}: {e}"
        );
    }
    assert!(e.to_string().starts_with("invalid URDF at "), "{case}: {e}");
}

/// A robot named `bad` of `body`.
fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="bad">{body}</robot>"#)
}

fn link(name: &str) -> String {
    format!(r#"<link name="{name}"/>"#)
}

/// A revolute joint about z, 0.1 m above its parent, limits ±1 rad, with `extra` inside.
fn revolute(name: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>{extra}</joint>"#
    )
}

/// A joint of type `kind` with no limit or axis.
fn plain_joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="0.1 0 0"/></joint>"#
    )
}

// ---------------------------------------------------------------------------------------------
// 1. Forward kinematics of the real descriptions.

/// The UR5 alone: its one fingertip is `ee_link`, the arm is joint1 … joint6, and 1,000 random
/// configurations put the tip where the independent FK puts `ee_link`.
#[test]
fn ur5_tip_matches_an_independent_fk() {
    let spec = from_urdf(UR5, &options_without_spheres()).unwrap();
    assert_eq!(spec.tips, ["ee_link"], "the UR5's default fingertip");
    let model = build(&spec);
    assert_eq!(model.dof(), 6);
    check_fk("UR5", &model, &Reference::alone(UR5), 1, SAMPLES);
}

/// The UR5 from a chosen root link (`link2`): the model starts at that link's frame, its joints
/// are joint3 … joint6, and its tip is where the reference puts `ee_link` in `link2`'s frame.
#[test]
fn ur5_from_a_chosen_root_matches_an_independent_fk() {
    let o = UrdfOptions {
        root: Some("link2".into()),
        ..options_without_spheres()
    };
    let model = build(&from_urdf(UR5, &o).unwrap());
    assert_eq!(
        model.joint_names(),
        ["joint3", "joint4", "joint5", "joint6"]
    );
    check_fk(
        "UR5 from link2",
        &model,
        &Reference::rooted(UR5, "link2"),
        11,
        SAMPLES,
    );
}

/// The Allegro hand alone: four fingers of four joints from `base_link` (no arm joints), the
/// four fixed tip links as fingertips, and 1,000 random configurations against the reference.
#[test]
fn allegro_tips_match_an_independent_fk() {
    let spec = from_urdf(ALLEGRO, &options_without_spheres()).unwrap();
    let tips: BTreeSet<&str> = spec.tips.iter().map(String::as_str).collect();
    assert_eq!(
        tips,
        BTreeSet::from(ALLEGRO_TIPS),
        "the Allegro's default fingertips"
    );
    let model = build(&spec);
    assert_eq!(
        (model.dof(), model.arm_dof(), model.finger_count()),
        (16, 0, 4)
    );
    check_fk("Allegro", &model, &Reference::alone(ALLEGRO), 2, SAMPLES);

    // Tips named in another order: the fingers (and their joints) follow it.
    let o = UrdfOptions {
        tips: vec!["link_15.0_tip".into(), "link_3.0_tip".into()],
        ..options_without_spheres()
    };
    let spec = from_urdf(ALLEGRO, &o).unwrap();
    assert_eq!(spec.tips, ["link_15.0_tip", "link_3.0_tip"]);
    let model = build(&spec);
    assert_eq!(model.fingers()[0].tip, "link_15.0_tip");
    check_fk(
        "Allegro, two tips",
        &model,
        &Reference::alone(ALLEGRO),
        2,
        SAMPLES,
    );
}

/// The Allegro mounted on the UR5's `ee_link` (pitched 90°): 6 arm joints, four fingers, and
/// 1,000 random configurations against arm FK · mount · hand FK.
#[test]
fn ur5_with_allegro_tips_match_an_independent_fk() {
    let mount = wrist_mount();
    let spec = from_urdf_mounted(UR5, ALLEGRO, &mount, &options_without_spheres()).unwrap();
    let model = build(&spec);
    assert_eq!(
        (model.dof(), model.arm_dof(), model.finger_count()),
        (22, 6, 4)
    );
    check_fk(
        "UR5 + Allegro",
        &model,
        &Reference::mounted(UR5, ALLEGRO, &mount),
        3,
        SAMPLES,
    );
}

// ---------------------------------------------------------------------------------------------
// 2. Contact spheres.

fn ur5_allegro_with_spheres() -> HandArm {
    build(&from_urdf_mounted(UR5, ALLEGRO, &wrist_mount(), &UrdfOptions::default()).unwrap())
}

/// Checks the contact fingers of `model` (tip spheres read from the URDF: `Contact::Sphere` of
/// that radius, 4 real + 3 virtual joints) and, for random configurations, that each fingertip
/// frame is on its sphere: `radius` from the centre, origin = centre + radius · z. Returns the
/// worst radial (mm) and normal (rad, z against (p − c)/r) errors.
fn check_spheres(label: &str, model: &HandArm, reference: &Reference, seed: u64) -> (f64, f64) {
    assert_eq!(model.finger_count(), 4, "{label}");
    for (k, f) in model.fingers().iter().enumerate() {
        let (_, radius) = reference.sphere(&f.tip).expect("a tip sphere in the URDF");
        assert_eq!(radius, 12.0, "{label}: the Allegro's tip spheres are 12 mm");
        assert_eq!(
            f.contact,
            Contact::Sphere {
                radius: radius as f32
            },
            "{label}: finger {k}"
        );
        assert_eq!(
            f.joints.len(),
            7,
            "{label}: finger {k}: 4 real + 3 virtual joints"
        );
        let start = model.finger_start(k);
        let virtuals: Vec<bool> = (start..start + 7).map(|i| model.is_virtual(i)).collect();
        assert_eq!(
            virtuals,
            [false, false, false, false, true, true, true],
            "{label}: finger {k}"
        );
    }
    assert!(
        (0..model.arm_dof()).all(|i| !model.is_virtual(i)),
        "{label}"
    );

    let mut rng = SplitMix64::new(seed);
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..SAMPLES {
        let q = random_configuration(model, &mut rng);
        let e = sphere_errors(model, reference, &q);
        worst = (worst.0.max(e.0), worst.1.max(e.1));
    }
    println!(
        "{label}: contact frames on the spheres: worst radial error {:.3e} mm, normal {:.3e} rad",
        worst.0, worst.1
    );
    assert!(
        worst.0 <= POS_TOL_MM,
        "{label}: a contact frame is {:.3e} mm off its sphere",
        worst.0
    );
    worst
}

/// With contact spheres (the default), each Allegro fingertip is a contact frame on its tip
/// link's 12 mm sphere, for the hand alone and mounted on the UR5: 1,000 random configurations
/// each, the frame 12 mm from the centre, z along the outward normal (p − c)/12.
///
/// The normal is compared with a direction made of two positions 12 mm apart, so an f32
/// position rounding δ turns into δ/12 rad: on the hand alone (within ~0.2 m of the origin)
/// that is far below 1e-5 rad, but ~1 m out on the UR5 the positions carry ~2e-4 mm of f32
/// rounding (the UR5 check above measures it), ~1.5e-5 rad of normal. There the normal is held
/// to the position tolerance over the radius (1e-3/12 rad).
#[test]
fn contact_frames_lie_on_the_tip_spheres() {
    let hand = build(&from_urdf(ALLEGRO, &UrdfOptions::default()).unwrap());
    let (_, normal) = check_spheres("Allegro", &hand, &Reference::alone(ALLEGRO), 4);
    assert!(
        normal <= ROT_TOL_RAD,
        "Allegro: a contact z axis is {normal:.3e} rad off the normal"
    );

    let model = ur5_allegro_with_spheres();
    let reference = Reference::mounted(UR5, ALLEGRO, &wrist_mount());
    let (_, normal) = check_spheres("UR5 + Allegro", &model, &reference, 4);
    assert!(
        normal <= POS_TOL_MM / 12.0,
        "UR5 + Allegro: a contact z axis is {normal:.3e} rad off the normal"
    );
}

/// A tip sphere off the tip link's origin (its collision `<origin>`), of another radius: the
/// contact frames lie on that sphere, for random configurations and for a solve.
#[test]
fn offset_tip_spheres_are_followed() {
    let sphere = r#"<collision><origin xyz="0.004 -0.002 0.01" rpy="0.3 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>"#;
    let hand = MINI_HAND
        .replace(
            r#"<link name="left_tip"/>"#,
            &format!(r#"<link name="left_tip">{sphere}</link>"#),
        )
        .replace(
            r#"<link name="right_tip"/>"#,
            &format!(r#"<link name="right_tip">{sphere}</link>"#),
        );
    let mount = mini_mount();
    let model =
        build(&from_urdf_mounted(MINI_ARM, &hand, &mount, &UrdfOptions::default()).unwrap());
    let reference = Reference::mounted(MINI_ARM, &hand, &mount);
    for (k, f) in model.fingers().iter().enumerate() {
        assert_eq!(f.contact, Contact::Sphere { radius: 8.0 }, "finger {k}");
        assert_eq!(f.joints.len(), 4, "finger {k}: 1 real + 3 virtual joints");
    }
    let mut rng = SplitMix64::new(12);
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..SAMPLES {
        let q = random_configuration(&model, &mut rng);
        let e = sphere_errors(&model, &reference, &q);
        worst = (worst.0.max(e.0), worst.1.max(e.1));
    }
    println!(
        "offset spheres: worst radial error {:.3e} mm, normal {:.3e} rad",
        worst.0, worst.1
    );
    assert!(
        worst.0 <= POS_TOL_MM && worst.1 <= ROT_TOL_RAD,
        "off the offset spheres: {worst:?}"
    );

    let grasp = Grasp::from_configuration(&model, &random_configuration(&model, &mut rng));
    let sol = Method::default()
        .default_config()
        .solve(&model, &grasp, Start::Sequence)
        .unwrap();
    assert!(
        sol.found,
        "not found: {:?}, F = {}",
        sol.ended, sol.objective
    );
    let (radial, normal) = sphere_errors(&model, &reference, &sol.joints);
    assert!(
        radial <= POS_TOL_MM && normal <= ROT_TOL_RAD,
        "solved contacts off the spheres: {radial:.3e} mm, {normal:.3e} rad"
    );
}

/// Solves of grasps made from random configurations (default method): found, the solved
/// contact frames on the spheres with z along the outward normal, and the FK within ε of the
/// targets.
#[test]
fn solved_contact_frames_lie_on_the_spheres_and_meet_the_targets() {
    let model = ur5_allegro_with_spheres();
    let reference = Reference::mounted(UR5, ALLEGRO, &wrist_mount());
    let config = Method::default().default_config();
    // ε = 1e-5 on the mean over 4 fingers, L = 80 mm: each finger within 80·√(4e-5) mm and
    // √(4e-5·4/π²) rad.
    let (pos_tol, rot_tol) = (
        80.0 * 4e-5f64.sqrt() + 1e-3,
        (16e-5 / (std::f64::consts::PI.powi(2))).sqrt() + 1e-5,
    );
    let mut rng = SplitMix64::new(5);
    for g in 0..4 {
        let q = random_configuration(&model, &mut rng);
        let grasp = Grasp::from_configuration(&model, &q);
        let sol = config.solve(&model, &grasp, Start::Sequence).unwrap();
        assert!(
            sol.found,
            "grasp {g}: not found ({:?}, F = {})",
            sol.ended, sol.objective
        );
        model
            .check_joints(&sol.joints, 0.0)
            .expect("inside the limits");
        let (radial, normal) = sphere_errors(&model, &reference, &sol.joints);
        assert!(
            radial <= POS_TOL_MM,
            "grasp {g}: solved contact {radial:.3e} mm off its sphere"
        );
        assert!(
            normal <= ROT_TOL_RAD,
            "grasp {g}: solved contact z {normal:.3e} rad off the normal"
        );
        for (k, (tip, target)) in model
            .fingertips(&sol.joints)
            .iter()
            .zip(grasp.targets())
            .enumerate()
        {
            let target = Tf {
                r: target.rot.as_dmat3(),
                p: target.pos.as_dvec3(),
            };
            let (mm, rad) = pose_error(tip, &target);
            assert!(
                mm <= pos_tol && rad <= rot_tol,
                "grasp {g}, finger {k}: {mm:.3e} mm, {rad:.3e} rad from the target"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Malformed descriptions.

/// A joint whose parent or child link does not exist is an error naming the joint and the link.
#[test]
fn missing_links_are_errors() {
    let o = UrdfOptions::default();
    let text = robot(&(link("base") + &link("tip") + &revolute("j1", "nowhere", "tip", "")));
    assert_urdf_error(
        "missing parent",
        &text,
        &o,
        r#"joint "j1""#,
        &["parent", "\"nowhere\"", "does not exist"],
    );
    let text = robot(&(link("base") + &revolute("j1", "base", "ghost", "")));
    assert_urdf_error(
        "missing child",
        &text,
        &o,
        r#"joint "j1""#,
        &["child", "\"ghost\"", "does not exist"],
    );
}

/// A moving joint with a zero axis is an error naming it.
#[test]
fn zero_axes_are_errors() {
    let o = UrdfOptions::default();
    for kind in ["revolute", "continuous", "prismatic"] {
        let joint = format!(
            r#"<joint name="j1" type="{kind}"><parent link="base"/><child link="tip"/><axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
        );
        let text = robot(&(link("base") + &link("tip") + &joint));
        assert_urdf_error(
            &format!("zero {kind} axis"),
            &text,
            &o,
            r#"joint "j1""#,
            &["axis is zero"],
        );
    }
}

/// A link that is the child of two joints, and a cycle of joints, are errors.
#[test]
fn loops_are_errors() {
    let o = UrdfOptions::default();
    let text = robot(
        &(link("base")
            + &link("a")
            + &link("tip")
            + &revolute("j1", "base", "a", "")
            + &revolute("j2", "a", "tip", "")
            + &revolute("j3", "base", "tip", "")),
    );
    assert_urdf_error(
        "two parents",
        &text,
        &o,
        r#"link "tip""#,
        &["child of two joints", "\"j2\"", "\"j3\""],
    );

    let text = robot(
        &(link("a")
            + &link("b")
            + &link("c")
            + &revolute("j1", "a", "b", "")
            + &revolute("j2", "b", "c", "")
            + &revolute("j3", "c", "a", "")),
    );
    let e = import("cycle", &text, &o).expect_err("a cycle must be an error");
    assert!(matches!(e, Error::Urdf { .. }), "cycle: {e:?}");
    assert!(
        [r#"joint "j1""#, r#"joint "j2""#, r#"joint "j3""#].contains(&e.at()),
        "cycle: the error names a joint of the cycle: {e}"
    );
    assert!(e.to_string().contains("loop"), "cycle: {e}");
}

/// No fingertip (one link, no joints), a tip outside the chosen root, a tip that does not
/// exist, a root that does not exist.
#[test]
fn bad_tips_are_errors() {
    let text = robot(&link("base"));
    assert_urdf_error(
        "no joints",
        &text,
        &UrdfOptions::default(),
        r#"robot "bad""#,
        &["no fingertip"],
    );

    let two_branches = robot(
        &(link("base")
            + &link("a")
            + &link("tip_a")
            + &link("b")
            + &link("tip_b")
            + &revolute("ja", "base", "a", "")
            + &revolute("ja2", "a", "tip_a", "")
            + &revolute("jb", "base", "b", "")
            + &revolute("jb2", "b", "tip_b", "")),
    );
    let o = UrdfOptions {
        root: Some("a".into()),
        tips: vec!["tip_b".into()],
        ..UrdfOptions::default()
    };
    assert_urdf_error(
        "tip not below the root",
        &two_branches,
        &o,
        r#"link "tip_b""#,
        &["not below", "\"a\""],
    );
    // The same tip with the tree's root is fine.
    let o = UrdfOptions {
        tips: vec!["tip_b".into()],
        ..UrdfOptions::default()
    };
    let spec = import("tip below the root", &two_branches, &o).unwrap();
    assert_eq!(spec.joint_names, ["jb", "jb2"]);

    let o = UrdfOptions {
        tips: vec!["tip_a".into(), "nope".into()],
        ..UrdfOptions::default()
    };
    assert_urdf_error(
        "missing tip",
        &two_branches,
        &o,
        r#"link "nope""#,
        &["does not exist"],
    );
    let o = UrdfOptions {
        root: Some("nowhere".into()),
        ..UrdfOptions::default()
    };
    assert_urdf_error(
        "missing root",
        &two_branches,
        &o,
        r#"link "nowhere""#,
        &["does not exist"],
    );
}

/// Mimic joints on a fingertip's chain are not supported; the error names the joint.
#[test]
fn mimic_joints_are_errors() {
    let text = robot(
        &(link("base")
            + &link("a")
            + &link("tip")
            + &revolute("j1", "base", "a", "")
            + &revolute(
                "j2",
                "a",
                "tip",
                r#"<mimic joint="j1" multiplier="1" offset="0"/>"#,
            )),
    );
    assert_urdf_error(
        "mimic",
        &text,
        &UrdfOptions::default(),
        r#"joint "j2""#,
        &["mimic", "\"j1\""],
    );
}

/// Floating and planar joints on a chain are not supported; the error names the joint.
#[test]
fn floating_and_planar_joints_are_errors() {
    for kind in ["floating", "planar"] {
        let text = robot(
            &(link("base")
                + &link("a")
                + &link("tip")
                + &plain_joint("free", kind, "base", "a")
                + &revolute("j2", "a", "tip", "")),
        );
        assert_urdf_error(
            kind,
            &text,
            &UrdfOptions::default(),
            r#"joint "free""#,
            &[kind, "not supported"],
        );
    }
}

/// Text that is not a URDF (XML that does not parse, or no XML) is an `Error::Urdf`.
#[test]
fn unreadable_xml_is_an_error() {
    for (case, text) in [
        (
            "unclosed element",
            r#"<robot name="x"><link name="a"></robot>"#,
        ),
        (
            "truncated",
            r#"<?xml version="1.0"?><robot name="x"><link name="a"/><joint name="j" type="revolute"><parent link="a"/>"#,
        ),
        ("not XML", "this is not a robot"),
        ("empty", ""),
    ] {
        let e = import(case, text, &UrdfOptions::default()).expect_err(case);
        assert!(matches!(e, Error::Urdf { .. }), "{case}: {e:?}");
        assert!(e.to_string().starts_with("invalid URDF"), "{case}: {e}");
    }
}

/// Elements the importer does not know (`<gazebo>`, `<transmission>`, …) are ignored: the
/// import succeeds and its FK is the reference's.
#[test]
fn unknown_elements_are_ignored() {
    let text = robot(
        &(link("base")
            + &link("a")
            + &link("tip")
            + &revolute("j1", "base", "a", "")
            + r#"<joint name="j2" type="revolute"><parent link="a"/><child link="tip"/><origin xyz="0.2 0 0.05" rpy="0.1 0.2 0.3"/><axis xyz="0 1 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/><dynamics damping="0.1"/><safety_controller soft_lower_limit="-1" soft_upper_limit="1" k_velocity="1"/></joint>"#
            + r#"<transmission name="t1"><type>transmission_interface/SimpleTransmission</type><joint name="j1"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint><actuator name="m1"><mechanicalReduction>50</mechanicalReduction></actuator></transmission>"#
            + r#"<gazebo reference="tip"><material>Gazebo/Red</material><mu1>0.5</mu1></gazebo>"#
            + r#"<gazebo><plugin name="ros_control" filename="libgazebo_ros_control.so"/></gazebo>"#),
    );
    let spec = import("unknown elements", &text, &UrdfOptions::default())
        .expect("unknown elements are ignored");
    let model = build(&spec);
    assert_eq!(model.joint_names(), ["j1", "j2"]);
    check_fk("unknown elements", &model, &Reference::alone(&text), 6, 100);
}

// ---------------------------------------------------------------------------------------------
// 4. Mounting.

/// The mounted model's fingertips are the hand-alone model's fingertips carried by the UR5's
/// `ee_link` frame (independent FK) and the mount transform, for the same finger joint values;
/// for the wrist mount and for a general one (all three angles, an offset).
#[test]
fn mounted_tips_are_the_hand_alone_tips_carried_by_the_arm() {
    let hand = build(&from_urdf(ALLEGRO, &options_without_spheres()).unwrap());
    let arm = RefRobot::read(UR5);
    let general = Mount {
        link: "ee_link".into(),
        xyz_mm: [12.0, -7.5, 25.0],
        rpy_deg: [30.0, -20.0, 50.0],
    };
    for mount in [wrist_mount(), general] {
        let mounted =
            build(&from_urdf_mounted(UR5, ALLEGRO, &mount, &options_without_spheres()).unwrap());
        let carry = Tf::origin(mount.xyz_mm, mount.rpy_deg.map(f64::to_radians));
        let mut rng = SplitMix64::new(7);
        let mut worst = 0.0f64;
        for _ in 0..200 {
            let q = random_configuration(&mounted, &mut rng);
            let values = joint_values(&mounted, &q);
            // The same finger joint values for the hand alone, by name.
            let q_hand: Vec<f32> = hand
                .joint_names()
                .iter()
                .map(|n| values[n] as f32)
                .collect();
            let base = arm
                .pose(&arm.root(), "ee_link", &|n: &str| values[n])
                .mul(&carry);
            let alone = hand.fingertips(&q_hand);
            for (k, tip) in mounted.fingertips(&q).iter().enumerate() {
                let h = hand
                    .fingers()
                    .iter()
                    .position(|f| f.tip == mounted.fingers()[k].tip)
                    .expect("the same tips");
                let expected = base.mul(&Tf {
                    r: alone[h].rot.as_dmat3(),
                    p: alone[h].pos.as_dvec3(),
                });
                let (mm, rad) = pose_error(tip, &expected);
                worst = worst.max(mm);
                assert!(
                    mm <= POS_TOL_MM && rad <= ROT_TOL_RAD,
                    "mount {mount:?}, finger {k}: {mm:.3e} mm, {rad:.3e} rad"
                );
            }
        }
        println!(
            "mount {:?}: worst {worst:.3e} mm against the hand alone",
            mount.rpy_deg
        );
    }
}

/// A mount link the arm does not have is an error naming it.
#[test]
fn missing_mount_link_is_an_error() {
    let mount = Mount {
        link: "tool0".into(),
        ..wrist_mount()
    };
    let e = catch_unwind(|| from_urdf_mounted(UR5, ALLEGRO, &mount, &UrdfOptions::default()))
        .expect("no panic")
        .expect_err("tool0 is not a UR5 link here");
    assert!(matches!(e, Error::Urdf { .. }), "{e:?}");
    assert_eq!(e.at(), r#"link "tool0""#, "{e}");
}

/// A two-joint arm (for the name clashes).
const MINI_ARM: &str = r#"<robot name="mini_arm">
        <link name="base_link"/><link name="l1"/><link name="tool"/>
        <joint name="joint1" type="revolute"><parent link="base_link"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        <joint name="joint2" type="revolute"><parent link="l1"/><child link="tool"/><origin xyz="0 0 0.3" rpy="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
    </robot>"#;

/// A two-finger gripper whose root link, first joint and a link share the arm's names.
const MINI_HAND: &str = r#"<robot name="gripper">
        <link name="base_link"/><link name="l1"/><link name="left_tip"/><link name="right_tip"/>
        <joint name="joint1" type="revolute"><parent link="base_link"/><child link="l1"/><origin xyz="0 0 0.02"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="left" type="prismatic"><parent link="l1"/><child link="left_tip"/><origin xyz="0 0.02 0.05"/><axis xyz="0 1 0"/><limit lower="0" upper="0.03" effort="1" velocity="1"/></joint>
        <joint name="right" type="revolute"><parent link="l1"/><child link="right_tip"/><origin xyz="0 -0.02 0.05" rpy="0 0.4 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;

fn mini_mount() -> Mount {
    Mount {
        link: "tool".into(),
        xyz_mm: [0.0, 5.0, 10.0],
        rpy_deg: [10.0, 20.0, 30.0],
    }
}

/// Hand links and joints whose names the arm has are renamed `<hand>/<name>`: the UR5 and the
/// Allegro both have `base_link`; an inline arm and gripper share a joint and a link name too.
/// The renamed model's FK is the reference's.
#[test]
fn clashing_hand_names_are_prefixed() {
    let spec = from_urdf_mounted(UR5, ALLEGRO, &wrist_mount(), &UrdfOptions::default()).unwrap();
    let links: Vec<&str> = spec.links.iter().map(|l| l.name.as_str()).collect();
    assert!(links.contains(&"allegro_hand_right/base_link"), "{links:?}");
    assert!(
        links.contains(&"base_link") && links.contains(&"link_3.0"),
        "{links:?}"
    );

    let (arm, hand, mount) = (MINI_ARM, MINI_HAND, mini_mount());
    let spec = from_urdf_mounted(arm, hand, &mount, &UrdfOptions::default()).unwrap();
    let model = build(&spec);
    assert_eq!(
        model.joint_names(),
        ["joint1", "joint2", "gripper/joint1", "left", "right"]
    );
    let links: BTreeSet<&str> = spec.links.iter().map(|l| l.name.as_str()).collect();
    for l in [
        "base_link",
        "l1",
        "tool",
        "gripper/base_link",
        "gripper/l1",
        "left_tip",
        "right_tip",
    ] {
        assert!(links.contains(l), "link {l} in {links:?}");
    }
    assert_eq!(model.kind(3), JointKind::Prismatic);
    assert_eq!(
        model.limits(3),
        (0.0, 30.0),
        "the prismatic finger's range in mm"
    );
    check_fk(
        "mini arm + gripper",
        &model,
        &Reference::mounted(arm, hand, &mount),
        8,
        SAMPLES,
    );
}

// ---------------------------------------------------------------------------------------------
// 5. Continuous joints' range.

/// The UR5's continuous joints get ±180° by default and ±360° when asked; a range that is not
/// positive and finite is an error, not a panic.
#[test]
fn continuous_joints_get_the_chosen_range() {
    for (deg, expected) in [
        (None, std::f64::consts::PI),
        (Some(360.0), 2.0 * std::f64::consts::PI),
    ] {
        let mut o = UrdfOptions::default();
        if let Some(d) = deg {
            o.continuous_range_deg = d;
        }
        let model = build(&from_urdf(UR5, &o).unwrap());
        for i in 0..model.dof() {
            let (lo, hi) = model.limits(i);
            assert!(
                (f64::from(lo) + expected).abs() < 1e-6 && (f64::from(hi) - expected).abs() < 1e-6,
                "range {deg:?}: {} has [{lo}, {hi}] rad, expected ±{expected}",
                model.joint_names()[i]
            );
        }
    }
    for bad in [0.0, -90.0, f64::NAN, f64::INFINITY] {
        let o = UrdfOptions {
            continuous_range_deg: bad,
            ..UrdfOptions::default()
        };
        let r =
            catch_unwind(|| from_urdf(UR5, &o)).unwrap_or_else(|_| panic!("range {bad}: panicked"));
        let e = r.expect_err("a bad continuous range is an error");
        assert!(e.at().contains("continuous"), "range {bad}: {e}");
    }
}

// ---------------------------------------------------------------------------------------------
// 6. JSON.

/// The imported spec written as JSON and read back is the same model: dof, joint names and
/// bit-identical fingertips; the JSON lists the joint names (the URDF's for real joints) and
/// the tip links.
#[test]
fn json_round_trip_is_bit_identical() {
    let spec = from_urdf_mounted(UR5, ALLEGRO, &wrist_mount(), &UrdfOptions::default()).unwrap();
    let model = build(&spec);
    let json = serde_json::to_string(&spec).unwrap();
    let back = HandArm::from_json(&json).unwrap();
    assert_eq!(back.dof(), model.dof());
    assert_eq!(back.joint_names(), model.joint_names());
    let again = HandArm::from_json(&model.to_json()).unwrap();
    let mut rng = SplitMix64::new(9);
    for _ in 0..20 {
        let q = random_configuration(&model, &mut rng);
        assert_eq!(back.fingertips(&q), model.fingertips(&q));
        assert_eq!(again.fingertips(&q), model.fingertips(&q));
    }

    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let names: Vec<&str> = v["joint_names"]
        .as_array()
        .expect("a joint_names array")
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert_eq!(names, model.joint_names());
    let (ur5, allegro) = (RefRobot::read(UR5), RefRobot::read(ALLEGRO));
    for i in (0..model.dof()).filter(|&i| !model.is_virtual(i)) {
        assert!(
            ur5.has_joint(names[i]) || allegro.has_joint(names[i]),
            "{} is a URDF joint",
            names[i]
        );
    }
    let tips: BTreeSet<&str> = v["tips"]
        .as_array()
        .expect("a tips array")
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert_eq!(tips, BTreeSet::from(ALLEGRO_TIPS));
}

// ---------------------------------------------------------------------------------------------
// 7. A prismatic joint.

/// An arm on a linear rail: a prismatic joint (±0.5 m along x of a rail frame yawed 0.4 rad),
/// then five revolute joints and a fixed tool.
const RAIL_ARM: &str = r#"<?xml version="1.0"?>
<robot name="rail_arm">
  <link name="world"/><link name="carriage"/><link name="shoulder"/><link name="upper"/>
  <link name="fore"/><link name="wrist"/><link name="flange"/><link name="tool"/>
  <joint name="rail" type="prismatic">
    <parent link="world"/><child link="carriage"/>
    <origin xyz="0 0 0.05" rpy="0 0 0.4"/><axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/>
  </joint>
  <joint name="pan" type="revolute">
    <parent link="carriage"/><child link="shoulder"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="lift" type="revolute">
    <parent link="shoulder"/><child link="upper"/>
    <origin xyz="0 0.1 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.35"/><axis xyz="0 1 0"/><limit lower="-2.8" upper="2.8" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist_pitch" type="revolute">
    <parent link="fore"/><child link="wrist"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist_roll" type="revolute">
    <parent link="wrist"/><child link="flange"/>
    <origin xyz="0 0 0.08"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="flange"/><child link="tool"/>
    <origin xyz="0 0 0.05" rpy="0.3 1.5707963 0"/>
  </joint>
</robot>"#;

/// The rail arm's FK agrees with the reference, the rail is prismatic with its range in mm.
#[test]
fn rail_arm_matches_an_independent_fk() {
    let model = build(&from_urdf(RAIL_ARM, &UrdfOptions::default()).unwrap());
    assert_eq!(
        model.joint_names(),
        ["rail", "pan", "lift", "elbow", "wrist_pitch", "wrist_roll"]
    );
    assert_eq!(model.kind(0), JointKind::Prismatic);
    assert_eq!(model.limits(0), (-500.0, 500.0));
    assert!((1..6).all(|i| model.kind(i) == JointKind::Revolute));
    check_fk("rail arm", &model, &Reference::alone(RAIL_ARM), 10, SAMPLES);
}

/// A collision sphere on the rail arm's one tip (a finger with no real joints of its own, only
/// the three virtual ones after the arm): the contact frames lie on it.
#[test]
fn a_sphere_on_an_arm_tip_is_followed() {
    let text = RAIL_ARM.replace(
        r#"<link name="tool"/>"#,
        r#"<link name="tool"><collision><origin xyz="0.01 0 0.02"/><geometry><sphere radius="0.015"/></geometry></collision></link>"#,
    );
    let model = build(&from_urdf(&text, &UrdfOptions::default()).unwrap());
    let reference = Reference::alone(&text);
    assert_eq!(model.fingers()[0].contact, Contact::Sphere { radius: 15.0 });
    assert_eq!(
        (model.arm_dof(), model.dof()),
        (6, 9),
        "6 arm joints, 3 virtual"
    );
    let mut rng = SplitMix64::new(13);
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..SAMPLES {
        let q = random_configuration(&model, &mut rng);
        let e = sphere_errors(&model, &reference, &q);
        worst = (worst.0.max(e.0), worst.1.max(e.1));
    }
    println!(
        "rail arm tip sphere: worst radial error {:.3e} mm, normal {:.3e} rad",
        worst.0, worst.1
    );
    // Positions up to ~1.5 m from the origin: the normal is held to the position tolerance over
    // the radius (see `contact_frames_lie_on_the_tip_spheres`).
    assert!(
        worst.0 <= POS_TOL_MM && worst.1 <= POS_TOL_MM / 15.0,
        "off the tip sphere: {worst:?}"
    );
}

/// A grasp beyond the arm's reach from the rail's zero is solved by moving the rail: found,
/// the FK (independent) meets the target, the rail inside its mm range and moved forward.
#[test]
fn rail_arm_solve_uses_the_rail() {
    let model = build(&from_urdf(RAIL_ARM, &UrdfOptions::default()).unwrap());
    let reference = Reference::alone(RAIL_ARM);
    let robot = RefRobot::read(RAIL_ARM);
    // Reach from the carriage's origin: the sum of the offsets after the rail.
    let reach: f64 = robot
        .joints
        .iter()
        .skip(1)
        .map(|j| j.xyz.length() * 1000.0)
        .sum();
    let carriage = |rail: f64| robot.pose("world", "carriage", &|_: &str| rail).p;
    let q_target: [f32; 6] = [450.0, 0.2, 1.2, 0.3, 0.2, 0.5];
    let values: HashMap<String, f64> = model
        .joint_names()
        .iter()
        .cloned()
        .zip(q_target.iter().map(|&v| f64::from(v)))
        .collect();
    let target_ref = reference.tip("tool", &values);
    assert!(
        (target_ref.p - carriage(0.0)).length() > reach + 1.0,
        "the target must be out of reach without the rail ({:.1} mm, reach {reach:.1} mm)",
        (target_ref.p - carriage(0.0)).length()
    );
    let grasp = Grasp::from_configuration(&model, &q_target);
    let sol = Method::default()
        .default_config()
        .solve(&model, &grasp, Start::Sequence)
        .unwrap();
    assert!(
        sol.found,
        "not found: {:?}, F = {}",
        sol.ended, sol.objective
    );
    let rail = f64::from(sol.joints[0]);
    assert!(
        (-500.0..=500.0).contains(&rail),
        "rail {rail} mm outside its range"
    );
    assert!(
        rail > 0.0,
        "the rail must move towards the target, got {rail} mm"
    );
    let solved = reference.tip("tool", &joint_values(&model, &sol.joints));
    assert!(
        (solved.p - carriage(rail)).length() <= reach + 1e-6,
        "the solved tool is within reach of the solved carriage"
    );
    // ε = 1e-5 with L = 80 mm, one finger: within 80·√1e-5 mm and √(4e-5/π²) rad.
    let tip_error = pose_error(&model.fingertips(&sol.joints)[0], &target_ref);
    assert!(
        tip_error.0 <= 80.0 * 1e-5f64.sqrt() + 1e-3,
        "model FK {:.3e} mm from the target",
        tip_error.0
    );
    let (mm, rad) = (
        (solved.p - target_ref.p).length(),
        angle_between(solved.r.z_axis, target_ref.r.z_axis)
            .max(angle_between(solved.r.x_axis, target_ref.r.x_axis)),
    );
    assert!(
        mm <= 80.0 * 1e-5f64.sqrt() + 1e-3,
        "reference FK of the answer {mm:.3e} mm from the target"
    );
    assert!(
        rad <= (4e-5 / std::f64::consts::PI.powi(2)).sqrt() + 1e-5,
        "reference FK of the answer {rad:.3e} rad from the target"
    );
}

/// Every method on models of every shape the import makes: a hand on a fixed base (no arm
/// joints), an arm alone (one "finger" without joints of its own), the UR5 + Allegro. Reachable
/// grasps (FK of random configurations) are found, and every "found" is met by FK.
#[test]
fn every_method_solves_every_shape_of_imported_model() {
    use graspik::solver::Method;
    let hand = from_urdf(ALLEGRO, &UrdfOptions::default())
        .and_then(|s| s.build())
        .unwrap();
    let arm = from_urdf(UR5, &UrdfOptions::default())
        .and_then(|s| s.build())
        .unwrap();
    assert_eq!(
        (hand.arm_dof(), arm.arm_dof(), arm.fingers()[0].joints.len()),
        (0, 6, 0)
    );
    for (name, model) in [("Allegro alone", &hand), ("UR5 alone", &arm)] {
        for method in Method::ALL {
            let config = method.default_config();
            let mut found = 0;
            let grasps = graspik::experiment::random_grasps(model, 9, 6);
            for (_, g) in &grasps {
                let sol = config.solve(model, g, graspik::Start::Sequence).unwrap();
                model.check_joints(&sol.joints, 1e-6).unwrap();
                if sol.found {
                    found += 1;
                    for (tip, t) in model.fingertips(&sol.joints).iter().zip(g.targets()) {
                        assert!(
                            (tip.pos - t.pos).length() < 1.0,
                            "{name} {method:?}: found but {} mm off",
                            (tip.pos - t.pos).length()
                        );
                    }
                }
            }
            // The paper's retrials restart every finger at once, so a hand of four independent
            // fingers without an arm misses more often with it (`validate` measures the rate).
            let need = if method == Method::Paper && model.arm_dof() == 0 {
                3
            } else {
                5
            };
            assert!(
                found >= need,
                "{name} {method:?}: {found} of {} found",
                grasps.len()
            );
        }
    }
}
