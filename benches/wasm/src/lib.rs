//! Timing of graspik's solvers inside wasm, for `benches/wasm/bench.mjs`: the same seeded grasps
//! and parameters as `graspik bench` natively, so the two times compare directly. A crate of its
//! own so that `benchSolves` never ships in the graspik package.

use graspik::experiment::random_grasps;
use graspik::{rx90_mai, Method, Start};
use wasm_bindgen::prelude::*;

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
    let method = Method::parse(solver).map_err(|e| JsError::new(&e.to_string()))?;
    if n == 0 {
        return Err(JsError::new("n must be at least 1"));
    }
    let model = rx90_mai();
    let cases = random_grasps(&model, seed, n as usize);
    let grasps: Vec<&graspik::Grasp> = cases.iter().map(|(_, g)| g).collect();
    timed(method, &model, &grasps, None, seed)
}

/// Solves the `n` seeded box grasps on a table of `graspik bench --boxes --n n --seed seed`
/// (`validate --boxes`'s) with `solver` in the table scene, each with its box; the same JSON
/// as [`bench_solves`].
#[wasm_bindgen(js_name = benchBoxSolves)]
pub fn bench_box_solves(n: u32, seed: u64, solver: &str) -> Result<String, JsError> {
    use graspik::collision::CollisionTolerances;
    use graspik::experiment::box_test_set;
    let method = Method::parse(solver).map_err(|e| JsError::new(&e.to_string()))?;
    if n == 0 {
        return Err(JsError::new("n must be at least 1"));
    }
    let model = rx90_mai();
    let table_z = -(graspik::kinematics::RX90_SHOULDER_HEIGHT_MM as f32);
    let (collider, cases) = box_test_set(
        &model,
        table_z,
        CollisionTolerances::default(),
        seed,
        n as usize,
    )
    .map_err(|e| JsError::new(&e.to_string()))?;
    if cases.len() < n as usize {
        return Err(JsError::new("fewer box grasps than asked for"));
    }
    let grasps: Vec<&graspik::Grasp> = cases.iter().map(|b| &b.grasp).collect();
    timed(method, &model, &grasps, Some(&collider), seed)
}

/// Solves `grasps` with `method` from the default start (in `collider`'s scene when given)
/// and times them: the JSON record both functions return.
fn timed(
    method: Method,
    model: &graspik::HandArm,
    grasps: &[&graspik::Grasp],
    collider: Option<&std::sync::Arc<graspik::collision::Collider>>,
    seed: u64,
) -> Result<String, JsError> {
    let config = method.default_config();
    let t0 = performance_now();
    let (mut found, mut iterations) = (0u32, 0u64);
    for g in grasps {
        let s = config
            .solve_in(model, g, Start::Sequence, collider, None)
            .map_err(|e| JsError::new(&e.to_string()))?;
        found += u32::from(s.found);
        iterations += u64::from(s.iterations);
    }
    let n = grasps.len() as u32;
    let ms = (performance_now() - t0) / f64::from(n);
    Ok(serde_json::json!({
        "solver": method.name(),
        "boxes": collider.is_some(),
        "n": n,
        "seed": seed,
        "found": found,
        "iterations": iterations,
        "ms_per_solve": ms,
    })
    .to_string())
}
