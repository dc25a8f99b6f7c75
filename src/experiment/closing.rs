//! Box grasps made by closing the hand on a box (GraspIt!'s auto-grasp, in joint space), for
//! hands whose random postures almost never face a box across: of 10,000 draws of the UR5 +
//! Allegro, 2 had the thumb and the three fingers facing each other, and none of those left
//! the phalanges out of the box between them.
//!
//! A box stands on the table between the thumb (the last finger) and the other fingertips of
//! a drawn configuration, narrower than the gap between them. Each finger then closes along a
//! straight line in its joint space, towards a drawn posture whose fingertip is inside the
//! box, and stops where its fingertip sphere first touches the box; that must be on its face
//! (the thumb's or the others'). The contact joints are then turned so that each contact
//! frame's z axis is the face's inward normal. The configuration is an exact answer of its
//! grasp (the targets are its fingertips' frames) and collision-free: no link but the
//! fingertips touches the box, and nothing touches the table or itself.
//!
//! Most draws give nothing (one grasp in 3,500 to 4,600 draws of the UR5 + Allegro in two
//! runs: the open hand's palm or phalanges in the way of the box, a finger that cannot reach
//! its face, a distal box through the face beside its sphere's contact), so the draws run in
//! chunks on the machine's threads: about 0.3 s per grasp on 2 cores.

use glam::{Mat3, Vec3};
use serde_json::json;

use std::sync::Arc;

use super::{random_configuration, virtual_joints_to_mid, BOX_SOURCE_CLEARANCE_MM};
use crate::collision::{Collider, Environment, Obstacle, Other};
use crate::grasp::Grasp;
use crate::kinematics::{Contact, HandArm, Pose, TreeFrames};
use crate::solver::sampling::SplitMix64;

/// The share of each finger joint's range, from its lower limit, that the open hand's
/// posture is drawn from.
const OPEN_FRACTION: f32 = 0.5;
/// Postures drawn for each finger to close towards.
const CLOSING_DRAWS: usize = 64;
/// Steps of the scan along a closing line before the bisection, and bisection steps.
const SCAN_STEPS: usize = 16;
const BISECTION_STEPS: usize = 24;
/// The box's width as a fraction of the free gap between the fingertip spheres.
const WIDTH_FRACTION: (f32, f32) = (0.05, 0.25);
/// How closely a contact frame's z axis must match its face's normal (cosine of 0.5°).
const NORMAL_COS: f32 = 0.999_96;
/// The box's margin around the fingertips sideways, and its top above the highest fingertip
/// sphere's centre (mm): the spheres touch its side faces, the palm stays above it.
const MARGIN_MM: f32 = 3.0;
const TOP_MM: f32 = 2.0;
/// How many times the box's top may be lowered below the open hand's links.
const MAX_LOWERING: usize = 8;
/// The deepest any link but a fingertip may be in the box (mm): half the tolerance.
const SOURCE_DEPTH_MM: f32 = 0.5;

/// A grasp made and its exact, collision-free answer (radians).
type Made = (Grasp, Vec<f32>);

/// Draws per grasp asked for before [`closed_grasps`] gives fewer.
const DRAWS_PER_GRASP: usize = 20_000;
/// Draws per chunk: each chunk draws from its own generator, so that chunks run on threads in
/// any order and the set is the same for any number of threads.
const CHUNK: usize = 256;

/// `n` box grasps made by closing the hand ([`close_on_box`]) on configurations drawn with
/// `seed`, in chunks of draws on the machine's threads (one thread in wasm); fewer when
/// 20,000·n draws did not give n.
pub(super) fn closed_grasps(
    model: &HandArm,
    collider: &Arc<Collider>,
    table_z: f32,
    seed: u64,
    n: usize,
) -> Vec<Made> {
    let base = SplitMix64::new(seed ^ 0xC105_1A6E).next_u64();
    let chunk = |c: usize| {
        let mut rng = SplitMix64::new(base ^ c as u64);
        let mut out = Vec::new();
        for _ in 0..CHUNK {
            let mut q = random_configuration(model, &mut rng);
            virtual_joints_to_mid(model, &mut q);
            out.extend(close_on_box(model, collider, &q, table_z, &mut rng));
        }
        out
    };
    let threads = threads();
    let chunks = (DRAWS_PER_GRASP * n).div_ceil(CHUNK);
    let mut out = Vec::with_capacity(n);
    let mut next = 0;
    while out.len() < n && next < chunks {
        let window = (next..chunks.min(next + 4 * threads)).collect::<Vec<_>>();
        next += window.len();
        for made in run_chunks(&window, threads, &chunk) {
            out.extend(made);
        }
    }
    out.truncate(n);
    out
}

#[cfg(not(target_arch = "wasm32"))]
fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

#[cfg(target_arch = "wasm32")]
fn threads() -> usize {
    1
}

/// `chunk` of each of `window`, in its order, on up to `threads` threads.
fn run_chunks<F: Fn(usize) -> Vec<Made> + Sync>(
    window: &[usize],
    threads: usize,
    chunk: &F,
) -> Vec<Vec<Made>> {
    if threads <= 1 {
        return window.iter().map(|&c| chunk(c)).collect();
    }
    let per = window.len().div_ceil(threads);
    std::thread::scope(|s| {
        let handles: Vec<_> = window
            .chunks(per)
            .map(|part| s.spawn(move || part.iter().map(|&c| chunk(c)).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a box-making thread does not panic"))
            .collect()
    })
}

/// A box, level on the table: centre, the unit axis across (thumb to the other fingers), half
/// extents along (across, sideways, up).
struct LevelBox {
    centre: Vec3,
    rot: Mat3,
    half: Vec3,
}

impl LevelBox {
    /// Signed distance from `p` and the outward normal of the nearest face there (world).
    fn sdf(&self, p: Vec3) -> (f32, Vec3) {
        let (d, _, n) =
            crate::collision::box_sdf(self.rot.transpose() * (p - self.centre), self.half);
        (d, self.rot * n)
    }
}

/// The centre of finger `k`'s fingertip sphere at `tip` (its frame's z axis is the outward
/// normal at the contact point).
fn sphere_centre(tip: &Pose, radius: f32) -> Vec3 {
    tip.pos - tip.rot.z_axis * radius
}

/// The box grasp made by closing the hand of configuration `q` (its arm and the table already
/// clear) on a box between its fingertips, if one can be made; see the module.
fn close_on_box(
    model: &HandArm,
    collider: &Arc<Collider>,
    q: &[f32],
    table_z: f32,
    rng: &mut SplitMix64,
) -> Option<(Grasp, Vec<f32>)> {
    let k = model.finger_count();
    let radii: Vec<f32> = model
        .fingers()
        .iter()
        .map(|f| match f.contact {
            Contact::Sphere { radius } => Some(radius),
            Contact::TipFrame => None,
        })
        .collect::<Option<_>>()?;
    let mut q = q.to_vec();
    // An open hand: the fingers' real joints drawn in the lower half of their ranges (for
    // the Allegro: straight to half bent).
    for (i, v) in q.iter_mut().enumerate().skip(model.arm_dof()) {
        if !model.is_virtual(i) {
            let (lo, hi) = model.limits(i);
            *v = rng.range(lo, lo + OPEN_FRACTION * (hi - lo));
        }
    }
    reach_down(model, &mut q, &radii, table_z, rng)?;
    let env = Environment::new(collider.clone(), None);
    let mut near = Vec::new();
    env.proximities(&model.forward(&q), BOX_SOURCE_CLEARANCE_MM, &mut near);
    let bodies = &collider.robot().bodies;
    let on_arm = |b: usize| bodies[b].frame.finger.is_none();
    if near.iter().any(|p| {
        on_arm(p.body)
            && match p.other {
                Other::Body(o) => on_arm(o) && p.distance < 0.0,
                Other::Obstacle(_) | Other::Object => true,
            }
    }) {
        return None;
    }
    let frames = model.forward(&q);
    let centres: Vec<Vec3> = radii
        .iter()
        .enumerate()
        .map(|(f, &r)| sphere_centre(frames.tip(f), r))
        .collect();
    // Across: from the thumb's sphere to the others' mean, level.
    let thumb = centres[k - 1];
    let mean = centres[..k - 1].iter().sum::<Vec3>() / (k - 1) as f32;
    let flat = Vec3::new(mean.x - thumb.x, mean.y - thumb.y, 0.0);
    let r_max = radii.iter().copied().fold(0.0, f32::max);
    let gap = flat.length() - 2.0 * r_max;
    if gap < 20.0 {
        return None;
    }
    let x = flat.normalize();
    let y = Vec3::Z.cross(x);
    let width = gap * rng.range(WIDTH_FRACTION.0, WIDTH_FRACTION.1);
    let mid = 0.5 * (thumb.dot(x) + mean.dot(x));
    let (y_lo, y_hi) = centres
        .iter()
        .map(|c| c.dot(y))
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if centres
        .iter()
        .zip(&radii)
        .any(|(c, r)| c.z - r < table_z + 10.0)
    {
        return None;
    }
    // The top just above the highest fingertip sphere's centre, lowered below whatever
    // other link of the open hand it would hold; the spheres' centres stay below it, so that
    // they touch its side faces.
    let mut z_top = centres
        .iter()
        .map(|c| c.z)
        .fold(f32::NEG_INFINITY, f32::max)
        + TOP_MM;
    let mut lowered = 0;
    let (b, object, with_box) = loop {
        if lowered > MAX_LOWERING || (centres.iter().any(|c| c.z > z_top)) {
            return None;
        }
        let half = Vec3::new(
            0.5 * width,
            0.5 * (y_hi - y_lo) + r_max + MARGIN_MM,
            0.5 * (z_top - table_z),
        );
        let b = LevelBox {
            centre: x * mid + y * (0.5 * (y_lo + y_hi)) + Vec3::Z * (0.5 * (z_top + table_z)),
            rot: Mat3::from_cols(x, y, Vec3::Z),
            half,
        };
        let object = Obstacle::from_value(
            &json!({"name": "box", "box": {
                "size_mm": (half * 2.0).to_array(), "xyz_mm": b.centre.to_array(),
                "rpy_deg": [0.0, 0.0, libm::atan2f(x.y, x.x).to_degrees()]}}),
            "object",
            false,
        )
        .ok()?;
        let with_box = Environment::new(collider.clone(), Some(object.clone()));
        with_box.proximities(&frames, -SOURCE_DEPTH_MM, &mut near);
        let deepest = near
            .iter()
            .filter(|p| p.other == Other::Object)
            .map(|p| p.distance)
            .fold(f32::INFINITY, f32::min);
        if deepest.is_infinite() {
            break (b, object, with_box);
        }
        z_top += deepest - TOP_MM;
        lowered += 1;
    };
    // Every fingertip starts outside the box.
    if centres.iter().zip(&radii).any(|(c, &r)| b.sdf(*c).0 <= r) {
        return None;
    }
    for (f, &radius) in radii.iter().enumerate() {
        let face = if f == k - 1 { -x } else { x };
        let clear = |q: &[f32], near: &mut Vec<_>| {
            with_box.proximities(&model.forward(q), -SOURCE_DEPTH_MM, near);
            !near
                .iter()
                .any(|p: &crate::collision::Proximity| bodies[p.body].frame.finger == Some(f))
        };
        close_finger(model, &mut q, f, radius, &b, face, rng, clear)?;
        turn_contact(model, &mut q, f, -face)?;
    }
    // Only the fingertips touch the box; nothing else collides.
    let frames = model.forward(&q);
    with_box.proximities(&frames, -SOURCE_DEPTH_MM, &mut near);
    if !near.is_empty() {
        return None;
    }
    env.proximities(&frames, BOX_SOURCE_CLEARANCE_MM, &mut near);
    if near
        .iter()
        .any(|p| !matches!(p.other, Other::Body(_)) || p.distance < 0.0)
    {
        return None;
    }
    let targets = (0..k).map(|f| *frames.tip(f)).collect();
    let grasp = Grasp::new(targets).ok()?.with_object(Some(object));
    Some((grasp, q))
}

/// Turns the hand of `q` to reach down: the direction from its palm to its fingertips to
/// straight down tilted by up to 30° in a drawn direction, turned about it by a drawn angle,
/// the lowest fingertip sphere 10 to 80 mm above the table; the arm solved for that palm pose
/// by damped least squares from its drawn configuration.
fn reach_down(
    model: &HandArm,
    q: &mut [f32],
    radii: &[f32],
    table_z: f32,
    rng: &mut SplitMix64,
) -> Option<()> {
    let frames = model.forward(q);
    let palm = model.hand_frame(&frames.arm, q);
    let rel: Vec<Vec3> = frames
        .fingers
        .iter()
        .zip(radii)
        .map(|(f, &r)| sphere_centre(f.last().expect("a tip frame"), r) - palm.pos)
        .collect();
    let towards = (rel.iter().sum::<Vec3>() / rel.len() as f32).try_normalize()?;
    let tilt = rng.range(0.0, 30f32.to_radians());
    let heading = rng.range(0.0, std::f32::consts::TAU);
    let down = Vec3::new(
        tilt.sin() * heading.cos(),
        tilt.sin() * heading.sin(),
        -tilt.cos(),
    );
    let turn = glam::Quat::from_axis_angle(down, rng.range(0.0, std::f32::consts::TAU))
        * glam::Quat::from_rotation_arc(towards, down);
    let turn = Mat3::from_quat(turn);
    let lowest = rel
        .iter()
        .zip(radii)
        .map(|(c, r)| (turn * *c).z - r)
        .fold(f32::INFINITY, f32::min);
    let mut pos = palm.pos;
    pos.z = table_z + rng.range(10.0, 80.0) - lowest;
    let target = Pose::new(turn * palm.rot, pos);
    let l = crate::solver::Tolerances::default().weight_l;
    let e2 = crate::solver::solve_arm(model, &target, l, q, 60);
    (e2 < 1e-4).then_some(())
}

/// Closes finger `f` of `q` on box `b`: along the line to a drawn posture whose fingertip
/// sphere is inside the box, up to where the sphere first touches it, which must be on the
/// face of outward normal `face`. `None` when no drawn line does.
#[allow(clippy::too_many_arguments)]
fn close_finger(
    model: &HandArm,
    q: &mut [f32],
    f: usize,
    radius: f32,
    b: &LevelBox,
    face: Vec3,
    rng: &mut SplitMix64,
    mut clear: impl FnMut(&[f32], &mut Vec<crate::collision::Proximity>) -> bool,
) -> Option<()> {
    let mut near = Vec::new();
    let start = model.finger_start(f);
    let joints: Vec<usize> = (start..start + model.fingers()[f].joints.len())
        .filter(|&i| !model.is_virtual(i))
        .collect();
    let from: Vec<f32> = joints.iter().map(|&i| q[i]).collect();
    let mut trial = q.to_vec();
    let mut frames = TreeFrames::default();
    // The gap between the fingertip sphere and the box at `t` along the line to `to`, with
    // the outward normal of the box's face nearest the sphere's centre.
    let mut gap = |trial: &mut Vec<f32>, to: &[f32], t: f32| -> (f32, Vec3) {
        for ((&i, a), z) in joints.iter().zip(&from).zip(to) {
            trial[i] = a + (z - a) * t;
        }
        model.forward_into(trial, &mut frames);
        let (d, n) = b.sdf(sphere_centre(frames.tip(f), radius));
        (d - radius, n)
    };
    for _ in 0..CLOSING_DRAWS {
        let to: Vec<f32> = joints
            .iter()
            .map(|&i| {
                let (lo, hi) = model.limits(i);
                rng.range(lo, hi)
            })
            .collect();
        // Its fingertip sphere's centre inside the box.
        if gap(&mut trial, &to, 1.0).0 > -radius {
            continue;
        }
        let Some(hit) = (1..=SCAN_STEPS)
            .map(|s| s as f32 / SCAN_STEPS as f32)
            .find(|&t| gap(&mut trial, &to, t).0 <= 0.0)
        else {
            continue;
        };
        let (mut lo, mut hi) = (hit - 1.0 / SCAN_STEPS as f32, hit);
        for _ in 0..BISECTION_STEPS {
            let m = 0.5 * (lo + hi);
            if gap(&mut trial, &to, m).0 > 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        // Just outside (the sphere touching, not penetrating): on its face?
        let (_, n) = gap(&mut trial, &to, lo);
        if n.dot(face) < 0.999 {
            continue;
        }
        if !clear(&trial, &mut near) {
            continue;
        }
        q.copy_from_slice(&trial);
        return Some(());
    }
    None
}

/// Turns finger `f`'s contact joints (the first two virtual joints: the point on the sphere)
/// so that its contact frame's z axis is `normal`: a grid over their ranges, then coordinate
/// descent. `None` when their ranges do not reach it within 0.5°.
fn turn_contact(model: &HandArm, q: &mut [f32], f: usize, normal: Vec3) -> Option<()> {
    let start = model.finger_start(f);
    let virtuals: Vec<usize> = (start..start + model.fingers()[f].joints.len())
        .filter(|&i| model.is_virtual(i))
        .take(2)
        .collect();
    let [ja, jb] = virtuals[..] else {
        return None;
    };
    let mut frames = TreeFrames::default();
    let mut cos = |q: &mut [f32], a: f32, b: f32| {
        q[ja] = a;
        q[jb] = b;
        model.forward_into(q, &mut frames);
        frames.tip(f).rot.z_axis.dot(normal)
    };
    let ((alo, ahi), (blo, bhi)) = (model.limits(ja), model.limits(jb));
    let (mut best, mut a, mut b) = (f32::NEG_INFINITY, q[ja], q[jb]);
    for i in 0..=24 {
        for j in 0..=12 {
            let (x, y) = (
                alo + (ahi - alo) * i as f32 / 24.0,
                blo + (bhi - blo) * j as f32 / 12.0,
            );
            let c = cos(q, x, y);
            if c > best {
                (best, a, b) = (c, x, y);
            }
        }
    }
    let mut step = 0.5 * ((ahi - alo) / 24.0).max((bhi - blo) / 12.0);
    while step > 1e-5 {
        let mut moved = false;
        for (da, db) in [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)] {
            let (x, y) = ((a + da).clamp(alo, ahi), (b + db).clamp(blo, bhi));
            let c = cos(q, x, y);
            if c > best {
                (best, a, b, moved) = (c, x, y, true);
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    q[ja] = a;
    q[jb] = b;
    (best >= NORMAL_COS).then_some(())
}
