//! FK → IK → FK round trips, unreachable grasps, warm starts, stepping, determinism, bad input.

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix algebra

mod support;

use glam::{Mat3, Vec3};
use graspik::io::{parse_grasp_file, GraspSpec};
use graspik::solver::sampling::SplitMix64;
use graspik::solver::{metric, PaperSolver, Status};
use graspik::{
    rx90_mai, solve, Error, Grasp, HandArm, IkSolver, LimitMode, Params, Pose, Solution, Start,
    Tolerances,
};
use support::{moved, random_configuration};

/// Independent check of an answer: the joints are inside the limits, and forward kinematics of
/// them, evaluated here, meets ε and agrees with the reported errors.
fn assert_answer_is_true(model: &HandArm, grasp: &Grasp, sol: &Solution, params: &Params) {
    let params = &params.tolerances;
    assert_eq!(sol.joints.len(), model.dof());
    for (i, &v) in sol.joints.iter().enumerate() {
        let (lo, hi) = model.limits(i);
        assert!(
            v >= lo && v <= hi,
            "{} = {v} outside [{lo}, {hi}]",
            model.joint_name(i)
        );
    }
    let tips = model.fingertips(&sol.joints);
    let inv_l2 = 1.0 / (params.weight_l * params.weight_l);
    let f: f32 = tips
        .iter()
        .zip(grasp.targets())
        .map(|(t, g)| metric::objective(t, g, inv_l2))
        .sum::<f32>()
        / tips.len() as f32;
    assert!(
        (f - sol.objective).abs() <= 1e-6 + 1e-3 * f,
        "reported F {} vs FK {f}",
        sol.objective
    );
    assert_eq!(
        sol.found,
        f < params.epsilon,
        "found must mean F < ε by FK (F = {f})"
    );
    for (k, (t, g)) in tips.iter().zip(grasp.targets()).enumerate() {
        let d = (t.pos - g.pos).length();
        assert!(
            (d - sol.fingers[k].position_mm).abs() < 1e-3,
            "finger {k} position error"
        );
        if sol.found {
            // F < 1e-5 bounds each fingertip: Δ < L·√(Kε) and the angle likewise.
            assert!(
                d < params.weight_l * (4.0 * params.epsilon).sqrt() + 1e-3,
                "finger {k} is {d} mm off"
            );
        }
    }
}

struct Stats {
    found: usize,
    iterations: Vec<u32>,
    retrials: Vec<u32>,
}

fn round_trips(mode: LimitMode, n: usize) -> Stats {
    let model = rx90_mai();
    let params = Params::with_limits(mode);
    let mut rng = SplitMix64::new(2005);
    let mut stats = Stats {
        found: 0,
        iterations: vec![],
        retrials: vec![],
    };
    for _ in 0..n {
        let q = random_configuration(&model, &mut rng);
        let grasp = Grasp::from_configuration(&model, &q);
        let sol = solve(&model, &grasp, params, Start::Sequence).unwrap();
        assert_answer_is_true(&model, &grasp, &sol, &params);
        stats.found += usize::from(sol.found);
        stats.iterations.push(sol.iterations);
        stats.retrials.push(sol.retrials);
    }
    stats.iterations.sort_unstable();
    let mean = |v: &[u32]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64;
    println!(
        "{mode:?}: {}/{n} found, iterations mean {:.0} median {}, retrials mean {:.1}",
        stats.found,
        mean(&stats.iterations),
        stats.iterations[n / 2],
        mean(&stats.retrials)
    );
    stats
}

graspik_test! {
    fn hundred_random_grasps_round_trip_with_exact_limits() {
        // Every grasp made by FK is reachable, but the method is a local search with restarts
        // and a budget of I_max = 25,000 iterations: on this set it solves 99 of 100 (the
        // paper reports 100% of its 1,000). Every answer, found or not, is checked above.
        let stats = round_trips(LimitMode::Exact, 100);
        assert!(stats.found >= 97, "only {} of 100 solved", stats.found);
        assert!(stats.retrials.iter().any(|&r| r > 0), "restarts must happen on some grasps");
    }
}

graspik_test! {
    fn paper_clamp_round_trips_are_honest() {
        // The paper's literal clamp solves far fewer; whatever it reports must be true.
        let stats = round_trips(LimitMode::Paper, 100);
        assert!(stats.found >= 30, "only {} of 100 solved", stats.found);
    }
}

graspik_test! {
    fn unreachable_grasps_are_not_found() {
        let model = rx90_mai();
        let mut rng = SplitMix64::new(77);
        let params = Params::default();
        let grasp = Grasp::from_configuration(&model, &random_configuration(&model, &mut rng));
        // One fingertip half a metre from the others: no hand spans that.
        let one_off = moved(&grasp, 2, Vec3::new(0.0, 500.0, 0.0));
        // The whole grasp five metres away: out of the arm's reach.
        let far = Grasp::new(grasp.targets().iter().map(|t| Pose::new(t.rot, t.pos + Vec3::new(5000.0, 0.0, 0.0))).collect()).unwrap();
        for g in [one_off, far] {
            let sol = solve(&model, &g, params, Start::Sequence).unwrap();
            assert!(!sol.found);
            assert_eq!(sol.iterations, params.tolerances.max_iterations);
            assert!(sol.retrials > 0);
            assert_answer_is_true(&model, &g, &sol, &params);
        }
    }
}

graspik_test! {
    fn warm_start_follows_a_nearby_grasp_in_one_trial() {
        let model = rx90_mai();
        let mut rng = SplitMix64::new(4);
        let params = Params::default();
        let mut q = random_configuration(&model, &mut rng);
        let first = Grasp::from_configuration(&model, &q);
        let sol = solve(&model, &first, params, Start::Sequence).unwrap();
        assert!(sol.found);
        // A path: move every joint a little, keep inside the limits.
        for _ in 0..5 {
            for (i, v) in q.iter_mut().enumerate() {
                let (lo, hi) = model.limits(i);
                *v = (*v + rng.range(-0.01, 0.01)).clamp(lo, hi);
            }
            let next = Grasp::from_configuration(&model, &q);
            let cold = solve(&model, &next, params, Start::Sequence).unwrap();
            let warm = solve(&model, &next, params, Start::From(sol.joints.clone())).unwrap();
            assert!(warm.found);
            assert_eq!(warm.retrials, 0, "a warm start this close must converge in its first trial");
            assert_answer_is_true(&model, &next, &warm, &params);
            assert!(warm.iterations < cold.iterations.max(2), "warm {} vs cold {}", warm.iterations, cold.iterations);
        }
    }
}

graspik_test! {
    fn stepping_is_solve_and_every_step_tells_the_truth() {
        let model = rx90_mai();
        let mut rng = SplitMix64::new(12);
        let grasp = Grasp::from_configuration(&model, &random_configuration(&model, &mut rng));
        let params = Params::default();
        let whole = solve(&model, &grasp, params, Start::Sequence).unwrap();
        let mut s = PaperSolver::new(&model, &grasp, params, Start::Sequence).unwrap();
        let mut retrials = 0;
        while s.status() == Status::Running {
            let before_q = s.joints().to_vec();
            s.step();
            let r = s.last_step().clone();
            let arm = r.arm.expect("the RX90 has arm joints");
            // The arm move: the reported curve evaluated at the new value is the new F.
            let predicted = arm.curve.eval(arm.to);
            assert!((predicted - arm.objective_after).abs() < 1e-3 * (1.0 + predicted.abs()), "{r:?}");
            assert_eq!(before_q[arm.joint], arm.from);
            assert!(arm.joint < model.arm_dof());
            // Exact limits never increase the objective.
            assert!(arm.objective_after <= arm.objective_before * (1.0 + 1e-4) + 1e-7);
            for (k, m) in r.fingers.iter().enumerate() {
                let m = m.as_ref().expect("every MA-I finger has joints");
                assert_eq!(model.finger_joint(m.joint).0, k);
                assert!(m.objective_after <= m.objective_before * (1.0 + 1e-4) + 1e-7);
            }
            if r.retrial {
                retrials += 1;
                assert!(r.check.is_some_and(|c| c.retrial));
            }
            if r.iteration % 10 == 0 {
                assert!(r.check.is_some());
            }
        }
        assert_eq!(s.solution(), whole, "stepping must give exactly what solve gives");
        assert_eq!(retrials, whole.retrials);
    }
}

fn bits(s: &Solution) -> (Vec<u32>, u32, u32, u32) {
    (
        s.joints.iter().map(|v| v.to_bits()).collect(),
        s.iterations,
        s.retrials,
        s.objective.to_bits(),
    )
}

graspik_test! {
    fn same_input_same_output() {
        // The answer may depend on nothing but the input: not on what was solved before, not on
        // the thread, not on a model built anew, not on a solver cloned half-way (hidden global
        // state, time-seeded choices or hash-ordered iteration would each break one of these).
        // Native against wasm is tests/determinism.sh.
        let model = rx90_mai();
        let mut rng = SplitMix64::new(99);
        for mode in [LimitMode::Exact, LimitMode::Paper] {
            let grasp = Grasp::from_configuration(&model, &random_configuration(&model, &mut rng));
            let other = Grasp::from_configuration(&model, &random_configuration(&model, &mut rng));
            let params = Params {
                limits: mode,
                tolerances: Tolerances { max_iterations: 3000, ..Tolerances::default() },
            };
            let a = solve(&model, &grasp, params, Start::Sequence).unwrap();
            let _ = solve(&model, &other, params, Start::Sequence).unwrap();
            let b = solve(&rx90_mai(), &grasp, params, Start::Sequence).unwrap();
            assert_eq!(bits(&a), bits(&b), "after another solve, on a new model");
            let mut s = PaperSolver::new(&model, &grasp, params, Start::Sequence).unwrap();
            for _ in 0..a.iterations / 2 {
                s.step();
            }
            let mut copy = s.clone();
            assert_eq!(bits(&s.run()), bits(&a), "stepped");
            assert_eq!(bits(&copy.run()), bits(&a), "cloned half-way");
            #[cfg(not(target_arch = "wasm32"))]
            {
                let (m, g) = (model.clone(), grasp.clone());
                let c = std::thread::spawn(move || solve(&m, &g, params, Start::Sequence).unwrap())
                    .join()
                    .unwrap();
                assert_eq!(bits(&c), bits(&a), "on another thread");
            }
        }
    }
}

graspik_test! {
    fn bad_grasps_starts_and_parameters_are_rejected_by_name() {
        let model = rx90_mai();
        let good = Grasp::from_configuration(&model, &model.mid_configuration());
        let mut t = good.targets().to_vec();
        t[1].pos.y = f32::NAN;
        let e = Grasp::new(t).unwrap_err();
        assert_eq!(e.at(), "fingertips[1].position", "{e}");

        let mut t = good.targets().to_vec();
        t[3].rot = Mat3::from_cols(Vec3::X, Vec3::X, Vec3::Z);
        let e = Grasp::new(t).unwrap_err();
        assert_eq!(e.at(), "fingertips[3].rotation", "{e}");
        assert!(e.to_string().contains("not a rotation"), "{e}");

        // A mirror is orthonormal but not a rotation.
        let mut t = good.targets().to_vec();
        t[0].rot = Mat3::from_cols(Vec3::X, Vec3::Y, -Vec3::Z);
        assert_eq!(Grasp::new(t).unwrap_err().at(), "fingertips[0].rotation");

        let three = Grasp::new(good.targets()[..3].to_vec()).unwrap();
        let e = solve(&model, &three, Params::default(), Start::Sequence).unwrap_err();
        assert!(matches!(e, Error::Grasp { .. }) && e.to_string().contains("4 fingers"), "{e}");

        let e = solve(&model, &good, Params::default(), Start::From(vec![0.0; 30])).unwrap_err();
        assert_eq!(e.at(), "start.joints", "{e}");
        let mut q = model.mid_configuration();
        q[0] = 3.0;
        let e = solve(&model, &good, Params::default(), Start::From(q)).unwrap_err();
        assert_eq!(e.at(), "start.joints[0]", "{e}");

        let d = Tolerances::default();
        for (t, at) in [
            (Tolerances { weight_l: 0.0, ..d }, "weight_l"),
            (Tolerances { weight_l: 2e6, ..d }, "weight_l"),
            (Tolerances { epsilon: f32::NAN, ..d }, "epsilon"),
            (Tolerances { epsilon: 1e38, ..d }, "epsilon"),
            (Tolerances { delta: -1.0, ..d }, "delta"),
            (Tolerances { max_iterations: 0, ..d }, "max_iterations"),
            (Tolerances { max_iterations: u32::MAX, ..d }, "max_iterations"),
        ] {
            let p = Params { tolerances: t, ..Params::default() };
            assert_eq!(solve(&model, &good, p, Start::Sequence).unwrap_err().at(), at);
        }

        // The JSON grasp format: errors name the grasp and the field; the others still parse.
        let spec = serde_json::to_string(&GraspSpec::from(&good)).unwrap();
        let file = format!(
            "{{\"grasps\": [{}, {}, {{\"fingertips\": 3}}, {}]}}",
            spec,
            spec.replacen("[[", "[[7,", 1),
            spec,
        );
        let parsed = parse_grasp_file(&file).unwrap();
        assert_eq!(parsed.len(), 4);
        assert!(parsed[0].is_ok() && parsed[3].is_ok());
        assert_eq!(parsed[1].as_ref().unwrap_err().at(), "grasps[1].fingertips[0].rotation[0]", "{:?}", parsed[1]);
        assert_eq!(parsed[2].as_ref().unwrap_err().at(), "grasps[2].fingertips");
        assert!(parse_grasp_file("{\"grasps\": [").is_err());
    }
}

/// L and ε have lower ends: L = 1e-20 made 1/L² infinite (the fast solver trapped in wasm, the
/// others returned NaN), and an ε below f32's range was stored as 0. Each is refused by name;
/// at the lower ends every method answers with a finite objective.
#[test]
fn tolerances_refuse_values_f32_cannot_carry() {
    for l in [1e-20f32, 1e-30, 9.9e-4] {
        let t = Tolerances {
            weight_l: l,
            ..Tolerances::default()
        };
        let e = t.validate().unwrap_err().to_string();
        assert!(e.contains("weight_l"), "L = {l}: {e}");
    }
    for eps in [1e-45f32, 9.9e-13] {
        let t = Tolerances {
            epsilon: eps,
            ..Tolerances::default()
        };
        let e = t.validate().unwrap_err().to_string();
        assert!(e.contains("epsilon"), "ε = {eps}: {e}");
    }
    let low = Tolerances {
        weight_l: graspik::solver::MIN_WEIGHT_L_MM,
        epsilon: graspik::solver::MIN_EPSILON,
        max_iterations: 300,
        ..Tolerances::default()
    };
    low.validate().unwrap();
    let model = rx90_mai();
    let grasp = Grasp::from_configuration(&model, &model.mid_configuration());
    for method in graspik::Method::ALL {
        let config = method.config(low, LimitMode::Exact);
        let s = config.solve(&model, &grasp, Start::Sequence).unwrap();
        assert!(
            s.objective.is_finite(),
            "{}: F = {}",
            method.name(),
            s.objective
        );
    }
}
