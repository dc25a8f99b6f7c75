//! `graspik.reach_map`: the library's reachability map (graspik::map, what `graspik reach`
//! computes) over NumPy, in metres and radians, its slabs on rayon's threads.

use graspik::map::{Arrays, Grid, ReachMap};
use numpy::ndarray::{Array1, ArrayD, IxDyn};
use numpy::{IntoPyArray, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::convert::{pool_of, value_error, MM};
use crate::PyModel;

/// A reachability map of `model`'s grasp `targets` `(K, 4, 4)`, given in the object's frame:
/// the object's frame at every (x, y, z) of the ranges (metres, `(a, b)`, `step` apart) turned
/// by `yaw_steps` yaws over 360° about the base's z axis, every cell solved (warm-started
/// along each slab) and classified. Returns a dict of NumPy arrays: `x`, `y`, `z` (m), `yaw`
/// (rad), `status` (uint8, `(nx, ny, nz, nyaw)`: 0 not found, 1 found, 2 unreachable by the
/// reach bounds, 3 reaches but collides), `iterations` (uint32), `seconds` (float64) and `q`
/// (radians, NaN where not found, `shape + (dof,)`). The same map for any `threads`.
/// `miss_iterations` caps the budget of a cell after one that nothing reached on its slab
/// (`graspik reach --miss-iterations`); `turns=False` leaves out the second pass's retries
/// from turned cells (`graspik reach --no-turns`); `seed_iterations` are those of its cold
/// retries (`graspik reach --seed-iterations`, 0: none); `certify` as [`Model.solve`]'s.
#[pyfunction]
#[pyo3(signature = (model, targets, x, y, z, step, yaw_steps=1, *, method="fast", max_iterations=None, budget_ms=None, threads=None, scene=None, miss_iterations=None, turns=true, seed_iterations=i64::from(graspik::map::SEED_ITERATIONS), certify=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn reach_map<'py>(
    py: Python<'py>,
    model: &PyModel,
    targets: PyReadonlyArrayDyn<'py, f64>,
    x: (f64, f64),
    y: (f64, f64),
    z: (f64, f64),
    step: f64,
    yaw_steps: u32,
    method: &str,
    max_iterations: Option<u32>,
    budget_ms: Option<f64>,
    threads: Option<usize>,
    scene: Option<&str>,
    miss_iterations: Option<u32>,
    turns: bool,
    seed_iterations: i64,
    certify: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    if miss_iterations == Some(0) {
        return Err(PyValueError::new_err(
            "miss_iterations must be at least 1 (or None: the method's budget)",
        ));
    }
    let seed_iterations = u32::try_from(seed_iterations).map_err(|_| {
        PyValueError::new_err(format!(
            "seed_iterations must be from 0 (no cold retries) to {}, not {seed_iterations}",
            u32::MAX
        ))
    })?;
    let (grasps, batched) = model.grasps_of(&targets)?;
    if batched {
        let k = model.inner.finger_count();
        return Err(PyValueError::new_err(format!(
            "targets of a map is one grasp, shape ({k}, 4, 4)"
        )));
    }
    let mm = |(a, b): (f64, f64)| ((a * MM) as f32, (b * MM) as f32);
    let grid =
        Grid::new(mm(x), mm(y), mm(z), (step * MM) as f32, yaw_steps).map_err(value_error)?;
    let (config, collider) =
        model.config_of(method, None, max_iterations, budget_ms, scene, certify)?;
    let pool = pool_of(threads)?;
    let inner = &model.inner;
    let map = ReachMap {
        collider,
        budget_ms,
        miss_iterations,
        turns,
        seed_iterations,
        ..ReachMap::new(
            inner,
            &grasps[0],
            &grid,
            config,
            graspik::solver::system_clock_ms,
        )
    };
    let slabs = py
        .detach(|| {
            pool.install(|| {
                (0..grid.slabs())
                    .into_par_iter()
                    .map(|s| map.slab(s))
                    .collect::<graspik::Result<Vec<_>>>()
            })
        })
        .map_err(value_error)?;
    let dof = inner.dof();
    let mut a = Arrays::gather(&grid, dof, &slabs);
    // The second pass, as `graspik reach` runs it: each cell not found retried from its
    // found neighbours (and turned images), a round at a time.
    py.detach(|| {
        map.flood_with(&mut a, |round| {
            pool.install(|| round.par_iter().map(|r| map.retry(r)).collect())
        })
    })
    .map_err(value_error)?;
    let shape = grid.shape().to_vec();
    let mut with_dof = shape.clone();
    with_dof.push(dof);
    let mut q = Vec::with_capacity(a.joints.len());
    for row in a.joints.chunks(dof) {
        if row[0].is_nan() {
            q.extend(std::iter::repeat_n(f64::NAN, dof));
        } else {
            q.extend(model.to_python(row));
        }
    }
    fn cube<T: numpy::Element>(v: Vec<T>, s: &[usize]) -> ArrayD<T> {
        ArrayD::from_shape_vec(IxDyn(s), v).expect("the map's shape")
    }
    let axis = |v: &[f32], scale: f64| Array1::from_iter(v.iter().map(|&t| f64::from(t) * scale));
    let seconds = a.micros.iter().map(|&m| f64::from(m) * 1e-6).collect();
    let out = PyDict::new(py);
    out.set_item("x", axis(&grid.x, 1.0 / MM).into_pyarray(py))?;
    out.set_item("y", axis(&grid.y, 1.0 / MM).into_pyarray(py))?;
    out.set_item("z", axis(&grid.z, 1.0 / MM).into_pyarray(py))?;
    let yaw = axis(&grid.yaw_deg, std::f64::consts::PI / 180.0);
    out.set_item("yaw", yaw.into_pyarray(py))?;
    out.set_item("status", cube(a.status, &shape).into_pyarray(py))?;
    out.set_item("iterations", cube(a.iterations, &shape).into_pyarray(py))?;
    out.set_item("seconds", cube(seconds, &shape).into_pyarray(py))?;
    out.set_item("q", cube(q, &with_dof).into_pyarray(py))?;
    Ok(out)
}
