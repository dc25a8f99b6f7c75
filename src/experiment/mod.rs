//! The test sets of Section V, above the solver layer and seeded so that every target (the
//! command line, the criterion benches, the wasm timing) builds the very same grasps: random reachable grasps (forward
//! kinematics of random joint values inside the limits), smooth joint-space paths, and grasps
//! that no configuration reaches.

use glam::Vec3;

use crate::grasp::Grasp;
use crate::kinematics::{orthonormalize, HandArm, Pose};
use crate::solver::sampling::SplitMix64;

mod boxes;
mod closing;
pub use boxes::{box_grasps, box_test_set, table_scene, table_scene_json, BoxGrasp};

/// How far the configuration a box grasp is made around stays from the table (mm); its
/// links only need to be apart from each other.
pub const BOX_SOURCE_CLEARANCE_MM: f32 = 5.0;

/// Uniform random joint values inside the limits (radians).
#[must_use]
pub fn random_configuration(model: &HandArm, rng: &mut SplitMix64) -> Vec<f32> {
    (0..model.dof())
        .map(|i| {
            let (lo, hi) = model.limits(i);
            rng.range(lo, hi)
        })
        .collect()
}

/// The paper's experiment: `n` configurations drawn with `seed` and the grasps they realise.
#[must_use]
pub fn random_grasps(model: &HandArm, seed: u64, n: usize) -> Vec<(Vec<f32>, Grasp)> {
    random_grasps_with(model, seed, n, false)
}

/// [`random_grasps`], optionally with the fingertips' virtual joints (θ11–θ13 of every MA-I
/// finger; the contact-sphere joints of an imported hand) put at mid-range after the
/// draw, so that only the real joints are random. The other values drawn are the same.
#[must_use]
pub fn random_grasps_with(
    model: &HandArm,
    seed: u64,
    n: usize,
    virtual_mid: bool,
) -> Vec<(Vec<f32>, Grasp)> {
    random_grasp_iter(model, seed, virtual_mid)
        .take(n)
        .collect()
}

/// The grasps of [`random_grasps_with`], one at a time and without end: the same sequence for
/// the same seed, for writers that stream any number of them.
pub fn random_grasp_iter(
    model: &HandArm,
    seed: u64,
    virtual_mid: bool,
) -> impl Iterator<Item = (Vec<f32>, Grasp)> + '_ {
    let mut rng = SplitMix64::new(seed);
    std::iter::from_fn(move || {
        let mut q = random_configuration(model, &mut rng);
        if virtual_mid {
            virtual_joints_to_mid(model, &mut q);
        }
        let g = Grasp::from_configuration(model, &q);
        Some((q, g))
    })
}

/// Puts every virtual joint (the fingertip contacts' joints, Section II-B: for the MA-I the
/// last three of every finger) at mid-range.
pub fn virtual_joints_to_mid(model: &HandArm, q: &mut [f32]) {
    for (i, v) in q.iter_mut().enumerate() {
        if model.is_virtual(i) {
            let (lo, hi) = model.limits(i);
            *v = 0.5 * (lo + hi);
        }
    }
}

/// A smooth joint-space path of `steps` configurations: from a random configuration to another
/// one at most `span` radians away in every joint (inside the limits), eased by smoothstep so
/// that it starts and ends at rest.
#[must_use]
pub fn smooth_path(
    model: &HandArm,
    rng: &mut SplitMix64,
    steps: usize,
    span: f32,
) -> Vec<Vec<f32>> {
    let a = random_configuration(model, rng);
    let b: Vec<f32> = a
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let (lo, hi) = model.limits(i);
            (v + rng.range(-span, span)).clamp(lo, hi)
        })
        .collect();
    (0..steps)
        .map(|s| {
            let t = if steps > 1 {
                s as f32 / (steps - 1) as f32
            } else {
                0.0
            };
            let t = t * t * (3.0 - 2.0 * t);
            a.iter()
                .zip(&b)
                .enumerate()
                .map(|(i, (&x, &y))| {
                    let (lo, hi) = model.limits(i);
                    (x + (y - x) * t).clamp(lo, hi)
                })
                .collect()
        })
        .collect()
}

/// `count` paths of `steps` configurations each (see [`smooth_path`]), drawn with `seed`.
#[must_use]
pub fn smooth_paths(
    model: &HandArm,
    seed: u64,
    count: usize,
    steps: usize,
    span: f32,
) -> Vec<Vec<Vec<f32>>> {
    let mut rng = SplitMix64::new(seed);
    (0..count)
        .map(|_| smooth_path(model, &mut rng, steps, span))
        .collect()
}

/// How an unreachable grasp was made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Unreachable {
    /// One fingertip of a reachable grasp moved [`FINGER_SHIFT_MM`] away from the others.
    FingerMoved,
    /// A whole reachable grasp moved [`ARM_SHIFT_MM`] away from the base.
    OutOfReach,
    /// One fingertip of a reachable grasp moved [`NUDGE_MM`] in a random direction, its
    /// rotation kept: inside the distance bounds mostly, and unreachable mostly, not always.
    FingerNudged,
}

/// How far [`Unreachable::FingerNudged`] moves a fingertip (mm, uniform).
pub const NUDGE_MM: (f32, f32) = (100.0, 300.0);

/// How far [`Unreachable::FingerMoved`] moves a fingertip (mm). The MA-I's fingertips are never
/// more than about 400 mm apart (tested), so a fingertip this far from the others' centroid
/// cannot be reached together with them.
pub const FINGER_SHIFT_MM: f32 = 1000.0;

/// How far [`Unreachable::OutOfReach`] moves a grasp (mm). The RX90 with the hand reaches about
/// 1,400 mm from its base (tested: under 1,500).
pub const ARM_SHIFT_MM: f32 = 5000.0;

/// `n` grasps of each kind of [`Unreachable`], built from reachable grasps drawn with `seed`
/// (no [`Unreachable::FingerMoved`] for a one-finger model). A moved grasp that would leave
/// the accepted coordinates (±[`crate::grasp::MAX_POSITION_MM`], a model reaching near them)
/// is left out: fewer than `n` of that kind then.
#[must_use]
pub fn unreachable_grasps(model: &HandArm, seed: u64, n: usize) -> Vec<(Unreachable, Grasp)> {
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::with_capacity(2 * n);
    for _ in 0..n {
        let q = random_configuration(model, &mut rng);
        let tips = model.fingertips(&q);
        // One fingertip pushed away from the centroid of the others (a hand of one finger has
        // no others: that kind is left out for it).
        let k = (rng.next_u64() % tips.len() as u64) as usize;
        let others: Vec<Vec3> = tips
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != k)
            .map(|(_, t)| t.pos)
            .collect();
        let centroid = if others.is_empty() {
            Vec3::ZERO
        } else {
            others.iter().copied().sum::<Vec3>() / others.len() as f32
        };
        let away = (tips[k].pos - centroid).try_normalize().unwrap_or(Vec3::X);
        if tips.len() > 1 {
            let mut moved = tips.clone();
            moved[k].pos = centroid + away * FINGER_SHIFT_MM;
            out.extend(grasp_of(moved).map(|g| (Unreachable::FingerMoved, g)));
        }

        // The whole grasp moved away from the base, in the direction of its centroid.
        let c = tips.iter().map(|t| t.pos).sum::<Vec3>() / tips.len() as f32;
        let dir = c.try_normalize().unwrap_or(Vec3::X);
        let moved: Vec<Pose> = tips
            .iter()
            .map(|t| Pose::new(t.rot, t.pos + dir * ARM_SHIFT_MM))
            .collect();
        out.extend(grasp_of(moved).map(|g| (Unreachable::OutOfReach, g)));
    }
    // Its own stream, so that the other kinds' grasps stay what they were.
    let mut rng = SplitMix64::new(seed ^ 0x6e75_6467_6564);
    for _ in 0..n {
        let q = random_configuration(model, &mut rng);
        let mut tips = model.fingertips(&q);
        let k = (rng.next_u64() % tips.len() as u64) as usize;
        let dir = loop {
            let v = Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            if (0.01..=1.0).contains(&v.length_squared()) {
                break v.normalize();
            }
        };
        tips[k].pos += dir * rng.range(NUDGE_MM.0, NUDGE_MM.1);
        out.extend(grasp_of(tips).map(|g| (Unreachable::FingerNudged, g)));
    }
    out
}

/// The grasp of frames made by forward kinematics, their rotations orthonormalised first (so
/// that the test set is the same whatever `Grasp::new` keeps of a near-exact rotation); `None`
/// if they leave the accepted coordinates.
fn grasp_of(targets: Vec<Pose>) -> Option<Grasp> {
    let targets = targets
        .into_iter()
        .map(|t| Pose::new(orthonormalize(t.rot), t.pos))
        .collect();
    Grasp::new(targets).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::rx90_mai;

    #[test]
    fn virtual_mid_changes_only_the_virtual_joints() {
        let model = rx90_mai();
        let all = random_grasps_with(&model, 3, 5, false);
        let mid = random_grasps_with(&model, 3, 5, true);
        for ((qa, _), (qm, gm)) in all.iter().zip(&mid) {
            for i in 0..model.dof() {
                // The MA-I's virtual joints, counted from the appendix: θ11–θ13 of every finger.
                let virtual_joint = i >= model.arm_dof() && (i - model.arm_dof()) % 7 >= 4;
                let (lo, hi) = model.limits(i);
                if virtual_joint {
                    assert_eq!(qm[i], 0.5 * (lo + hi), "{}", model.joint_name(i));
                } else {
                    assert_eq!(qm[i], qa[i], "{}", model.joint_name(i));
                }
            }
            assert_eq!(gm, &Grasp::from_configuration(&model, qm));
        }
    }

    #[test]
    fn random_grasps_are_seeded_and_inside_the_limits() {
        let model = rx90_mai();
        let a = random_grasps(&model, 7, 20);
        let b = random_grasps(&model, 7, 20);
        assert_eq!(a, b);
        for (q, _) in &a {
            model.check_joints(q, 0.0).unwrap();
        }
        assert_ne!(random_grasps(&model, 8, 1)[0].0, a[0].0);
    }

    #[test]
    fn unreachable_shifts_exceed_the_workspace() {
        // Brute force over many random configurations: fingertip spread and reach.
        let model = rx90_mai();
        let mut rng = SplitMix64::new(99);
        let (mut spread, mut reach) = (0.0f32, 0.0f32);
        for _ in 0..5000 {
            let q = random_configuration(&model, &mut rng);
            let tips = model.fingertips(&q);
            for a in &tips {
                reach = reach.max(a.pos.length());
                for b in &tips {
                    spread = spread.max((a.pos - b.pos).length());
                }
            }
        }
        assert!(spread < 400.0, "fingertips {spread} mm apart");
        assert!(reach < 1500.0, "reach {reach} mm");
        // A fingertip at FINGER_SHIFT_MM from the others' centroid is farther than the spread
        // from at least one of them; a grasp moved by ARM_SHIFT_MM is beyond the reach.
        assert!(FINGER_SHIFT_MM > 2.0 * spread);
        assert!(ARM_SHIFT_MM > 2.0 * reach);
    }

    #[test]
    fn paths_are_smooth() {
        let model = rx90_mai();
        let paths = smooth_paths(&model, 3, 2, 50, 0.5);
        for p in &paths {
            assert_eq!(p.len(), 50);
            for w in p.windows(2) {
                let d = w[0]
                    .iter()
                    .zip(&w[1])
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0f32, f32::max);
                assert!(d < 2.0 * 0.5 * 1.5 / 49.0 + 1e-6, "step {d}");
            }
        }
    }
}
