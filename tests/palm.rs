//! The rigid-palm certificate: it never rejects a reachable grasp (120,000 configurations of
//! four models, by forward kinematics), and what it proves unreachable no method reaches with
//! ten times its budget.
#![cfg(not(target_arch = "wasm32"))]

mod support;

use glam::Vec3;
use graspik::experiment::{unreachable_grasps, Unreachable};
use graspik::kinematics::{PalmVerdict, ReachBounds, Slack};
use graspik::solver::sampling::SplitMix64;
use graspik::{rx90_mai, Method, Start};
use support::random_configuration;

#[test]
fn the_rigid_palm_never_rejects_a_reachable_grasp() {
    // Forward kinematics of random configurations inside the limits: every one is reachable
    // exactly, so no slack at all may be needed for the certificate to let it through.
    let none = Slack {
        position_mm: 0.0,
        chord: 0.0,
    };
    let mut rng = SplitMix64::new(2027);
    let mut checked = 0;
    for model in support::varied_models(78, true) {
        let palm = model.palm_bounds();
        let mut undecided = 0;
        for _ in 0..30_000 {
            let q = random_configuration(&model, &mut rng);
            let tips = model.fingertips(&q);
            match palm.certify(&tips, none) {
                PalmVerdict::Unreachable { cells } => panic!(
                    "{}: a reachable grasp proved unreachable over {cells} cells: {q:?}",
                    model.name()
                ),
                PalmVerdict::Undecided => undecided += 1,
                PalmVerdict::Possible => {}
            }
            checked += 1;
        }
        eprintln!("{}: {undecided} of 30,000 undecided", model.name());
    }
    assert_eq!(checked, 120_000);
}

#[test]
fn what_the_rigid_palm_proves_no_method_reaches() {
    // Nudged grasps (one fingertip moved 100-300 mm) inside the distance bounds that the palm
    // proves unreachable: the paper's method, DLS and the fast solver without the certificate,
    // each with ten times its iteration budget, find none of them.
    let model = rx90_mai();
    let slack = graspik::solver::Tolerances::default().slack(model.finger_count());
    let bounds = ReachBounds::of(&model);
    let proved: Vec<_> = unreachable_grasps(&model, 3, 60)
        .into_iter()
        .filter(|(kind, g)| {
            *kind == Unreachable::FingerNudged
                && bounds.check(g.targets(), slack.position_mm).is_none()
                && matches!(
                    model.palm_bounds().certify(g.targets(), slack),
                    PalmVerdict::Unreachable { .. }
                )
        })
        .take(6)
        .collect();
    assert!(proved.len() >= 4, "only {} proved", proved.len());
    for (_, grasp) in &proved {
        for method in Method::ALL {
            let mut config = method.default_config().with_certify_after(0);
            let budget = 10 * method.default_max_iterations();
            match &mut config {
                graspik::SolverConfig::Paper(p) => p.tolerances.max_iterations = budget,
                graspik::SolverConfig::Dls(p) => p.tolerances.max_iterations = budget,
                graspik::SolverConfig::Fast(p) => p.tolerances.max_iterations = budget,
            }
            let sol = config.solve(&model, grasp, Start::Sequence).unwrap();
            assert!(
                !sol.found,
                "{method:?} found a grasp the palm proved unreachable"
            );
        }
        // And the fast solver with the certificate says so, with the reason.
        let sol = Method::Fast
            .default_config()
            .solve(&model, grasp, Start::Sequence)
            .unwrap();
        assert_eq!(sol.ended.name(), "unreachable");
        assert!(
            sol.ended.reason().unwrap().contains("palm"),
            "{:?}",
            sol.ended
        );
    }
}

#[test]
fn a_fingertip_far_outside_its_finger_is_proved_unreachable() {
    // Every fingertip where a reachable grasp has it but one, pushed 150 mm along the palm's
    // normal direction out of its finger's plane: the distance bounds allow it (the fingers
    // span far more), the palm does not.
    let model = rx90_mai();
    let q = model.mid_configuration();
    let mut tips = model.fingertips(&q);
    let frames = model.forward(&q);
    let hand = model.hand_frame(&frames.arm, &q);
    tips[1].pos += hand.rot * Vec3::new(150.0, 0.0, 0.0);
    let slack = graspik::solver::Tolerances::default().slack(4);
    assert!(ReachBounds::of(&model)
        .check(&tips, slack.position_mm)
        .is_none());
    assert!(matches!(
        model.palm_bounds().certify(&tips, slack),
        PalmVerdict::Unreachable { .. }
    ));
}
