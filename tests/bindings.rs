//! The JavaScript boundary, under Node.js (`wasm-pack test --node -- --features wasm`): every
//! bad input comes back as an error naming what and where, never a panic.
#![cfg(all(target_arch = "wasm32", feature = "wasm"))]

use graspik::bindings::{Model, SolveOptions};
use wasm_bindgen::JsValue;
use wasm_bindgen_test::wasm_bindgen_test;

fn message(e: wasm_bindgen::JsError) -> String {
    let v: JsValue = e.into();
    js_sys::Error::from(v).message().into()
}

#[wasm_bindgen_test]
fn solve_through_the_js_api_round_trips() {
    let model = Model::new();
    assert_eq!(model.dof(), 34);
    let q = model.mid_configuration_deg();
    let targets = model.fingertips(&q).unwrap();
    assert_eq!(targets.len(), 48);
    let r = model.solve(&targets, &SolveOptions::new(), None).unwrap();
    assert!(r.found());
    // FK of the answer, through the same API, reaches the targets.
    let back = model.fingertips(&r.joints_deg()).unwrap();
    for k in 0..4 {
        let d: f32 = (0..3)
            .map(|i| (back[12 * k + i] - targets[12 * k + i]).powi(2))
            .sum::<f32>()
            .sqrt();
        assert!(d < 0.5, "finger {k} is {d} mm off");
        assert!((d - r.position_errors_mm()[k]).abs() < 1e-3);
    }
}

#[wasm_bindgen_test]
fn stepping_through_the_js_api_matches_solve() {
    let model = Model::new();
    let targets = model.fingertips(&model.mid_configuration_deg()).unwrap();
    let whole = model.solve(&targets, &SolveOptions::new(), None).unwrap();
    let mut s = model.stepper(&targets, &SolveOptions::new(), None).unwrap();
    while s.step(7) == "running" {}
    assert_eq!(
        s.status(),
        if whole.found() { "found" } else { "not_found" }
    );
    assert_eq!(s.iterations(), whole.iterations());
    assert_eq!(s.solution().joints_deg(), whole.joints_deg());
    let step: serde_json::Value = serde_json::from_str(&s.last_step_json()).unwrap();
    assert_eq!(step["iteration"], whole.iterations());
}

#[wasm_bindgen_test]
fn bad_input_is_an_error_not_a_panic() {
    let model = Model::new();
    let targets = model.fingertips(&model.mid_configuration_deg()).unwrap();
    let e = message(
        model
            .solve(&targets[..40], &SolveOptions::new(), None)
            .err()
            .unwrap(),
    );
    assert!(e.contains("targets") && e.contains("48"), "{e}");
    let mut nan = targets.clone();
    nan[13] = f32::NAN;
    let e = message(model.solve(&nan, &SolveOptions::new(), None).err().unwrap());
    assert!(e.contains("fingertips[1].position"), "{e}");
    let mut skew = targets.clone();
    skew[3] = 2.0;
    let e = message(
        model
            .solve(&skew, &SolveOptions::new(), None)
            .err()
            .unwrap(),
    );
    assert!(e.contains("fingertips[0].rotation"), "{e}");
    let e = message(
        model
            .solve(&targets, &SolveOptions::new(), Some(vec![0.0; 3]))
            .err()
            .unwrap(),
    );
    assert!(e.contains("warmStartDeg"), "{e}");
    let mut o = SolveOptions::new();
    o.set_weight_l(-1.0);
    let e = message(model.solve(&targets, &o, None).err().unwrap());
    assert!(e.contains("weight_l"), "{e}");
    let e = message(Model::from_json("{\"arm\": 1}").err().unwrap());
    assert!(e.contains("invalid JSON"), "{e}");
    let e = message(model.fingertips(&[1.0, 2.0]).err().unwrap());
    assert!(e.contains("jointsDeg"), "{e}");
    let e = message(
        model
            .solve_grasp_file("[", &SolveOptions::new(), false)
            .err()
            .unwrap(),
    );
    assert!(e.contains("line 1"), "{e}");
}
