//! Forward kinematics against independent computations, the preset, and the JSON model format.

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix algebra

mod support;

use graspik::kinematics::{rx90_mai_spec, HandArm};
use graspik::solver::sampling::SplitMix64;
use graspik::{rx90_mai, Error};
use support::random_configuration;

type M4 = [[f64; 4]; 4];

/// Eq. (1) written out as the paper's matrix (row 3 corrected to `[0, sin α, cos α, d]`), in f64.
fn dh_matrix(theta: f64, alpha: f64, a: f64, d: f64) -> M4 {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    [
        [ct, -ca * st, sa * st, a * ct],
        [st, ca * ct, -sa * ct, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

fn mul(x: &M4, y: &M4) -> M4 {
    let mut out = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            out[i][j] = (0..4).map(|k| x[i][k] * y[k][j]).sum();
        }
    }
    out
}

/// Fingertip transform of finger `k` straight from the appendix-style spec (degrees), in f64.
fn reference_fingertip(model: &HandArm, q: &[f32], k: usize) -> M4 {
    let spec = model.to_spec().dh().expect("a DH model");
    let rad = |deg: f64| deg.to_radians();
    let mut t: M4 = [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    for (j, row) in spec.arm.iter().enumerate() {
        t = mul(
            &t,
            &dh_matrix(
                f64::from(q[j]) + rad(row.theta),
                rad(row.alpha),
                row.a,
                row.d,
            ),
        );
    }
    let a = spec.arm.len();
    let f = &spec.fingers[k];
    let theta6 = f64::from(q[a]) + rad(f.wrist_offset) + rad(f.wrist.theta);
    t = mul(
        &t,
        &dh_matrix(theta6, rad(f.wrist.alpha), f.wrist.a, f.wrist.d),
    );
    let start = model.finger_start(k);
    for (i, row) in f.joints.iter().enumerate() {
        t = mul(
            &t,
            &dh_matrix(
                f64::from(q[start + i]) + rad(row.theta),
                rad(row.alpha),
                row.a,
                row.d,
            ),
        );
    }
    t
}

graspik_test! {
    fn fk_matches_independent_f64_matrices() {
        let model = rx90_mai();
        let mut rng = SplitMix64::new(7);
        for _ in 0..50 {
            let q = random_configuration(&model, &mut rng);
            let tips = model.fingertips(&q);
            for (k, tip) in tips.iter().enumerate() {
                let r = reference_fingertip(&model, &q, k);
                for i in 0..3 {
                    let p = f64::from(tip.pos[i]);
                    assert!((p - r[i][3]).abs() < 2e-3, "finger {k} position[{i}]: {p} vs {}", r[i][3]);
                    for j in 0..3 {
                        let m = f64::from(tip.rot.col(j)[i]);
                        assert!((m - r[i][j]).abs() < 2e-5, "finger {k} R[{i}][{j}]: {m} vs {}", r[i][j]);
                    }
                }
            }
        }
    }
}

graspik_test! {
    fn fk_by_hand_at_the_zero_configuration() {
        // θ = 0 everywhere (FK does not need the limits). By hand, from the appendix:
        // F1 = Rx(−90); F2 adds a2 = 450 along x1 = x0 → (450, 0, 0); F3 = Rx(−90)Rx(90) = I;
        // F4 adds d4 = 450 along z3 = z0 → (450, 0, 450), rotation Rx(−90); F5 = I at the
        // same point. Finger 1's θ6 row (α 90, a 67, d 276) then puts its frame 6 at
        // (450 + 67, 0, 450 + 276) = (517, 0, 726) with rotation Rx(90): y6 = z0, z6 = −y0.
        let model = rx90_mai();
        let q = vec![0.0; model.dof()];
        let frames = model.forward(&q);
        let f5 = frames.arm[5];
        assert!((f5.pos - glam::Vec3::new(450.0, 0.0, 450.0)).length() < 1e-3, "{:?}", f5.pos);
        assert!((f5.rot - glam::Mat3::IDENTITY).abs_diff_eq(glam::Mat3::ZERO, 1e-6));
        let f6 = frames.fingers[0][0];
        assert!((f6.pos - glam::Vec3::new(517.0, 0.0, 726.0)).length() < 1e-3, "{:?}", f6.pos);
        assert!(f6.rot.y_axis.abs_diff_eq(glam::Vec3::Z, 1e-6), "{:?}", f6.rot);
        assert!(f6.rot.z_axis.abs_diff_eq(-glam::Vec3::Y, 1e-6), "{:?}", f6.rot);
        // Frame 13 is 15 mm (the fingertip sphere's radius) from the sphere centre, frame 10.
        for k in 0..4 {
            let centre = frames.fingers[k][4].pos;
            let tip = frames.tip(k);
            assert!(((tip.pos - centre).length() - 15.0).abs() < 1e-3);
            // and its z axis is the outward normal there.
            assert!(((tip.pos - centre).normalize() - tip.z_axis()).length() < 1e-4);
        }
    }
}

graspik_test! {
    fn preset_layout_and_conventions() {
        let model = rx90_mai();
        assert_eq!(model.dof(), 34);
        assert_eq!(model.arm_dof(), 6);
        assert_eq!(model.finger_count(), 4);
        for k in 0..4 {
            assert_eq!(model.finger_start(k), 6 + 7 * k);
            assert_eq!(model.fingers()[k].joints.len(), 7);
        }
        let deg = |r: f32| r.to_degrees();
        // θ6 in finger 1's convention, [−180, 360]; finger 4 sees it shifted by δ4 = −33.7°,
        // giving the appendix's [−213.7, 326.3].
        let (lo, hi) = model.limits(5);
        assert!((deg(lo) + 180.0).abs() < 1e-3 && (deg(hi) - 360.0).abs() < 1e-3);
        let d4 = deg(model.fingers()[3].wrist_offset);
        assert!((d4 + 33.7).abs() < 1e-4);
        assert!((deg(lo) + d4 + 213.7).abs() < 1e-3 && (deg(hi) + d4 - 326.3).abs() < 1e-3);
        // Finger 2's a8 is 0 as printed.
        assert_eq!(model.fingers()[1].joints[1].dh.unwrap().a, 0.0);
        assert_eq!(model.fingers()[0].joints[1].dh.unwrap().a, 76.0);
        // θ13 covers a full turn.
        let (lo, hi) = model.limits(6 + 6);
        assert!((deg(hi - lo) - 360.0).abs() < 1e-3);
    }
}

graspik_test! {
    fn preset_round_trips_through_json() {
        let model = rx90_mai();
        let text = model.to_json();
        let back = HandArm::from_json(&text).expect("the preset's own JSON loads");
        assert_eq!(back, model);
        assert_eq!(back.to_spec().dh(), Some(&rx90_mai_spec()));
        // A JSON model written by hand (the preset's structure) gives the same FK.
        let q = model.mid_configuration();
        assert_eq!(back.fingertips(&q), model.fingertips(&q));
    }
}

graspik_test! {
    fn every_kind_of_type_error_in_a_model_file_gives_the_path_and_the_line() {
        // These said e.g. `invalid type: string "1", expected f64` with no place at all.
        type Edit = dyn Fn(&mut serde_json::Value);
        let pretty = |edit: &Edit| {
            let mut v: serde_json::Value = serde_json::from_str(&rx90_mai().to_json()).unwrap();
            edit(&mut v);
            serde_json::to_string_pretty(&v).unwrap()
        };
        let cases: [(&Edit, &str, &str); 4] = [
            (&|v| v["arm"][2]["alpha"] = "1".into(), "arm[2].alpha (line ", "invalid type: string \"1\", expected f64"),
            (&|v| { v["arm"][1].as_object_mut().unwrap().remove("alpha"); }, "arm[1] (line ", "missing field `alpha`"),
            (&|v| v["fingers"][0]["joints"][1]["d"] = serde_json::json!([1]), "fingers[0].joints[1].d (line ", "expected f64"),
            (&|v| v["fingers"][3]["wrist"]["theta"] = serde_json::json!(null), "fingers[3].wrist.theta (line ", "expected f64"),
        ];
        for (edit, at, words) in cases {
            let e = model_error(&pretty(edit));
            assert!(matches!(e, Error::Json { .. }), "{e}");
            assert!(e.at().starts_with(at) && e.at().contains("column "), "{at}: {e}");
            assert!(e.to_string().contains(words), "{words}: {e}");
        }
        // The general form: an unknown joint type, a wrong array length.
        let tree = |joint: serde_json::Value| {
            serde_json::json!({"name": "t", "arm": [joint], "fingers": [{"name": "f", "joints": [
                {"axis": [0, 0, 1], "min": -90, "max": 90}]}]}).to_string()
        };
        let e = model_error(&tree(serde_json::json!({"type": "screw", "axis": [0, 0, 1], "min": 0, "max": 1})));
        assert!(e.at().starts_with("arm[0].type (line 1 column "), "{e}");
        assert!(e.to_string().contains("unknown variant `screw`"), "{e}");
        let e = model_error(&tree(serde_json::json!({"axis": [0, 1], "min": 0, "max": 1})));
        assert!(e.at().starts_with("arm[0].axis (line 1 column "), "{e}");
        assert!(e.to_string().contains("invalid length 2"), "{e}");
        // A long string is echoed short.
        let long = "x".repeat(100_000);
        let e = model_error(&tree(serde_json::json!({"type": long, "axis": [0, 0, 1], "min": 0, "max": 1})));
        assert!(e.to_string().len() < 300, "{} characters", e.to_string().len());
    }
}

fn model_error(text: &str) -> Error {
    HandArm::from_json(text).expect_err("the model must be rejected")
}

fn preset_json_with(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(&rx90_mai().to_json()).unwrap();
    edit(&mut v);
    v.to_string()
}

graspik_test! {
    fn bad_models_are_rejected_with_their_location() {
        let e = model_error("{\"arm\": [");
        assert!(matches!(e, Error::Json { .. }), "{e}");
        assert!(e.at().starts_with("line 1"), "{e}");

        let e = model_error(&preset_json_with(|v| v["fingers"][1]["joints"][3]["min"] = 120.0.into()));
        assert_eq!(e.at(), "fingers[1].joints[3].min", "{e}");
        assert!(e.to_string().contains("greater than max"), "{e}");

        let e = model_error(&preset_json_with(|v| v["fingers"] = serde_json::json!([])));
        assert_eq!(e.at(), "fingers", "{e}");

        let e = model_error(&preset_json_with(|v| v["fingers"][2]["joints"] = serde_json::json!([])));
        assert_eq!(e.at(), "fingers[2].joints", "{e}");

        let e = model_error(&preset_json_with(|v| v["wrist"]["max"] = (-500.0).into()));
        assert_eq!(e.at(), "wrist.min", "{e}");

        let e = model_error(&preset_json_with(|v| v["arm"][0]["a"] = 1e300.into()));
        assert_eq!(e.at(), "arm[0].a", "{e}");

        // A typo is not silently ignored.
        let e = model_error(&preset_json_with(|v| v["arm"][0]["alhpa"] = 1.0.into()));
        assert!(e.to_string().contains("alhpa"), "{e}");

        // Numbers JSON cannot hold.
        let e = model_error(&rx90_mai().to_json().replacen("450.0", "1e999", 1));
        assert!(matches!(e, Error::Json { .. }), "{e}");
    }
}

graspik_test! {
    fn joint_vectors_are_checked() {
        let model = rx90_mai();
        let mut q = model.mid_configuration();
        assert!(model.check_joints(&q, 0.0).is_ok());
        assert_eq!(model.check_joints(&q[..33], 0.0).unwrap_err().at(), "joints");
        q[12] = f32::NAN;
        assert_eq!(model.check_joints(&q, 0.0).unwrap_err().at(), "joints[12]");
        q[12] = 10.0;
        let e = model.check_joints(&q, 0.0).unwrap_err();
        assert_eq!(e.at(), "joints[12]");
        assert!(e.to_string().contains("finger 1 θ13"), "{e}");
    }
}

/// The RX90 + MA-I with every length multiplied by `s` (its collision geometry left out).
fn scaled_rx90(s: f64) -> HandArm {
    let mut v = serde_json::to_value(rx90_mai_spec()).unwrap();
    let scale = |row: &mut serde_json::Value| {
        for key in ["a", "d"] {
            row[key] = (row[key].as_f64().unwrap() * s).into();
        }
    };
    v["arm"].as_array_mut().unwrap().iter_mut().for_each(scale);
    for f in v["fingers"].as_array_mut().unwrap() {
        scale(&mut f["wrist"]);
        f["joints"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .for_each(scale);
    }
    v.as_object_mut().unwrap().remove("collision");
    HandArm::from_json(&v.to_string()).unwrap()
}

/// F of eq. (13)–(14), averaged over the fingers, from the independent f64 matrices.
fn reference_objective(model: &HandArm, q: &[f32], grasp: &graspik::Grasp, l: f64) -> f64 {
    let mut f = 0.0;
    for (k, g) in grasp.targets().iter().enumerate() {
        let t = reference_fingertip(model, q, k);
        let mut trace = 0.0;
        let mut d2 = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                trace += t[i][j] * f64::from(g.rot.col(j)[i]);
            }
            d2 += (t[i][3] - f64::from(g.pos[i])).powi(2);
        }
        f += std::f64::consts::PI.powi(2) / 4.0 * (3.0 - trace) + d2 / (l * l);
    }
    f / grasp.targets().len() as f64
}

/// How far above ε (as a multiple of it) the f64 F of the fast solver's found answers goes,
/// on 20 grasps of the RX90 + MA-I scaled by `s`; and how many were found.
fn worst_f64_objective(s: f64) -> (usize, f64) {
    let model = scaled_rx90(s);
    let config = graspik::SolverConfig::Fast(Default::default());
    let tol = config.tolerances();
    let mut rng = SplitMix64::new(11);
    let (mut found, mut worst) = (0, 0.0f64);
    for _ in 0..20 {
        let q = random_configuration(&model, &mut rng);
        let grasp = graspik::Grasp::from_configuration(&model, &q);
        let sol = config
            .solve(&model, &grasp, graspik::Start::Sequence)
            .unwrap();
        if sol.found {
            found += 1;
            let f = reference_objective(&model, &sol.joints, &grasp, f64::from(tol.weight_l));
            worst = worst.max(f / f64::from(tol.epsilon));
        }
    }
    (found, worst)
}

graspik_test! {
    fn found_answers_meet_epsilon_by_f64_fk_to_a_few_percent_up_to_the_coordinate_range() {
        // "Found" is F < ε in f32, the arithmetic the solvers run in. An independent f64
        // evaluation of the same joints agrees to f32's rounding: at the RX90's own scale every
        // found answer meets ε (0.97 ε at worst); scaled ×60, the fingertips ~90 m out, near the accepted ±10⁵ mm where
        // f32's step is 0.008 mm, to 10 % (at ±10⁶ mm it was 2.2 ε: the range was tightened).
        let model = scaled_rx90(60.0);
        let far = (0..200)
            .map(|i| {
                let q = random_configuration(&model, &mut SplitMix64::new(i));
                model.fingertips(&q).iter().map(|t| t.pos.abs().max_element()).fold(0.0, f32::max)
            })
            .fold(0.0, f32::max);
        assert!(far > 5.0e4, "the scaled model only reaches {far} mm");
        for (s, bound) in [(1.0, 1.0), (60.0, 1.10)] {
            let (found, worst) = worst_f64_objective(s);
            println!("×{s}: {found}/20 found; worst f64 F = {worst:.4} ε");
            assert!(found >= 15, "×{s}: {found}/20 found");
            assert!(worst < bound, "×{s}: a found answer has F = {worst} ε by f64 FK");
        }
    }
}
