//! The boundary's conversions and helpers: NumPy matrices (metres) ↔ poses (mm), errors as
//! `ValueError`, thread pools, the timed solve every method shares.

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Mat3, Vec3};
use graspik::collision::Collider;
use graspik::solver::{SolverConfig, Start};
use graspik::{Grasp, HandArm, Pose};
use numpy::ndarray::Axis;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Millimetres per metre.
pub(crate) const MM: f64 = 1000.0;

/// A solve's outcome and its wall time (seconds).
pub(crate) type Timed = (graspik::Result<graspik::Solution>, f64);

/// A time budget per solve on the system clock.
pub(crate) fn budget_of(budget_ms: Option<f64>) -> Option<(f64, fn() -> f64)> {
    budget_ms.map(|ms| (ms, graspik::solver::system_clock_ms as fn() -> f64))
}

/// Grasp `i` solved as `graspik solve` solves it ([`graspik::io::solve_grasp_in`]), timed.
pub(crate) fn solve_timed(
    model: &HandArm,
    i: usize,
    grasp: &Grasp,
    config: &SolverConfig,
    start: Start,
    budget_ms: Option<f64>,
    collider: Option<&Arc<Collider>>,
) -> Timed {
    let t = std::time::Instant::now();
    let r = graspik::io::solve_grasp_in(
        model,
        i,
        Ok(grasp.clone()),
        config,
        start,
        budget_of(budget_ms),
        collider,
    );
    (r, t.elapsed().as_secs_f64())
}

/// `a` without its leading axis of one grasp when the call was for one grasp.
pub(crate) fn lead<T: Clone>(
    a: numpy::ndarray::ArrayD<T>,
    batched: bool,
) -> numpy::ndarray::ArrayD<T> {
    if batched {
        a
    } else {
        a.index_axis_move(Axis(0), 0)
    }
}

pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A 4×4 homogeneous matrix (metres) as a pose (mm), checked: finite, last row `[0, 0, 0, 1]`.
pub(crate) fn pose_of(m: &[f64], at: &str) -> PyResult<Pose> {
    if let Some(i) = m.iter().position(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{at}[{}, {}] is not finite: {}",
            i / 4,
            i % 4,
            m[i]
        )));
    }
    let last = [m[12], m[13], m[14], m[15]];
    if last
        .iter()
        .zip([0.0, 0.0, 0.0, 1.0])
        .any(|(a, b)| (a - b).abs() > 1e-9)
    {
        return Err(PyValueError::new_err(format!(
            "{at} is not a homogeneous transform: its last row is {last:?}, not [0, 0, 0, 1]"
        )));
    }
    let col = |j: usize| Vec3::new(m[j] as f32, m[4 + j] as f32, m[8 + j] as f32);
    let rot = Mat3::from_cols(col(0), col(1), col(2));
    let pos = Vec3::new((m[3] * MM) as f32, (m[7] * MM) as f32, (m[11] * MM) as f32);
    Ok(Pose::new(rot, pos))
}

/// A pose (mm) as a row-major 4×4 homogeneous matrix (metres).
pub(crate) fn matrix_of(p: &Pose) -> [f64; 16] {
    let r = p.rot;
    let c = |j: usize, i: usize| f64::from(r.col(j)[i]);
    [
        c(0, 0),
        c(1, 0),
        c(2, 0),
        f64::from(p.pos.x) / MM,
        c(0, 1),
        c(1, 1),
        c(2, 1),
        f64::from(p.pos.y) / MM,
        c(0, 2),
        c(1, 2),
        c(2, 2),
        f64::from(p.pos.z) / MM,
        0.0,
        0.0,
        0.0,
        1.0,
    ]
}

/// A thread pool of `threads` threads (`None` or 0: one per core).
pub(crate) fn pool_of(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    let threads = threads.unwrap_or(0);
    if threads > 1024 {
        return Err(PyValueError::new_err(format!(
            "threads must be at most 1024, got {threads}"
        )));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(value_error)
}

pub(crate) fn read_text(path: &PathBuf, what: &str) -> PyResult<String> {
    std::fs::read_to_string(path)
        .map_err(|e| PyValueError::new_err(format!("{what}: cannot read {}: {e}", path.display())))
}
