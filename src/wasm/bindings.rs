//! The JavaScript API (feature `wasm`): `Model`, `SolveResult` and `Stepper`, thin wrapper
//! types over the core in the spirit of rapier.js, with the options of [`super::options`] and
//! the reports of [`super::reports`]. Millimetres and degrees everywhere on this side; bulk data travels as typed arrays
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
use std::sync::Arc;

use glam::{Mat3, Vec3};
use tsify::{Ts, Tsify};
use wasm_bindgen::prelude::*;

use super::args::{boolean, floats, optional_floats, string, whole};
use super::options::{SolveOptions, SolveStatus};
use super::reports::{
    step_view, FingerErrorView, FingerErrors, GraspAnswer, GraspAnswers, StepView,
};
use crate::collision::{Collider, CollisionTolerances, Obstacle, Scene};
use crate::io::{parse_grasp_file, AnswerLine, SolveEach};
use crate::kinematics::{Contact, HandArm, JointKind, Pose};
use crate::solver::{IkSolver, PaperSolver, Solution, SolverConfig, Start, Status};
use crate::{Error, Grasp};

pub(crate) fn js(e: Error) -> JsError {
    JsError::new(&e.to_string())
}

/// Floats per fingertip frame in flat arrays: position xyz (mm), then the rotation's rows.
pub const FRAME_FLOATS: usize = 12;

pub(crate) fn frames_to_flat(frames: &[Pose]) -> Vec<f32> {
    let mut out = Vec::with_capacity(frames.len() * FRAME_FLOATS);
    for f in frames {
        out.extend_from_slice(&f.pos.to_array());
        for row in f.rotation_rows() {
            out.extend_from_slice(&row);
        }
    }
    out
}

pub(crate) fn grasp_from_flat(model: &HandArm, flat: &[f32]) -> Result<Grasp, Error> {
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

/// A grasped object from JavaScript (`undefined` or `null`: none); the error names `object`.
pub(crate) fn object_of(v: Option<JsValue>) -> Result<Option<Obstacle>, JsError> {
    let Some(v) = v.filter(|v| !v.is_undefined() && !v.is_null()) else {
        return Ok(None);
    };
    if !v.is_object() {
        return Err(JsError::new(
            "invalid grasp at object: expected an object {name, box: {...}}, or undefined",
        ));
    }
    let value: serde_json::Value = serde_wasm_bindgen::from_value(v)
        .map_err(|e| JsError::new(&format!("invalid grasp at object: {e}")))?;
    Ok(Some(
        Obstacle::from_value(&value, "object", false).map_err(js)?,
    ))
}

fn joints_from_deg(model: &HandArm, deg: &[f32], at: &str) -> Result<Vec<f32>, Error> {
    let q = model.from_units(deg);
    model.check_joints(&q, 1e-5).map_err(|e| e.within(at))?;
    Ok(q)
}

/// The answer of a solve (degrees and millimetres).
#[wasm_bindgen]
pub struct SolveResult {
    sol: Solution,
    /// The joints in degrees (mm for a prismatic joint).
    units: Vec<f32>,
}

impl SolveResult {
    fn new(model: &HandArm, sol: Solution) -> SolveResult {
        SolveResult {
            units: model.to_units(&sol.joints),
            sol,
        }
    }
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
    /// What ended the solve: `"converged"`, `"iterations"`, `"time"`, `"unreachable"`,
    /// `"collision"` (the fingertips met ε but a checked pair collides) or `"stalled"` (in a
    /// scene, the fast solver gave up: its retrials stopped improving).
    #[wasm_bindgen(getter)]
    pub fn ended(&self) -> String {
        self.sol.ended.name().to_string()
    }
    /// Why the grasp is unreachable (fingers, distance and bound in mm), when it is.
    #[wasm_bindgen(getter)]
    pub fn reason(&self) -> Option<String> {
        self.sol.ended.reason().map(str::to_string)
    }
    /// The joints (degrees; mm for a prismatic joint), the converged ones or the best seen.
    #[wasm_bindgen(js_name = jointsDeg)]
    pub fn joints_deg(&self) -> Vec<f32> {
        self.units.clone()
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
    /// With a scene or an object: the smallest signed distance over the checked pairs (mm;
    /// negative when they penetrate).
    #[wasm_bindgen(getter, js_name = clearanceMm)]
    pub fn clearance_mm(&self) -> Option<f32> {
        self.sol.clearance_mm
    }
    /// With a scene or an object: the closest pair, `[link, obstacle or link]`.
    #[wasm_bindgen(getter)]
    pub fn closest(&self) -> Option<Vec<String>> {
        self.sol.closest.as_ref().map(|c| c.to_vec())
    }
    /// Per-finger errors as objects.
    pub fn fingers(&self) -> Result<Ts<FingerErrors>, JsError> {
        Ok(FingerErrors(self.sol.fingers.iter().map(FingerErrorView::from).collect()).into_ts()?)
    }
}

/// A hand-arm model. `new Model()` is the RX90 + MA-I preset; `Model.fromJson(text)` loads any.
#[wasm_bindgen]
pub struct Model {
    pub(crate) inner: Rc<HandArm>,
    /// The collider of the last scene solved in (built once per scene and tolerances).
    collider: std::cell::RefCell<Option<ColliderCache>>,
}

/// A scene's collider for this model, and what it was built from.
struct ColliderCache {
    scene: Rc<Scene>,
    tolerances: CollisionTolerances,
    collider: Arc<Collider>,
}

impl Model {
    /// A model around `inner`.
    pub(crate) fn wrap(inner: HandArm) -> Model {
        Model {
            inner: Rc::new(inner),
            collider: std::cell::RefCell::new(None),
        }
    }

    /// The collider of `options`' scene, if it has one (cached while the scene and the
    /// tolerances stay the same).
    pub(crate) fn collider(
        &self,
        options: &SolveOptions,
        object: bool,
    ) -> Result<Option<Arc<Collider>>, Error> {
        let (scene, tolerances) = match options.collision_scene() {
            Some((s, t)) => (s.clone(), t),
            None if object => (
                Rc::new(Scene::default()),
                CollisionTolerances {
                    penetration_mm: options.penetration_mm(),
                    clearance_mm: options.clearance_mm(),
                },
            ),
            None => return Ok(None),
        };
        let mut cache = self.collider.borrow_mut();
        if let Some(c) = cache.as_ref() {
            if (Rc::ptr_eq(&c.scene, &scene) || *c.scene == *scene) && c.tolerances == tolerances {
                return Ok(Some(c.collider.clone()));
            }
        }
        let collider = Arc::new(Collider::new(&self.inner, (*scene).clone(), tolerances)?);
        *cache = Some(ColliderCache {
            scene,
            tolerances,
            collider: collider.clone(),
        });
        Ok(Some(collider))
    }
}

#[wasm_bindgen]
impl Model {
    /// The Stäubli RX90 + MA-I of the paper's appendix.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Model {
        Model::wrap(crate::rx90_mai())
    }

    /// Loads a JSON model file (mm, degrees); the error names the field.
    #[wasm_bindgen(js_name = fromJson)]
    pub fn from_json(
        #[wasm_bindgen(unchecked_param_type = "string")] text: JsValue,
    ) -> Result<Model, JsValue> {
        let text = string(&text, "Model.fromJson: text")?;
        Ok(Model::wrap(HandArm::from_json(&text).map_err(js)?))
    }

    /// The fingertip links of an imported model, in finger order (empty strings for a model
    /// not imported from URDF).
    #[wasm_bindgen(js_name = tipLinks)]
    pub fn tip_links(&self) -> Vec<String> {
        self.inner.fingers().iter().map(|f| f.tip.clone()).collect()
    }

    /// Each fingertip's contact-sphere radius (mm), 0 where the target is the tip frame itself.
    #[wasm_bindgen(js_name = contactRadiiMm)]
    pub fn contact_radii_mm(&self) -> Vec<f32> {
        self.inner
            .fingers()
            .iter()
            .map(|f| match f.contact {
                Contact::Sphere { radius } => radius,
                Contact::TipFrame => 0.0,
            })
            .collect()
    }

    /// Whether each joint slides (prismatic, values in mm) rather than turns (degrees).
    #[wasm_bindgen(js_name = prismaticJoints)]
    pub fn prismatic_joints(&self) -> Vec<u8> {
        (0..self.inner.dof())
            .map(|i| u8::from(self.inner.kind(i) == JointKind::Prismatic))
            .collect()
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

    /// Limits as `[min0, max0, min1, max1, ...]` (degrees; mm for a prismatic joint).
    #[wasm_bindgen(js_name = limitsDeg)]
    pub fn limits_deg(&self) -> Vec<f32> {
        (0..self.inner.dof())
            .flat_map(|i| {
                let (lo, hi) = self.inner.limits(i);
                [self.inner.to_unit(i, lo), self.inner.to_unit(i, hi)]
            })
            .collect()
    }

    /// Every joint at mid-range (degrees).
    #[wasm_bindgen(js_name = midConfigurationDeg)]
    pub fn mid_configuration_deg(&self) -> Vec<f32> {
        self.inner.to_units(&self.inner.mid_configuration())
    }

    /// Forward kinematics: the fingertip frames of `jointsDeg`, flat, 12 floats a finger
    /// (position mm, then rotation rows).
    pub fn fingertips(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Float32Array | number[]")] joints_deg: JsValue,
    ) -> Result<Vec<f32>, JsValue> {
        let deg = floats(&joints_deg, "Model.fingertips: jointsDeg")?;
        let q = joints_from_deg(&self.inner, &deg, "jointsDeg").map_err(js)?;
        Ok(frames_to_flat(&self.inner.fingertips(&q)))
    }

    /// `n` grasps the robot can reach, seeded: the fingertips of random configurations inside
    /// the limits (the paper's Section V protocol, the grasps of `graspik validate --seed`),
    /// flat, 12 floats a fingertip, `fingerCount` fingertips a grasp.
    #[wasm_bindgen(js_name = randomGrasps)]
    pub fn random_grasps(
        &self,
        #[wasm_bindgen(unchecked_param_type = "number")] n: JsValue,
        #[wasm_bindgen(unchecked_param_type = "number")] seed: JsValue,
    ) -> Result<Vec<f32>, JsValue> {
        let n = whole(&n, "Model.randomGrasps: n", 1.0, 100_000.0)?;
        // 2^53 − 1, the largest whole number a JS number holds exactly.
        let seed = whole(
            &seed,
            "Model.randomGrasps: seed",
            0.0,
            9_007_199_254_740_991.0,
        )?;
        Ok(
            crate::experiment::random_grasps(&self.inner, seed as u64, n as usize)
                .iter()
                .flat_map(|(_, g)| frames_to_flat(g.targets()))
                .collect(),
        )
    }

    /// Solves a grasp given as flat fingertip targets (12 floats a finger, the layout of
    /// [`Model::fingertips`]), from the start sequence or warm-started from `warmStartDeg`;
    /// with `object` (the grasped object: a sphere, box, capsule or cylinder, as in a grasp
    /// file) or `options.scene`, collision-free answers only.
    pub fn solve(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Float32Array | number[]")] targets: JsValue,
        options: &SolveOptions,
        #[wasm_bindgen(unchecked_optional_param_type = "Float32Array | number[] | null")]
        warm_start_deg: Option<JsValue>,
        #[wasm_bindgen(unchecked_optional_param_type = "ObstacleSpec | null")] object: Option<
            JsValue,
        >,
    ) -> Result<SolveResult, JsValue> {
        let (grasp, start) = self.request("Model.solve", &targets, warm_start_deg)?;
        let object = object_of(object)?;
        let collider = self.collider(options, object.is_some()).map_err(js)?;
        let grasp = grasp.with_object(object);
        let sol = options
            .config()
            .solve_in(
                &self.inner,
                &grasp,
                start,
                collider.as_ref(),
                options.deadline().as_ref(),
            )
            .map_err(js)?;
        Ok(SolveResult::new(&self.inner, sol))
    }

    /// Solves every grasp of a grasp file (`{"grasps": [{"fingertips": [...]}, ...]}`, the
    /// format of `graspik solve`), in order, each from the default start or, with `warmStart`,
    /// from the previous answer. One answer per grasp; a grasp that cannot be read or solved
    /// gives an answer with its `error` (the others are still solved). A file that is not JSON
    /// of that shape is an `Error`.
    #[wasm_bindgen(js_name = solveGraspFile)]
    pub fn solve_grasp_file(
        &self,
        #[wasm_bindgen(unchecked_param_type = "string")] text: JsValue,
        options: &SolveOptions,
        #[wasm_bindgen(unchecked_param_type = "boolean")] warm_start: JsValue,
    ) -> Result<Ts<GraspAnswers>, JsValue> {
        let text = string(&text, "Model.solveGraspFile: text")?;
        let warm_start = boolean(&warm_start, "Model.solveGraspFile: warmStart")?;
        let grasps = parse_grasp_file(&text).map_err(js)?;
        let objects = grasps
            .iter()
            .any(|g| g.as_ref().is_ok_and(|g| g.object().is_some()));
        let collider = self.collider(options, objects).map_err(js)?;
        let mut each =
            SolveEach::new(&self.inner, grasps, options.config(), warm_start).in_scene(collider);
        if let Some((ms, clock)) = options.budget() {
            each = each.within(ms, clock).map_err(js)?;
        }
        let answers = GraspAnswers(
            each.map(|r| GraspAnswer::from(AnswerLine::of(&self.inner, &r, None)))
                .collect(),
        );
        Ok(answers.into_ts().map_err(JsError::from)?)
    }

    /// A solver advanced one iteration at a time, for animation.
    pub fn stepper(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Float32Array | number[]")] targets: JsValue,
        options: &SolveOptions,
        #[wasm_bindgen(unchecked_optional_param_type = "Float32Array | number[] | null")]
        warm_start_deg: Option<JsValue>,
    ) -> Result<Stepper, JsValue> {
        let (grasp, start) = self.request("Model.stepper", &targets, warm_start_deg)?;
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
    /// The grasp and start of a `solve` or `stepper` call (`call`), checked.
    fn request(
        &self,
        call: &str,
        targets: &JsValue,
        warm_start_deg: Option<JsValue>,
    ) -> Result<(Grasp, Start), JsValue> {
        let targets = floats(targets, &format!("{call}: targets"))?;
        let warm = match warm_start_deg {
            Some(v) => optional_floats(&v, &format!("{call}: warmStartDeg"))?,
            None => None,
        };
        let grasp = grasp_from_flat(&self.inner, &targets).map_err(js)?;
        let start = match warm {
            Some(d) => Start::From(joints_from_deg(&self.inner, &d, "warmStartDeg").map_err(js)?),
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
    pub fn step(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number")] n: JsValue,
    ) -> Result<SolveStatus, JsValue> {
        let n = whole(
            &n,
            "Stepper.step: n",
            0.0,
            f64::from(crate::solver::MAX_ITERATIONS),
        )? as u32;
        let s = self.solver.solver_mut();
        for _ in 0..n {
            if s.status() != Status::Running {
                break;
            }
            s.step();
        }
        Ok(self.status())
    }

    /// Where the solve stands.
    #[wasm_bindgen(getter)]
    pub fn status(&self) -> SolveStatus {
        self.solver.solver().status().into()
    }

    /// The current joints (degrees; mm for a prismatic joint).
    #[wasm_bindgen(js_name = jointsDeg)]
    pub fn joints_deg(&self) -> Vec<f32> {
        self.model.to_units(self.solver.solver().joints())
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
        SolveResult::new(&self.model, self.solver.solver().solution())
    }
}
