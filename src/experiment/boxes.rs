//! Box grasps on a table: the collision-aware test set. Each grasp is made around a seeded
//! random configuration that is itself clear of the table and of itself, so that the grasp
//! is near something the robot can do: a box standing on the table between the thumb (the
//! last finger) and the other fingers, the thumb's target on one vertical face and the other
//! fingers' on the opposite one, each fingertip's z axis pointing into the box.

use std::sync::Arc;

use glam::{Mat3, Vec3};
use serde_json::json;

use super::{random_configuration, virtual_joints_to_mid, BOX_SOURCE_CLEARANCE_MM};
use crate::collision::{Collider, CollisionTolerances, Environment, Obstacle, Other, Scene};
use crate::grasp::Grasp;
use crate::kinematics::{FrameRef, HandArm, Pose};
use crate::solver::sampling::SplitMix64;

/// How many times the fingers' joints are drawn again for one draw of the arm's.
const FINGER_DRAWS: usize = 20;

/// Draws without a box grasp after which the hand is closed on its boxes instead.
const CLOSING_AFTER: usize = 2000;

/// Margin of the box around the fingertips across the faces and above them (mm).
const BOX_MARGIN_MM: f32 = 15.0;

/// One box grasp: the grasp (its object the box) and the configuration it was made around
/// (radians), which is *not* an answer (its fingertips are not on the faces).
#[derive(Clone, Debug)]
pub struct BoxGrasp {
    /// The targets and the box.
    pub grasp: Grasp,
    /// The configuration the box was placed around.
    pub source: Vec<f32>,
}

/// The table: the half-space below `table_z` (mm), the robot's base links (those riding on
/// the base frame, which cannot move) allowed to touch it.
#[must_use]
pub fn table_scene(model: &HandArm, table_z: f32) -> Scene {
    Scene::from_value(&table_scene_json(model, table_z)).expect("a table scene is valid")
}

/// [`table_scene`] as a scene file's JSON (what `graspik gen --boxes --scene-out` writes).
#[must_use]
pub fn table_scene_json(model: &HandArm, table_z: f32) -> serde_json::Value {
    let geometry = crate::collision::RobotGeometry::of(model);
    let base = FrameRef {
        finger: None,
        index: 0,
    };
    let allow: Vec<_> = geometry
        .bodies
        .iter()
        .filter(|b| b.frame == base)
        .map(|b| json!([b.link, "table"]))
        .collect();
    json!({
        "obstacles": [{"name": "table", "halfspace": {"normal": [0, 0, 1], "offset_mm": table_z}}],
        "allow": allow,
    })
}

/// The box experiment's test set: the collider of `model` in the table scene at `table_z`
/// (mm) with `tolerances`, and `n` box grasps drawn with `seed` in it ([`box_grasps`]): what
/// `graspik validate --boxes`, `graspik bench --boxes` and the wasm bench all solve.
pub fn box_test_set(
    model: &HandArm,
    table_z: f32,
    tolerances: CollisionTolerances,
    seed: u64,
    n: usize,
) -> crate::Result<(Arc<Collider>, Vec<BoxGrasp>)> {
    let collider = Arc::new(Collider::new(
        model,
        table_scene(model, table_z),
        tolerances,
    )?);
    let made = box_grasps(model, &collider, table_z, seed, n);
    Ok((collider, made))
}

/// `n` box grasps drawn with `seed` in `collider`'s scene (a table at `table_z`, mm): see the
/// module. Gives fewer when a model has under two fingers or when 2,000·n draws did not
/// give n (20,000·n for a hand closed on its boxes).
#[must_use]
pub fn box_grasps(
    model: &HandArm,
    collider: &Arc<Collider>,
    table_z: f32,
    seed: u64,
    n: usize,
) -> Vec<BoxGrasp> {
    let mut rng = SplitMix64::new(seed);
    let env = Environment::new(collider.clone(), None);
    let k = model.finger_count();
    let mut out = Vec::with_capacity(n);
    if k < 2 {
        return out;
    }
    let mut near = Vec::new();
    let arm = model.arm_dof();
    'draws: for draw in 0..2000 * n {
        if out.len() == n {
            break;
        }
        // A hand whose drawn postures gave no box grasp in the first draws is closed on its
        // boxes instead; the other hands' test sets are as they always were.
        if draw == CLOSING_AFTER && out.is_empty() {
            return super::closing::closed_grasps(model, collider, table_z, seed, n)
                .into_iter()
                .map(|(grasp, source)| BoxGrasp { grasp, source })
                .collect();
        }
        let mut q = random_configuration(model, &mut rng);
        virtual_joints_to_mid(model, &mut q);
        // The arm first, then the fingers: a pair that involves the arm alone (against the
        // table or itself) draws everything again; otherwise only the fingers' joints are
        // drawn again, up to FINGER_DRAWS times. Rejecting whole configurations
        // would almost never give a clear one on a hand of many links (the Allegro's 30).
        for _ in 0..FINGER_DRAWS {
            env.proximities(&model.forward(&q), BOX_SOURCE_CLEARANCE_MM, &mut near);
            // Links of one robot may sit closer than that by design (the UR5's wrist links'
            // capsules are always within 5 mm of each other): only overlaps count there.
            near.retain(|p| !matches!(p.other, Other::Body(_)) || p.distance < 0.0);
            if near.is_empty() {
                if let Some(grasp) = box_around(model, &q, table_z) {
                    // Only the fingertips may be inside the box: a phalanx or the palm
                    // through it would make a grasp no posture near this one takes.
                    let with_box = Environment::new(collider.clone(), grasp.object().cloned());
                    with_box.proximities(&model.forward(&q), 0.0, &mut near);
                    if !near.iter().any(|p| p.other == Other::Object) {
                        out.push(BoxGrasp { grasp, source: q });
                    }
                }
                continue 'draws;
            }
            let bodies = &env.collider().robot().bodies;
            let on_arm = |b: usize| bodies[b].frame.finger.is_none();
            let arm_only = near.iter().any(|p| {
                on_arm(p.body)
                    && match p.other {
                        Other::Body(o) => on_arm(o),
                        Other::Obstacle(_) | Other::Object => true,
                    }
            });
            if arm_only {
                continue 'draws;
            }
            for (i, v) in q.iter_mut().enumerate().skip(arm) {
                let (lo, hi) = model.limits(i);
                *v = rng.range(lo, hi);
            }
            virtual_joints_to_mid(model, &mut q);
        }
    }
    out
}

/// The direction across the box, from the thumb (the last fingertip) to the others' mean,
/// level; `None` when they are within 20 mm of each other across.
fn across(tips: &[Pose]) -> Option<Vec3> {
    let k = tips.len();
    let thumb = tips[k - 1].pos;
    let mean = tips[..k - 1].iter().map(|t| t.pos).sum::<Vec3>() / (k - 1) as f32;
    let a = mean - thumb;
    let flat = Vec3::new(a.x, a.y, 0.0);
    (flat.length() >= 20.0).then(|| flat.normalize())
}

/// Whether a fingertip frame's z axis is within 45° of `n`.
fn facing(tip: &Pose, n: Vec3) -> bool {
    tip.rot.z_axis.dot(n) >= std::f32::consts::FRAC_1_SQRT_2
}

/// The box grasp around configuration `q`, if its fingertips allow one (the thumb at least
/// 20 mm across from the others, every fingertip 20 mm above the table and facing its face
/// within 45°).
fn box_around(model: &HandArm, q: &[f32], table_z: f32) -> Option<Grasp> {
    let tips = model.fingertips(q);
    let k = tips.len();
    let x = across(&tips)?;
    if tips.iter().any(|t| t.pos.z < table_z + 20.0) {
        return None;
    }
    let y = Vec3::Z.cross(x);
    // The fingertips already face the box's faces within 45° (the targets' normals are then
    // turned onto the faces): a posture the hand can bend to.
    if !facing(&tips[k - 1], x) || !(0..k - 1).all(|i| facing(&tips[i], -x)) {
        return None;
    }
    let thumb = tips[k - 1].pos;
    let mean = tips[..k - 1].iter().map(|t| t.pos).sum::<Vec3>() / (k - 1) as f32;
    let (s_thumb, s_others) = (thumb.dot(x), mean.dot(x));
    let ys: Vec<f32> = tips.iter().map(|t| t.pos.dot(y)).collect();
    let (y_lo, y_hi) = ys
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let z_hi = tips
        .iter()
        .map(|t| t.pos.z)
        .fold(f32::NEG_INFINITY, f32::max)
        + BOX_MARGIN_MM;
    let size = [
        s_others - s_thumb,
        y_hi - y_lo + 2.0 * BOX_MARGIN_MM,
        z_hi - table_z,
    ];
    let centre = x * (0.5 * (s_thumb + s_others))
        + y * (0.5 * (y_lo + y_hi))
        + Vec3::Z * (0.5 * (table_z + z_hi));
    let yaw = libm::atan2f(x.y, x.x).to_degrees();
    let object = Obstacle::from_value(
        &json!({"name": "box", "box": {
            "size_mm": size, "xyz_mm": centre.to_array(), "rpy_deg": [0.0, 0.0, yaw]}}),
        "object",
        false,
    )
    .ok()?;
    // Each target on its face, its z axis into the box, its x axis up.
    let frame = |z: Vec3| Mat3::from_cols(Vec3::Z, z.cross(Vec3::Z), z);
    let targets: Vec<Pose> = tips
        .iter()
        .enumerate()
        .map(|(i, t)| {
            if i == k - 1 {
                Pose::new(frame(x), t.pos + x * (s_thumb - t.pos.dot(x)))
            } else {
                Pose::new(frame(-x), t.pos + x * (s_others - t.pos.dot(x)))
            }
        })
        .collect();
    Some(Grasp::new(targets).ok()?.with_object(Some(object)))
}
