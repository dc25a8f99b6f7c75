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
