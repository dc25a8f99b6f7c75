//! The rigid-palm certificate: it never rejects a reachable grasp (120,000 configurations of
//! four models, by forward kinematics), and what it proves unreachable, with or without the
//! fingers' contact normals, no method reaches with ten times its budget.
#![cfg(not(target_arch = "wasm32"))]

mod support;

use glam::Vec3;
use graspik::experiment::{unreachable_grasps, Unreachable};
use graspik::kinematics::{PalmBounds, PalmVerdict, ReachBounds, Slack};
use graspik::solver::sampling::SplitMix64;
use graspik::{rx90_mai, Method, Start};
use support::random_configuration;

/// Forward kinematics of `per` random configurations inside the limits of each of `models`:
/// every one is reachable exactly, so no slack at all may be needed for `certify` to let it
/// through. Returns how many were checked.
fn assert_never_rejected(
    models: Vec<graspik::HandArm>,
    per: usize,
    seed: u64,
    certify: impl Fn(&PalmBounds, &[graspik::kinematics::Pose], Slack) -> PalmVerdict,
) -> usize {
    let none = Slack {
        position_mm: 0.0,
        chord: 0.0,
    };
    let mut rng = SplitMix64::new(seed);
    let mut checked = 0;
    for model in models {
        let palm = model.palm_bounds();
        let mut undecided = 0;
        for _ in 0..per {
            let q = random_configuration(&model, &mut rng);
            let tips = model.fingertips(&q);
            match certify(palm, &tips, none) {
                PalmVerdict::Unreachable { cells, .. } => panic!(
                    "{}: a reachable grasp proved unreachable over {cells} cells: {q:?}",
                    model.name()
                ),
                PalmVerdict::Undecided => undecided += 1,
                PalmVerdict::Possible => {}
            }
            checked += 1;
        }
        eprintln!("{}: {undecided} of {per} undecided", model.name());
    }
    checked
}

#[test]
fn the_rigid_palm_never_rejects_a_reachable_grasp() {
    let checked =
        assert_never_rejected(support::varied_models(78, true), 30_000, 2027, |p, t, s| {
            p.certify(t, s)
        });
    assert_eq!(checked, 120_000);
}

#[test]
fn the_workspace_tables_never_reject_a_reachable_grasp() {
    // The same for the search against the fingers' voxel tables of their real workspaces
    // (PalmBounds::certify_workspaces), which every grasp the rigid palm lets through takes.
    let mut models = support::varied_models(79, true);
    #[cfg(feature = "urdf")]
    models.push(support::ur5_allegro());
    let per = 120_000 / models.len();
    let checked = assert_never_rejected(models, per, 2028, |p, t, s| p.certify_workspaces(t, s));
    assert!(checked >= 120_000, "{checked}");
}

/// Up to `take` nudged grasps (one fingertip moved 100-300 mm) inside the distance bounds that
/// the rigid palm proves unreachable (`normals`: only those whose proof needed the contact
/// normals).
fn proved_nudges(model: &graspik::HandArm, take: usize) -> Vec<graspik::Grasp> {
    proved_nudges_where(model, take, false)
}

fn proved_nudges_where(
    model: &graspik::HandArm,
    take: usize,
    normals: bool,
) -> Vec<graspik::Grasp> {
    let slack = graspik::solver::Tolerances::default().slack(model.finger_count());
    let bounds = ReachBounds::of(model);
    unreachable_grasps(model, 3, 60)
        .into_iter()
        .filter(|(kind, g)| {
            *kind == Unreachable::FingerNudged
                && bounds.check(g.targets(), slack.position_mm).is_none()
                && matches!(
                    model.palm_bounds().certify(g.targets(), slack),
                    PalmVerdict::Unreachable { normals: n, .. } if n || !normals
                )
        })
        .map(|(_, g)| g)
        .take(take)
        .collect()
}

/// No method finds any of `proved` with ten times its iteration budget (the fast solver
/// without the certificate), and the fast solver with it ends each "unreachable" for a reason
/// that contains `reason`.
fn assert_no_method_reaches(model: &graspik::HandArm, proved: &[graspik::Grasp], reason: &str) {
    for grasp in proved {
        for method in Method::ALL {
            let config = method
                .default_config()
                .with_certify_after(0)
                .with_max_iterations(10 * method.default_max_iterations());
            let sol = config.solve(model, grasp, Start::Sequence).unwrap();
            assert!(
                !sol.found,
                "{method:?} found a grasp the palm proved unreachable"
            );
        }
        let sol = Method::Fast
            .default_config()
            .solve(model, grasp, Start::Sequence)
            .unwrap();
        assert_eq!(sol.ended.name(), "unreachable");
        let said = sol.ended.reason().unwrap();
        assert!(said.contains(reason), "{said}");
    }
}

#[test]
fn what_the_rigid_palm_proves_no_method_reaches() {
    // Nudged grasps (one fingertip moved 100-300 mm) inside the distance bounds that the palm
    // proves unreachable: the paper's method, DLS and the fast solver without the certificate,
    // each with ten times its iteration budget, find none of them.
    let model = rx90_mai();
    let proved = proved_nudges(&model, 6);
    assert!(proved.len() >= 4, "only {} proved", proved.len());
    assert_no_method_reaches(&model, &proved, "palm");
}

#[test]
fn what_the_contact_normals_prove_no_method_reaches() {
    // Nudged grasps that only the second search, with each finger's point coupled to its
    // target's contact normal, proves unreachable: no method finds them with ten times its
    // budget either, and the fast solver's reason says the normals were used.
    let model = rx90_mai();
    let proved = proved_nudges_where(&model, 3, true);
    assert!(proved.len() >= 3, "only {} proved", proved.len());
    assert_no_method_reaches(&model, &proved, "contact normal");
}

#[test]
fn what_the_workspace_tables_prove_no_method_reaches() {
    // Nudged grasps that neither of the rigid palm's first two searches proves unreachable,
    // and the search against the fingers' voxel tables does: no method finds them with ten
    // times its budget, the fast solver with FastParams::certify_workspaces answers each
    // "unreachable" naming the workspaces, and without it does not.
    let model = rx90_mai();
    let slack = graspik::solver::Tolerances::default().slack(model.finger_count());
    let bounds = ReachBounds::of(&model);
    let palm = model.palm_bounds();
    let proved: Vec<graspik::Grasp> = unreachable_grasps(&model, 3, 60)
        .into_iter()
        .filter(|(kind, g)| {
            *kind == Unreachable::FingerNudged
                && bounds.check(g.targets(), slack.position_mm).is_none()
                && !matches!(
                    palm.certify(g.targets(), slack),
                    PalmVerdict::Unreachable { .. }
                )
                && matches!(
                    palm.certify_workspaces(g.targets(), slack),
                    PalmVerdict::Unreachable {
                        workspaces: true,
                        ..
                    }
                )
        })
        .map(|(_, g)| g)
        .take(3)
        .collect();
    assert!(proved.len() >= 3, "only {} proved", proved.len());
    for grasp in &proved {
        for method in Method::ALL {
            let config = method
                .default_config()
                .with_certify_after(0)
                .with_max_iterations(10 * method.default_max_iterations());
            let sol = config.solve(&model, grasp, Start::Sequence).unwrap();
            assert!(
                !sol.found,
                "{method:?} found a grasp the tables proved unreachable"
            );
        }
        let on = Method::Fast.default_config().with_certify_workspaces(true);
        let sol = on.solve(&model, grasp, Start::Sequence).unwrap();
        assert_eq!(sol.ended.name(), "unreachable");
        let said = sol.ended.reason().unwrap();
        assert!(said.contains("in its finger's workspace"), "{said}");
        let off = Method::Fast.default_config();
        let sol = off.solve(&model, grasp, Start::Sequence).unwrap();
        assert!(!sol.found);
        assert_ne!(sol.ended.name(), "unreachable", "{:?}", sol.ended);
    }
}

#[test]
fn without_the_normals_the_fast_solver_does_not_prove_them() {
    // FastParams::certify_normals off: a grasp only the coupled search proves is no longer
    // answered "unreachable" (it runs out its budget instead).
    let model = rx90_mai();
    let grasp = proved_nudges_where(&model, 1, true).remove(0);
    let off = Method::Fast.default_config().with_certify_normals(false);
    let sol = off.solve(&model, &grasp, Start::Sequence).unwrap();
    assert!(!sol.found);
    assert_ne!(sol.ended.name(), "unreachable", "{:?}", sol.ended);
    let on = Method::Fast.default_config().with_certify_normals(true);
    let sol = on.solve(&model, &grasp, Start::Sequence).unwrap();
    assert_eq!(sol.ended.name(), "unreachable");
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

#[test]
fn the_fast_outline_shows_the_rigid_palm_ending_a_run() {
    // On a grasp the rigid palm proves unreachable, the stepper's outline of the fast solver's
    // run says the palm's test ran exactly once, at the step after C iterations, and ended the
    // run there.
    use graspik::demo::outline::{fast_iteration_lines, fast_line};
    use graspik::solver::{FastParams, FastSolver, IkSolver};
    let model = rx90_mai();
    let grasp = proved_nudges(&model, 1).remove(0);
    let params = FastParams::default();
    let mut s = FastSolver::new(&model, &grasp, params, Start::Sequence).unwrap();
    let mut steps = Vec::new();
    while s.status() == graspik::Status::Running {
        s.step();
        steps.push(s.last_step().clone());
    }
    assert_eq!(s.iterations(), params.certify_after);
    assert_eq!(steps.len() as u32, params.certify_after + 1);
    for (k, step) in steps.iter().enumerate() {
        let lines = fast_iteration_lines(step, &params, k == 0, 0);
        let ran: Vec<_> = lines
            .iter()
            .filter(|r| r.line == fast_line::PALM)
            .map(|r| r.watch[2].1.clone())
            .collect();
        assert_eq!(ran.len(), 1);
        let last = k + 1 == steps.len();
        assert_eq!(ran[0].starts_with("yes"), last, "step {}", k + 1);
        if last {
            let proves = &lines.last().unwrap().watch[3].1;
            assert!(proves.starts_with("yes"), "{proves}");
        }
    }
    assert!(!s.solution().found);
}
