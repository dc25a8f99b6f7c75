//! The JavaScript API (feature `wasm`): thin wrapper types over the core, in the spirit of
//! rapier.js. Millimetres and degrees everywhere on this side; bulk data travels as typed arrays
//! (`Float32Array`), reports as plain objects whose TypeScript interfaces are generated from
//! these structs; every error is an `Error` whose message names what was wrong and where.
//! Nothing here panics on user input.
//!
//! ```js
//! import init, { Model, SolveOptions } from 'graspik';
//! await init();
//! const model = new Model();                                   // RX90 + MA-I
//! const targets = model.fingertips(model.midConfigurationDeg()); // 4 × 12 floats
//! const result = model.solve(targets, new SolveOptions());
//! console.log(result.found, result.iterations, result.jointsDeg());
//! ```

use std::rc::Rc;

use glam::{Mat3, Vec3};
use serde::Serialize;
use tsify::{Ts, Tsify};
use wasm_bindgen::prelude::*;

use crate::io::{parse_grasp_file, SolveEach};
use crate::kinematics::{HandArm, Pose};
use crate::solver::{
    self, Curve, FingerError, IkSolver, JointMove, LimitMode, PaperSolver, Solution, SolverConfig,
    Start, Status, StepReport, Tolerances,
};
use crate::{Error, Grasp};

pub(crate) fn js(e: Error) -> JsError {
    JsError::new(&e.to_string())
}

/// Floats per fingertip frame in flat arrays: position xyz (mm), then the rotation's rows.
pub const FRAME_FLOATS: usize = 12;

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

pub use names::{SolveStatus, SolverMethod};

/// The string enums of the API. wasm-bindgen adds an undocumented `__Invalid` variant (a string
/// that is none of the names) and conversions to each.
mod names {
    #![allow(missing_docs)]
    use wasm_bindgen::prelude::*;

    /// Where a solve stands (`"running"`, `"found"`, `"notFound"`).
    #[wasm_bindgen]
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum SolveStatus {
        /// Neither converged nor out of iterations.
        Running = "running",
        /// Forward kinematics of the joints meets ε.
        Found = "found",
        /// I_max iterations without reaching ε.
        NotFound = "notFound",
    }

    /// Which solver (`"paper"`, `"dls"`).
    #[wasm_bindgen]
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum SolverMethod {
        /// The paper's single-joint method (Section IV).
        Paper = "paper",
        /// The damped-least-squares baseline.
        Dls = "dls",
    }
}

/// The JS name of a status (the values of [`SolveStatus`]), for plain objects.
#[must_use]
pub fn status_name(s: Status) -> &'static str {
    match s {
        Status::Running => "running",
        Status::Found => "found",
        Status::NotFound => "notFound",
    }
}

impl From<Status> for SolveStatus {
    fn from(s: Status) -> Self {
        match s {
            Status::Running => SolveStatus::Running,
            Status::Found => SolveStatus::Found,
            Status::NotFound => SolveStatus::NotFound,
        }
    }
}

impl From<SolverMethod> for solver::Method {
    fn from(m: SolverMethod) -> Self {
        match m {
            SolverMethod::Paper => solver::Method::Paper,
            SolverMethod::Dls => solver::Method::Dls,
            SolverMethod::__Invalid => solver::Method::Paper,
        }
    }
}

/// The solver's options, checked on every write: the method, L (mm), ε, δ, I_max and the limit
/// mode. The defaults are the paper's (L = 80 mm, ε = 1e-5, δ = 0.01, I_max = 25,000 for the
/// paper's method, 7,000 for DLS) with exact joint limits. One type for `Model` and `Demo`.
#[wasm_bindgen]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    method: solver::Method,
    tolerances: Tolerances,
    /// I_max as set; `None` = the method's default.
    max_iterations: Option<u32>,
    limits: LimitMode,
}

/// A JS number that must be a finite f32 inside `[lo, hi]` (`lo` excluded when `open`).
fn option_number(
    name: &str,
    v: f64,
    lo: f64,
    open: bool,
    hi: f64,
    unit: &str,
) -> Result<f32, JsError> {
    let ok = v.is_finite() && (if open { v > lo } else { v >= lo }) && v <= hi;
    if !ok {
        let left = if open { "(" } else { "[" };
        return Err(JsError::new(&format!(
            "invalid option {name}: must be a number{unit} in {left}{lo}, {hi}], got {v}"
        )));
    }
    Ok(v as f32)
}

#[wasm_bindgen]
impl SolveOptions {
    /// The paper's parameters, exact limits, the paper's method.
    #[wasm_bindgen(constructor)]
    pub fn new() -> SolveOptions {
        SolveOptions {
            method: solver::Method::Paper,
            tolerances: Tolerances::default(),
            max_iterations: None,
            limits: LimitMode::Exact,
        }
    }
    /// Which solver.
    #[wasm_bindgen(getter)]
    pub fn method(&self) -> SolverMethod {
        match self.method {
            solver::Method::Paper => SolverMethod::Paper,
            solver::Method::Dls => SolverMethod::Dls,
        }
    }
    /// Which solver.
    #[wasm_bindgen(setter)]
    pub fn set_method(&mut self, m: SolverMethod) -> Result<(), JsError> {
        if m == SolverMethod::__Invalid {
            return Err(JsError::new(
                "invalid option method: must be \"paper\" or \"dls\"",
            ));
        }
        self.method = m.into();
        Ok(())
    }
    /// L (mm), in (0, 1e6].
    #[wasm_bindgen(getter, js_name = weightL)]
    pub fn weight_l(&self) -> f32 {
        self.tolerances.weight_l
    }
    /// L (mm), in (0, 1e6].
    #[wasm_bindgen(setter, js_name = weightL)]
    pub fn set_weight_l(&mut self, v: f64) -> Result<(), JsError> {
        self.tolerances.weight_l = option_number(
            "weightL",
            v,
            0.0,
            true,
            f64::from(solver::MAX_WEIGHT_L_MM),
            " of mm",
        )?;
        Ok(())
    }
    /// ε, in (0, 1].
    #[wasm_bindgen(getter)]
    pub fn epsilon(&self) -> f32 {
        self.tolerances.epsilon
    }
    /// ε, in (0, 1].
    #[wasm_bindgen(setter)]
    pub fn set_epsilon(&mut self, v: f64) -> Result<(), JsError> {
        self.tolerances.epsilon =
            option_number("epsilon", v, 0.0, true, f64::from(solver::MAX_EPSILON), "")?;
        Ok(())
    }
    /// δ, in [0, 1000].
    #[wasm_bindgen(getter)]
    pub fn delta(&self) -> f32 {
        self.tolerances.delta
    }
    /// δ, in [0, 1000].
    #[wasm_bindgen(setter)]
    pub fn set_delta(&mut self, v: f64) -> Result<(), JsError> {
        self.tolerances.delta =
            option_number("delta", v, 0.0, false, f64::from(solver::MAX_DELTA), "")?;
        Ok(())
    }
    /// I_max: a whole number from 1 to 100,000,000 (default: the method's).
    #[wasm_bindgen(getter, js_name = maxIterations)]
    pub fn max_iterations(&self) -> u32 {
        self.config().tolerances().max_iterations
    }
    /// I_max: a whole number from 1 to 100,000,000. Checked as the JS number it is: no
    /// wrap-around of negative or huge values.
    #[wasm_bindgen(setter, js_name = maxIterations)]
    pub fn set_max_iterations(&mut self, v: f64) -> Result<(), JsError> {
        let max = f64::from(solver::MAX_ITERATIONS);
        if !(v.fract() == 0.0 && (1.0..=max).contains(&v)) {
            return Err(JsError::new(&format!(
                "invalid option maxIterations: must be a whole number from 1 to {max}, got {v}"
            )));
        }
        self.max_iterations = Some(v as u32);
        Ok(())
    }
    /// `true` for the paper's literal clamp (eqs. 19–20), `false` for the exact minimum.
    #[wasm_bindgen(getter, js_name = paperClamp)]
    pub fn paper_clamp(&self) -> bool {
        self.limits == LimitMode::Paper
    }
    /// See the getter.
    #[wasm_bindgen(setter, js_name = paperClamp)]
    pub fn set_paper_clamp(&mut self, v: bool) {
        self.limits = if v {
            LimitMode::Paper
        } else {
            LimitMode::Exact
        };
    }
    /// A copy, to change without touching this one.
    #[wasm_bindgen(js_name = clone)]
    pub fn duplicate(&self) -> SolveOptions {
        *self
    }
}

impl SolveOptions {
    /// The method and its parameters.
    #[must_use]
    pub fn config(&self) -> SolverConfig {
        let mut config = self.method.default_config();
        let default_max = config.tolerances().max_iterations;
        let tolerances = Tolerances {
            max_iterations: self.max_iterations.unwrap_or(default_max),
            ..self.tolerances
        };
        match &mut config {
            SolverConfig::Paper(p) => {
                p.tolerances = tolerances;
                p.limits = self.limits;
            }
            SolverConfig::Dls(d) => d.tolerances = tolerances,
        }
        config
    }

    /// The paper's parameters of these options (the teaching view animates the paper).
    #[must_use]
    pub fn paper_params(&self) -> solver::Params {
        match solver::Method::Paper.default_config() {
            SolverConfig::Paper(p) => solver::Params {
                tolerances: Tolerances {
                    max_iterations: self.max_iterations.unwrap_or(p.tolerances.max_iterations),
                    ..self.tolerances
                },
                limits: self.limits,
            },
            SolverConfig::Dls(_) => unreachable!("the paper's method has the paper's parameters"),
        }
    }

    /// Options of the paper's method with `params`.
    #[must_use]
    pub fn from_params(params: &solver::Params) -> SolveOptions {
        SolveOptions {
            method: solver::Method::Paper,
            tolerances: params.tolerances,
            max_iterations: Some(params.tolerances.max_iterations),
            limits: params.limits,
        }
    }

    /// The options as a plain object for state reports.
    #[must_use]
    pub fn view(&self) -> OptionsView {
        OptionsView {
            method: self.method.name(),
            weight_l: self.weight_l(),
            epsilon: self.epsilon(),
            delta: self.delta(),
            max_iterations: self.max_iterations(),
            paper_clamp: self.paper_clamp(),
        }
    }
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self::new()
    }
}

/// [`SolveOptions`] as a plain object (in state reports).
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct OptionsView {
    /// Which solver.
    #[tsify(type = "SolverMethod")]
    pub method: &'static str,
    /// L (mm).
    pub weight_l: f32,
    /// ε.
    pub epsilon: f32,
    /// δ.
    pub delta: f32,
    /// I_max.
    pub max_iterations: u32,
    /// The paper's clamp (eqs. 19–20) instead of the exact minimum.
    pub paper_clamp: bool,
}

/// One fingertip's error (mm, degrees).
#[derive(Clone, Copy, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct FingerErrorView {
    /// Distance to the target (mm).
    pub position_mm: f32,
    /// Rotation angle to the target, eq. (8) (degrees).
    pub angle_deg: f32,
    /// The finger's objective F_k.
    pub objective: f32,
}

impl From<&FingerError> for FingerErrorView {
    fn from(e: &FingerError) -> Self {
        FingerErrorView {
            position_mm: e.position_mm,
            angle_deg: e.angle_deg,
            objective: e.objective,
        }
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
    /// Retrials (trials after the first).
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
    /// Per-finger errors as objects.
    pub fn fingers(&self) -> Result<Ts<FingerErrors>, JsError> {
        Ok(FingerErrors(self.sol.fingers.iter().map(FingerErrorView::from).collect()).into_ts()?)
    }
}

/// Where an answer line's error is and what it says.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct AnswerErrorView {
    /// Path into the file, e.g. `grasps[1].fingertips[2].position[1]`.
    pub at: String,
    /// The whole message.
    pub message: String,
}

/// The answer to one grasp of a grasp file: a solve's answer, or the error of a grasp that
/// could not be read or solved (then `found` is false and `error` says why).
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
#[tsify(missing_as_null)]
pub struct GraspAnswer {
    /// Whether forward kinematics of `jointsDeg` meets ε.
    pub found: bool,
    /// The joints (degrees); empty for an error.
    pub joints_deg: Vec<f32>,
    /// Iterations over all trials (0 for an error).
    pub iterations: u32,
    /// Retrials (0 for an error).
    pub retrials: u32,
    /// Mean objective F (`null` for an error).
    pub objective: Option<f32>,
    /// What was wrong, for a grasp that could not be read or solved.
    pub error: Option<AnswerErrorView>,
}

/// The answers to a grasp file, one per grasp, in order.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(transparent)]
#[tsify(missing_as_null)]
pub struct GraspAnswers(pub Vec<GraspAnswer>);

/// Per-finger errors, in finger order.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(transparent)]
pub struct FingerErrors(pub Vec<FingerErrorView>);

/// A hand-arm model. `new Model()` is the RX90 + MA-I preset; `Model.fromJson(text)` loads any.
#[wasm_bindgen]
pub struct Model {
    inner: Rc<HandArm>,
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

    /// Loads a JSON model file (mm, degrees); the error names the field.
    #[wasm_bindgen(js_name = fromJson)]
    pub fn from_json(text: &str) -> Result<Model, JsError> {
        Ok(Model {
            inner: Rc::new(HandArm::from_json(text).map_err(js)?),
        })
    }

    /// The model file (JSON text, mm and degrees) of this model.
    #[wasm_bindgen(js_name = toJson)]
    pub fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// Display name.
    #[wasm_bindgen(getter)]
    pub fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// Number of joints (34 for the preset).
    #[wasm_bindgen(getter)]
    pub fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Number of arm joints A (the last one included).
    #[wasm_bindgen(getter, js_name = armDof)]
    pub fn arm_dof(&self) -> usize {
        self.inner.arm_dof()
    }

    /// Number of fingers.
    #[wasm_bindgen(getter, js_name = fingerCount)]
    pub fn finger_count(&self) -> usize {
        self.inner.finger_count()
    }

    /// Index in the joint vector of each finger's first joint.
    #[wasm_bindgen(js_name = fingerStarts)]
    pub fn finger_starts(&self) -> Vec<u32> {
        (0..self.inner.finger_count())
            .map(|k| self.inner.finger_start(k) as u32)
            .collect()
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
        let sol = options
            .config()
            .solve(&self.inner, &grasp, start)
            .map_err(js)?;
        Ok(SolveResult { sol })
    }

    /// Solves every grasp of a grasp file (`{"grasps": [{"fingertips": [...]}, ...]}`, the
    /// format of `graspik solve`), in order, each from the default start or, with `warmStart`,
    /// from the previous answer. One answer per grasp; a grasp that cannot be read or solved
    /// gives an answer with its `error` (the others are still solved). A file that is not JSON
    /// of that shape is an `Error`.
    #[wasm_bindgen(js_name = solveGraspFile)]
    pub fn solve_grasp_file(
        &self,
        text: &str,
        options: &SolveOptions,
        warm_start: bool,
    ) -> Result<Ts<GraspAnswers>, JsError> {
        let grasps = parse_grasp_file(text).map_err(js)?;
        let answers = GraspAnswers(
            SolveEach::new(&self.inner, grasps, options.config(), warm_start)
                .map(|r| match r {
                    Ok(sol) => GraspAnswer {
                        found: sol.found,
                        joints_deg: crate::to_degrees(&sol.joints),
                        iterations: sol.iterations,
                        retrials: sol.retrials,
                        objective: Some(sol.objective),
                        error: None,
                    },
                    Err(e) => GraspAnswer {
                        found: false,
                        joints_deg: Vec::new(),
                        iterations: 0,
                        retrials: 0,
                        objective: None,
                        error: Some(AnswerErrorView {
                            at: e.at().to_string(),
                            message: e.to_string(),
                        }),
                    },
                })
                .collect(),
        );
        Ok(answers.into_ts()?)
    }

    /// A solver advanced one iteration at a time, for animation.
    pub fn stepper(
        &self,
        targets: &[f32],
        options: &SolveOptions,
        warm_start_deg: Option<Vec<f32>>,
    ) -> Result<Stepper, JsError> {
        let (grasp, start) = self.request(targets, warm_start_deg).map_err(js)?;
        let solver = match options.config() {
            SolverConfig::Paper(p) => Steps::Paper(Box::new(
                PaperSolver::new(Rc::clone(&self.inner), &grasp, p, start).map_err(js)?,
            )),
            other => Steps::Other(
                other
                    .solver(Rc::clone(&self.inner), &grasp, start)
                    .map_err(js)?,
            ),
        };
        Ok(Stepper {
            solver,
            model: Rc::clone(&self.inner),
        })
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

enum Steps {
    Paper(Box<PaperSolver<Rc<HandArm>>>),
    Other(Box<dyn IkSolver>),
}

impl Steps {
    fn solver(&self) -> &dyn IkSolver {
        match self {
            Steps::Paper(s) => s.as_ref(),
            Steps::Other(s) => s.as_ref(),
        }
    }
    fn solver_mut(&mut self) -> &mut dyn IkSolver {
        match self {
            Steps::Paper(s) => s.as_mut(),
            Steps::Other(s) => s.as_mut(),
        }
    }
}

/// The curve `F(θ) = a cos θ + b sin θ + c` of one joint's objective over its range.
#[derive(Clone, Copy, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct CurveView {
    /// Coefficient of cos θ.
    pub a: f32,
    /// Coefficient of sin θ.
    pub b: f32,
    /// Constant.
    pub c: f32,
}

impl From<Curve> for CurveView {
    fn from(c: Curve) -> Self {
        CurveView {
            a: c.a,
            b: c.b,
            c: c.c,
        }
    }
}

/// One joint moved by an iteration (degrees).
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct JointMoveView {
    /// Index in the joint vector.
    pub joint: u32,
    /// The joint's name.
    pub name: String,
    /// Value before (degrees).
    pub from_deg: f32,
    /// Value after (degrees).
    pub to_deg: f32,
    /// Objective before: the mean F for the arm's move, the finger's F_k for a finger's.
    pub objective_before: f32,
    /// The same objective after.
    pub objective_after: f32,
    /// That objective along the joint before the move, in the joint's absolute angle.
    pub curve: CurveView,
}

/// The relative-decrement test of an iteration that is a multiple of ten.
#[derive(Clone, Copy, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
#[tsify(missing_as_null)]
pub struct DecrementCheckView {
    /// F ten iterations ago (`null` at the first check of a trial).
    pub previous: Option<f32>,
    /// `(F_ant − F)/F`, when there is an F_ant.
    pub relative: Option<f32>,
    /// Whether it was below δ (a retrial follows).
    pub retrial: bool,
}

/// What one iteration of the paper's method did (degrees).
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
#[tsify(missing_as_null)]
pub struct StepView {
    /// Iterations done so far, this one included.
    pub iteration: u32,
    /// Trial of this iteration: 0 for the first start, t for the t-th retrial.
    pub trial: u32,
    /// Mean objective F before.
    pub objective_before: f32,
    /// Mean objective F after (before any retrial).
    pub objective_after: f32,
    /// The arm joint moved (OptimizeArm).
    pub arm: JointMoveView,
    /// The joint each finger moved (OptimizeFinger), in finger order.
    pub fingers: Vec<JointMoveView>,
    /// The decrement test, on every tenth iteration.
    pub check: Option<DecrementCheckView>,
    /// Whether the iteration ended with a retrial.
    pub retrial: bool,
    /// Status after it.
    #[tsify(type = "SolveStatus")]
    pub status: &'static str,
}

fn move_view(model: &HandArm, m: &JointMove) -> JointMoveView {
    JointMoveView {
        joint: m.joint as u32,
        name: model.joint_name(m.joint),
        from_deg: m.from.to_degrees(),
        to_deg: m.to.to_degrees(),
        objective_before: m.objective_before,
        objective_after: m.objective_after,
        curve: m.curve.into(),
    }
}

fn step_view(model: &HandArm, r: &StepReport) -> StepView {
    StepView {
        iteration: r.iteration,
        trial: r.trial,
        objective_before: r.objective_before,
        objective_after: r.objective_after,
        arm: move_view(model, &r.arm),
        fingers: r.fingers.iter().map(|m| move_view(model, m)).collect(),
        check: r.check.map(|c| DecrementCheckView {
            previous: c.previous,
            relative: c.relative,
            retrial: c.retrial,
        }),
        retrial: r.retrial,
        status: status_name(r.status),
    }
}

/// The state machine of a solve, for animating it: call `step()` and read the state.
#[wasm_bindgen]
pub struct Stepper {
    solver: Steps,
    model: Rc<HandArm>,
}

#[wasm_bindgen]
impl Stepper {
    /// Runs up to `n` iterations (stops early when found or out of iterations); returns the
    /// status after them.
    pub fn step(&mut self, n: u32) -> SolveStatus {
        let s = self.solver.solver_mut();
        for _ in 0..n {
            if s.status() != Status::Running {
                break;
            }
            s.step();
        }
        self.status()
    }

    /// Where the solve stands.
    #[wasm_bindgen(getter)]
    pub fn status(&self) -> SolveStatus {
        self.solver.solver().status().into()
    }

    /// The current joints (degrees).
    #[wasm_bindgen(js_name = jointsDeg)]
    pub fn joints_deg(&self) -> Vec<f32> {
        crate::to_degrees(self.solver.solver().joints())
    }

    /// Mean objective F now.
    #[wasm_bindgen(getter)]
    pub fn objective(&self) -> f32 {
        self.solver.solver().objective()
    }

    /// Iterations so far.
    #[wasm_bindgen(getter)]
    pub fn iterations(&self) -> u32 {
        self.solver.solver().iterations()
    }

    /// Retrials so far.
    #[wasm_bindgen(getter)]
    pub fn retrials(&self) -> u32 {
        self.solver.solver().retrials()
    }

    /// What the last iteration did (the paper's method only; `undefined` for the others and
    /// before the first step).
    #[wasm_bindgen(js_name = lastStep)]
    pub fn last_step(&self) -> Result<Option<Ts<StepView>>, JsError> {
        Ok(match &self.solver {
            Steps::Paper(s) if s.iterations() > 0 => {
                Some(step_view(&self.model, s.last_step()).into_ts()?)
            }
            _ => None,
        })
    }

    /// The answer so far (the converged configuration, or the best seen).
    pub fn solution(&self) -> SolveResult {
        SolveResult {
            sol: self.solver.solver().solution(),
        }
    }
}
