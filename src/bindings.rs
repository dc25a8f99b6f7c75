//! JavaScript bindings (feature `wasm`): thin wrapper types over the core, in the spirit of
//! rapier.js. Units at this boundary are millimetres and degrees; bulk data travels as typed
//! arrays; every error is a `JsError` whose message names what was wrong and where. Nothing
//! here panics on user input.
//!
//! ```js
//! import init, { Model, SolveOptions } from './pkg/graspik.js';
//! await init();
//! const model = new Model();                          // RX90 + MA-I
//! const targets = model.fingertips(model.midConfigurationDeg()); // 4 × 12 floats
//! const result = model.solve(targets, new SolveOptions());
//! console.log(result.found, result.iterations, result.jointsDeg());
//! ```

use std::rc::Rc;

use glam::{Mat3, Vec3};
use wasm_bindgen::prelude::*;

use crate::grasp::{parse_grasp_file, AnswerLine};
use crate::kinematics::{HandArm, Pose};
use crate::solver::{self, LimitMode, Params, Solution, Solver, Start, Status};
use crate::{Error, Grasp};

fn js(e: Error) -> JsError {
    JsError::new(&e.to_string())
}

/// Floats per fingertip frame in flat arrays: position xyz (mm), then the rotation's rows.
const FRAME_FLOATS: usize = 12;

fn frames_to_flat(frames: &[Pose]) -> Vec<f32> {
    let mut out = Vec::with_capacity(frames.len() * FRAME_FLOATS);
    for f in frames {
        out.extend_from_slice(&f.pos.to_array());
        for row in f.rotation_rows() {
            out.extend_from_slice(&row);
        }
    }
    out
}

fn grasp_from_flat(model: &HandArm, flat: &[f32]) -> Result<Grasp, Error> {
    let k = model.finger_count();
    if flat.len() != k * FRAME_FLOATS {
        return Err(Error::Grasp {
            at: "targets".into(),
            reason: format!(
                "expected {} floats ({k} fingertips × {FRAME_FLOATS}: position, rotation rows), got {}",
                k * FRAME_FLOATS,
                flat.len()
            ),
        });
    }
    let targets = flat
        .chunks_exact(FRAME_FLOATS)
        .map(|c| {
            let rows = Mat3::from_cols(
                Vec3::new(c[3], c[4], c[5]),
                Vec3::new(c[6], c[7], c[8]),
                Vec3::new(c[9], c[10], c[11]),
            );
            Pose::new(rows.transpose(), Vec3::new(c[0], c[1], c[2]))
        })
        .collect();
    Grasp::new(targets)
}

fn joints_from_deg(model: &HandArm, deg: &[f32], at: &str) -> Result<Vec<f32>, Error> {
    let q = crate::to_radians(deg);
    model.check_joints(&q, 1e-5).map_err(|e| e.within(at))?;
    Ok(q)
}

/// A hand-arm model. `new Model()` is the RX90 + MA-I preset; `Model.fromJson(text)` loads any.
#[wasm_bindgen]
pub struct Model {
    inner: Rc<HandArm>,
}

/// The solver's parameters; the defaults are the paper's (L = 80 mm, ε = 1e-5, δ = 0.01,
/// I_max = 25,000) with exact joint limits.
#[wasm_bindgen]
#[derive(Clone, Copy)]
pub struct SolveOptions {
    params: Params,
}

#[wasm_bindgen]
impl SolveOptions {
    /// The paper's parameters, exact limits.
    #[wasm_bindgen(constructor)]
    pub fn new() -> SolveOptions {
        SolveOptions {
            params: Params::default(),
        }
    }
    /// L (mm).
    #[wasm_bindgen(getter, js_name = weightL)]
    pub fn weight_l(&self) -> f32 {
        self.params.weight_l
    }
    /// L (mm).
    #[wasm_bindgen(setter, js_name = weightL)]
    pub fn set_weight_l(&mut self, v: f32) {
        self.params.weight_l = v;
    }
    /// ε.
    #[wasm_bindgen(getter)]
    pub fn epsilon(&self) -> f32 {
        self.params.epsilon
    }
    /// ε.
    #[wasm_bindgen(setter)]
    pub fn set_epsilon(&mut self, v: f32) {
        self.params.epsilon = v;
    }
    /// δ.
    #[wasm_bindgen(getter)]
    pub fn delta(&self) -> f32 {
        self.params.delta
    }
    /// δ.
    #[wasm_bindgen(setter)]
    pub fn set_delta(&mut self, v: f32) {
        self.params.delta = v;
    }
    /// I_max.
    #[wasm_bindgen(getter, js_name = maxIterations)]
    pub fn max_iterations(&self) -> u32 {
        self.params.max_iterations
    }
    /// I_max.
    #[wasm_bindgen(setter, js_name = maxIterations)]
    pub fn set_max_iterations(&mut self, v: u32) {
        self.params.max_iterations = v;
    }
    /// `true` for the paper's literal clamp (eqs. 19–20), `false` for the exact minimum.
    #[wasm_bindgen(getter, js_name = paperClamp)]
    pub fn paper_clamp(&self) -> bool {
        self.params.limits == LimitMode::Paper
    }
    /// See the getter.
    #[wasm_bindgen(setter, js_name = paperClamp)]
    pub fn set_paper_clamp(&mut self, v: bool) {
        self.params.limits = if v {
            LimitMode::Paper
        } else {
            LimitMode::Exact
        };
    }
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self::new()
    }
}

/// The answer of a solve (degrees and millimetres).
#[wasm_bindgen]
pub struct SolveResult {
    sol: Solution,
}

#[wasm_bindgen]
impl SolveResult {
    /// Whether forward kinematics of the joints meets ε.
    #[wasm_bindgen(getter)]
    pub fn found(&self) -> bool {
        self.sol.found
    }
    /// Iterations over all trials.
    #[wasm_bindgen(getter)]
    pub fn iterations(&self) -> u32 {
        self.sol.iterations
    }
    /// Restarts.
    #[wasm_bindgen(getter)]
    pub fn retrials(&self) -> u32 {
        self.sol.retrials
    }
    /// Mean objective F.
    #[wasm_bindgen(getter)]
    pub fn objective(&self) -> f32 {
        self.sol.objective
    }
    /// The joints (degrees), the converged ones or the best seen.
    #[wasm_bindgen(js_name = jointsDeg)]
    pub fn joints_deg(&self) -> Vec<f32> {
        crate::to_degrees(&self.sol.joints)
    }
    /// Per-finger position errors (mm).
    #[wasm_bindgen(js_name = positionErrorsMm)]
    pub fn position_errors_mm(&self) -> Vec<f32> {
        self.sol.fingers.iter().map(|f| f.position_mm).collect()
    }
    /// Per-finger angle errors, eq. (8) (degrees).
    #[wasm_bindgen(js_name = angleErrorsDeg)]
    pub fn angle_errors_deg(&self) -> Vec<f32> {
        self.sol.fingers.iter().map(|f| f.angle_deg).collect()
    }
}

#[wasm_bindgen]
impl Model {
    /// The Stäubli RX90 + MA-I of the paper's appendix.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Model {
        Model {
            inner: Rc::new(crate::rx90_mai()),
        }
    }

    /// Loads a JSON model (mm, degrees); the error names the field.
    #[wasm_bindgen(js_name = fromJson)]
    pub fn from_json(text: &str) -> Result<Model, JsError> {
        Ok(Model {
            inner: Rc::new(HandArm::from_json(text).map_err(js)?),
        })
    }

    /// The model as JSON (mm, degrees).
    #[wasm_bindgen(js_name = toJson)]
    pub fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// Number of joints (34 for the preset).
    #[wasm_bindgen(getter)]
    pub fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Number of fingers.
    #[wasm_bindgen(getter, js_name = fingerCount)]
    pub fn finger_count(&self) -> usize {
        self.inner.finger_count()
    }

    /// Joint names, in joint-vector order.
    #[wasm_bindgen(js_name = jointNames)]
    pub fn joint_names(&self) -> Vec<String> {
        (0..self.inner.dof())
            .map(|i| self.inner.joint_name(i))
            .collect()
    }

    /// Limits as `[min0, max0, min1, max1, ...]` (degrees).
    #[wasm_bindgen(js_name = limitsDeg)]
    pub fn limits_deg(&self) -> Vec<f32> {
        (0..self.inner.dof())
            .flat_map(|i| {
                let (lo, hi) = self.inner.limits(i);
                [lo.to_degrees(), hi.to_degrees()]
            })
            .collect()
    }

    /// Every joint at mid-range (degrees).
    #[wasm_bindgen(js_name = midConfigurationDeg)]
    pub fn mid_configuration_deg(&self) -> Vec<f32> {
        crate::to_degrees(&self.inner.mid_configuration())
    }

    /// Forward kinematics: the fingertip frames of `jointsDeg`, flat, 12 floats a finger
    /// (position mm, then rotation rows).
    pub fn fingertips(&self, joints_deg: &[f32]) -> Result<Vec<f32>, JsError> {
        let q = joints_from_deg(&self.inner, joints_deg, "jointsDeg").map_err(js)?;
        Ok(frames_to_flat(&self.inner.fingertips(&q)))
    }

    /// Solves a grasp given as flat fingertip targets (12 floats a finger, the layout of
    /// [`Model::fingertips`]), from the start sequence or warm-started from `warmStartDeg`.
    pub fn solve(
        &self,
        targets: &[f32],
        options: &SolveOptions,
        warm_start_deg: Option<Vec<f32>>,
    ) -> Result<SolveResult, JsError> {
        let (grasp, start) = self.request(targets, warm_start_deg).map_err(js)?;
        let sol = solver::solve(&self.inner, &grasp, options.params, start).map_err(js)?;
        Ok(SolveResult { sol })
    }

    /// Solves every grasp of a grasp file (`{"grasps": [{"fingertips": [...]}, ...]}`) and
    /// returns one JSON line per grasp, as `graspik solve` prints them (without the timing):
    /// `{"found", "joints" (degrees), "iterations", "retrials", "objective"}`, or
    /// `{"found": false, "error": {"at", "message"}}` for a grasp that cannot be read or solved.
    #[wasm_bindgen(js_name = solveGraspFile)]
    pub fn solve_grasp_file(
        &self,
        text: &str,
        options: &SolveOptions,
        warm_start: bool,
    ) -> Result<String, JsError> {
        let grasps = parse_grasp_file(text).map_err(js)?;
        Ok(solve_lines(&self.inner, grasps, options.params, warm_start))
    }

    /// A solver advanced one iteration at a time, for animation.
    pub fn stepper(
        &self,
        targets: &[f32],
        options: &SolveOptions,
        warm_start_deg: Option<Vec<f32>>,
    ) -> Result<Stepper, JsError> {
        let (grasp, start) = self.request(targets, warm_start_deg).map_err(js)?;
        let solver =
            Solver::new(Rc::clone(&self.inner), &grasp, options.params, start).map_err(js)?;
        Ok(Stepper { solver })
    }
}

impl Model {
    /// The grasp and start of a `solve` or `stepper` call, checked.
    fn request(
        &self,
        targets: &[f32],
        warm_start_deg: Option<Vec<f32>>,
    ) -> Result<(Grasp, Start), Error> {
        let grasp = grasp_from_flat(&self.inner, targets)?;
        let start = match warm_start_deg {
            Some(d) => Start::From(joints_from_deg(&self.inner, &d, "warmStartDeg")?),
            None => Start::Sequence,
        };
        Ok((grasp, start))
    }
}

impl Default for Model {
    fn default() -> Self {
        Self::new()
    }
}

/// One JSON line per grasp ([`AnswerLine`], the format of `graspik solve` without `micros`).
pub(crate) fn solve_lines(
    model: &HandArm,
    grasps: Vec<Result<Grasp, Error>>,
    params: Params,
    warm_start: bool,
) -> String {
    let mut out = String::new();
    let mut previous: Option<Vec<f32>> = None;
    for (i, g) in grasps.into_iter().enumerate() {
        let start = match (&previous, warm_start) {
            (Some(q), true) => Start::From(q.clone()),
            _ => Start::Sequence,
        };
        let solved = g.and_then(|g| {
            solver::solve(model, &g, params, start).map_err(|e| e.within(&format!("grasps[{i}]")))
        });
        let line = match solved {
            Ok(sol) => {
                let line = AnswerLine::solved(&sol, None);
                previous = Some(sol.joints);
                line
            }
            Err(e) => AnswerLine::failed(&e),
        };
        out.push_str(&line.to_json());
        out.push('\n');
    }
    out
}

/// The state machine of a solve, for animating it: call `step()` and read the state.
#[wasm_bindgen]
pub struct Stepper {
    solver: Solver<Rc<HandArm>>,
}

#[wasm_bindgen]
impl Stepper {
    /// Runs up to `n` iterations (stops early when found or out of iterations); returns the
    /// status: `"running"`, `"found"` or `"not_found"`.
    pub fn step(&mut self, n: u32) -> String {
        for _ in 0..n {
            if self.solver.status() != Status::Running {
                break;
            }
            self.solver.step();
        }
        self.status()
    }

    /// `"running"`, `"found"` or `"not_found"`.
    #[wasm_bindgen(getter)]
    pub fn status(&self) -> String {
        match self.solver.status() {
            Status::Running => "running",
            Status::Found => "found",
            Status::NotFound => "not_found",
        }
        .into()
    }

    /// The current joints (degrees).
    #[wasm_bindgen(js_name = jointsDeg)]
    pub fn joints_deg(&self) -> Vec<f32> {
        crate::to_degrees(self.solver.joints())
    }

    /// Mean objective F now.
    #[wasm_bindgen(getter)]
    pub fn objective(&self) -> f32 {
        self.solver.objective()
    }

    /// Iterations so far.
    #[wasm_bindgen(getter)]
    pub fn iterations(&self) -> u32 {
        self.solver.iterations()
    }

    /// Restarts so far.
    #[wasm_bindgen(getter)]
    pub fn retrials(&self) -> u32 {
        self.solver.retrials()
    }

    /// What the last iteration did, as JSON (angles in radians, as in the core's
    /// `StepReport`: joint indices, from/to, objectives, the moved joints' curves).
    #[wasm_bindgen(js_name = lastStepJson)]
    pub fn last_step_json(&self) -> String {
        serde_json::to_string(self.solver.last_step())
            .unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
    }

    /// The answer so far (the converged configuration, or the best seen).
    pub fn solution(&self) -> SolveResult {
        SolveResult {
            sol: self.solver.solution(),
        }
    }
}
