//! Arbitrary finite targets (positions and rotations from the input's bytes) solved by one of
//! the methods (the first byte picks it) with a small iteration budget, so that each input is
//! bounded in time: an error or an answer, never a panic, answers inside the limits, and every
//! "found" re-checked here by forward kinematics.
#![no_main]

use glam::{Mat3, Vec3};
use graspik::solver::metric;
use graspik::{rx90_mai, Grasp, Method, Pose, SolverConfig, Start};
use libfuzzer_sys::fuzz_target;

fn floats(data: &[u8]) -> impl Iterator<Item = f32> + '_ {
    data.chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
}

fuzz_target!(|data: &[u8]| {
    let Some((&pick, data)) = data.split_first() else {
        return;
    };
    let model = rx90_mai();
    let mut f = floats(data).filter(|v| v.is_finite());
    let mut targets = Vec::new();
    for _ in 0..model.finger_count() {
        let (Some(x), Some(y), Some(z), Some(ax), Some(ay), Some(az), Some(angle)) = (
            f.next(),
            f.next(),
            f.next(),
            f.next(),
            f.next(),
            f.next(),
            f.next(),
        ) else {
            return;
        };
        let axis = Vec3::new(ax, ay, az).try_normalize().unwrap_or(Vec3::Z);
        targets.push(Pose::new(
            Mat3::from_axis_angle(axis, angle % 7.0),
            Vec3::new(x, y, z),
        ));
    }
    let Ok(grasp) = Grasp::new(targets) else {
        return; // out of range or not a rotation: refused by name, as it should
    };
    {
        let method = Method::ALL[usize::from(pick) % Method::ALL.len()];
        let mut config = method.default_config();
        match &mut config {
            SolverConfig::Paper(p) => p.tolerances.max_iterations = 60,
            SolverConfig::Dls(p) => p.tolerances.max_iterations = 15,
            SolverConfig::Fast(p) => p.tolerances.max_iterations = 40,
        }
        let sol = config
            .solve(&model, &grasp, Start::Sequence)
            .expect("a valid grasp solves");
        model
            .check_joints(&sol.joints, 0.0)
            .expect("answers stay inside the limits");
        let tips = model.fingertips(&sol.joints);
        let fk = tips
            .iter()
            .zip(grasp.targets())
            .map(|(t, g)| metric::objective(t, g, 1.0 / (80.0 * 80.0)))
            .sum::<f32>()
            / tips.len() as f32;
        assert_eq!(
            sol.found,
            fk < 1e-5,
            "{method:?}: found {} but FK gives F = {fk}",
            sol.found
        );
    }
});
