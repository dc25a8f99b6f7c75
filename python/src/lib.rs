//! graspik for Python: the hand–arm model, its forward kinematics and the three solvers over
//! NumPy arrays, in the Python ecosystem's units (metres, radians, 4×4 homogeneous matrices,
//! `float64`). The library itself stays free of Python: this crate converts at the boundary
//! (mm ↔ m, f64 ↔ f32) and solves batches on rayon's thread pool with the GIL released.

use std::path::PathBuf;
use std::sync::Arc;

use graspik::collision::{Collider, CollisionTolerances, Scene};
use graspik::kinematics::urdf::{from_urdf, from_urdf_mounted, Mount, UrdfOptions};
use graspik::kinematics::JointKind;
use graspik::solver::{Certify, Deadline, Method, Params, SolverConfig, Start};
use graspik::{Grasp, HandArm};
use numpy::ndarray::{Array1, Array2, Array4, ArrayViewD, Axis, IxDyn};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

mod convert;
mod reach;
use convert::{
    budget_of, lead, matrix_of, pool_of, pose_of, read_text, solve_timed, value_error, Timed, MM,
};

/// A float64 array handed to Python.
type Array<'py> = Bound<'py, PyArrayDyn<f64>>;

/// Grasps solved between two checks for Ctrl-C (KeyboardInterrupt).
const CHUNK: usize = 64;

/// A hand–arm model: an arm carrying a hand of K fingers, `dof` joints in all.
///
/// Units: metres and radians (a prismatic joint's value in metres); frames are 4×4 homogeneous
/// matrices in the base frame, `float64`. (graspik's JSON files and command line use mm and
/// degrees.)
#[pyclass(name = "Model", module = "graspik", frozen)]
struct PyModel {
    inner: Arc<HandArm>,
}

/// The answers of a batch solve, one row per grasp.
#[pyclass(name = "Solutions", module = "graspik", frozen, get_all)]
struct PySolutions {
    /// Joint values `(N, dof)` (radians; metres for a prismatic joint).
    q: Py<PyArrayDyn<f64>>,
    /// Whether forward kinematics of `q` meets the tolerance (and, with a scene, clears it).
    found: Py<PyArrayDyn<bool>>,
    /// What ended each solve: `converged`, `iterations`, `time`, `unreachable`, `collision`,
    /// `stalled` (a NumPy array of strings).
    ended: Py<PyAny>,
    /// The wall time of each solve (seconds), measured around it on the thread that ran it.
    seconds: Py<PyArrayDyn<f64>>,
    /// Iterations each solve ran.
    iterations: Py<PyArrayDyn<u32>>,
    /// Restarts each solve made.
    retrials: Py<PyArrayDyn<u32>>,
    /// The mean objective F of the answer (eq. 13–14).
    objective: Py<PyArrayDyn<f64>>,
    /// Distance of each fingertip from its target `(N, K)` (metres).
    position_error: Py<PyArrayDyn<f64>>,
    /// Rotation angle between each fingertip and its target `(N, K)` (radians).
    angle_error: Py<PyArrayDyn<f64>>,
    /// Why a grasp is unreachable (the reach bounds), else `None`.
    reason: Vec<Option<String>>,
}

impl PyModel {
    /// Joint values from Python units (radians, metres) to the library's (radians, mm).
    fn to_internal(&self, q: &[f64]) -> Vec<f32> {
        q.iter()
            .enumerate()
            .map(|(j, &v)| match self.inner.kind(j) {
                JointKind::Prismatic => (v * MM) as f32,
                JointKind::Revolute => v as f32,
            })
            .collect()
    }

    fn to_python(&self, q: &[f32]) -> Vec<f64> {
        q.iter()
            .enumerate()
            .map(|(j, &v)| match self.inner.kind(j) {
                JointKind::Prismatic => f64::from(v) / MM,
                JointKind::Revolute => f64::from(v),
            })
            .collect()
    }

    /// Rows of joint values: `(dof,)` → one row, `(N, dof)` → N rows; each finite.
    fn joint_rows(&self, q: &ArrayViewD<f64>, name: &str) -> PyResult<(Vec<Vec<f32>>, bool)> {
        let dof = self.inner.dof();
        let (rows, batched) = match q.shape() {
            [d] if *d == dof => (vec![q.iter().copied().collect::<Vec<f64>>()], false),
            [_, d] if *d == dof => (
                q.axis_iter(Axis(0))
                    .map(|r| r.iter().copied().collect())
                    .collect(),
                true,
            ),
            s => {
                return Err(PyValueError::new_err(format!(
                    "{name} must have shape ({dof},) or (N, {dof}), got {s:?}"
                )))
            }
        };
        let mut out = Vec::with_capacity(rows.len());
        for (i, r) in rows.iter().enumerate() {
            if let Some(j) = r.iter().position(|v| !v.is_finite()) {
                let at = if batched {
                    format!("{name}[{i}, {j}]")
                } else {
                    format!("{name}[{j}]")
                };
                return Err(PyValueError::new_err(format!(
                    "{at} is not finite: {}",
                    r[j]
                )));
            }
            out.push(self.to_internal(r));
        }
        Ok((out, batched))
    }
}

#[pymethods]
impl PyModel {
    /// The Stäubli RX90 with the MA-I hand of the paper's appendix (4 fingers, 34 joints).
    #[staticmethod]
    fn rx90_mai() -> Self {
        PyModel {
            inner: Arc::new(graspik::rx90_mai()),
        }
    }

    /// A model from graspik's JSON model format (mm and degrees, as `graspik model` prints
    /// it). Errors name the field, its line and column.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(PyModel {
            inner: Arc::new(HandArm::from_json(text).map_err(value_error)?),
        })
    }

    /// A model from a URDF file: the robot alone, or with the hand URDF `attach` mounted on its
    /// link `at` at `mount` = `(x, y, z, roll, pitch, yaw)` (metres, radians; URDF's
    /// convention). `tips` names the fingertip links (default: the leaves with a joint of
    /// their own); continuous joints get `±continuous_range_deg` degrees. A fingertip link with
    /// a collision sphere makes its target a contact frame on the sphere (the paper's virtual
    /// joints) unless `contact_spheres` is false: then the tip link's frame.
    #[staticmethod]
    #[pyo3(signature = (path, *, attach=None, at=None, mount=None, tips=None, continuous_range_deg=180.0, contact_spheres=true))]
    fn from_urdf(
        path: PathBuf,
        attach: Option<PathBuf>,
        at: Option<String>,
        mount: Option<[f64; 6]>,
        tips: Option<Vec<String>>,
        continuous_range_deg: f64,
        contact_spheres: bool,
    ) -> PyResult<Self> {
        let text = read_text(&path, "path")?;
        if !graspik::kinematics::urdf::continuous_range_ok(continuous_range_deg) {
            return Err(PyValueError::new_err(format!(
                "continuous_range_deg must be in (0, 3600], got {continuous_range_deg}"
            )));
        }
        let options = UrdfOptions {
            tips: tips.unwrap_or_default(),
            continuous_range_deg,
            contact_spheres,
            ..UrdfOptions::default()
        };
        let spec = match attach {
            None => {
                if at.is_some() || mount.is_some() {
                    return Err(PyValueError::new_err(
                        "at and mount need attach (the hand URDF)",
                    ));
                }
                from_urdf(&text, &options)
            }
            Some(hand_path) => {
                let hand = read_text(&hand_path, "attach")?;
                let Some(link) = at else {
                    return Err(PyValueError::new_err(
                        "attach needs at: the arm link the hand is mounted on",
                    ));
                };
                let m = mount.unwrap_or([0.0; 6]);
                if let Some(i) = m.iter().position(|v| !v.is_finite()) {
                    return Err(PyValueError::new_err(format!(
                        "mount[{i}] is not finite: {}",
                        m[i]
                    )));
                }
                let mount = Mount {
                    link,
                    xyz_mm: [m[0] * MM, m[1] * MM, m[2] * MM],
                    rpy_deg: [m[3].to_degrees(), m[4].to_degrees(), m[5].to_degrees()],
                };
                from_urdf_mounted(&text, &hand, &mount, &options)
            }
        }
        .map_err(|e| value_error(format!("{}: {e}", path.display())))?;
        Ok(PyModel {
            inner: Arc::new(spec.build().map_err(value_error)?),
        })
    }

    /// The model in graspik's JSON format (mm and degrees).
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// The number of joints (the arm's, then each finger's).
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// The number of fingers K.
    #[getter]
    fn finger_count(&self) -> usize {
        self.inner.finger_count()
    }

    /// The name of every joint, in the joint vector's order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names().to_vec()
    }

    /// The fingertip links of an imported model (empty strings for a DH model).
    #[getter]
    fn tips(&self) -> Vec<String> {
        self.inner.fingers().iter().map(|f| f.tip.clone()).collect()
    }

    /// Lower joint limits `(dof,)` (radians; metres for a prismatic joint).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        let lo: Vec<f32> = (0..self.inner.dof())
            .map(|j| self.inner.limits(j).0)
            .collect();
        Array1::from(self.to_python(&lo))
            .into_dyn()
            .into_pyarray(py)
    }

    /// Upper joint limits `(dof,)` (radians; metres for a prismatic joint).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        let hi: Vec<f32> = (0..self.inner.dof())
            .map(|j| self.inner.limits(j).1)
            .collect();
        Array1::from(self.to_python(&hi))
            .into_dyn()
            .into_pyarray(py)
    }

    /// Forward kinematics: the fingertip frames of `q`, shape `(dof,)` → `(K, 4, 4)` or
    /// `(N, dof)` → `(N, K, 4, 4)` (metres).
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (rows, batched) = self.joint_rows(&q.as_array(), "q")?;
        let k = self.inner.finger_count();
        let mut out = Array4::<f64>::zeros((rows.len(), k, 4, 4));
        for (i, r) in rows.iter().enumerate() {
            for (f, tip) in self.inner.fingertips(r).iter().enumerate() {
                for (e, v) in matrix_of(tip).iter().enumerate() {
                    out[[i, f, e / 4, e % 4]] = *v;
                }
            }
        }
        let out = out.into_dyn();
        Ok(if batched {
            out.into_pyarray(py)
        } else {
            out.index_axis_move(Axis(0), 0).into_pyarray(py)
        })
    }

    /// `n` grasps the robot can reach, seeded: the fingertip frames of random configurations
    /// inside the limits (the paper's Section V protocol, `graspik gen --seed`). Returns
    /// `(q, targets)` of shapes `(n, dof)` and `(n, K, 4, 4)`.
    fn random_grasps<'py>(
        &self,
        py: Python<'py>,
        n: usize,
        seed: u64,
    ) -> PyResult<(Array<'py>, Array<'py>)> {
        if !(1..=1_000_000).contains(&n) {
            return Err(PyValueError::new_err(format!(
                "n must be from 1 to 1,000,000, got {n}"
            )));
        }
        let grasps = graspik::experiment::random_grasps(&self.inner, seed, n);
        let (dof, k) = (self.inner.dof(), self.inner.finger_count());
        let mut q = Array2::<f64>::zeros((n, dof));
        let mut t = Array4::<f64>::zeros((n, k, 4, 4));
        for (i, (qi, g)) in grasps.iter().enumerate() {
            for (j, v) in self.to_python(qi).into_iter().enumerate() {
                q[[i, j]] = v;
            }
            for (f, p) in g.targets().iter().enumerate() {
                for (e, v) in matrix_of(p).iter().enumerate() {
                    t[[i, f, e / 4, e % 4]] = *v;
                }
            }
        }
        Ok((q.into_dyn().into_pyarray(py), t.into_dyn().into_pyarray(py)))
    }

    /// Solves grasps: `targets` of shape `(K, 4, 4)` (one grasp) or `(N, K, 4, 4)` (metres,
    /// homogeneous), from graspik's start sequence or from `q0` (`(dof,)` for every grasp, or
    /// `(N, dof)` one each). `method`: `"fast"` (default), `"paper"` or `"dls"`; `epsilon`,
    /// `max_iterations` override the method's; `budget_ms` bounds each solve's time; `scene`
    /// (graspik's scene JSON text, mm) makes answers collision-free. `certify` (the fast
    /// solver's; default `"normals"`) is how far it goes to prove a grasp unreachable before
    /// iterating on: `"bounds"` (the distance bounds alone), `"palm"` (and the rigid palm),
    /// `"normals"` (and the contact normals), `"workspaces"` (and the fingers' voxel tables,
    /// built on first use: seconds once per model). Solved on `threads`
    /// threads (default: every core) with the GIL released; the answers do not depend on it.
    /// Ctrl-C stops a long batch (KeyboardInterrupt).
    #[pyo3(signature = (targets, q0=None, *, method="fast", epsilon=None, max_iterations=None, budget_ms=None, threads=None, scene=None, certify=None))]
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        py: Python<'_>,
        targets: PyReadonlyArrayDyn<'_, f64>,
        q0: Option<PyReadonlyArrayDyn<'_, f64>>,
        method: &str,
        epsilon: Option<f64>,
        max_iterations: Option<u32>,
        budget_ms: Option<f64>,
        threads: Option<usize>,
        scene: Option<&str>,
        certify: Option<&str>,
    ) -> PyResult<PySolutions> {
        let (grasps, batched) = self.grasps_of(&targets)?;
        let n = grasps.len();
        let starts: Vec<Start> = match &q0 {
            None => vec![Start::Sequence; n],
            Some(q) => {
                let (rows, per) = self.joint_rows(&q.as_array(), "q0")?;
                if per && rows.len() != n {
                    return Err(PyValueError::new_err(format!(
                        "q0 has {} rows for {n} grasps",
                        rows.len()
                    )));
                }
                for (i, r) in rows.iter().enumerate() {
                    self.inner.check_joints(r, 1e-5).map_err(|e| {
                        value_error(format!(
                            "{}: {e}",
                            if per { format!("q0[{i}]") } else { "q0".into() }
                        ))
                    })?;
                }
                (0..n)
                    .map(|i| Start::From(rows[if per { i } else { 0 }].clone()))
                    .collect()
            }
        };
        let (config, collider) =
            self.config_of(method, epsilon, max_iterations, budget_ms, scene, certify)?;
        let pool = pool_of(threads)?;
        let model = &self.inner;
        let mut answers = Vec::with_capacity(n);
        for lo in (0..n).step_by(CHUNK) {
            let solved: Vec<Timed> = py.detach(|| {
                pool.install(|| {
                    (lo..(lo + CHUNK).min(n))
                        .into_par_iter()
                        .map(|i| {
                            solve_timed(
                                model,
                                i,
                                &grasps[i],
                                &config,
                                starts[i].clone(),
                                budget_ms,
                                collider.as_ref(),
                            )
                        })
                        .collect()
                })
            });
            answers.extend(solved);
            py.check_signals()?;
        }
        self.solutions(py, answers, batched)
    }

    /// Solves a grasp file in graspik's format (`{"grasps": [{"fingertips": [{"position": [x,
    /// y, z] (mm), "rotation": [[…], […], […]]}, …]}, …]}`, as `graspik gen` writes it) and
    /// returns one JSON line per grasp, exactly as `graspik solve` prints them but without the
    /// timing (so that the same file always gives the same lines). A grasp that cannot be read
    /// gives a line with its `error`. Options as [`Model.solve`].
    #[pyo3(signature = (text, *, method="fast", epsilon=None, max_iterations=None, budget_ms=None, threads=None, scene=None, certify=None))]
    #[allow(clippy::too_many_arguments)]
    fn solve_grasp_file(
        &self,
        py: Python<'_>,
        text: &str,
        method: &str,
        epsilon: Option<f64>,
        max_iterations: Option<u32>,
        budget_ms: Option<f64>,
        threads: Option<usize>,
        scene: Option<&str>,
        certify: Option<&str>,
    ) -> PyResult<Vec<String>> {
        let grasps = graspik::io::parse_grasp_file(text).map_err(value_error)?;
        let objects = grasps
            .iter()
            .any(|g| g.as_ref().is_ok_and(|g| g.object().is_some()));
        let (config, mut collider) =
            self.config_of(method, epsilon, max_iterations, budget_ms, scene, certify)?;
        if collider.is_none() && objects {
            // Grasps that carry their object are checked against it, as `graspik solve` does.
            collider = Some(Arc::new(
                Collider::new(
                    &self.inner,
                    Scene::default(),
                    CollisionTolerances::default(),
                )
                .map_err(value_error)?,
            ));
        }
        let pool = pool_of(threads)?;
        let model = &self.inner;
        let budget = budget_of(budget_ms);
        let lines = py.detach(|| {
            pool.install(|| {
                grasps
                    .into_par_iter()
                    .enumerate()
                    .map(|(i, g)| {
                        let r = graspik::io::solve_grasp_in(
                            model,
                            i,
                            g,
                            &config,
                            Start::Sequence,
                            budget,
                            collider.as_ref(),
                        );
                        graspik::io::AnswerLine::of(model, &r, None).to_json()
                    })
                    .collect()
            })
        });
        Ok(lines)
    }

    /// Solves a path of grasps in order, `targets` `(T, K, 4, 4)`, each warm-started from the
    /// previous answer (the first from `q0`, `(dof,)`, or the start sequence): a tracked
    /// motion, without jumps where the previous answer is near. A grasp not found hands on
    /// its best configuration. Options as [`Model.solve`]; one thread (each solve starts from
    /// the one before).
    #[pyo3(signature = (targets, q0=None, *, method="fast", epsilon=None, max_iterations=None, budget_ms=None, scene=None, certify=None))]
    #[allow(clippy::too_many_arguments)]
    fn solve_path(
        &self,
        py: Python<'_>,
        targets: PyReadonlyArrayDyn<'_, f64>,
        q0: Option<PyReadonlyArrayDyn<'_, f64>>,
        method: &str,
        epsilon: Option<f64>,
        max_iterations: Option<u32>,
        budget_ms: Option<f64>,
        scene: Option<&str>,
        certify: Option<&str>,
    ) -> PyResult<PySolutions> {
        let (grasps, batched) = self.grasps_of(&targets)?;
        if !batched {
            let k = self.inner.finger_count();
            return Err(PyValueError::new_err(format!(
                "targets must be a path of shape (T, {k}, 4, 4)"
            )));
        }
        let mut start = match &q0 {
            None => Start::Sequence,
            Some(q) => {
                let (rows, per) = self.joint_rows(&q.as_array(), "q0")?;
                if per {
                    let dof = self.inner.dof();
                    return Err(PyValueError::new_err(format!(
                        "q0 of a path is one configuration, shape ({dof},)"
                    )));
                }
                self.inner
                    .check_joints(&rows[0], 1e-5)
                    .map_err(|e| value_error(format!("q0: {e}")))?;
                Start::From(rows[0].clone())
            }
        };
        let (config, collider) =
            self.config_of(method, epsilon, max_iterations, budget_ms, scene, certify)?;
        let model = &self.inner;
        let mut answers = Vec::with_capacity(grasps.len());
        for (i, g) in grasps.iter().enumerate() {
            let from = start.clone();
            let r =
                py.detach(|| solve_timed(model, i, g, &config, from, budget_ms, collider.as_ref()));
            if let (Ok(s), _) = &r {
                start = Start::From(s.joints.clone());
            }
            answers.push(r);
            if i % 64 == 63 {
                py.check_signals()?;
            }
        }
        self.solutions(py, answers, true)
    }

    fn __repr__(&self) -> String {
        format!(
            "graspik.Model({:?}: {} joints, {} fingers)",
            self.inner.name(),
            self.inner.dof(),
            self.inner.finger_count()
        )
    }
}

impl PyModel {
    /// `targets` `(K, 4, 4)` or `(N, K, 4, 4)` as grasps, each checked (the error names the
    /// index); whether it had the leading axis.
    fn grasps_of(&self, targets: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<(Vec<Grasp>, bool)> {
        let k = self.inner.finger_count();
        let t = targets.as_array();
        let (n, batched) = match t.shape() {
            [a, b, 4, 4] if *b == k => (*a, true),
            [b, 4, 4] if *b == k => (1, false),
            s => {
                return Err(PyValueError::new_err(format!(
                    "targets must have shape ({k}, 4, 4) or (N, {k}, 4, 4), got {s:?}"
                )))
            }
        };
        let t = t
            .into_shape_with_order(IxDyn(&[n, k, 16]))
            .map_err(value_error)?;
        let mut grasps = Vec::with_capacity(n);
        for i in 0..n {
            let mut frames = Vec::with_capacity(k);
            for f in 0..k {
                let at = if batched {
                    format!("targets[{i}, {f}]")
                } else {
                    format!("targets[{f}]")
                };
                let m: Vec<f64> = t
                    .index_axis(Axis(0), i)
                    .index_axis(Axis(0), f)
                    .iter()
                    .copied()
                    .collect();
                frames.push(pose_of(&m, &at)?);
            }
            let g = Grasp::new(frames).map_err(|e| {
                let at = if batched {
                    format!("targets[{i}]")
                } else {
                    "targets".to_string()
                };
                value_error(format!("{at}: {e}"))
            })?;
            grasps.push(g);
        }
        Ok((grasps, batched))
    }

    /// The method with its tolerances, the deadline checked, and the scene's collider.
    fn config_of(
        &self,
        method: &str,
        epsilon: Option<f64>,
        max_iterations: Option<u32>,
        budget_ms: Option<f64>,
        scene: Option<&str>,
        certify: Option<&str>,
    ) -> PyResult<(SolverConfig, Option<Arc<Collider>>)> {
        let method = Method::parse(method).map_err(|_| {
            PyValueError::new_err(format!(
                "method must be \"fast\", \"paper\" or \"dls\", got {method:?}"
            ))
        })?;
        let mut params = Params::default();
        if let Some(e) = epsilon {
            params.tolerances.epsilon = e as f32;
        }
        params.tolerances.max_iterations =
            max_iterations.unwrap_or(method.default_max_iterations());
        params.tolerances.validate().map_err(value_error)?;
        // These tolerances as they are, I_max too (`Method::like`, the teaching view's, would
        // give the fast solver and DLS their own I_max).
        let mut config: SolverConfig = method.config(params.tolerances, params.limits);
        if let Some(level) = certify {
            let level = Certify::parse(level).map_err(value_error)?;
            if method != Method::Fast {
                return Err(PyValueError::new_err(format!(
                    "certify applies to the fast solver only (method={:?} proves nothing unreachable)",
                    method.name()
                )));
            }
            config = config.with_certify(level);
        }
        if let Some(ms) = budget_ms {
            Deadline::after_ms(ms, graspik::solver::system_clock_ms).map_err(value_error)?;
        }
        let collider: Option<Arc<Collider>> = match scene {
            None => None,
            Some(text) => {
                let scene =
                    Scene::from_json(text).map_err(|e| value_error(format!("scene: {e}")))?;
                Some(Arc::new(
                    Collider::new(&self.inner, scene, CollisionTolerances::default())
                        .map_err(|e| value_error(format!("scene: {e}")))?,
                ))
            }
        };
        Ok((config, collider))
    }

    /// The answers as NumPy arrays (no leading axis for one grasp, `batched` false).
    fn solutions(
        &self,
        py: Python<'_>,
        answers: Vec<Timed>,
        batched: bool,
    ) -> PyResult<PySolutions> {
        let (dof, k, n) = (self.inner.dof(), self.inner.finger_count(), answers.len());
        let mut q = Array2::<f64>::zeros((n, dof));
        let mut found = Array1::<bool>::from_elem(n, false);
        let mut iterations = Array1::<u32>::zeros(n);
        let mut retrials = Array1::<u32>::zeros(n);
        let mut objective = Array1::<f64>::zeros(n);
        let mut pos = Array2::<f64>::zeros((n, k));
        let mut ang = Array2::<f64>::zeros((n, k));
        let mut seconds = Array1::<f64>::zeros(n);
        let (mut ended, mut reason) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for (i, (a, t)) in answers.into_iter().enumerate() {
            seconds[i] = t;
            // The error names `grasps[i]` (graspik::io::solve_grasp_in).
            let s = a.map_err(value_error)?;
            for (j, v) in self.to_python(&s.joints).into_iter().enumerate() {
                q[[i, j]] = v;
            }
            found[i] = s.found;
            iterations[i] = s.iterations;
            retrials[i] = s.retrials;
            objective[i] = f64::from(s.objective);
            for (f, e) in s.fingers.iter().enumerate() {
                pos[[i, f]] = f64::from(e.position_mm) / MM;
                ang[[i, f]] = f64::from(e.angle_deg).to_radians();
            }
            ended.push(s.ended.name().to_string());
            reason.push(s.ended.reason().map(str::to_string));
        }
        let ended = if batched {
            ended.into_pyobject(py)?.into_any()
        } else {
            ended.swap_remove(0).into_pyobject(py)?.into_any()
        };
        Ok(PySolutions {
            q: lead(q.into_dyn(), batched).into_pyarray(py).unbind(),
            found: lead(found.into_dyn(), batched).into_pyarray(py).unbind(),
            ended: py
                .import("numpy")?
                .call_method1("asarray", (ended,))?
                .unbind(),
            seconds: lead(seconds.into_dyn(), batched).into_pyarray(py).unbind(),
            iterations: lead(iterations.into_dyn(), batched)
                .into_pyarray(py)
                .unbind(),
            retrials: lead(retrials.into_dyn(), batched).into_pyarray(py).unbind(),
            objective: lead(objective.into_dyn(), batched)
                .into_pyarray(py)
                .unbind(),
            position_error: lead(pos.into_dyn(), batched).into_pyarray(py).unbind(),
            angle_error: lead(ang.into_dyn(), batched).into_pyarray(py).unbind(),
            reason,
        })
    }
}

#[pymethods]
impl PySolutions {
    fn __repr__(&self, py: Python<'_>) -> String {
        let found = self.found.bind(py).readonly();
        let f = found.as_array();
        format!(
            "graspik.Solutions({} of {} found)",
            f.iter().filter(|&&b| b).count(),
            f.len()
        )
    }
}

/// graspik's native module (the Python package re-exports it).
#[pymodule]
fn _graspik(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_class::<PySolutions>()?;
    m.add_function(wrap_pyfunction!(reach::reach_map, m)?)?;
    Ok(())
}
