//! What one frame of the demo draws, free of any GPU type: instances of unit primitives (their
//! transforms and colours) and line segments, built from any [`HandArm`] and its frames, the
//! box scene and the highlights. The renderer ([`crate::render`], feature `render`) turns a
//! [`DrawList`] into GPU buffers.
//!
//! The robot is drawn from its frames alone (`TreeFrames`): a DH row moves `d` along the
//! previous frame's z axis and then `a` along the new x axis, so each link is the two segments
//! `o → o + ((o' − o)·z) z → o'`; each joint is a cylinder on its axis (the z axis of the frame
//! before it); each fingertip is a sphere. Nothing here is specific to the RX90 + MA-I.

use glam::{Mat3, Vec3};

use super::meshes::MeshLibrary;
use super::scene::GraspScene;
use crate::kinematics::{Contact, GeometrySpec, HandArm, LinkSpec, Pose, TreeFrames};

/// One instance of a primitive: an affine transform (columns, the last the translation) and a
/// colour (linear RGB; alpha above 1 adds `alpha − 1` of self-illumination, for highlights).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Instance {
    /// Transform columns: x, y, z axes scaled, then the origin (w = 1).
    pub cols: [[f32; 4]; 4],
    /// Linear RGB and the glow flag in alpha.
    pub color: [f32; 4],
}

impl Instance {
    /// The instance with rotation `rot`, per-axis `scale` and origin `pos`.
    #[must_use]
    pub fn new(rot: Mat3, scale: Vec3, pos: Vec3, color: [f32; 4]) -> Instance {
        let c = |v: Vec3| [v.x, v.y, v.z, 0.0];
        Instance {
            cols: [
                c(rot.x_axis * scale.x),
                c(rot.y_axis * scale.y),
                c(rot.z_axis * scale.z),
                [pos.x, pos.y, pos.z, 1.0],
            ],
            color,
        }
    }
}

/// A line vertex for the unlit line pipeline (floor grid).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LineVertex {
    /// Position (mm).
    pub pos: [f32; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// The primitives every instance refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// Radius 1, z from −½ to ½, capped.
    Cylinder = 0,
    /// Radius 1.
    Sphere = 1,
    /// `[−1, 1]³`.
    Cube = 2,
    /// Base radius 1 at z = 0, apex at z = 1.
    Cone = 3,
}

/// Number of [`Shape`]s.
pub const SHAPES: usize = 4;

/// Linear RGB from an sRGB hex colour.
#[must_use]
pub fn srgb(hex: u32) -> [f32; 3] {
    let f = |c: u32| {
        let s = c as f32 / 255.0;
        if s <= 0.04045 {
            s / 12.92
        } else {
            ((s + 0.055) / 1.055).powf(2.4)
        }
    };
    [f((hex >> 16) & 255), f((hex >> 8) & 255), f(hex & 255)]
}

/// The fingers' colours (sRGB hex), also used by the page's panel.
pub const FINGER_COLORS: [u32; 4] = [0xef476f, 0x06d6a0, 0x2f9bff, 0xa66cff];
/// Colour of the joints moved by the iteration shown.
pub const HIGHLIGHT_COLOR: u32 = 0xffb703;

/// Finger `k`'s colour (sRGB hex), cycling for hands with more than four fingers.
#[must_use]
pub fn finger_color(k: usize) -> u32 {
    FINGER_COLORS[k % FINGER_COLORS.len()]
}

/// Everything one frame draws: instances per shape, instances of loaded meshes and floor
/// lines.
#[derive(Clone, Debug, Default)]
pub struct DrawList {
    /// Instances, indexed by [`Shape`].
    pub instances: [Vec<Instance>; SHAPES],
    /// Instances of the meshes of a [`MeshLibrary`], by mesh index.
    pub meshes: Vec<(usize, Instance)>,
    /// Line list vertices (pairs).
    pub lines: Vec<LineVertex>,
}

/// An orthonormal basis whose z axis is `z` (unit).
fn basis(z: Vec3) -> Mat3 {
    let helper = if z.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let x = helper.cross(z).normalize();
    Mat3::from_cols(x, z.cross(x), z)
}

fn color4(rgb: [f32; 3], glow: f32) -> [f32; 4] {
    [rgb[0], rgb[1], rgb[2], 1.0 + glow]
}

impl DrawList {
    /// Empties the list, keeping its storage.
    pub fn clear(&mut self) {
        for v in &mut self.instances {
            v.clear();
        }
        self.meshes.clear();
        self.lines.clear();
    }

    /// Adds an instance of mesh `index` of a [`MeshLibrary`].
    pub fn add_mesh(&mut self, index: usize, rot: Mat3, scale: Vec3, pos: Vec3, color: [f32; 4]) {
        self.meshes
            .push((index, Instance::new(rot, scale, pos, color)));
    }

    /// Adds a primitive with rotation `rot`, per-axis `scale` and origin `pos`.
    pub fn add(&mut self, shape: Shape, rot: Mat3, scale: Vec3, pos: Vec3, color: [f32; 4]) {
        self.instances[shape as usize].push(Instance::new(rot, scale, pos, color));
    }

    /// A cylinder of `radius` from `a` to `b` (skipped when shorter than a micrometre).
    pub fn rod(&mut self, a: Vec3, b: Vec3, radius: f32, color: [f32; 4]) {
        let d = b - a;
        let len = d.length();
        if len < 1e-3 {
            return;
        }
        self.add(
            Shape::Cylinder,
            basis(d / len),
            Vec3::new(radius, radius, len),
            0.5 * (a + b),
            color,
        );
    }

    /// A cylinder of `length` and `radius` centred on `center` along unit `axis`.
    pub fn drum(&mut self, center: Vec3, axis: Vec3, length: f32, radius: f32, color: [f32; 4]) {
        self.add(
            Shape::Cylinder,
            basis(axis),
            Vec3::new(radius, radius, length),
            center,
            color,
        );
    }

    /// A sphere.
    pub fn ball(&mut self, center: Vec3, radius: f32, color: [f32; 4]) {
        self.add(
            Shape::Sphere,
            Mat3::IDENTITY,
            Vec3::splat(radius),
            center,
            color,
        );
    }

    /// An arrow from `from` along unit `dir`, `length` long, shaft `radius`.
    pub fn arrow(&mut self, from: Vec3, dir: Vec3, length: f32, radius: f32, color: [f32; 4]) {
        let head = (radius * 4.0).min(length * 0.4);
        let tip_base = from + dir * (length - head);
        self.rod(from, tip_base, radius, color);
        self.add(
            Shape::Cone,
            basis(dir),
            Vec3::new(radius * 2.4, radius * 2.4, head),
            tip_base,
            color,
        );
    }

    /// A line segment (unlit).
    pub fn line(&mut self, a: Vec3, b: Vec3, color: [f32; 4]) {
        self.lines.push(LineVertex {
            pos: a.to_array(),
            color,
        });
        self.lines.push(LineVertex {
            pos: b.to_array(),
            color,
        });
    }

    /// Number of instances of every shape.
    #[must_use]
    pub fn instance_count(&self) -> usize {
        self.instances.iter().map(Vec::len).sum()
    }
}

/// Sizes of the drawn robot, derived from the model's own link lengths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotStyle {
    /// Radius of the arm's links (mm).
    pub arm_link: f32,
    /// Radius and length of the arm's joint cylinders (mm).
    pub arm_joint: (f32, f32),
    /// Radius of the hand's mounting links (the last arm joint's per-finger rows).
    pub palm_link: f32,
    /// Radius of the fingers' links (mm).
    pub finger_link: f32,
    /// Radius and length of the fingers' joint cylinders (mm).
    pub finger_joint: (f32, f32),
    /// Height of the floor (mm, base frame z).
    pub floor_z: f32,
}

impl RobotStyle {
    /// Proportions read from the model: the arm's longest DH offset sets the arm's thickness,
    /// the fingers' longest sets theirs.
    #[must_use]
    pub fn for_model(model: &HandArm) -> RobotStyle {
        let arm_len = model
            .arm()
            .iter()
            .map(|j| j.link.fixed.pos.abs().max_element())
            .fold(0.0f32, f32::max)
            .max(50.0);
        let finger_len = model
            .fingers()
            .iter()
            .flat_map(|f| f.joints.iter())
            .map(|j| j.link.fixed.pos.abs().max_element())
            .fold(0.0f32, f32::max)
            .max(10.0)
            .min(arm_len * 0.5);
        let arm_link = arm_len * 0.075;
        let finger_link = finger_len * 0.095;
        RobotStyle {
            arm_link,
            arm_joint: (arm_len * 0.1, arm_len * 0.27),
            palm_link: (arm_link * 0.45).max(finger_link * 1.6),
            finger_link,
            finger_joint: (finger_len * 0.13, finger_len * 0.3),
            floor_z: -arm_len,
        }
    }
}

impl RobotStyle {
    /// The stick figure drawn with the links' meshes: thinner, so that it marks the joints
    /// (and the ones an iteration moves) without hiding the meshes.
    #[must_use]
    pub fn beside_meshes(&self) -> RobotStyle {
        RobotStyle {
            arm_link: self.arm_link * 0.35,
            arm_joint: (self.arm_joint.0 * 0.45, self.arm_joint.1 * 0.6),
            palm_link: self.palm_link * 0.35,
            finger_link: self.finger_link * 0.5,
            finger_joint: (self.finger_joint.0 * 0.6, self.finger_joint.1 * 0.8),
            floor_z: self.floor_z,
        }
    }
}

/// What to emphasise when drawing a configuration.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Highlight {
    /// Joint-vector indices of the joints moved by the iteration shown.
    pub joints: Vec<usize>,
    /// Draw a line from every fingertip to its target (when not converged).
    pub errors: bool,
    /// The grasp point being dragged.
    pub selected: Option<usize>,
    /// The grasp point under the pointer.
    pub hovered: Option<usize>,
    /// Leave the robot out (the collision geometry is drawn instead).
    pub hide_robot: bool,
}

/// The fingertip sphere of finger `k`: centre and radius. When the fingertip is a contact on a
/// sphere (the MA-I's θ13: d = 15 mm; a URDF tip's collision sphere) that sphere; otherwise a
/// small ball at the fingertip.
#[must_use]
pub fn fingertip_sphere(
    model: &HandArm,
    frames: &TreeFrames,
    k: usize,
    style: &RobotStyle,
) -> (Vec3, f32) {
    let tip = frames.tip(k);
    match model.fingers()[k].contact {
        Contact::Sphere { radius } if radius <= style.finger_joint.1 * 3.0 => {
            (tip.pos - tip.z_axis() * radius, radius)
        }
        _ => (tip.pos, style.finger_link * 1.3),
    }
}

/// Adds the robot in configuration `frames` to `list`.
pub fn add_robot(
    list: &mut DrawList,
    model: &HandArm,
    frames: &TreeFrames,
    style: &RobotStyle,
    highlight: &Highlight,
) {
    let link = color4(srgb(0xd9dde3), 0.0);
    let finger_link = color4(srgb(0xc9ced6), 0.0);
    let joint = color4(srgb(0x3b4454), 0.0);
    let hot = color4(srgb(HIGHLIGHT_COLOR), 0.55);
    let is_hot = |i: usize| highlight.joints.contains(&i);

    // Pedestal from the floor to the base frame.
    let base = frames.arm[0].pos;
    list.rod(
        Vec3::new(base.x, base.y, style.floor_z),
        base - Vec3::Z * style.arm_joint.1 * 0.5,
        style.arm_joint.0 * 1.35,
        color4(srgb(0x59627a), 0.0),
    );

    // Arm links between consecutive frames, then joints on their axes.
    let a = model.arm_dof();
    for j in 0..a.saturating_sub(1) {
        dh_link(
            list,
            &frames.arm[j],
            frames.arm[j + 1].pos,
            style.arm_link,
            link,
        );
    }
    for k in 0..model.finger_count() {
        dh_link(
            list,
            &frames.arm[a.saturating_sub(1)],
            frames.fingers[k][0].pos,
            style.palm_link,
            link,
        );
    }
    for j in 0..a {
        let f = &frames.arm[j];
        let (r, l) = style.arm_joint;
        let (r, l) = if j + 1 == a {
            (r * 0.8, l * 0.7)
        } else {
            (r, l)
        };
        list.drum(f.pos, f.z_axis(), l, r, if is_hot(j) { hot } else { joint });
    }

    // Fingers.
    for k in 0..model.finger_count() {
        let chain = &frames.fingers[k];
        let (center, radius) = fingertip_sphere(model, frames, k, style);
        let start = model.finger_start(k);
        for i in 0..chain.len() - 1 {
            dh_link(
                list,
                &chain[i],
                chain[i + 1].pos,
                style.finger_link,
                finger_link,
            );
        }
        for (i, f) in chain.iter().enumerate().take(chain.len() - 1) {
            let inside = (f.pos - center).length() < radius * 0.99;
            let hot_here = is_hot(start + i);
            let (r, l) = style.finger_joint;
            if inside {
                // A virtual joint inside the fingertip sphere: a ring on its axis, shown only
                // while it is the one moving.
                if hot_here {
                    list.drum(f.pos, f.z_axis(), radius * 0.35, radius * 1.25, hot);
                }
            } else {
                list.drum(f.pos, f.z_axis(), l, r, if hot_here { hot } else { joint });
            }
        }
        list.ball(center, radius, color4(srgb(finger_color(k)), 0.08));
    }
}

/// The two segments of a DH link: `d` along the previous z axis, then `a` to the next origin.
fn dh_link(list: &mut DrawList, from: &Pose, to: Vec3, radius: f32, color: [f32; 4]) {
    let z = from.z_axis();
    let corner = from.pos + z * (to - from.pos).dot(z);
    list.rod(from.pos, corner, radius, color);
    list.rod(corner, to, radius, color);
    if (corner - from.pos).length() > 1e-3 && (to - corner).length() > 1e-3 {
        list.ball(corner, radius, color);
    }
}

/// Adds the box, its grasp points and their target frames (outward contact normal as an arrow,
/// the frame's x and y axes as short rods). `selected` enlarges one point.
pub fn add_scene(
    list: &mut DrawList,
    scene: &GraspScene,
    selected: Option<usize>,
    hovered: Option<usize>,
) {
    let o = &scene.object;
    list.add(
        Shape::Cube,
        o.rot,
        o.half,
        o.center,
        color4(srgb(0xb08d6e), 0.0),
    );
    let size = o.half.min_element().clamp(10.0, 60.0);
    for (k, p) in scene.points.iter().enumerate() {
        let t = scene.target(k, p);
        let c = srgb(finger_color(k));
        let big = selected == Some(k) || hovered == Some(k);
        let glow = if selected == Some(k) {
            0.6
        } else if big {
            0.35
        } else {
            0.15
        };
        let n = -t.z_axis();
        list.ball(t.pos, size * if big { 0.16 } else { 0.11 }, color4(c, glow));
        list.arrow(t.pos, n, size * 1.6, size * 0.035, color4(c, glow));
        list.rod(
            t.pos,
            t.pos + t.rot.x_axis * size * 0.55,
            size * 0.025,
            color4(srgb(0xff5a4e), 0.1),
        );
        list.rod(
            t.pos,
            t.pos + t.rot.y_axis * size * 0.55,
            size * 0.025,
            color4(srgb(0x5ad15a), 0.1),
        );
    }
}

/// Lines from each fingertip to its target.
pub fn add_errors(list: &mut DrawList, frames: &TreeFrames, targets: &[Pose]) {
    for (k, t) in targets.iter().enumerate() {
        let c = srgb(finger_color(k));
        list.line(frames.tip(k).pos, t.pos, [c[0], c[1], c[2], 1.0]);
    }
}

/// A floor grid at `z`, `half` mm each way of `center`, every `step` mm, plus a dark floor.
pub fn add_floor(list: &mut DrawList, center: Vec3, z: f32, half: f32, step: f32) {
    let n = (half / step).ceil() as i32;
    let cx = (center.x / step).round() * step;
    let cy = (center.y / step).round() * step;
    let h = n as f32 * step;
    for i in -n..=n {
        let s = i as f32 * step;
        let major = i % 5 == 0;
        let c = if major {
            [0.16, 0.19, 0.25, 1.0]
        } else {
            [0.075, 0.085, 0.11, 1.0]
        };
        list.line(
            Vec3::new(cx + s, cy - h, z),
            Vec3::new(cx + s, cy + h, z),
            c,
        );
        list.line(
            Vec3::new(cx - h, cy + s, z),
            Vec3::new(cx + h, cy + s, z),
            c,
        );
    }
    list.add(
        Shape::Cube,
        Mat3::IDENTITY,
        Vec3::new(h, h, 1.0),
        Vec3::new(cx, cy, z - 1.5),
        color4([0.018, 0.021, 0.028], 0.0),
    );
}

/// Where a link of an imported model is, in configuration `frames`: the frame it rides on
/// times its offset.
#[must_use]
pub fn link_pose(frames: &TreeFrames, link: &LinkSpec) -> Option<Pose> {
    let frame = match link.frame.finger {
        None => frames.arm.get(link.frame.index),
        Some(k) => frames.fingers.get(k).and_then(|f| f.get(link.frame.index)),
    }?;
    Some(frame.mul(&link.offset.transform("offset").ok()?.to_pose()))
}

/// The visual elements of an imported model's links: the meshes `meshes` holds, boxes,
/// cylinders and spheres. A mesh file not loaded is left out (the stick figure still shows its
/// link); returns how many were.
pub fn add_links(
    list: &mut DrawList,
    model: &HandArm,
    frames: &TreeFrames,
    meshes: &MeshLibrary,
) -> usize {
    let Some(tree) = model.to_spec().tree() else {
        return 0;
    };
    let default = color4(srgb(0xb8bec9), 0.0);
    let mut missing = 0;
    for link in &tree.links {
        let Some(at) = link_pose(frames, link) else {
            continue;
        };
        for v in &link.visuals {
            let Ok(origin) = v.origin.transform("origin") else {
                continue;
            };
            let pose = at.mul(&origin.to_pose());
            // URDF colours are display values: to linear, lifted a little so that black
            // parts stay visible on the dark background.
            let color = v.color.map_or(default, |c| {
                let lin = |x: f64| 0.08 + 0.92 * (x.clamp(0.0, 1.0) as f32).powf(2.2);
                color4([lin(c[0]), lin(c[1]), lin(c[2])], 0.0)
            });
            let v3 = |a: [f64; 3]| Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32);
            match &v.geometry {
                GeometrySpec::Mesh { file, scale } => match meshes.find(file) {
                    Some(i) => list.add_mesh(i, pose.rot, v3(*scale), pose.pos, color),
                    None => missing += 1,
                },
                GeometrySpec::Box { size } => {
                    list.add(Shape::Cube, pose.rot, v3(*size) * 0.5, pose.pos, color);
                }
                GeometrySpec::Cylinder { radius, length } => {
                    let (r, l) = (*radius as f32, *length as f32);
                    list.add(
                        Shape::Cylinder,
                        pose.rot,
                        Vec3::new(r, r, l),
                        pose.pos,
                        color,
                    );
                }
                GeometrySpec::Sphere { radius } => {
                    list.add(
                        Shape::Sphere,
                        pose.rot,
                        Vec3::splat(*radius as f32),
                        pose.pos,
                        color,
                    );
                }
            }
        }
    }
    missing
}

/// The mesh files an imported model's links refer to that `meshes` does not hold, each once.
#[must_use]
pub fn missing_meshes(model: &HandArm, meshes: &MeshLibrary) -> Vec<String> {
    mesh_files(model, meshes, false)
}

/// The mesh files an imported model's links refer to that `meshes` holds (drawn), each once.
#[must_use]
pub fn used_meshes(model: &HandArm, meshes: &MeshLibrary) -> Vec<String> {
    mesh_files(model, meshes, true)
}

/// The mesh files the model's links name that `meshes` holds (`loaded`) or does not.
fn mesh_files(model: &HandArm, meshes: &MeshLibrary, loaded: bool) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for link in model.to_spec().tree().map_or(&[][..], |t| &t.links[..]) {
        for v in &link.visuals {
            if let GeometrySpec::Mesh { file, .. } = &v.geometry {
                if meshes.find(file).is_some() == loaded && !out.contains(file) {
                    out.push(file.clone());
                }
            }
        }
    }
    out
}

/// The whole picture of one configuration: floor, robot (its links' meshes from `meshes`
/// where it has them), scene, error lines.
pub fn build_frame(
    list: &mut DrawList,
    model: &HandArm,
    frames: &TreeFrames,
    style: &RobotStyle,
    meshes: &MeshLibrary,
    scene: Option<&GraspScene>,
    highlight: &Highlight,
) {
    list.clear();
    let base = frames.arm[0].pos;
    add_floor(
        list,
        base,
        style.floor_z,
        1500.0_f32.max(-style.floor_z * 3.5),
        100.0,
    );
    if !highlight.hide_robot {
        let before = list.meshes.len();
        add_links(list, model, frames, meshes);
        if list.meshes.len() > before {
            add_robot(list, model, frames, &style.beside_meshes(), highlight);
        } else {
            add_robot(list, model, frames, style, highlight);
        }
    }
    if let Some(s) = scene {
        add_scene(list, s, highlight.selected, highlight.hovered);
        if highlight.errors {
            add_errors(list, frames, &s.targets());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_model_builds_a_robot() {
        let model = crate::rx90_mai();
        let q = model.mid_configuration();
        let frames = model.forward(&q);
        let style = RobotStyle::for_model(&model);
        let mut list = DrawList::default();
        add_robot(&mut list, &model, &frames, &style, &Highlight::default());
        assert!(list.instances[Shape::Sphere as usize].len() >= 4);
        for inst in list.instances.iter().flatten() {
            assert!(inst.cols.iter().flatten().all(|v| v.is_finite()));
        }
    }
}
