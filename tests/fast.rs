//! The fast solver and the reach bounds: round trips checked by forward kinematics here, warm
//! path steps, unreachable grasps answered before any iteration with a reason, the bounds'
//! soundness on many random configurations of several models, and the time budget.

mod support;

use glam::Vec3;
use graspik::experiment::{random_grasps, smooth_paths};
use graspik::kinematics::ReachBounds;
use graspik::solver::sampling::SplitMix64;
use graspik::solver::{metric, solve_fast, Ending, FastParams};
use graspik::{rx90_mai, Grasp, HandArm, Method, Pose, Start};
use support::random_configuration;

/// found ⇒ forward kinematics of the answer, evaluated here, meets ε; always inside the limits.
fn assert_true(model: &HandArm, grasp: &Grasp, sol: &graspik::Solution) {
    model.check_joints(&sol.joints, 0.0).unwrap();
    let tips = model.fingertips(&sol.joints);
    let f = tips
        .iter()
        .zip(grasp.targets())
        .map(|(t, g)| metric::objective(t, g, 1.0 / (80.0 * 80.0)))
        .sum::<f32>()
        / tips.len() as f32;
    assert_eq!(sol.found, f < 1e-5, "found must mean F < ε by FK (F = {f})");
    assert_eq!(sol.found, sol.ended == Ending::Converged, "{:?}", sol.ended);
}

graspik_test! {
    fn random_grasps_round_trip() {
        let model = rx90_mai();
        let mut found = 0;
        for (_, g) in random_grasps(&model, 21, 60) {
            let sol = solve_fast(&model, &g, FastParams::default(), Start::Sequence).unwrap();
            assert_true(&model, &g, &sol);
            found += usize::from(sol.found);
        }
        // `graspik validate --solver fast` finds 1,000 of 1,000 on seeds 1–3 (README).
        assert!(found >= 59, "{found} of 60");
    }
}

graspik_test! {
    fn warm_path_steps_converge_in_a_few_iterations() {
        let model = rx90_mai();
        let path = smooth_paths(&model, 4, 1, 30, 20f32.to_radians()).remove(0);
        let mut start = Start::Sequence;
        let mut iterations = Vec::new();
        for (s, q) in path.iter().enumerate() {
            let g = Grasp::from_configuration(&model, q);
            let sol = solve_fast(&model, &g, FastParams::default(), start).unwrap();
            assert_true(&model, &g, &sol);
            assert!(sol.found, "step {s}");
            if s > 0 {
                iterations.push(sol.iterations);
            }
            start = Start::From(sol.joints);
        }
        iterations.sort_unstable();
        assert!(iterations[iterations.len() / 2] <= 5, "median {:?}", iterations);
    }
}

graspik_test! {
    fn grasps_beyond_the_bounds_are_answered_before_any_iteration() {
        let model = rx90_mai();
        let (_, g) = random_grasps(&model, 3, 1).remove(0);
        let far: Vec<Pose> = g
            .targets()
            .iter()
            .map(|t| Pose::new(t.rot, t.pos + Vec3::new(0.0, 4000.0, 0.0)))
            .collect();
        // Fingertip 3 put farther from fingertip 1 than the two fingers span, toward the base
        // so that it stays within the arm's reach.
        let bounds = ReachBounds::of(&model);
        let mut apart = g.targets().to_vec();
        let span = bounds.finger_mm[0] + bounds.finger_mm[2] + 50.0;
        apart[2].pos = apart[0].pos - apart[0].pos.normalize() * span;
        for (targets, words) in [(far, "from the base"), (apart, "apart")] {
            let grasp = Grasp::new(targets).unwrap();
            let sol = Method::Fast
                .default_config()
                .solve(&model, &grasp, Start::Sequence)
                .unwrap();
            assert!(!sol.found);
            assert_eq!(sol.iterations, 0);
            let why = sol.ended.reason().expect("a reason");
            assert!(why.contains(words) && why.contains("mm"), "{why}");
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn the_bounds_never_reject_a_reachable_grasp() {
    // Forward kinematics of random configurations inside the limits: every one is reachable,
    // so no bound may reject it. 30,000 configurations of each of four models.
    let mut rng = SplitMix64::new(2026);
    let mut checked = 0;
    for model in support::varied_models(77, false) {
        let bounds = ReachBounds::of(&model);
        let mut closest = f32::INFINITY;
        for _ in 0..30_000 {
            let q = random_configuration(&model, &mut rng);
            let tips = model.fingertips(&q);
            if let Some(why) = bounds.check(&tips, 0.0) {
                panic!("{}: a reachable grasp rejected: {why}", model.name());
            }
            // How tight the bound is, for the record: the largest fingertip-to-base ratio.
            for (k, t) in tips.iter().enumerate() {
                closest = closest.min(bounds.arm_mm + bounds.finger_mm[k] - t.pos.length());
            }
            checked += 1;
        }
        assert!(closest >= 0.0);
    }
    assert_eq!(checked, 120_000);
}

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn a_time_budget_ends_a_long_solve() {
    // A grasp inside the bounds that no configuration reaches (a fingertip 600 mm from the
    // others: the MA-I spans under 400 mm, the loose bounds allow 760), with an iteration
    // budget of hours: the clock must end it, and say so.
    use graspik::solver::{system_clock_ms, Deadline};
    let model = rx90_mai();
    let (_, g) = random_grasps(&model, 8, 1).remove(0);
    let mut t = g.targets().to_vec();
    let others = (t[0].pos + t[2].pos + t[3].pos) / 3.0;
    t[1].pos = others + (t[1].pos - others).normalize() * 600.0;
    let grasp = Grasp::new(t).unwrap();
    assert!(ReachBounds::of(&model)
        .check(grasp.targets(), 0.0)
        .is_none());
    for method in Method::ALL {
        // The rigid palm would prove this grasp unreachable: the clock is what is tested.
        let mut config = method.default_config().with_certify_after(0);
        let huge = graspik::solver::MAX_ITERATIONS;
        match &mut config {
            graspik::SolverConfig::Paper(p) => p.tolerances.max_iterations = huge,
            graspik::SolverConfig::Dls(p) => p.tolerances.max_iterations = huge,
            graspik::SolverConfig::Fast(p) => p.tolerances.max_iterations = huge,
        }
        let budget = 60.0;
        let t0 = system_clock_ms();
        let deadline = Deadline::after_ms(budget, system_clock_ms).unwrap();
        let sol = config
            .solve_within(&model, &grasp, Start::Sequence, Some(&deadline))
            .unwrap();
        let took = system_clock_ms() - t0;
        assert!(!sol.found, "{method:?}");
        assert_eq!(sol.ended, Ending::Time, "{method:?}");
        // Generous for a shared machine: the check runs every few iterations.
        assert!(
            took < 2.0 * budget + 100.0,
            "{method:?}: {took} ms for a {budget} ms budget"
        );
    }
    assert!(Deadline::after_ms(-1.0, system_clock_ms).is_err());
    assert!(Deadline::after_ms(f64::NAN, system_clock_ms).is_err());
}

#[test]
fn each_start_begins_with_its_own_damping() {
    // The starts given to the race (here the starts fitted to the grasp, which lead) begin
    // with λ = lambda_start and every point drawn from the start sequence with
    // lambda_sequence: the first LM step each start takes after its trial begins, read off
    // the solver's own step reports, uses exactly that λ; and the page's outline of each
    // trial shows the λ its new starts begin with.
    use graspik::demo::outline::{fast_iteration_lines, fast_line};
    use graspik::solver::{FastEvent, FastSolver, IkSolver};
    use graspik::Status;
    let model = rx90_mai();
    let mut rng = SplitMix64::new(3);
    let reachable = Grasp::from_configuration(&model, &random_configuration(&model, &mut rng));
    // One fingertip moved 200 mm: a grasp that takes many trials.
    let grasp = support::moved(&reachable, 0, Vec3::new(200.0, 0.0, 0.0));
    let params = FastParams {
        lambda_start: 0.5,
        lambda_sequence: 7.0,
        certify_after: 0,
        tolerances: graspik::solver::Tolerances {
            max_iterations: 400,
            ..FastParams::default().tolerances
        },
        ..FastParams::default()
    };
    let batch = params.batch as usize;
    let mut s = FastSolver::new(&model, &grasp, params, Start::Sequence).unwrap();
    // Per slot, the λ its next first step must use (None: a start carried on, or stepped
    // already in this trial).
    let mut expect: Vec<Option<f32>> = vec![None; batch];
    let (mut leads, mut drawn_checked, mut given_checked) = (0, 0, 0);
    let (mut first, mut shown_checked) = (true, 0);
    while s.status() == Status::Running {
        s.step();
        let lines = fast_iteration_lines(s.last_step(), &params, first, 0);
        first = false;
        let mut shown = lines
            .iter()
            .filter(|r| r.line == fast_line::TRIAL)
            .filter_map(|r| r.watch.iter().find(|(k, _)| k.starts_with("λ of each")));
        for e in &s.last_step().events {
            match *e {
                FastEvent::Trial {
                    lead,
                    starts,
                    drawn,
                    ..
                } => {
                    if lead || drawn > 0 {
                        let want = if lead {
                            params.lambda_start
                        } else {
                            params.lambda_sequence
                        };
                        let (_, v) = shown.next().expect("the trial's λ shown");
                        assert_eq!(v.parse::<f32>().unwrap(), want, "{v}");
                        shown_checked += 1;
                    }
                    expect = vec![None; batch.max(starts)];
                    if lead {
                        leads += 1;
                        for x in expect.iter_mut().take(starts) {
                            *x = Some(params.lambda_start);
                        }
                    } else {
                        // A race's drawn points fill its last slots.
                        let size = batch.max(starts);
                        for x in expect.iter_mut().skip(size - drawn) {
                            *x = Some(params.lambda_sequence);
                        }
                    }
                }
                FastEvent::Lm { slot, lambda, .. } => {
                    if let Some(want) = expect[slot].take() {
                        assert_eq!(lambda, want, "slot {slot}");
                        if want == params.lambda_sequence {
                            drawn_checked += 1;
                        } else {
                            given_checked += 1;
                        }
                    }
                }
                _ => {}
            }
        }
    }
    assert!(!s.solution().found);
    assert!(
        leads >= 1 && given_checked >= 2,
        "{leads} leads, {given_checked} given starts"
    );
    assert!(drawn_checked >= 3 * batch, "{drawn_checked} drawn starts");
    assert!(shown_checked >= 4, "{shown_checked} trials' λ shown");
}

#[test]
fn a_bad_sequence_lambda_is_rejected_by_name() {
    let model = rx90_mai();
    let mut rng = SplitMix64::new(5);
    let grasp = Grasp::from_configuration(&model, &random_configuration(&model, &mut rng));
    for (bad, says) in [
        (f32::NAN, "positive and finite"),
        (-1.0, "positive and finite"),
        (1e5, "lambda_min ≤ lambda_sequence ≤ lambda_max"),
        (1e-12, "lambda_min ≤ lambda_sequence ≤ lambda_max"),
    ] {
        let params = FastParams {
            lambda_sequence: bad,
            ..FastParams::default()
        };
        let err = solve_fast(&model, &grasp, params, Start::Sequence)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("lambda_sequence") && err.contains(says),
            "{bad}: {err}"
        );
    }
    // The default is inside the default bounds, and a solve with it is found.
    let sol = solve_fast(&model, &grasp, FastParams::default(), Start::Sequence).unwrap();
    assert_true(&model, &grasp, &sol);
    assert!(sol.found);
}
