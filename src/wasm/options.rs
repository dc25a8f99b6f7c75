//! The solver's options as JavaScript sees them: one checked type, [`SolveOptions`], for
//! `Model` and the demo, and the string enums of the API.

use serde::Serialize;
use tsify::Tsify;
use wasm_bindgen::prelude::*;

use super::args::{boolean, number, range_error, type_error, what};
use crate::collision::{CollisionTolerances, Scene};
use crate::error::shown;
use crate::solver::{self, LimitMode, SolverConfig, Status, Tolerances};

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
        /// The fast solver: bounded LM raced over starts fitted to the grasp (the default).
        Fast = "fast",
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
            SolverMethod::Fast => solver::Method::Fast,
            SolverMethod::Paper => solver::Method::Paper,
            SolverMethod::Dls => solver::Method::Dls,
            SolverMethod::__Invalid => solver::Method::Fast,
        }
    }
}

/// The solver's options, checked on every write: the method, L (mm), ε, δ, I_max, the time
/// budget and the limit mode. The defaults: the fast solver, the paper's L = 80 mm, ε = 1e-5,
/// δ = 0.01, each method's own I_max (10,000 fast, 25,000 paper, 7,000 DLS), no time budget,
/// exact joint limits. One type for `Model` and `Demo`.
#[wasm_bindgen]
#[derive(Clone, Debug, PartialEq)]
pub struct SolveOptions {
    method: solver::Method,
    tolerances: Tolerances,
    /// I_max as set; `None` = the method's default.
    max_iterations: Option<u32>,
    /// Wall-clock budget of a solve (ms); `None` = none.
    budget_ms: Option<f64>,
    limits: LimitMode,
    /// The scene answers must stay clear of, with its tolerances; `None` = none.
    scene: Option<std::rc::Rc<Scene>>,
    collision: CollisionTolerances,
    /// The fast solver's certificates.
    certify: solver::Certify,
}

#[wasm_bindgen(typescript_custom_section)]
const SCENE_TS: &'static str = r#"
/** How far the fast solver goes to prove a grasp unreachable (`SolveOptions.certify`). */
export type CertifyLevel = "bounds" | "palm" | "normals" | "workspaces";
/** A point or vector (mm). */
export type Xyz = [number, number, number];
/** An obstacle or a grasped object (mm, degrees): a name and exactly one shape. */
export interface ObstacleSpec {
  name: string;
  sphere?: { radius_mm: number; xyz_mm?: Xyz };
  box?: { size_mm: Xyz; xyz_mm?: Xyz; rpy_deg?: Xyz };
  capsule?: { radius_mm: number; from_mm: Xyz; to_mm: Xyz };
  cylinder?: { radius_mm: number; length_mm: number; xyz_mm?: Xyz; rpy_deg?: Xyz };
  /** Obstacles only: the solid side opposite the normal (normal · x ≤ offset_mm). */
  halfspace?: { normal: Xyz; offset_mm?: number };
}
/** A scene: obstacles and the (link, obstacle) or (link, link) pairs never checked. */
export interface SceneSpec {
  obstacles: ObstacleSpec[];
  allow?: [string, string][];
}
"#;

/// The page's clock (ms), for time budgets.
pub(crate) fn js_clock() -> f64 {
    js_sys::Date::now()
}

/// A JS number that must be a finite f32 inside `[lo, hi]`: a `TypeError` if `v` is not a
/// number, a `RangeError` if it is outside.
fn option_number(name: &str, v: &JsValue, lo: f64, hi: f64, unit: &str) -> Result<f32, JsValue> {
    let v = number(v, &format!("invalid option {name}"))?;
    if !(v.is_finite() && v >= lo && v <= hi) {
        return Err(range_error(&format!(
            "invalid option {name}: must be a number{unit} in [{lo}, {hi}], got {}",
            shown(v)
        )));
    }
    Ok(v as f32)
}

#[wasm_bindgen]
impl SolveOptions {
    /// The fast solver with the paper's tolerances, exact limits, no time budget.
    #[wasm_bindgen(constructor)]
    pub fn new() -> SolveOptions {
        SolveOptions {
            method: solver::Method::Fast,
            tolerances: Tolerances::default(),
            max_iterations: None,
            budget_ms: None,
            limits: LimitMode::Exact,
            scene: None,
            collision: CollisionTolerances::default(),
            certify: solver::Certify::default(),
        }
    }
    /// Which solver.
    #[wasm_bindgen(getter)]
    pub fn method(&self) -> SolverMethod {
        match self.method {
            solver::Method::Fast => SolverMethod::Fast,
            solver::Method::Paper => SolverMethod::Paper,
            solver::Method::Dls => SolverMethod::Dls,
        }
    }
    /// Which solver.
    #[wasm_bindgen(setter)]
    pub fn set_method(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "SolverMethod")] m: JsValue,
    ) -> Result<(), JsValue> {
        let method = match m.as_string().as_deref() {
            Some("fast") => solver::Method::Fast,
            Some("paper") => solver::Method::Paper,
            Some("dls") => solver::Method::Dls,
            Some(_) => {
                return Err(range_error(&format!(
                    "invalid option method: must be \"fast\", \"paper\" or \"dls\", got {}",
                    what(&m)
                )))
            }
            None => {
                return Err(type_error(&format!(
                "invalid option method: must be the string \"fast\", \"paper\" or \"dls\", got {}",
                what(&m)
            )))
            }
        };
        self.method = method;
        Ok(())
    }
    /// Wall-clock budget of a solve (ms), `undefined` for none: a solve that runs out of it
    /// answers "not found" with `ended: "time"`.
    #[wasm_bindgen(getter, js_name = budgetMs)]
    pub fn budget_ms(&self) -> Option<f64> {
        self.budget_ms
    }
    /// Wall-clock budget of a solve (ms, in (0, 1e7]), `undefined` for none.
    #[wasm_bindgen(setter, js_name = budgetMs)]
    pub fn set_budget_ms(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number | undefined")] v: JsValue,
    ) -> Result<(), JsValue> {
        if v.is_undefined() || v.is_null() {
            self.budget_ms = None;
            return Ok(());
        }
        let ms = number(&v, "invalid option budgetMs")?;
        if !(ms.is_finite() && ms > 0.0 && ms <= solver::MAX_BUDGET_MS) {
            return Err(range_error(&format!(
                "invalid option budgetMs: must be a number of ms in (0, {}] or undefined, got {}",
                solver::MAX_BUDGET_MS,
                shown(ms)
            )));
        }
        self.budget_ms = Some(ms);
        Ok(())
    }
    /// L (mm), in (0, 1e6].
    #[wasm_bindgen(getter, js_name = weightL)]
    pub fn weight_l(&self) -> f32 {
        self.tolerances.weight_l
    }
    /// L (mm), in [1e-3, 1e6].
    #[wasm_bindgen(setter, js_name = weightL)]
    pub fn set_weight_l(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number")] v: JsValue,
    ) -> Result<(), JsValue> {
        self.tolerances.weight_l = option_number(
            "weightL",
            &v,
            // solver::MIN_WEIGHT_L_MM, as the decimal a user types (its f32 widened is larger).
            1.0e-3,
            f64::from(solver::MAX_WEIGHT_L_MM),
            " of mm",
        )?;
        Ok(())
    }
    /// ε, in [1e-12, 1].
    #[wasm_bindgen(getter)]
    pub fn epsilon(&self) -> f32 {
        self.tolerances.epsilon
    }
    /// ε, in [1e-12, 1].
    #[wasm_bindgen(setter)]
    pub fn set_epsilon(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number")] v: JsValue,
    ) -> Result<(), JsValue> {
        self.tolerances.epsilon = option_number(
            "epsilon",
            &v,
            // solver::MIN_EPSILON, as typed.
            1.0e-12,
            f64::from(solver::MAX_EPSILON),
            "",
        )?;
        Ok(())
    }
    /// δ, in [0, 1000].
    #[wasm_bindgen(getter)]
    pub fn delta(&self) -> f32 {
        self.tolerances.delta
    }
    /// δ, in [0, 1000].
    #[wasm_bindgen(setter)]
    pub fn set_delta(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number")] v: JsValue,
    ) -> Result<(), JsValue> {
        self.tolerances.delta = option_number("delta", &v, 0.0, f64::from(solver::MAX_DELTA), "")?;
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
    pub fn set_max_iterations(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number")] v: JsValue,
    ) -> Result<(), JsValue> {
        let max = f64::from(solver::MAX_ITERATIONS);
        let v = super::args::whole(&v, "invalid option maxIterations", 1.0, max)?;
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
    pub fn set_paper_clamp(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "boolean")] v: JsValue,
    ) -> Result<(), JsValue> {
        self.limits = if boolean(&v, "invalid option paperClamp")? {
            LimitMode::Paper
        } else {
            LimitMode::Exact
        };
        Ok(())
    }
    /// How far the fast solver goes to prove a grasp unreachable before iterating on (other
    /// methods prove nothing unreachable): `"bounds"` (the distance bounds alone), `"palm"`
    /// (and the rigid palm), `"normals"` (and the contact normals; the default) or
    /// `"workspaces"` (and the fingers' voxel tables, built on the model's first use of them:
    /// seconds in the page).
    #[wasm_bindgen(getter, unchecked_return_type = "CertifyLevel")]
    pub fn certify(&self) -> String {
        self.certify.name().to_string()
    }
    /// See the getter.
    #[wasm_bindgen(setter)]
    pub fn set_certify(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "CertifyLevel")] v: JsValue,
    ) -> Result<(), JsValue> {
        let levels = solver::Certify::choices();
        let Some(text) = v.as_string() else {
            return Err(type_error(&format!(
                "invalid option certify: must be the string {levels}, got {}",
                what(&v)
            )));
        };
        self.certify = solver::Certify::parse(&text).map_err(|_| {
            range_error(&format!(
                "invalid option certify: must be {levels}, got {}",
                what(&v)
            ))
        })?;
        Ok(())
    }
    /// A copy, to change without touching this one.
    #[wasm_bindgen(js_name = clone)]
    pub fn duplicate(&self) -> SolveOptions {
        self.clone()
    }

    /// The scene answers must stay clear of (`{obstacles: [...], allow: [[link, obstacle],
    /// ...]}`, mm and degrees, the format of `graspik solve --scene`), or `undefined`. With a
    /// scene (or a grasp's object) a result is found only when no checked pair penetrates by
    /// more than `penetrationMm`. A scene that is wrong throws an `Error` naming the field.
    #[wasm_bindgen(getter, unchecked_return_type = "SceneSpec | undefined")]
    pub fn scene(&self) -> JsValue {
        match &self.scene {
            None => JsValue::UNDEFINED,
            Some(s) => js_sys::JSON::parse(&s.to_json()).unwrap_or(JsValue::UNDEFINED),
        }
    }

    /// See the getter.
    #[wasm_bindgen(setter)]
    pub fn set_scene(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "SceneSpec | undefined | null")] v: JsValue,
    ) -> Result<(), JsError> {
        if v.is_undefined() || v.is_null() {
            self.scene = None;
            return Ok(());
        }
        if !v.is_object() {
            return Err(JsError::new(
                "invalid option scene: expected an object {obstacles: [...]}, or undefined",
            ));
        }
        let value: serde_json::Value = serde_wasm_bindgen::from_value(v)
            .map_err(|e| JsError::new(&format!("invalid option scene: {e}")))?;
        let scene = Scene::from_value(&value).map_err(|e| JsError::new(&e.to_string()))?;
        self.scene = Some(std::rc::Rc::new(scene));
        Ok(())
    }

    /// The penetration a collision-free answer may have (mm, in [0, 1000]; default 1).
    #[wasm_bindgen(getter, js_name = penetrationMm)]
    pub fn penetration_mm(&self) -> f32 {
        self.collision.penetration_mm
    }

    /// See the getter.
    #[wasm_bindgen(setter, js_name = penetrationMm)]
    pub fn set_penetration_mm(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number")] v: JsValue,
    ) -> Result<(), JsValue> {
        self.collision.penetration_mm = option_number("penetrationMm", &v, 0.0, 1000.0, " of mm")?;
        Ok(())
    }

    /// The clearance asked of a collision-free answer (mm, in [0, 1000]; default 0).
    #[wasm_bindgen(getter, js_name = clearanceMm)]
    pub fn clearance_mm(&self) -> f32 {
        self.collision.clearance_mm
    }

    /// See the getter.
    #[wasm_bindgen(setter, js_name = clearanceMm)]
    pub fn set_clearance_mm(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number")] v: JsValue,
    ) -> Result<(), JsValue> {
        self.collision.clearance_mm = option_number("clearanceMm", &v, 0.0, 1000.0, " of mm")?;
        Ok(())
    }
}

impl SolveOptions {
    /// The scene and the collision tolerances, if a scene is set.
    #[must_use]
    pub fn collision_scene(&self) -> Option<(&std::rc::Rc<Scene>, CollisionTolerances)> {
        self.scene.as_ref().map(|s| (s, self.collision))
    }

    /// The method and its parameters.
    #[must_use]
    pub fn config(&self) -> SolverConfig {
        let max_iterations = self
            .max_iterations
            .unwrap_or(self.method.default_max_iterations());
        self.method
            .config(
                Tolerances {
                    max_iterations,
                    ..self.tolerances
                },
                self.limits,
            )
            .with_certify(self.certify)
    }

    /// The time budget, as a deadline on the page's clock from now, and the same as a
    /// `(ms, clock)` pair for batches.
    #[must_use]
    pub fn deadline(&self) -> Option<solver::Deadline> {
        self.budget()
            .and_then(|(ms, clock)| solver::Deadline::after_ms(ms, clock).ok())
    }

    /// See [`SolveOptions::deadline`].
    #[must_use]
    pub fn budget(&self) -> Option<(f64, fn() -> f64)> {
        self.budget_ms.map(|ms| (ms, js_clock as fn() -> f64))
    }

    /// The paper's parameters of these options (the teaching view animates the paper).
    #[must_use]
    pub fn paper_params(&self) -> solver::Params {
        let max_iterations = self
            .max_iterations
            .unwrap_or(solver::Method::Paper.default_max_iterations());
        solver::Params {
            tolerances: Tolerances {
                max_iterations,
                ..self.tolerances
            },
            limits: self.limits,
        }
    }

    /// Options of the paper's method with `params`.
    #[must_use]
    pub fn from_params(params: &solver::Params) -> SolveOptions {
        SolveOptions {
            method: solver::Method::Paper,
            tolerances: params.tolerances,
            max_iterations: Some(params.tolerances.max_iterations),
            budget_ms: None,
            limits: params.limits,
            scene: None,
            collision: CollisionTolerances::default(),
            certify: solver::Certify::default(),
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
            budget_ms: self.budget_ms,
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
#[tsify(missing_as_null)]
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
    /// Wall-clock budget (ms), `null` for none.
    pub budget_ms: Option<f64>,
    /// The paper's clamp (eqs. 19–20) instead of the exact minimum.
    pub paper_clamp: bool,
}
