//! The JavaScript boundary, under Node.js (`wasm-pack test --node -- --features wasm`): every
//! bad input comes back as an error naming what and where, never a panic.
#![cfg(all(target_arch = "wasm32", feature = "wasm"))]

use graspik::wasm::{Model, SolveOptions, SolveStatus, SolverMethod};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test;

/// The distance (mm) from each fingertip of `joints_deg` to its target, through the JS API.
fn fingertip_offsets(model: &Model, joints_deg: &[f32], targets: &[f32]) -> Vec<f32> {
    let back = model.fingertips(floats(joints_deg)).unwrap();
    (0..model.finger_count())
        .map(|k| {
            (0..3)
                .map(|i| (back[12 * k + i] - targets[12 * k + i]).powi(2))
                .sum::<f32>()
                .sqrt()
        })
        .collect()
}

fn message(e: impl Into<JsValue>) -> String {
    js_sys::Error::from(e.into()).message().into()
}

/// The fingertip frames of `model`'s mid configuration: a reachable grasp.
fn mid_fingertips(model: &Model) -> Vec<f32> {
    model
        .fingertips(floats(&model.mid_configuration_deg()))
        .expect("fingertips of the mid configuration")
}

/// Floats as JavaScript passes them (a `Float32Array`).
fn floats(v: &[f32]) -> JsValue {
    js_sys::Float32Array::from(v).into()
}

#[wasm_bindgen_test]
fn solve_through_the_js_api_round_trips() {
    let model = Model::new();
    assert_eq!(model.dof(), 34);
    let q = model.mid_configuration_deg();
    let targets = model.fingertips(floats(&q)).unwrap();
    assert_eq!(targets.len(), 48);
    let r = model
        .solve(floats(&targets), &SolveOptions::new(), None, None)
        .unwrap();
    assert!(r.found());
    // FK of the answer, through the same API, reaches the targets.
    for (k, d) in fingertip_offsets(&model, &r.joints_deg(), &targets)
        .into_iter()
        .enumerate()
    {
        assert!(d < 0.5, "finger {k} is {d} mm off");
        assert!((d - r.position_errors_mm()[k]).abs() < 1e-3);
    }
}

#[wasm_bindgen_test]
fn stepping_through_the_js_api_matches_solve() {
    let model = Model::new();
    let targets = mid_fingertips(&model);
    let mut paper = SolveOptions::new();
    paper
        .set_method(JsValue::from(SolverMethod::Paper))
        .unwrap();
    let whole = model.solve(floats(&targets), &paper, None, None).unwrap();
    let mut s = model.stepper(floats(&targets), &paper, None).unwrap();
    assert!(s.last_step().unwrap().is_none(), "no step before the first");
    while s.step(JsValue::from(7)).unwrap() == SolveStatus::Running {}
    assert_eq!(
        s.status(),
        if whole.found() {
            SolveStatus::Found
        } else {
            SolveStatus::NotFound
        }
    );
    assert_eq!(s.iterations(), whole.iterations());
    assert_eq!(s.solution().joints_deg(), whole.joints_deg());
    // The step report is a plain object, in degrees.
    let step: JsValue = s.last_step().unwrap().unwrap().into();
    let get = |o: &JsValue, k: &str| js_sys::Reflect::get(o, &JsValue::from_str(k)).unwrap();
    assert_eq!(
        get(&step, "iteration").as_f64(),
        Some(f64::from(whole.iterations()))
    );
    let arm = get(&step, "arm");
    let joint = get(&arm, "joint").as_f64().unwrap() as usize;
    let to_deg = get(&arm, "toDeg").as_f64().unwrap() as f32;
    assert!(joint < 6, "an arm joint: {joint}");
    assert_eq!(
        to_deg,
        s.joints_deg()[joint],
        "toDeg is the joint's value now, in degrees"
    );
    assert_eq!(get(&step, "status").as_string().as_deref(), Some("found"));
}

#[wasm_bindgen_test]
fn every_method_steps_through_the_same_api() {
    let model = Model::new();
    let targets = mid_fingertips(&model);
    let mut o = SolveOptions::new();
    o.set_method(JsValue::from(SolverMethod::Dls)).unwrap();
    assert_eq!(o.max_iterations(), 7000, "DLS's own default budget");
    let whole = model.solve(floats(&targets), &o, None, None).unwrap();
    let mut s = model.stepper(floats(&targets), &o, None).unwrap();
    while s.step(JsValue::from(3)).unwrap() == SolveStatus::Running {}
    assert_eq!(s.iterations(), whole.iterations());
    assert_eq!(s.solution().joints_deg(), whole.joints_deg());
    assert!(
        s.last_step().unwrap().is_none(),
        "step reports are the paper's method's"
    );
}

#[wasm_bindgen_test]
fn the_fast_solver_is_the_default_and_says_unreachable_at_once() {
    let model = Model::new();
    let mut targets = mid_fingertips(&model);
    let o = SolveOptions::new();
    assert_eq!(o.method(), SolverMethod::Fast);
    let r = model.solve(floats(&targets), &o, None, None).unwrap();
    assert!(r.found());
    assert_eq!(r.ended(), "converged");
    // Fingertip 3 five metres out: beyond the reach bounds, answered before any iteration.
    targets[24] += 5000.0;
    let r = model.solve(floats(&targets), &o, None, None).unwrap();
    assert!(!r.found());
    assert_eq!((r.iterations(), r.ended().as_str()), (0, "unreachable"));
    let why = r.reason().unwrap();
    assert!(why.contains("fingertip 3") && why.contains("mm"), "{why}");
}

#[wasm_bindgen_test]
fn the_certify_option_picks_the_fast_solvers_proofs() {
    // Fingertip 3 moved 100-375 mm along x from a reachable grasp: inside the distance
    // bounds. The first nudge the default ("normals") proves unreachable after its 60
    // iterations is proved by the rigid palm; with "bounds" the same grasp runs out its budget.
    let model = Model::new();
    let base = mid_fingertips(&model);
    let mut o = SolveOptions::new();
    assert_eq!(o.certify(), "normals");
    o.set_max_iterations(JsValue::from(200.0)).unwrap();
    let nudged = |mm: f32| {
        let mut t = base.clone();
        t[24] += mm;
        t
    };
    let (targets, r) = (0..12)
        .map(|i| nudged(100.0 + 25.0 * i as f32))
        .map(|t| {
            let r = model.solve(floats(&t), &o, None, None).unwrap();
            (t, r)
        })
        .find(|(_, r)| r.ended() == "unreachable" && r.iterations() > 0)
        .expect("a nudge the rigid palm proves");
    assert_eq!(r.iterations(), 60, "proved when the certificate runs");
    assert!(r.reason().unwrap().contains("pose of the palm"));
    o.set_certify(JsValue::from("bounds")).unwrap();
    assert_eq!(o.certify(), "bounds");
    let r = model.solve(floats(&targets), &o, None, None).unwrap();
    assert!(!r.found());
    assert_eq!((r.iterations(), r.ended().as_str()), (200, "iterations"));
    for level in ["palm", "normals"] {
        o.set_certify(JsValue::from(level)).unwrap();
        let r = model.solve(floats(&targets), &o, None, None).unwrap();
        assert!(!r.found(), "{level}");
        if r.ended() == "unreachable" {
            assert!(r.reason().unwrap().contains("pose of the palm"), "{level}");
        }
    }
    // Wrong values are refused by name, and leave the option as it was.
    assert_thrown(o.set_certify(JsValue::from(5)), "certify", false);
    assert_thrown(o.set_certify(JsValue::UNDEFINED), "certify", false);
    assert_thrown(o.set_certify(JsValue::from("all")), "certify", true);
    assert_eq!(o.certify(), "normals");
}

#[wasm_bindgen_test]
fn options_reject_what_is_out_of_their_domain_by_name() {
    let mut o = SolveOptions::new();
    for (v, ok) in [
        (-1.0, false),
        (0.0, false),
        (1.5, false),
        (f64::NAN, false),
        (4294967296.0, false),
        (2e8, false),
        (1.0, true),
        (100.0, true),
    ] {
        let r = o.set_max_iterations(JsValue::from(v));
        assert_eq!(r.is_ok(), ok, "maxIterations = {v}");
        if let Err(e) = r {
            assert!(message(e).contains("maxIterations"), "{v}");
        }
    }
    assert_eq!(
        o.max_iterations(),
        100,
        "a rejected value leaves the option as it was"
    );
    assert!(message(o.set_weight_l(JsValue::from(-1.0)).unwrap_err()).contains("weightL"));
    assert!(message(o.set_weight_l(JsValue::from(2e6)).unwrap_err()).contains("weightL"));
    assert!(message(o.set_epsilon(JsValue::from(1e38)).unwrap_err()).contains("epsilon"));
    assert!(message(o.set_delta(JsValue::from(f64::INFINITY)).unwrap_err()).contains("delta"));
    assert!(message(o.set_budget_ms(JsValue::from(-5.0)).unwrap_err()).contains("budgetMs"));
    assert!(message(o.set_budget_ms(JsValue::from(f64::NAN)).unwrap_err()).contains("budgetMs"));
    assert!(
        o.set_budget_ms(JsValue::from(20.0)).is_ok() && o.set_budget_ms(JsValue::UNDEFINED).is_ok()
    );
    assert!(o.set_epsilon(JsValue::from(1e-4)).is_ok());
    assert!((o.epsilon() - 1e-4).abs() < 1e-10);
    // Tiny values that f32 loses or that make 1/L² infinite (the fast solver trapped on
    // L = 1e-20, the others returned NaN; Number.MIN_VALUE was stored as 0): refused by name,
    // the lower ends themselves accepted.
    for v in [1e-20, 1e-30, 1e-45, 5e-324, 9.9e-4] {
        assert!(
            message(o.set_weight_l(JsValue::from(v)).unwrap_err()).contains("weightL"),
            "L = {v}"
        );
    }
    for v in [5e-324, 1e-45, 9.9e-13] {
        assert!(
            message(o.set_epsilon(JsValue::from(v)).unwrap_err()).contains("epsilon"),
            "ε = {v}"
        );
    }
    assert!(
        o.set_weight_l(JsValue::from(1e-3)).is_ok() && o.set_epsilon(JsValue::from(1e-12)).is_ok()
    );
    // At the lower ends every method runs and answers with a finite objective.
    let model = Model::new();
    let targets = mid_fingertips(&model);
    for method in [SolverMethod::Fast, SolverMethod::Paper, SolverMethod::Dls] {
        o.set_method(JsValue::from(method)).unwrap();
        o.set_max_iterations(JsValue::from(200.0)).unwrap();
        let r = model
            .solve(floats(&targets), &o, None, None)
            .expect("solves");
        assert!(
            r.objective().is_finite(),
            "{method:?}: F = {}",
            r.objective()
        );
    }
}

#[wasm_bindgen_test]
fn bad_input_is_an_error_not_a_panic() {
    let model = Model::new();
    let targets = mid_fingertips(&model);
    let e = message(
        model
            .solve(floats(&targets[..40]), &SolveOptions::new(), None, None)
            .err()
            .unwrap(),
    );
    assert!(e.contains("targets") && e.contains("48"), "{e}");
    let mut nan = targets.clone();
    nan[13] = f32::NAN;
    let e = message(
        model
            .solve(floats(&nan), &SolveOptions::new(), None, None)
            .err()
            .unwrap(),
    );
    assert!(e.contains("fingertips[1].position"), "{e}");
    let mut skew = targets.clone();
    skew[3] = 2.0;
    let e = message(
        model
            .solve(floats(&skew), &SolveOptions::new(), None, None)
            .err()
            .unwrap(),
    );
    assert!(e.contains("fingertips[0].rotation"), "{e}");
    let e = message(
        model
            .solve(
                floats(&targets),
                &SolveOptions::new(),
                Some(floats(&[0.0; 3])),
                None,
            )
            .err()
            .unwrap(),
    );
    assert!(e.contains("warmStartDeg"), "{e}");
    assert!(SolveOptions::new()
        .set_weight_l(JsValue::from(-1.0))
        .is_err());
    let e = message(
        Model::from_json(JsValue::from("{\"arm\": 1}"))
            .err()
            .unwrap(),
    );
    assert!(
        e.contains("at arm") && e.contains("expected an array"),
        "{e}"
    );
    let e = message(
        Model::from_json(JsValue::from("{\"arm\": ["))
            .err()
            .unwrap(),
    );
    assert!(e.contains("invalid JSON"), "{e}");
    let e = message(model.fingertips(floats(&[1.0, 2.0])).err().unwrap());
    assert!(e.contains("jointsDeg"), "{e}");
    let e = message(
        model
            .solve_grasp_file(JsValue::from("["), &SolveOptions::new(), JsValue::FALSE)
            .err()
            .unwrap(),
    );
    assert!(e.contains("line 1"), "{e}");
}

const UR5: &str = include_str!("../robots/ur5/ur5.urdf");
const ALLEGRO: &str =
    include_str!("../robots/allegro_hand_right/allegro_hand_description_right.urdf");

fn options(js: &str) -> Option<tsify::Ts<graspik::wasm::UrdfImportOptions>> {
    let v = js_sys::JSON::parse(js).expect("test JSON");
    Some(tsify::Ts::new_unchecked(v))
}

#[wasm_bindgen_test]
fn a_urdf_robot_imports_and_solves_through_the_js_api() {
    let text = format!(
        r#"{{"continuousRangeDeg": 360, "attach": {{"urdf": {}, "at": "ee_link", "mount": [0, 0, 0, 0, 90, 0]}}}}"#,
        js_sys::JSON::stringify(&JsValue::from_str(ALLEGRO))
            .unwrap()
            .as_string()
            .unwrap()
    );
    let model = Model::from_urdf(JsValue::from(UR5), options(&text)).unwrap();
    assert_eq!(
        (model.dof(), model.arm_dof(), model.finger_count()),
        (34, 6, 4)
    );
    assert_eq!(
        model.tip_links(),
        [
            "link_3.0_tip",
            "link_7.0_tip",
            "link_11.0_tip",
            "link_15.0_tip"
        ]
    );
    assert_eq!(model.contact_radii_mm(), [12.0; 4]);
    assert_eq!(model.limits_deg()[..2], [-360.0, 360.0]);
    assert!(model
        .joint_names()
        .iter()
        .any(|n| n == "link_3.0_tip/contact_roll"));
    let targets = model
        .random_grasps(JsValue::from(1), JsValue::from(5.0))
        .unwrap();
    let r = model
        .solve(floats(&targets), &SolveOptions::new(), None, None)
        .unwrap();
    assert!(r.found());
    for (k, d) in fingertip_offsets(&model, &r.joints_deg(), &targets)
        .into_iter()
        .enumerate()
    {
        assert!(d < 0.6, "finger {k} is {d} mm off");
    }
    // No options: the robot alone, its one leaf link the fingertip.
    let arm = Model::from_urdf(JsValue::from(UR5), None).unwrap();
    assert_eq!((arm.dof(), arm.finger_count()), (6, 1));
    assert_eq!(arm.tip_links(), ["ee_link"]);
}

#[wasm_bindgen_test]
fn bad_urdf_input_is_an_error_naming_the_element() {
    let cases: [(&str, Option<&str>, &str); 5] = [
        ("<robot", None, "not well-formed XML"),
        (
            r#"<robot name="r"><link name="a"/><joint name="j" type="revolute"><parent link="x"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
            None,
            r#"joint "j""#,
        ),
        (UR5, Some(r#"{"tips": ["nope"]}"#), r#"link "nope""#),
        (UR5, Some(r#"{"continuousRangeDeg": -5}"#), "continuous"),
        (UR5, Some(r#"{"tipz": []}"#), "tipz"),
    ];
    for (urdf, opts, want) in cases {
        let e = Model::from_urdf(JsValue::from(urdf), opts.and_then(options))
            .err()
            .expect("an error");
        let m = message(e);
        assert!(m.contains(want), "{m:?} should name {want:?}");
    }
    let bad_mount = format!(
        r#"{{"attach": {{"urdf": {}, "at": "ee_link", "mount": [0, 0, 0]}}}}"#,
        js_sys::JSON::stringify(&JsValue::from_str(ALLEGRO))
            .unwrap()
            .as_string()
            .unwrap()
    );
    let m = message(
        Model::from_urdf(JsValue::from(UR5), options(&bad_mount))
            .err()
            .expect("an error"),
    );
    assert!(m.contains("mount"), "{m}");
}

/// A scene and an object through the JS API: typed objects in, clearance and closest pair out,
/// found only when clear; a wrong scene throws an error naming the field.
#[wasm_bindgen_test]
fn scenes_and_objects_through_the_js_api() {
    let model = Model::new();
    let q = model.mid_configuration_deg();
    let targets = model.fingertips(floats(&q)).unwrap();
    let mut o = SolveOptions::new();
    let scene = js_sys::JSON::parse(
        r#"{"obstacles": [{"name": "table", "halfspace": {"normal": [0, 0, 1], "offset_mm": -420}}],
            "allow": [["base", "table"]]}"#,
    )
    .unwrap();
    o.set_scene(scene).unwrap();
    let r = model.solve(floats(&targets), &o, None, None).unwrap();
    let clearance = r.clearance_mm().expect("a clearance with a scene");
    assert_eq!(r.found(), r.objective() < 1e-5 && clearance >= -1.0);
    if !r.found() {
        assert!(["collision", "iterations", "time"].contains(&r.ended().as_str()));
    }
    assert_eq!(r.closest().unwrap().len(), 2);
    // An object through the palm: the mid configuration's own fingertips, with a box around
    // the whole hand, cannot be taken.
    let object = js_sys::JSON::parse(&format!(
        r#"{{"name": "block", "box": {{"size_mm": [2000, 2000, 2000], "xyz_mm": [{}, {}, {}]}}}}"#,
        targets[0], targets[1], targets[2]
    ))
    .unwrap();
    let plain = SolveOptions::new();
    let r = model
        .solve(floats(&targets), &plain, None, Some(object))
        .unwrap();
    assert!(!r.found());
    assert!(r.clearance_mm().unwrap() < -1.0);
    // Without either, nothing about collisions.
    let r = model.solve(floats(&targets), &plain, None, None).unwrap();
    assert!(r.clearance_mm().is_none() && r.closest().is_none());
    let bad = js_sys::JSON::parse(r#"{"obstacles": [{"name": "x", "sphere": {"radius_mm": -1}}]}"#)
        .unwrap();
    let e = message(o.set_scene(bad).err().unwrap());
    assert!(e.contains("obstacles[0].sphere.radius_mm"), "{e}");
    let e = message(o.set_scene(JsValue::from(5)).err().unwrap());
    assert!(e.contains("scene"), "{e}");
    let e = message(o.set_penetration_mm(JsValue::from(-1.0)).err().unwrap());
    assert!(e.contains("penetrationMm"), "{e}");
}

/// `r` failed with a `TypeError` (or, with `range`, a `RangeError`) whose message names `name`.
fn assert_thrown<T>(r: Result<T, JsValue>, name: &str, range: bool) {
    let Err(e) = r else {
        panic!("{name}: accepted");
    };
    let (is_type, is_range) = (
        e.is_instance_of::<js_sys::TypeError>(),
        e.is_instance_of::<js_sys::RangeError>(),
    );
    let m = message(e);
    assert!(m.contains(name), "{name}: {m}");
    if range {
        assert!(is_range, "{name}: not a RangeError: {m}");
    } else {
        assert!(is_type, "{name}: not a TypeError: {m}");
    }
}

#[wasm_bindgen_test]
fn every_argument_of_the_wrong_type_is_a_type_error_naming_it() {
    // A number or object where a string is documented used to read wasm memory out of bounds;
    // "yes" for a boolean was stored as false; "5" for a number was coerced.
    let obj = || JsValue::from(js_sys::Object::new());
    for bad in [JsValue::from(5), obj(), JsValue::UNDEFINED, JsValue::NULL] {
        assert_thrown(Model::from_json(bad.clone()), "Model.fromJson: text", false);
        assert_thrown(
            Model::from_urdf(bad.clone(), None),
            "Model.fromUrdf: text",
            false,
        );
        let model = Model::new();
        let o = SolveOptions::new();
        assert_thrown(
            model.solve_grasp_file(bad.clone(), &o, JsValue::FALSE),
            "Model.solveGraspFile: text",
            false,
        );
        assert_thrown(
            model.fingertips(bad.clone()),
            "Model.fingertips: jointsDeg",
            false,
        );
        assert_thrown(
            model.solve(bad.clone(), &o, None, None),
            "Model.solve: targets",
            false,
        );
        assert_thrown(
            model.stepper(bad.clone(), &o, None),
            "Model.stepper: targets",
            false,
        );
    }
    let model = Model::new();
    let targets = mid_fingertips(&model);
    let mut o = SolveOptions::new();
    for bad in [
        JsValue::from("yes"),
        JsValue::from(0.5),
        obj(),
        JsValue::from(js_sys::Array::new()),
    ] {
        assert_thrown(o.set_paper_clamp(bad.clone()), "paperClamp", false);
        assert!(!o.paper_clamp());
        assert_thrown(
            model.solve_grasp_file(JsValue::from("{\"grasps\": []}"), &o, bad.clone()),
            "warmStart",
            false,
        );
    }
    for (name, set) in [
        (
            "weightL",
            SolveOptions::set_weight_l as fn(&mut SolveOptions, JsValue) -> Result<(), JsValue>,
        ),
        ("epsilon", SolveOptions::set_epsilon),
        ("delta", SolveOptions::set_delta),
        ("maxIterations", SolveOptions::set_max_iterations),
        ("budgetMs", SolveOptions::set_budget_ms),
        ("penetrationMm", SolveOptions::set_penetration_mm),
        ("clearanceMm", SolveOptions::set_clearance_mm),
    ] {
        assert_thrown(set(&mut o, JsValue::from("5")), name, false);
        assert_thrown(set(&mut o, obj()), name, false);
        assert_thrown(set(&mut o, JsValue::TRUE), name, false);
        assert_thrown(set(&mut o, JsValue::from(-1e300)), name, true);
    }
    assert_thrown(o.set_method(JsValue::from(5)), "method", false);
    assert_thrown(o.set_method(JsValue::from("newton")), "method", true);
    assert_thrown(
        model.random_grasps(JsValue::from("5"), JsValue::from(1)),
        "n",
        false,
    );
    assert_thrown(
        model.random_grasps(JsValue::from(2.5), JsValue::from(1)),
        "n",
        true,
    );
    assert_thrown(
        model.random_grasps(JsValue::from(1), JsValue::from(-1)),
        "seed",
        true,
    );
    let words = js_sys::Array::of2(&JsValue::from("a"), &JsValue::from("b"));
    assert_thrown(model.fingertips(words.into()), "jointsDeg[0]", false);
    assert_thrown(
        model.solve(floats(&targets), &o, Some(JsValue::from("x")), None),
        "warmStartDeg",
        false,
    );
    let mut s = model.stepper(floats(&targets), &o, None).unwrap();
    assert_thrown(s.step(JsValue::from("3")), "Stepper.step: n", false);
    assert_thrown(s.step(JsValue::from(-1)), "Stepper.step: n", true);
    // A plain array of numbers is a Float32Array's equal, and after every refusal the module
    // still answers.
    let plain: js_sys::Array = model
        .mid_configuration_deg()
        .iter()
        .map(|&x| JsValue::from(x))
        .collect();
    assert_eq!(model.fingertips(plain.into()).unwrap(), targets);
    assert!(model
        .solve(floats(&targets), &SolveOptions::new(), None, None)
        .unwrap()
        .found());
}
