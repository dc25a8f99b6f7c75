//! URDF import (feature `urdf`): a robot description, or an arm with a hand mounted on one of
//! its links, to the general model ([`TreeSpec`]).
//!
//! * Metres become millimetres, radians degrees; `<limit>` gives the ranges; `continuous`
//!   joints get `[−R, +R]` ([`UrdfOptions::continuous_range_deg`], 180° by default); fixed
//!   joints fold into the next joint's origin; unknown elements are ignored (the parser's).
//! * The fingertips are the links the user names or, by default, the leaf links that have a
//!   moving joint of their own (a leaf hanging rigidly off a link that carries other leaves,
//!   like a UR5's `ee_link` beside a mounted hand, is not a fingertip). The moving joints every
//!   fingertip's chain shares are the arm; the rest of each chain is its finger.
//! * A fingertip link with a collision sphere gets the paper's three virtual contact joints
//!   (Section II-B), so that its target is a contact frame on the sphere: z along the sphere's
//!   outward normal, the roll about it free ([`contact_joints`]). Without one, the target is
//!   the tip link's frame.
//! * Errors name the element: `joint "elbow"`, `link "tool0"`.

use std::collections::{HashMap, HashSet};

use glam::{DMat3, DVec3};

use super::model::HandArm;
use super::spec::{
    AxisJointSpec, ContactSpec, FrameRef, JointKind, LinkSpec, OriginSpec, Rigid, TreeFingerSpec,
    TreeSpec, DEFAULT_LINK_RADIUS_MM,
};
use crate::error::{Error, Result};

mod collision;
mod read;
mod terms;
mod xml;
pub use collision::collision_mesh_files;
use read::{is_moving, joint_at, link_at, parse, range, Robot, J};
use terms::{in_urdf_terms, names_listed};
pub use xml::{
    MAX_SHAPES_PER_LINK, MAX_URDF_DEPTH, MAX_URDF_JOINTS, MAX_URDF_LINKS, MAX_URDF_NODES,
    MAX_URDF_SHAPES,
};

/// How to read a URDF.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfOptions {
    /// The fingertip links, in finger order; empty: the leaf links (see the module).
    pub tips: Vec<String>,
    /// The link the model starts at; `None`: the tree's root.
    pub root: Option<String>,
    /// The range of `continuous` joints (and of revolute joints with infinite limits):
    /// `[−R, +R]` degrees.
    pub continuous_range_deg: f64,
    /// Whether a fingertip link's collision sphere makes its target a contact frame on the
    /// sphere (the paper's virtual joints); `false`: always the tip link's frame.
    pub contact_spheres: bool,
    /// The radius (mm) of the capsules a link without `<collision>` gets, from its frame's
    /// origin to each child joint's origin ([`DEFAULT_LINK_RADIUS_MM`] by default).
    pub link_radius_mm: f64,
    /// The vertices (in the file's units) of the STL files that `<collision>` meshes name, by
    /// the file name as written in the URDF: each such mesh becomes spheres that cover every
    /// vertex ([`cover_points`]). A mesh whose file is not here counts as no geometry (the
    /// link gets the default capsules).
    pub collision_meshes: HashMap<String, Vec<[f32; 3]>>,
}

impl Default for UrdfOptions {
    fn default() -> Self {
        UrdfOptions {
            tips: Vec::new(),
            root: None,
            continuous_range_deg: 180.0,
            contact_spheres: true,
            link_radius_mm: DEFAULT_LINK_RADIUS_MM,
            collision_meshes: HashMap::new(),
        }
    }
}

/// Where a hand is mounted on an arm: a link of the arm and the hand root's pose in that link's
/// frame (mm; roll, pitch, yaw in degrees, URDF's convention).
#[derive(Clone, Debug, PartialEq)]
pub struct Mount {
    /// The arm's link.
    pub link: String,
    /// Translation (mm).
    pub xyz_mm: [f64; 3],
    /// Roll, pitch, yaw (degrees).
    pub rpy_deg: [f64; 3],
}

/// The virtual contact joints' ranges (degrees): the first turns the contact point about the
/// last real joint's axis from the finger's outward direction, the second tilts it towards
/// that axis, the third is the roll about the normal.
pub const CONTACT_RANGES_DEG: [(f64, f64); 3] = [(-120.0, 120.0), (-90.0, 90.0), (-180.0, 180.0)];

/// The widest range continuous joints may be given, `[−R, +R]` (degrees).
pub const MAX_CONTINUOUS_RANGE_DEG: f64 = 3600.0;

/// Whether `deg` is a range continuous joints may be given: in (0°, 3600°].
#[must_use]
pub fn continuous_range_ok(deg: f64) -> bool {
    deg.is_finite() && deg > 0.0 && deg <= MAX_CONTINUOUS_RANGE_DEG
}

/// The checked tree: every link's parent joint, the links' children.
struct Tree {
    robot: Robot,
    link: HashMap<String, usize>,
    parent: HashMap<String, usize>,
    children: HashMap<String, Vec<usize>>,
}

impl Tree {
    fn new(robot: Robot) -> Result<Tree> {
        let mut link = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link.insert(l.name.clone(), i).is_some() {
                return Err(Error::urdf(link_at(&l.name), "is defined twice"));
            }
        }
        let mut names = HashSet::new();
        let mut parent: HashMap<String, usize> = HashMap::new();
        let mut children: HashMap<String, Vec<usize>> = HashMap::new();
        for (i, j) in robot.joints.iter().enumerate() {
            if !names.insert(j.name.as_str()) {
                return Err(Error::urdf(joint_at(&j.name), "is defined twice"));
            }
            for (what, l) in [("parent", &j.parent), ("child", &j.child)] {
                if !link.contains_key(l) {
                    return Err(Error::urdf(
                        joint_at(&j.name),
                        format!("its {what} link \"{l}\" does not exist"),
                    ));
                }
            }
            if let Some(&other) = parent.get(&j.child) {
                return Err(Error::urdf(
                    link_at(&j.child),
                    format!(
                        "is the child of two joints, \"{}\" and \"{}\": a URDF is a tree, without loops",
                        robot.joints[other].name, j.name
                    ),
                ));
            }
            parent.insert(j.child.clone(), i);
            children.entry(j.parent.clone()).or_default().push(i);
        }
        let tree = Tree {
            robot,
            link,
            parent,
            children,
        };
        // Every chain upwards must end at a root: a cycle has none.
        for l in &tree.robot.links {
            tree.path_to_root(&l.name)?;
        }
        Ok(tree)
    }

    /// The joints from the root down to `link` (root first).
    fn path_to_root(&self, link: &str) -> Result<Vec<usize>> {
        let mut path = Vec::new();
        let mut at = link.to_string();
        while let Some(&j) = self.parent.get(&at) {
            if path.contains(&j) || path.len() > self.robot.joints.len() {
                return Err(Error::urdf(
                    joint_at(&self.robot.joints[j].name),
                    "is part of a loop: following parents from it comes back to it",
                ));
            }
            path.push(j);
            at = self.robot.joints[j].parent.clone();
        }
        path.reverse();
        Ok(path)
    }

    /// The joints from `root` down to `link`, or an error if `link` is not below `root`.
    fn path(&self, root: &str, link: &str) -> Result<Vec<usize>> {
        let full = self.path_to_root(link)?;
        if link == root {
            return Ok(Vec::new());
        }
        match full
            .iter()
            .position(|&j| self.robot.joints[j].parent == root)
        {
            Some(p) => Ok(full[p..].to_vec()),
            None => Err(Error::urdf(
                link_at(link),
                format!("is not below the root link \"{root}\""),
            )),
        }
    }

    fn roots(&self) -> Vec<&str> {
        self.robot
            .links
            .iter()
            .filter(|l| !self.parent.contains_key(&l.name))
            .map(|l| l.name.as_str())
            .collect()
    }

    /// Links below `root` (`root` included), depth first.
    fn below(&self, root: &str) -> Vec<String> {
        let mut out = vec![root.to_string()];
        let mut i = 0;
        while i < out.len() {
            if let Some(c) = self.children.get(&out[i]) {
                out.extend(c.iter().map(|&j| self.robot.joints[j].child.clone()));
            }
            i += 1;
        }
        out
    }

    /// The default fingertips: leaves below `root` with a moving joint of their own.
    fn default_tips(&self, root: &str) -> Result<Vec<String>> {
        let leaves: Vec<String> = self
            .below(root)
            .into_iter()
            .filter(|l| !self.children.contains_key(l))
            .collect();
        let paths: Vec<Vec<usize>> = leaves
            .iter()
            .map(|l| self.path(root, l))
            .collect::<Result<_>>()?;
        let last_moving = |p: &[usize]| {
            p.iter()
                .rposition(|&j| is_moving(&self.robot.joints[j].kind))
                .map(|i| p[i])
        };
        let tips: Vec<String> = leaves
            .iter()
            .zip(&paths)
            .filter(|(_, p)| {
                let Some(own) = last_moving(p) else {
                    return false;
                };
                // Its last moving joint carries no other leaf.
                paths.iter().filter(|q| q.contains(&own)).count() == 1
            })
            .map(|(l, _)| l.clone())
            .collect();
        if tips.is_empty() {
            return Err(Error::urdf(
                format!("robot \"{}\"", self.robot.name),
                format!(
                    "no fingertip: no leaf link below \"{root}\" has a moving joint of its own; name the tips (--tips)"
                ),
            ));
        }
        Ok(tips)
    }
}

/// The robot of `text` alone.
fn robot(text: &str) -> Result<Robot> {
    parse(text)
}

/// Mounts `hand` on `arm`: the hand's root link becomes a child of `mount.link` through a
/// fixed joint. Hand links and joints whose names the arm already uses are renamed
/// `<hand robot>/<name>`.
fn mounted(arm: Robot, hand: Robot, mount: &Mount) -> Result<Robot> {
    let hand_tree = Tree::new(hand)?;
    let roots = hand_tree.roots();
    let [hand_root] = roots[..] else {
        return Err(Error::urdf(
            format!("robot \"{}\"", hand_tree.robot.name),
            format!("a hand to mount needs one root link, it has {roots:?}"),
        ));
    };
    let hand_root = hand_root.to_string();
    let hand = hand_tree.robot;
    if !arm.links.iter().any(|l| l.name == mount.link) {
        return Err(Error::urdf(
            link_at(&mount.link),
            format!("the mount link is not a link of the arm \"{}\"", arm.name),
        ));
    }
    let arm_links: HashSet<String> = arm.links.iter().map(|l| l.name.clone()).collect();
    let arm_joints: HashSet<String> = arm.joints.iter().map(|j| j.name.clone()).collect();
    let prefix = |name: &str, taken: &HashSet<String>| {
        if taken.contains(name) {
            format!("{}/{name}", hand.name)
        } else {
            name.to_string()
        }
    };
    let mut out = arm;
    for l in &hand.links {
        let mut l = l.clone();
        l.name = prefix(&l.name, &arm_links);
        out.links.push(l);
    }
    let mount_name = prefix("mount", &arm_joints);
    out.joints.push(J {
        name: mount_name,
        kind: urdf_rs::JointType::Fixed,
        parent: mount.link.clone(),
        child: prefix(&hand_root, &arm_links),
        origin: Rigid::from_xyz_rpy(
            DVec3::from(mount.xyz_mm),
            DVec3::from(mount.rpy_deg.map(f64::to_radians)),
        ),
        axis: DVec3::Z,
        lower: 0.0,
        upper: 0.0,
        mimic: None,
    });
    for j in &hand.joints {
        let mut j = j.clone();
        j.name = prefix(&j.name, &arm_joints);
        j.parent = prefix(&j.parent, &arm_links);
        j.child = prefix(&j.child, &arm_links);
        out.joints.push(j);
    }
    out.name = format!("{} + {}", out.name, hand.name);
    Ok(out)
}

/// Imports a URDF robot (`text`) with `options`.
pub fn from_urdf(text: &str, options: &UrdfOptions) -> Result<TreeSpec> {
    build(robot(text)?, options)
}

/// Imports an arm (`arm`) with a hand (`hand`) mounted on it, with `options`.
pub fn from_urdf_mounted(
    arm: &str,
    hand: &str,
    mount: &Mount,
    options: &UrdfOptions,
) -> Result<TreeSpec> {
    let numbers = mount.xyz_mm.iter().chain(&mount.rpy_deg);
    if let Some(i) = numbers.clone().position(|v| !v.is_finite()) {
        return Err(Error::params(
            format!("mount[{i}]"),
            "the mount's x, y, z, roll, pitch, yaw must be finite",
        ));
    }
    build(mounted(robot(arm)?, robot(hand)?, mount)?, options)
}

/// Builds the model: arm, fingers, contacts, links for display.
fn build(robot: Robot, options: &UrdfOptions) -> Result<TreeSpec> {
    if !continuous_range_ok(options.continuous_range_deg) {
        return Err(Error::params(
            "continuous_range",
            format!(
                "the range of continuous joints must be in (0°, {MAX_CONTINUOUS_RANGE_DEG}°], got {}",
                options.continuous_range_deg
            ),
        ));
    }
    let tree = Tree::new(robot)?;
    let root = match &options.root {
        Some(r) => {
            if !tree.link.contains_key(r) {
                return Err(Error::urdf(link_at(r), "the root link does not exist"));
            }
            r.clone()
        }
        None => {
            let roots = tree.roots();
            match roots[..] {
                [one] => one.to_string(),
                _ => {
                    return Err(Error::urdf(
                        format!("robot \"{}\"", tree.robot.name),
                        format!(
                            "{} root links {}: choose one",
                            roots.len(),
                            names_listed(&roots)
                        ),
                    ))
                }
            }
        }
    };
    let tips = if options.tips.is_empty() {
        tree.default_tips(&root)?
    } else {
        options.tips.clone()
    };
    let mut paths = Vec::with_capacity(tips.len());
    for t in &tips {
        if !tree.link.contains_key(t) {
            return Err(Error::urdf(link_at(t), "the fingertip link does not exist"));
        }
        paths.push(tree.path(&root, t)?);
    }
    for (i, t) in tips.iter().enumerate() {
        if tips[..i].contains(t) {
            return Err(Error::urdf(link_at(t), "is named twice as a fingertip"));
        }
    }
    // Every joint used: moving ones of a supported type, no mimic, a non-zero axis.
    for &j in paths.iter().flatten() {
        let jt = &tree.robot.joints[j];
        let at = joint_at(&jt.name);
        match jt.kind {
            urdf_rs::JointType::Floating
            | urdf_rs::JointType::Planar
            | urdf_rs::JointType::Spherical => {
                return Err(Error::urdf(
                    at,
                    format!(
                    "{:?} joints are not supported (revolute, continuous, prismatic and fixed are)",
                    jt.kind
                )
                    .to_lowercase(),
                ))
            }
            _ => {}
        }
        if let Some(m) = &jt.mimic {
            if is_moving(&jt.kind) {
                return Err(Error::urdf(
                    at,
                    format!("mimic joints are not supported (it mimics \"{m}\"); name tips whose chains avoid it"),
                ));
            }
        }
        if is_moving(&jt.kind) && !(jt.axis.is_finite() && jt.axis.length() > 1e-12) {
            return Err(Error::urdf(at, "its axis is zero"));
        }
    }
    // The shared prefix of every chain; its moving joints are the arm.
    let shared = paths.iter().skip(1).fold(paths[0].len(), |n, p| {
        n.min(p.iter().zip(&paths[0]).take_while(|(a, b)| a == b).count())
    });
    // The arm ends at the last shared moving joint; fixed joints after it belong to the mount.
    let arm_end = paths[0][..shared]
        .iter()
        .rposition(|&j| is_moving(&tree.robot.joints[j].kind))
        .map_or(0, |i| i + 1);

    let (arm, pending) = moving_joints(&tree, &paths[0][..arm_end], options)?;
    let shared_tail = paths[0][arm_end..shared]
        .iter()
        .fold(pending, |p, &j| p.mul(&tree.robot.joints[j].origin));

    let mut fingers = Vec::with_capacity(tips.len());
    for (tip, path) in tips.iter().zip(&paths) {
        let (mut joints, pending) = moving_joints(&tree, &path[shared..], options)?;
        // The last moving joint of this chain (the arm's if the finger has none) and the fixed
        // transform from its moving frame to the tip link.
        let last = path
            .iter()
            .rev()
            .find(|&&j| is_moving(&tree.robot.joints[j].kind))
            .map(|&j| tree.robot.joints[j].axis.normalize());
        let to_tip = if joints.is_empty() {
            shared_tail.mul(&pending)
        } else {
            pending
        };
        let sphere = tree.robot.links[tree.link[tip]].sphere;
        let (end, contact) = match (sphere, options.contact_spheres) {
            (Some((centre, radius)), true) if radius > 0.0 => {
                let (v0, mut virtuals) =
                    contact_joints(tip, &to_tip, last.unwrap_or(DVec3::Z), centre);
                // The first virtual joint's origin continues this finger's chain.
                virtuals[0].origin = OriginSpec::of(&pending.mul(&v0));
                joints.extend(virtuals);
                (
                    OriginSpec {
                        xyz: [0.0, 0.0, radius],
                        rpy: [0.0; 3],
                    },
                    ContactSpec::Sphere { radius },
                )
            }
            _ => (OriginSpec::of(&pending), ContactSpec::TipFrame),
        };
        fingers.push(TreeFingerSpec {
            name: tip.clone(),
            tip: tip.clone(),
            mount: OriginSpec::of(&shared_tail),
            joints,
            end,
            contact,
        });
    }
    let mut spec = TreeSpec {
        name: tree.robot.name.clone(),
        base: OriginSpec::default(),
        arm,
        fingers,
        joint_names: Vec::new(),
        tips: tips.clone(),
        links: Vec::new(),
    };
    // The model once, for what it derives: the joint vector's names and the links' frames.
    let model = spec.build().map_err(|e| in_urdf_terms(&spec, e))?;
    spec.joint_names = model.joint_names().to_vec();
    spec.links = display_links(&tree, &root, &paths, shared, &model)?;
    collision::add_collision(&tree, &mut spec.links, options, &tips)?;
    Ok(spec)
}

/// The moving joints along `path` (joint indices, root first) as general joints, each with the
/// fixed joints before it folded into its origin, and the fixed transform after the last one.
fn moving_joints(
    tree: &Tree,
    path: &[usize],
    options: &UrdfOptions,
) -> Result<(Vec<AxisJointSpec>, Rigid)> {
    let mut joints = Vec::new();
    let mut pending = Rigid::IDENTITY;
    for &j in path {
        let jt = &tree.robot.joints[j];
        pending = pending.mul(&jt.origin);
        if is_moving(&jt.kind) {
            joints.push(axis_joint(jt, &pending, options)?);
            pending = Rigid::IDENTITY;
        }
    }
    Ok((joints, pending))
}

/// A moving URDF joint as a general joint, its origin the fixed chain `origin` before it.
fn axis_joint(j: &J, origin: &Rigid, options: &UrdfOptions) -> Result<AxisJointSpec> {
    let (kind, min, max) = range(j, options.continuous_range_deg)?;
    Ok(AxisJointSpec {
        name: j.name.clone(),
        kind,
        origin: OriginSpec::of(origin),
        axis: j.axis.normalize().to_array(),
        min,
        max,
        is_virtual: false,
    })
}

/// The paper's three virtual joints on a fingertip sphere (Section II-B), for tip link `tip`:
/// `to_tip` is the fixed transform from the last moving joint's frame to the tip link, `axis`
/// that joint's axis (in its frame), `centre` the sphere's centre (tip link frame, mm).
/// Returns the contact frame V0 in the tip link's frame, which the caller puts after the
/// finger's chain as the first joint's origin, and the three joints (the first with no origin
/// yet). The finger's end is then `Tz(r)`.
///
/// V0 sits at the centre with z along the last joint's axis and x along the finger's outward
/// direction (from the joint to the centre, made perpendicular to the axis). Then `Rz(θa)`
/// turns the contact about the axis, `Rx(−90°)·Rz(θb)` tilts it towards the axis,
/// `Ry(90°)·Rz(θc)` brings z onto the normal and rolls about it, and `Tz(r)` puts the fingertip
/// frame on the surface: its z axis is the outward normal there, pointing into the object, as
/// the MA-I's frame 13. At θa = θb = 0 the contact is at the finger's outermost point; the
/// poles (θb = ±90°) are on the sides, away from where fingers touch.
#[must_use]
pub fn contact_joints(
    tip: &str,
    to_tip: &Rigid,
    axis: DVec3,
    centre: DVec3,
) -> (Rigid, [AxisJointSpec; 3]) {
    let inv = to_tip.inverse();
    let a = (inv.rot * axis).normalize();
    let out = centre - inv.pos;
    let x = (out - a * out.dot(a))
        .try_normalize()
        .unwrap_or_else(|| a.any_orthonormal_vector());
    let v0 = Rigid {
        rot: DMat3::from_cols(x, a.cross(x), a),
        pos: centre,
    };
    let joint = |name: &str, origin: Rigid, (min, max): (f64, f64)| AxisJointSpec {
        name: format!("{tip}/{name}"),
        kind: JointKind::Revolute,
        origin: OriginSpec::of(&origin),
        axis: [0.0, 0.0, 1.0],
        min,
        max,
        is_virtual: true,
    };
    (
        v0,
        [
            joint("contact_a", Rigid::IDENTITY, CONTACT_RANGES_DEG[0]),
            joint(
                "contact_b",
                Rigid::rotation(DMat3::from_rotation_x(-std::f64::consts::FRAC_PI_2)),
                CONTACT_RANGES_DEG[1],
            ),
            joint(
                "contact_roll",
                Rigid::rotation(DMat3::from_rotation_y(std::f64::consts::FRAC_PI_2)),
                CONTACT_RANGES_DEG[2],
            ),
        ],
    )
}

/// The links to draw: every link below the root that rides rigidly on a frame of the model,
/// with its offset from that frame (at the zero configuration) and its visuals.
fn display_links(
    tree: &Tree,
    root: &str,
    paths: &[Vec<usize>],
    shared: usize,
    model: &HandArm,
) -> Result<Vec<LinkSpec>> {
    let zero = vec![0.0; model.dof()];
    let frames = model.forward(&zero);
    let a = model.arm_dof();
    // Which frame each model joint's child rides on.
    let mut rides: HashMap<usize, FrameRef> = HashMap::new();
    let moving_arm: Vec<usize> = paths[0][..shared]
        .iter()
        .copied()
        .filter(|&j| is_moving(&tree.robot.joints[j].kind))
        .collect();
    for (i, &j) in moving_arm.iter().enumerate() {
        let frame = if i + 1 < a {
            FrameRef {
                finger: None,
                index: i + 1,
            }
        } else {
            FrameRef {
                finger: Some(0),
                index: 0,
            }
        };
        rides.insert(j, frame);
    }
    for (k, p) in paths.iter().enumerate() {
        let moving = p[shared..]
            .iter()
            .filter(|&&j| is_moving(&tree.robot.joints[j].kind));
        for (i, &j) in moving.enumerate() {
            rides.insert(
                j,
                FrameRef {
                    finger: Some(k),
                    index: i + 1,
                },
            );
        }
    }
    let mut out = Vec::new();
    for name in tree.below(root) {
        // World pose at zero (URDF FK from the root) and the frame it rides on.
        let path = tree.path(root, &name)?;
        let mut world = Rigid::IDENTITY;
        let mut on = FrameRef {
            finger: None,
            index: 0,
        };
        let mut known = true;
        for &j in &path {
            let jt = &tree.robot.joints[j];
            world = world.mul(&jt.origin);
            if is_moving(&jt.kind) {
                match rides.get(&j) {
                    Some(f) => on = *f,
                    None => known = false,
                }
            }
        }
        if !known {
            continue;
        }
        let frame = Rigid::from_pose(frames.frame(&on));
        let link = &tree.robot.links[tree.link[&name]];
        out.push(LinkSpec {
            name,
            frame: on,
            offset: OriginSpec::of(&frame.inverse().mul(&world)),
            visuals: link.visuals.clone(),
            collision: Vec::new(),
        });
    }
    Ok(out)
}
