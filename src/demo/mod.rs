//! The demo layer, free of the DOM and the GPU: the state machine of the page (the scene, the
//! solver run in progress stepped a time budget per frame, the [`recording`] of its iterations
//! for the scrubber, playback, what pointer gestures do), the box [`scene`], the orbit
//! [`camera`] and the [`draw`] list of a frame. [`crate::wasm::viewer`] wraps it for the page and
//! [`crate::render`] draws its lists; plain `cargo test` tests it.

use std::rc::Rc;

use glam::Vec2;
use serde::Serialize;

pub mod camera;
pub mod draw;
mod edits;
pub mod geometry;
mod gestures;
pub mod heat;
pub mod meshes;
pub mod outline;
mod playback;
pub mod pseudocode;
pub mod recording;
pub mod scene;
mod stepper;
pub mod world;

use camera::OrbitCamera;
use draw::{build_frame, fingertip_sphere, DrawList, Highlight, RobotStyle};
use gestures::Gesture;
use recording::Recording;
use scene::GraspScene;
pub use scene::{euler_zyx, ObjectPose};
use world::{Contacts, World};

pub use gestures::PICK_RADIUS_PX;
pub use playback::{Held, MAX_DRAG_JUMP_DEG, MAX_REPLAY_S};
pub use recording::RECORD_CAP;

use crate::collision::Environment;
use crate::kinematics::{HandArm, TreeFrames};
use crate::solver::{finger_errors, judge_collisions, FingerError, IkSolver, PaperSolver};
use crate::{Error, Method, Params, Result, Solution, Start, Status};

/// Why a solve was started.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunKind {
    /// From the start sequence (the page's opening solve, "solve from scratch", new parameters).
    Scratch,
    /// Warm-started from the configuration shown (drags, object moves).
    Warm,
}

/// The solver of a run: the paper's method, whose moves the teaching panel shows, or another.
pub enum RunSolver {
    /// The paper's method (Section IV): every iteration's moves are recorded.
    Paper(Box<PaperSolver<Rc<HandArm>>>),
    /// The fast solver or DLS: joints and F are recorded.
    Other(Box<dyn IkSolver>),
}

impl RunSolver {
    fn get(&self) -> &dyn IkSolver {
        match self {
            RunSolver::Paper(s) => s.as_ref(),
            RunSolver::Other(s) => s.as_ref(),
        }
    }
}

impl IkSolver for RunSolver {
    fn step(&mut self) -> Status {
        match self {
            RunSolver::Paper(s) => s.step(),
            RunSolver::Other(s) => s.step(),
        }
    }
    fn status(&self) -> Status {
        self.get().status()
    }
    fn iterations(&self) -> u32 {
        self.get().iterations()
    }
    fn retrials(&self) -> u32 {
        self.get().retrials()
    }
    fn joints(&self) -> &[f32] {
        self.get().joints()
    }
    fn objective(&self) -> f32 {
        self.get().objective()
    }
    fn solution(&self) -> Solution {
        self.get().solution()
    }
}

/// One solve and its recording.
pub struct Run {
    /// The method solving.
    pub method: Method,
    /// The solver.
    pub solver: RunSolver,
    /// The targets it solves for.
    pub targets: Vec<crate::Pose>,
    /// Every iteration so far (strided past [`RECORD_CAP`]).
    pub recording: Recording,
    /// How it started.
    pub kind: RunKind,
    /// Time spent stepping it (ms).
    pub compute_ms: f64,
    /// Page time when it started and when it finished (ms).
    pub started_at: f64,
    /// When the status left Running.
    pub finished_at: Option<f64>,
    /// The answer, once finished.
    pub solution: Option<Solution>,
    /// The collision environment the run avoids or is judged in (`None`: collisions off).
    pub env: Option<Environment>,
    /// The most iterations its method runs (the paper's I_max, or DLS's or the fast
    /// solver's own).
    pub max_iterations: u32,
    /// A drag's answer that jumped to another branch ([`Demo::max_drag_jump_deg`]): the page
    /// holds the configuration the solve started from (the last good one) until the pointer
    /// is released.
    pub held: Option<Held>,
}

/// One method's convergence on a grasp ([`Demo::compare`]).
#[derive(Clone, Debug)]
pub struct MethodCurve {
    /// The method.
    pub method: Method,
    /// Iterations, from 0 (the start).
    pub iterations: Vec<u32>,
    /// F after each (the best so far for the fast solver).
    pub objective: Vec<f32>,
    /// The answer.
    pub solution: Option<Solution>,
    /// Its time (ms, recording included).
    pub ms: f64,
}

/// The demo: model, scene, camera, the current run and playback.
pub struct Demo {
    model: Rc<HandArm>,
    style: RobotStyle,
    /// The scene being grasped.
    pub scene: GraspScene,
    /// The table, the obstacle and whether solves avoid collisions.
    pub world: World,
    /// What the configuration last built collides with.
    contacts: Contacts,
    /// Why the opening scene of an imported robot may collide (none clear was found).
    pub opening_note: Option<String>,
    pose: ObjectPose,
    /// The camera.
    pub camera: OrbitCamera,
    params: Params,
    /// The method of solves from scratch (the teaching view: the paper's by default).
    pub method: Method,
    /// The method of warm solves while dragging (the fast solver by default: it follows the
    /// pointer at frame rate).
    pub drag_method: Method,
    run: Run,
    /// Playback position (frame index, fractional).
    cursor: f64,
    /// Iterations per second shown; infinite = follow the solver live.
    pub speed: f64,
    /// Whether playback advances.
    pub playing: bool,
    /// Stepping budget per frame (ms).
    pub budget_ms: f64,
    /// During a drag, an answer whose revolute joints turn more than this (degrees) from the
    /// configuration shown is held back: the arm would flip to another branch between two
    /// samples of the pointer.
    pub max_drag_jump_deg: f32,
    gesture: Gesture,
    last_px: Vec2,
    hovered: Option<usize>,
    /// Whether the scene changed during the current drag and needs a final solve on release.
    drag_dirty: bool,
    /// Something visible changed since the last draw.
    pub dirty: bool,
    frames: TreeFrames,
    shown: Vec<f32>,
    /// Visual meshes loaded for imported models, by file name.
    pub meshes: meshes::MeshLibrary,
    /// The reachability map painted on the table, if any.
    heat: Option<heat::HeatMap>,
}

/// The configuration of `method` for the page's solves: as everywhere, except that the fast
/// solver never gives up early in a scene (`give_up_after` 0). The page's own time budget
/// ends a hopeless solve; a student dragging a point onto a hard face wants the answer that
/// more retrials find (`tests/opening_scene.rs`).
pub(crate) fn page_config(method: Method, params: &Params) -> crate::SolverConfig {
    method.like(params).with_give_up_after(0)
}

fn now_or(t: f64) -> f64 {
    if t.is_finite() {
        t
    } else {
        0.0
    }
}

impl Demo {
    /// The RX90 + MA-I demo on its opening scene, solved from scratch at once (`clock` = page
    /// time in ms; the solve's time is recorded).
    #[must_use]
    pub fn preset(clock: &dyn Fn() -> f64) -> Demo {
        let model = Rc::new(crate::rx90_mai());
        let scene = GraspScene::rx90_mai_default();
        let t0 = clock();
        let mut d = Demo::with(model, scene, t0, Start::Sequence)
            .expect("the preset's opening scene is a valid grasp (tests/render.rs)");
        d.finish_now(t0);
        let t1 = clock();
        d.run.compute_ms = t1 - t0;
        d.run.finished_at = Some(t1);
        d.cursor = (d.run.recording.len() - 1) as f64;
        d
    }

    /// A demo of `model` grasping `scene`, solved from scratch with the paper's method (the
    /// page's opening), collisions on. An error when the scene's points do not match the
    /// model's fingers.
    pub fn open(model: HandArm, scene: GraspScene, clock: &dyn Fn() -> f64) -> Result<Demo> {
        if scene.points.len() != model.finger_count() {
            return Err(Error::grasp(
                "points",
                format!(
                    "{} grasp points for {} fingers",
                    scene.points.len(),
                    model.finger_count()
                ),
            ));
        }
        let t0 = clock();
        let mut d = Demo::with(Rc::new(model), scene, t0, Start::Sequence)?;
        d.finish_now(t0);
        let t1 = clock();
        d.run.compute_ms = t1 - t0;
        d.run.finished_at = Some(t1);
        d.cursor = (d.run.recording.len() - 1) as f64;
        Ok(d)
    }

    /// A demo of `model` with `scene` (one grasp point per finger), solve started from scratch.
    ///
    /// # Panics
    /// If the scene has the wrong number of points for the model (callers check).
    fn with(model: Rc<HandArm>, scene: GraspScene, now: f64, start: Start) -> Result<Demo> {
        let style = RobotStyle::for_model(&model);
        let params = Params::default();
        let kind = match start {
            Start::Sequence => RunKind::Scratch,
            Start::From(_) => RunKind::Warm,
        };
        let (method, drag_method) = (Method::Paper, Method::Fast);
        let first = if kind == RunKind::Scratch {
            method
        } else {
            drag_method
        };
        let world = World::around(&model, &scene, style.floor_z)?;
        let run = Demo::start_run(&model, &scene, &world, (first, params), start, kind, now)?;
        let (yaw, pitch, roll) = euler_zyx(scene.object.rot);
        let pose = ObjectPose {
            center: scene.object.center.to_array(),
            yaw,
            pitch,
            roll,
        };
        let camera = OrbitCamera::opening(scene.object.center, style.floor_z);
        let shown = run.solver.joints().to_vec();
        Ok(Demo {
            frames: model.forward(&shown),
            model,
            style,
            scene,
            world,
            contacts: Contacts::default(),
            opening_note: None,
            pose,
            camera,
            params,
            method,
            drag_method,
            run,
            cursor: 0.0,
            speed: 250.0,
            playing: true,
            budget_ms: 8.0,
            max_drag_jump_deg: MAX_DRAG_JUMP_DEG,
            gesture: Gesture::None,
            last_px: Vec2::ZERO,
            hovered: None,
            drag_dirty: false,
            dirty: true,
            shown,
            meshes: meshes::MeshLibrary::default(),
            heat: None,
        })
    }

    /// Replaces the model (JSON, mm and degrees). The scene becomes a box near the fingertips of
    /// the mid configuration with one grasp point per finger; a solve from scratch starts.
    pub fn load_model(&mut self, json: &str, now: f64) -> Result<()> {
        self.set_model(HandArm::from_json(json)?, now)
    }

    /// Replaces the model: the scene becomes a box near the fingertips of the mid
    /// configuration with one grasp point per finger, and a solve starts; the meshes loaded
    /// stay.
    pub fn set_model(&mut self, model: HandArm, now: f64) -> Result<()> {
        let model = Rc::new(model);
        let opening = world::opening_scene(&model, RobotStyle::for_model(&model).floor_z);
        let mut d = Demo::with(model, opening.scene, now, Start::From(opening.start))?;
        d.opening_note = opening.note;
        d.camera.viewport = self.camera.viewport;
        d.speed = self.speed;
        d.meshes = std::mem::take(&mut self.meshes);
        d.world.show_geometry = self.world.show_geometry;
        if !self.world.collisions {
            d.world.collisions = false;
            d.solve(RunKind::Warm, now)?;
        }
        *self = d;
        Ok(())
    }

    /// Parses and keeps an STL mesh (binary or ASCII) for the links that name `file`; returns
    /// its number of triangles.
    pub fn add_mesh(&mut self, file: &str, bytes: &[u8]) -> Result<usize> {
        let n = self.meshes.add(file, bytes)?;
        self.dirty = true;
        Ok(n)
    }

    /// The mesh files the model's links name that are not loaded (drawn as the stick figure).
    #[must_use]
    pub fn missing_meshes(&self) -> Vec<String> {
        draw::missing_meshes(&self.model, &self.meshes)
    }

    /// The mesh files the model's links name that are loaded and drawn.
    #[must_use]
    pub fn used_meshes(&self) -> Vec<String> {
        draw::used_meshes(&self.model, &self.meshes)
    }

    /// A run of `method` (the paper's with `params`; the others with their defaults and the
    /// same L, ε and δ), avoiding or judged by `world`'s collisions when they are on.
    fn start_run(
        model: &Rc<HandArm>,
        scene: &GraspScene,
        world: &World,
        (method, params): (Method, Params),
        start: Start,
        kind: RunKind,
        now: f64,
    ) -> Result<Run> {
        let env = match world.collisions {
            true => Some(world.environment(scene)?),
            false => None,
        };
        let grasp = scene
            .grasp()?
            .with_object(env.as_ref().and_then(|e| e.object().cloned()));
        let max_iterations = match method {
            Method::Paper => params.tolerances.max_iterations,
            other => other.default_max_iterations(),
        };
        let warm = matches!(start, Start::From(_));
        let (solver, mut recording) = match method {
            Method::Paper => (
                RunSolver::Paper(Box::new(PaperSolver::new(
                    Rc::clone(model),
                    &grasp,
                    params,
                    start,
                )?)),
                Recording::new(model.dof(), model.finger_count()),
            ),
            other => {
                let config = page_config(other, &params);
                (
                    RunSolver::Other(config.solver_in(
                        Rc::clone(model),
                        &grasp,
                        start,
                        world.solve_collider(),
                    )?),
                    Recording::without_moves(model.dof()),
                )
            }
        };
        recording.push(0, solver.joints(), solver.objective(), &[]);
        recording.started_warm = warm;
        let done = solver.status() != Status::Running;
        let solution = done.then(|| answer(model, &solver, env.as_ref()));
        Ok(Run {
            method,
            targets: grasp.targets().to_vec(),
            solver,
            recording,
            kind,
            compute_ms: 0.0,
            started_at: now,
            finished_at: done.then_some(now),
            solution,
            env,
            max_iterations,
            held: None,
        })
    }

    /// The model shown.
    #[must_use]
    pub fn model(&self) -> &HandArm {
        &self.model
    }

    /// The current run.
    #[must_use]
    pub fn run(&self) -> &Run {
        &self.run
    }

    /// The parameters the next solve uses.
    #[must_use]
    pub fn params(&self) -> Params {
        self.params
    }

    /// Sets the parameters (validated) and re-solves from scratch so their effect shows.
    pub fn set_params(&mut self, params: Params, now: f64) -> Result<()> {
        params.validate()?;
        self.params = params;
        self.solve(RunKind::Scratch, now)
    }

    /// Starts a solve of the current scene: from scratch, or warm from the configuration shown.
    pub fn solve(&mut self, kind: RunKind, now: f64) -> Result<()> {
        let start = match kind {
            RunKind::Scratch => Start::Sequence,
            RunKind::Warm => Start::From(self.warm_start()),
        };
        let method = match kind {
            RunKind::Scratch => self.method,
            RunKind::Warm => self.drag_method,
        };
        self.restart(method, start, kind, now)
    }

    /// Replaces the run with a new one of `method` from `start`, played from its beginning.
    fn restart(&mut self, method: Method, start: Start, kind: RunKind, now: f64) -> Result<()> {
        self.world.follow(&self.scene)?;
        self.run = Demo::start_run(
            &self.model,
            &self.scene,
            &self.world,
            (method, self.params),
            start,
            kind,
            now,
        )?;
        self.cursor = 0.0;
        self.playing = true;
        self.dirty = true;
        Ok(())
    }

    /// The configuration a warm start begins from: what the solver holds (the converged or
    /// current joints, or the best found).
    fn warm_start(&self) -> Vec<f32> {
        if self.run.held.is_some() {
            return self.run.recording.frame(0).to_vec();
        }
        match &self.run.solution {
            Some(s) => s.joints.clone(),
            None => self.run.solver.joints().to_vec(),
        }
    }

    /// Refreshes the frames of the configuration shown and fills `list` with the picture.
    pub fn build(&mut self, list: &mut DrawList) {
        self.shown = self.shown_joints();
        self.model.forward_into(&self.shown, &mut self.frames);
        let i = self.shown_frame();
        let moved: Vec<usize> =
            if self.at_end() && self.run.solution.as_ref().is_some_and(|s| s.found) {
                Vec::new()
            } else {
                self.run
                    .recording
                    .frame_moves(i)
                    .iter()
                    .filter(|_| i > 0)
                    .map(|m| usize::from(m.joint))
                    .collect()
            };
        let highlight = Highlight {
            joints: moved,
            errors: true,
            selected: match self.gesture {
                Gesture::Point(k) => Some(k),
                _ => None,
            },
            hovered: self.hovered,
            hide_robot: self.world.show_geometry,
        };
        build_frame(
            list,
            &self.model,
            &self.frames,
            &self.style,
            &self.meshes,
            Some(&self.scene),
            &highlight,
        );
        self.contacts = match self.world.environment(&self.scene) {
            Ok(env) => World::contacts(&env, &self.frames),
            Err(_) => Contacts::default(),
        };
        geometry::add_world(list, &self.world);
        if let Some(h) = self.heat() {
            heat::add_heat(list, h);
        }
        geometry::add_collision_geometry(
            list,
            self.world.collider().robot(),
            &self.frames,
            &self.contacts,
            self.world.show_geometry,
        );
        self.dirty = false;
    }

    /// Floor height (mm).
    #[must_use]
    pub fn floor_z(&self) -> f32 {
        self.style.floor_z
    }

    /// Keeps grasp points this far inside the faces' edges (mm): the fingertip radius.
    pub(super) fn margin(&self) -> f32 {
        let (_, r) = fingertip_sphere(&self.model, &self.frames, 0, &self.style);
        r.min(self.scene.object.half.min_element())
    }

    /// The F of every iteration of each method on the current grasp, from the default start:
    /// what the page overlays to show linear and quadratic convergence side by side.
    pub fn compare(&self, clock: &dyn Fn() -> f64) -> Result<Vec<MethodCurve>> {
        let grasp = self.scene.grasp()?;
        Method::ALL
            .into_iter()
            .map(|method| {
                let config = page_config(method, &self.params);
                let t0 = clock();
                let mut s = config.solver(Rc::clone(&self.model), &grasp, Start::Sequence)?;
                let mut curve = MethodCurve {
                    method,
                    iterations: vec![0],
                    objective: vec![s.objective()],
                    solution: None,
                    ms: 0.0,
                };
                while s.status() == Status::Running {
                    s.step();
                    curve.iterations.push(s.iterations());
                    curve.objective.push(s.objective());
                }
                curve.solution = Some(s.solution());
                curve.ms = clock() - t0;
                Ok(curve)
            })
            .collect()
    }

    /// Errors of the configuration shown against the targets.
    #[must_use]
    pub fn shown_errors(&self) -> Vec<FingerError> {
        finger_errors(
            &self.model,
            &self.scene.targets(),
            &self.shown_joints(),
            self.params.tolerances.weight_l,
        )
    }

    /// The frames of the configuration last built.
    #[must_use]
    pub fn frames(&self) -> &TreeFrames {
        &self.frames
    }

    /// What the configuration last built collides with.
    #[must_use]
    pub fn contacts(&self) -> &Contacts {
        &self.contacts
    }
}

/// The answer of `solver`, judged for collisions in `env` where it was not already: the
/// paper's run is its plain solver (its moves are recorded), the others come from
/// [`crate::SolverConfig::solver_in`], which judges (DLS) or avoids (fast) them itself.
fn answer(model: &HandArm, solver: &RunSolver, env: Option<&Environment>) -> Solution {
    let mut sol = solver.solution();
    if let (RunSolver::Paper(_), Some(env)) = (solver, env) {
        judge_collisions(model, env, &mut sol);
    }
    sol
}

#[cfg(test)]
mod tests;
