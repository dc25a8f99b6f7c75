//! Shared helpers of the integration tests. Every test runs natively (`cargo test`) and under
//! Node.js (`wasm-pack test --node`): mark tests with [`graspik_test!`].
#![allow(dead_code)]

use graspik::solver::sampling::SplitMix64;
use graspik::HandArm;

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

/// A configuration drawn uniformly inside every joint's limits.
pub fn random_configuration(model: &HandArm, rng: &mut SplitMix64) -> Vec<f32> {
    (0..model.dof())
        .map(|i| {
            let (lo, hi) = model.limits(i);
            rng.range(lo, hi)
        })
        .collect()
}

/// Relative-or-absolute closeness.
pub fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}
