//! Shared helpers of the integration tests. Every test runs natively (`cargo test`) and under
//! Node.js (`wasm-pack test --node`): mark tests with [`graspik_test!`].
#![allow(dead_code)]

pub use graspik::experiment::random_configuration;

/// Declares a test that runs natively and as a `wasm_bindgen_test` under Node.js.
#[macro_export]
macro_rules! graspik_test {
    ($(#[$meta:meta])* fn $name:ident() $body:block) => {
        $(#[$meta])*
        #[cfg_attr(not(target_arch = "wasm32"), test)]
        #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
        fn $name() $body
    };
}

/// The preset and three models around it, drawn with `seed`: lengths scaled, offsets and
/// twists changed (the fingers' twists too with `twist_fingers`), fingers dropped, so that a
/// property is not tuned to one robot.
pub fn varied_models(seed: u64, twist_fingers: bool) -> Vec<graspik::HandArm> {
    let base = graspik::kinematics::rx90_mai_spec();
    let mut out = vec![graspik::rx90_mai()];
    let mut rng = graspik::solver::sampling::SplitMix64::new(seed);
    for m in 0..3 {
        let mut spec = base.clone();
        for j in spec.arm.iter_mut() {
            j.a *= f64::from(rng.range(0.3, 1.8));
            j.d *= f64::from(rng.range(0.3, 1.8));
            j.alpha += f64::from(rng.range(-20.0, 20.0));
        }
        for f in spec.fingers.iter_mut() {
            f.wrist.a += f64::from(rng.range(-30.0, 30.0));
            f.wrist.d += f64::from(rng.range(-30.0, 30.0));
            for j in f.joints.iter_mut() {
                j.a *= f64::from(rng.range(0.5, 2.0));
                j.d *= f64::from(rng.range(0.5, 2.0));
                if twist_fingers {
                    j.alpha += f64::from(rng.range(-15.0, 15.0));
                }
            }
        }
        spec.fingers.truncate(4 - m);
        out.push(spec.build().unwrap());
    }
    out
}
