//! Timing of the solvers inside wasm (feature `wasm`), for `benches/wasm/bench.mjs`: the same
//! seeded grasps and parameters as `graspik bench` natively, so the two times compare directly.

use wasm_bindgen::prelude::*;

use crate::solver::experiment::{random_grasps, Method};
use crate::solver::DlsParams;
use crate::{rx90_mai, Params, Start};

#[wasm_bindgen]
extern "C" {
    /// `performance.now()` (ms), in node ≥ 16 and in browsers.
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    fn performance_now() -> f64;
}

/// Solves `n` seeded random grasps (`graspik bench --n n --seed seed`) with `solver` (`paper`,
/// exact limits, or `dls`) from the default start; returns a JSON object
/// `{"solver", "n", "seed", "found", "iterations", "ms_per_solve"}`.
#[wasm_bindgen(js_name = benchSolves)]
pub fn bench_solves(n: u32, seed: u64, solver: &str) -> Result<String, JsError> {
    let method = Method::parse(solver)
        .ok_or_else(|| JsError::new(&format!("solver must be `paper` or `dls`, got `{solver}`")))?;
    if n == 0 {
        return Err(JsError::new("n must be at least 1"));
    }
    let model = rx90_mai();
    let cases = random_grasps(&model, seed, n as usize);
    let (params, dls) = (Params::default(), DlsParams::default());
    let t0 = performance_now();
    let (mut found, mut iterations) = (0u32, 0u64);
    for (_, g) in &cases {
        let s = method
            .solve(&model, g, params, dls, Start::Sequence)
            .map_err(|e| JsError::new(&e.to_string()))?;
        found += u32::from(s.found);
        iterations += u64::from(s.iterations);
    }
    let ms = (performance_now() - t0) / f64::from(n);
    Ok(serde_json::json!({
        "solver": method.name(),
        "n": n,
        "seed": seed,
        "found": found,
        "iterations": iterations,
        "ms_per_solve": ms,
    })
    .to_string())
}
