//! The demo's state machine, free of the DOM and the GPU: the scene, the solver run in
//! progress (stepped a time budget per frame), the recording of its iterations for the scrubber,
//! playback, and what pointer gestures do (orbit, pan, zoom, drag a grasp point, move or turn
//! the object). [`crate::viewer`] wraps it for the page; `cargo test --features render` tests it.

use std::rc::Rc;

use glam::{Mat3, Vec2, Vec3};
use serde::Serialize;

use super::camera::{drag_on_view_plane, OrbitCamera};
use super::mesh::{build_frame, fingertip_sphere, DrawList, Highlight, RobotStyle};
use super::scene::{face_normal, face_tangents, BoxObject, GraspPoint, GraspScene};
use crate::kinematics::{HandArm, TreeFrames};
use crate::solver::{finger_errors, FingerError};
use crate::{Error, Params, Result, Solution, Solver, Start, Status};

/// Most iterations kept for the scrubber; beyond it every other one is dropped and the stride
/// doubles (about 6 MB for the preset at the cap).
pub const RECORD_CAP: usize = 25_000;

/// Pixels within which a click picks a grasp point.
pub const PICK_RADIUS_PX: f32 = 18.0;

/// One joint move of a recorded iteration: what the teaching panel draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MoveRecord {
    /// Joint-vector index.
    pub joint: u16,
    /// Value before and after (radians).
    pub from: f32,
    /// Value after (radians).
    pub to: f32,
    /// F(θ) = a cos θ + b sin θ + c over the joint (absolute θ).
    pub a: f32,
    /// Coefficient of sin θ.
    pub b: f32,
    /// Constant term.
    pub c: f32,
}

/// The iterations of one solve, for replay.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    dof: usize,
    /// Iterations between kept frames (1, 2, 4, …).
    pub stride: u32,
    /// Iteration number of each kept frame (0 = the start).
    pub iterations: Vec<u32>,
    /// Joints of each kept frame, `dof` values each (radians).
    pub joints: Vec<f32>,
    /// Mean objective F of each kept frame.
    pub objective: Vec<f32>,
    /// The moves of each kept frame: the arm's, then each finger's (`1 + K` each).
    pub moves: Vec<MoveRecord>,
    /// Iterations that ended with a retry.
    pub restarts: Vec<u32>,
    moves_per_frame: usize,
}

impl Recording {
    fn new(dof: usize, fingers: usize) -> Recording {
        Recording {
            dof,
            stride: 1,
            moves_per_frame: fingers + 1,
            ..Recording::default()
        }
    }

    /// Number of kept frames.
    #[must_use]
    pub fn len(&self) -> usize {
        self.iterations.len()
    }

    /// Whether nothing is recorded.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.iterations.is_empty()
    }

    /// Joints of frame `i`.
    #[must_use]
    pub fn frame(&self, i: usize) -> &[f32] {
        &self.joints[i * self.dof..(i + 1) * self.dof]
    }

    /// Moves of frame `i` (empty for the start frame).
    #[must_use]
    pub fn frame_moves(&self, i: usize) -> &[MoveRecord] {
        &self.moves[i * self.moves_per_frame..(i + 1) * self.moves_per_frame]
    }

    fn push(&mut self, iteration: u32, q: &[f32], f: f32, moves: &[MoveRecord]) {
        if iteration % self.stride != 0 {
            return;
        }
        if self.len() >= RECORD_CAP {
            self.decimate();
            if iteration % self.stride != 0 {
                return;
            }
        }
        self.iterations.push(iteration);
        self.joints.extend_from_slice(q);
        self.objective.push(f);
        let mut m = moves.to_vec();
        m.resize(self.moves_per_frame, MoveRecord::default());
        self.moves.extend_from_slice(&m);
    }

    /// Keeps the start frame and every frame whose iteration is a multiple of the doubled stride.
    fn decimate(&mut self) {
        self.stride *= 2;
        let keep: Vec<usize> = (0..self.len())
            .filter(|&i| i == 0 || self.iterations[i] % self.stride == 0)
            .collect();
        let (d, m) = (self.dof, self.moves_per_frame);
        self.joints = keep
            .iter()
            .flat_map(|&i| self.joints[i * d..(i + 1) * d].to_vec())
            .collect();
        self.moves = keep
            .iter()
            .flat_map(|&i| self.moves[i * m..(i + 1) * m].to_vec())
            .collect();
        self.objective = keep.iter().map(|&i| self.objective[i]).collect();
        self.iterations = keep.iter().map(|&i| self.iterations[i]).collect();
    }
}

/// Why a solve was started.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunKind {
    /// From the start sequence (the page's opening solve, "solve from scratch", new parameters).
    Scratch,
    /// Warm-started from the configuration shown (drags, object moves).
    Warm,
}

/// One solve and its recording.
pub struct Run {
    /// The solver.
    pub solver: Solver<Rc<HandArm>>,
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
}

/// What a pointer drag is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Gesture {
    None,
    Orbit,
    Pan,
    /// Dragging grasp point k.
    Point(usize),
    /// Moving the object: the grabbed point's offset from the centre.
    Move(Vec3),
    /// Turning the object.
    Turn,
}

/// Object pose as the panel edits it: centre (mm) and Z–Y–X Euler angles (degrees).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ObjectPose {
    /// Centre (mm).
    pub center: [f32; 3],
    /// Yaw about z (degrees).
    pub yaw: f32,
    /// Pitch about y (degrees).
    pub pitch: f32,
    /// Roll about x (degrees).
    pub roll: f32,
}

impl ObjectPose {
    fn rotation(&self) -> Mat3 {
        Mat3::from_rotation_z(self.yaw.to_radians())
            * Mat3::from_rotation_y(self.pitch.to_radians())
            * Mat3::from_rotation_x(self.roll.to_radians())
    }
}

/// The demo: model, scene, camera, the current run and playback.
pub struct Demo {
    model: Rc<HandArm>,
    style: RobotStyle,
    /// The scene being grasped.
    pub scene: GraspScene,
    pose: ObjectPose,
    /// The camera.
    pub camera: OrbitCamera,
    params: Params,
    run: Run,
    /// Playback position (frame index, fractional).
    cursor: f64,
    /// Iterations per second shown; infinite = follow the solver live.
    pub speed: f64,
    /// Whether playback advances.
    pub playing: bool,
    /// Stepping budget per frame (ms).
    pub budget_ms: f64,
    gesture: Gesture,
    last_px: Vec2,
    hovered: Option<usize>,
    /// Whether the scene changed during the current drag and needs a final solve on release.
    drag_dirty: bool,
    /// Something visible changed since the last draw.
    pub dirty: bool,
    frames: TreeFrames,
    shown: Vec<f32>,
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
        let run = Demo::start_run(&model, &scene, params, start, kind, now)?;
        let (yaw, pitch, roll) = euler_zyx(scene.object.rot);
        let pose = ObjectPose {
            center: scene.object.center.to_array(),
            yaw,
            pitch,
            roll,
        };
        let mut camera = OrbitCamera::default();
        let mid = 0.6 * scene.object.center;
        camera.target = Vec3::new(
            mid.x,
            mid.y,
            (style.floor_z * 0.3 + scene.object.center.z) * 0.5,
        );
        camera.distance = (scene.object.center.length() * 2.2).max(-style.floor_z * 4.0);
        let shown = run.solver.joints().to_vec();
        Ok(Demo {
            frames: model.forward(&shown),
            model,
            style,
            scene,
            pose,
            camera,
            params,
            run,
            cursor: 0.0,
            speed: 250.0,
            playing: true,
            budget_ms: 8.0,
            gesture: Gesture::None,
            last_px: Vec2::ZERO,
            hovered: None,
            drag_dirty: false,
            dirty: true,
            shown,
        })
    }

    /// Replaces the model (JSON, mm and degrees). The scene becomes a box near the fingertips of
    /// the mid configuration with one grasp point per finger; a solve from scratch starts.
    pub fn load_model(&mut self, json: &str, now: f64) -> Result<()> {
        let model = Rc::new(HandArm::from_json(json)?);
        let scene = scene_for(&model);
        let start = Start::From(model.mid_configuration());
        let mut d = Demo::with(model, scene, now, start)?;
        d.camera.viewport = self.camera.viewport;
        d.speed = self.speed;
        *self = d;
        Ok(())
    }

    fn start_run(
        model: &Rc<HandArm>,
        scene: &GraspScene,
        params: Params,
        start: Start,
        kind: RunKind,
        now: f64,
    ) -> Result<Run> {
        let grasp = scene.grasp()?;
        let solver = Solver::new(Rc::clone(model), &grasp, params, start)?;
        let mut recording = Recording::new(model.dof(), model.finger_count());
        recording.push(0, solver.joints(), solver.objective(), &[]);
        let done = solver.status() != Status::Running;
        let solution = done.then(|| solver.solution());
        Ok(Run {
            solver,
            recording,
            kind,
            compute_ms: 0.0,
            started_at: now,
            finished_at: done.then_some(now),
            solution,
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
        self.run = Demo::start_run(&self.model, &self.scene, self.params, start, kind, now)?;
        self.cursor = 0.0;
        self.playing = true;
        self.dirty = true;
        Ok(())
    }

    /// The configuration a warm start begins from: what the solver holds (the converged or
    /// current joints, or the best found).
    fn warm_start(&self) -> Vec<f32> {
        match &self.run.solution {
            Some(s) => s.joints.clone(),
            None => self.run.solver.joints().to_vec(),
        }
    }

    /// Steps the solver until done (used for the opening solve).
    fn finish_now(&mut self, now: f64) {
        while self.run.solver.status() == Status::Running {
            self.step_once();
        }
        self.finish(now);
    }

    fn step_once(&mut self) {
        let r = self.run.solver.step();
        let mut moves = Vec::with_capacity(1 + r.fingers.len());
        for m in std::iter::once(&r.arm).chain(r.fingers.iter()) {
            moves.push(MoveRecord {
                joint: m.joint as u16,
                from: m.from,
                to: m.to,
                a: m.curve.a,
                b: m.curve.b,
                c: m.curve.c,
            });
        }
        let (iteration, restarted, f) = (r.iteration, r.restarted, r.objective_after);
        if restarted {
            self.run.recording.restarts.push(iteration);
        }
        let q = self.run.solver.joints().to_vec();
        self.run.recording.push(iteration, &q, f, &moves);
    }

    fn finish(&mut self, now: f64) {
        if self.run.finished_at.is_none() && self.run.solver.status() != Status::Running {
            self.run.finished_at = Some(now);
            self.run.solution = Some(self.run.solver.solution());
            self.dirty = true;
        }
    }

    /// One animation frame: steps the solver for up to [`Demo::budget_ms`] (timed by `clock`,
    /// ms), advances playback by `dt_ms`. Returns whether the picture changed.
    pub fn tick(&mut self, dt_ms: f64, clock: &dyn Fn() -> f64) -> bool {
        let t0 = clock();
        // When frames are slow (a software GPU), give the solver a share of the frame anyway.
        let budget = self.budget_ms.max((0.4 * now_or(dt_ms)).min(40.0));
        if self.run.solver.status() == Status::Running {
            let mut n = 0u32;
            while self.run.solver.status() == Status::Running {
                self.step_once();
                n += 1;
                if n % 16 == 0 && clock() - t0 >= budget {
                    break;
                }
            }
            let t1 = clock();
            self.run.compute_ms += t1 - t0;
            self.finish(t1);
            self.dirty = true;
        }
        let last = (self.run.recording.len() - 1) as f64;
        let live = self.speed.is_infinite()
            || matches!(
                self.gesture,
                Gesture::Point(_) | Gesture::Move(_) | Gesture::Turn
            );
        let before = self.cursor;
        if live {
            self.cursor = last;
        } else if self.playing && self.cursor < last {
            let dt = now_or(dt_ms).clamp(0.0, 250.0);
            let frames = self.speed * dt / 1000.0 / f64::from(self.run.recording.stride);
            self.cursor = (self.cursor + frames).min(last);
        }
        if self.cursor != before {
            self.dirty = true;
        }
        self.dirty
    }

    /// The frame index shown.
    #[must_use]
    pub fn shown_frame(&self) -> usize {
        (self.cursor.floor().max(0.0) as usize).min(self.run.recording.len() - 1)
    }

    /// Whether playback is at the newest frame of a finished run (the answer is shown).
    #[must_use]
    pub fn at_end(&self) -> bool {
        self.run.solution.is_some() && self.shown_frame() + 1 == self.run.recording.len()
    }

    /// Moves playback to `frame` (clamped) and pauses.
    pub fn seek(&mut self, frame: f64) {
        if frame.is_finite() {
            let last = (self.run.recording.len() - 1) as f64;
            self.cursor = frame.clamp(0.0, last).floor();
            self.playing = false;
            self.dirty = true;
        }
    }

    /// One recorded iteration forward (or back with `delta` < 0), paused.
    pub fn step_frames(&mut self, delta: i32) {
        let f = self.shown_frame() as f64 + f64::from(delta);
        self.seek(f);
    }

    /// The joints shown: the frame under the cursor, or the solution (best found when not
    /// found) at the end of a finished run.
    #[must_use]
    pub fn shown_joints(&self) -> Vec<f32> {
        match (&self.run.solution, self.at_end()) {
            (Some(s), true) => s.joints.clone(),
            _ => self.run.recording.frame(self.shown_frame()).to_vec(),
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
        };
        build_frame(
            list,
            &self.model,
            &self.frames,
            &self.style,
            Some(&self.scene),
            &highlight,
        );
        self.dirty = false;
    }

    /// Floor height (mm).
    #[must_use]
    pub fn floor_z(&self) -> f32 {
        self.style.floor_z
    }

    /// The object's pose as the panel shows it.
    #[must_use]
    pub fn object_pose(&self) -> ObjectPose {
        self.pose
    }

    /// Sets the object's pose (centre mm, Z–Y–X angles degrees) and re-solves warm.
    pub fn set_object_pose(&mut self, pose: ObjectPose, now: f64) -> Result<()> {
        let finite = pose.center.iter().all(|v| v.is_finite())
            && pose.yaw.is_finite()
            && pose.pitch.is_finite()
            && pose.roll.is_finite();
        if !finite {
            return Err(Error::grasp(
                "object",
                "the object's pose needs finite numbers",
            ));
        }
        self.pose = pose;
        self.scene.object.center = Vec3::from(pose.center);
        self.scene.object.rot = pose.rotation();
        self.solve(RunKind::Warm, now)
    }

    /// Puts grasp point `k` on `face` at `uv` (clamped inside the face) and re-solves warm.
    pub fn set_point(&mut self, k: usize, point: GraspPoint, now: f64) -> Result<()> {
        if k >= self.scene.points.len() || point.face > 5 || !point.uv.is_finite() {
            return Err(Error::grasp(
                format!("points[{k}]"),
                format!(
                    "no such grasp point or face (fingers: {}, faces 0–5)",
                    self.scene.points.len()
                ),
            ));
        }
        self.scene.points[k] = self.scene.object.clamp_point(point, self.margin());
        self.solve(RunKind::Warm, now)
    }

    /// Restores the opening scene of the preset (same model) and solves from scratch.
    pub fn reset_scene(&mut self, now: f64) -> Result<()> {
        self.scene = if self.model.to_spec() == crate::rx90_mai().to_spec() {
            GraspScene::rx90_mai_default()
        } else {
            scene_for(&self.model)
        };
        let (yaw, pitch, roll) = euler_zyx(self.scene.object.rot);
        self.pose = ObjectPose {
            center: self.scene.object.center.to_array(),
            yaw,
            pitch,
            roll,
        };
        if self.model.to_spec() == crate::rx90_mai().to_spec() {
            self.solve(RunKind::Scratch, now)
        } else {
            self.run = Demo::start_run(
                &self.model,
                &self.scene,
                self.params,
                Start::From(self.model.mid_configuration()),
                RunKind::Warm,
                now,
            )?;
            self.cursor = 0.0;
            self.playing = true;
            self.dirty = true;
            Ok(())
        }
    }

    /// Keeps grasp points this far inside the faces' edges (mm): the fingertip radius.
    fn margin(&self) -> f32 {
        let (_, r) = fingertip_sphere(&self.model, &self.frames, 0, &self.style);
        r.min(self.scene.object.half.min_element())
    }

    /// Screen position of grasp point `k` moved by `duv` mm on its face (for tests and hints).
    #[must_use]
    pub fn point_screen(&self, k: usize, duv: Vec2) -> Option<Vec2> {
        let p = *self.scene.points.get(k)?;
        let q = GraspPoint {
            face: p.face,
            uv: p.uv + duv,
        };
        self.camera.project(self.scene.object.world_point(&q))
    }

    fn pick_point(&self, px: Vec2) -> Option<usize> {
        let ray = self.camera.ray(px);
        let box_t = self
            .scene
            .object
            .intersect(&ray)
            .map_or(f32::INFINITY, |h| h.t);
        let mut best: Option<(usize, f32)> = None;
        for (k, p) in self.scene.points.iter().enumerate() {
            let w = self.scene.object.world_point(p);
            let Some(s) = self.camera.project(w) else {
                continue;
            };
            let d = (s - px).length();
            // A point behind the box (seen through it) can't be picked.
            let t = (w - ray.origin).dot(ray.dir);
            if d < PICK_RADIUS_PX && t <= box_t + 2.0 && best.is_none_or(|b| d < b.1) {
                best = Some((k, d));
            }
        }
        best.map(|b| b.0)
    }

    /// A pointer press at `px` (CSS pixels). `button` 0 = main, 1 = middle, 2 = secondary;
    /// `shift` turns an object drag into a rotation and an empty-space drag into a pan.
    pub fn pointer_down(&mut self, px: Vec2, button: i32, shift: bool) {
        self.last_px = px;
        self.drag_dirty = false;
        self.gesture = if button == 1 || button == 2 {
            Gesture::Pan
        } else if let Some(k) = self.pick_point(px) {
            Gesture::Point(k)
        } else if let Some(hit) = self.scene.object.intersect(&self.camera.ray(px)) {
            if shift {
                Gesture::Turn
            } else {
                let ray = self.camera.ray(px);
                Gesture::Move(ray.at(hit.t) - self.scene.object.center)
            }
        } else if shift {
            Gesture::Pan
        } else {
            Gesture::Orbit
        };
        self.dirty = true;
    }

    /// A pointer move; returns the CSS cursor the canvas should show.
    pub fn pointer_move(&mut self, px: Vec2, now: f64) -> &'static str {
        if !px.is_finite() {
            return "default";
        }
        let delta = px - self.last_px;
        self.last_px = px;
        match self.gesture {
            Gesture::None => {
                let h = self.pick_point(px);
                if h != self.hovered {
                    self.hovered = h;
                    self.dirty = true;
                }
                return if h.is_some() {
                    "grab"
                } else if self.scene.object.intersect(&self.camera.ray(px)).is_some() {
                    "move"
                } else {
                    "default"
                };
            }
            Gesture::Orbit => self.camera.orbit(delta),
            Gesture::Pan => self.camera.pan(delta),
            Gesture::Point(k) => {
                if let Some(hit) = self.scene.object.intersect(&self.camera.ray(px)) {
                    let p = self.scene.object.clamp_point(hit.point, self.margin());
                    if p != self.scene.points[k] {
                        self.scene.points[k] = p;
                        self.drag_dirty = true;
                        let _ = self.solve(RunKind::Warm, now);
                    }
                }
                return "grabbing";
            }
            Gesture::Move(offset) => {
                let anchor = self.scene.object.center + offset;
                if let Some(p) = drag_on_view_plane(&self.camera, anchor, px) {
                    let c = p - offset;
                    self.pose.center = c.to_array();
                    self.scene.object.center = c;
                    self.drag_dirty = true;
                    let _ = self.solve(RunKind::Warm, now);
                }
                return "grabbing";
            }
            Gesture::Turn => {
                self.pose.yaw = wrap_deg(self.pose.yaw + delta.x * 0.4);
                self.pose.pitch = (self.pose.pitch + delta.y * 0.4).clamp(-89.0, 89.0);
                self.scene.object.rot = self.pose.rotation();
                self.drag_dirty = true;
                let _ = self.solve(RunKind::Warm, now);
                return "grabbing";
            }
        }
        self.dirty = true;
        "grabbing"
    }

    /// The pointer is released: the final solve of a drag is replayed at the chosen speed.
    pub fn pointer_up(&mut self, now: f64) {
        let was_edit = matches!(
            self.gesture,
            Gesture::Point(_) | Gesture::Move(_) | Gesture::Turn
        );
        self.gesture = Gesture::None;
        if was_edit && self.drag_dirty {
            if self.run.solver.targets() == self.scene.targets().as_slice() {
                // The last solve of the drag was for where the point ended: replay it.
                self.cursor = 0.0;
                self.playing = true;
            } else {
                let _ = self.solve(RunKind::Warm, now);
            }
        }
        self.drag_dirty = false;
        self.dirty = true;
    }

    /// Whether a drag is in progress.
    #[must_use]
    pub fn dragging(&self) -> bool {
        self.gesture != Gesture::None
    }

    /// Frames the grasp (`true`: the object and the fingertips) or the whole robot (`false`).
    pub fn focus(&mut self, grasp: bool) {
        let frames = &self.frames;
        let mut pts: Vec<Vec3> = if grasp {
            frames.fingers.iter().flatten().map(|p| p.pos).collect()
        } else {
            frames
                .arm
                .iter()
                .chain(frames.fingers.iter().flatten())
                .map(|p| p.pos)
                .collect()
        };
        let o = &self.scene.object;
        pts.extend(
            [-1.0f32, 1.0]
                .iter()
                .flat_map(|&x| [-1.0f32, 1.0].map(move |y| (x, y)))
                .flat_map(|(x, y)| [-1.0f32, 1.0].map(move |z| Vec3::new(x, y, z)))
                .map(|c| o.center + o.rot * (c * o.half)),
        );
        if !grasp {
            pts.push(Vec3::new(0.0, 0.0, self.style.floor_z));
        }
        let lo = pts.iter().fold(Vec3::splat(f32::MAX), |a, b| a.min(*b));
        let hi = pts.iter().fold(Vec3::splat(f32::MIN), |a, b| a.max(*b));
        let aspect = (self.camera.viewport.x / self.camera.viewport.y.max(1.0)).clamp(0.3, 3.0);
        let radius = 0.5 * (hi - lo).length() / aspect.min(1.0);
        self.camera
            .frame(0.5 * (lo + hi), radius * if grasp { 0.8 } else { 1.0 });
        self.dirty = true;
    }

    /// Mouse wheel / pinch zoom: `factor` > 1 zooms out.
    pub fn zoom(&mut self, factor: f32) {
        self.camera.zoom(factor);
        self.dirty = true;
    }

    /// A two-finger pan by `delta` pixels.
    pub fn pan(&mut self, delta: Vec2) {
        if delta.is_finite() {
            self.camera.pan(delta);
            self.dirty = true;
        }
    }

    /// Errors of the configuration shown against the targets.
    #[must_use]
    pub fn shown_errors(&self) -> Vec<FingerError> {
        finger_errors(
            &self.model,
            &self.scene.targets(),
            &self.shown_joints(),
            self.params.weight_l,
        )
    }

    /// The frames of the configuration last built.
    #[must_use]
    pub fn frames(&self) -> &TreeFrames {
        &self.frames
    }
}

/// Z–Y–X Euler angles (degrees) of a rotation: `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
#[must_use]
pub fn euler_zyx(r: Mat3) -> (f32, f32, f32) {
    let pitch = (-r.x_axis.z).clamp(-1.0, 1.0).asin();
    let yaw = r.x_axis.y.atan2(r.x_axis.x);
    let roll = r.y_axis.z.atan2(r.z_axis.z);
    (yaw.to_degrees(), pitch.to_degrees(), roll.to_degrees())
}

fn wrap_deg(a: f32) -> f32 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}

/// A scene for any model, reachable by construction as far as positions go: the grasp points
/// are the fingertips of the mid configuration, each on the face of an axis-aligned box whose
/// outward normal is closest to that fingertip's (−z); the box's planes pass through them. Only
/// the normals differ from the mid configuration's, which a warm start from it then fixes when
/// the fingertips' spheres allow.
#[must_use]
pub fn scene_for(model: &HandArm) -> GraspScene {
    let q = model.mid_configuration();
    let tips = model.fingertips(&q);
    let faces: Vec<u8> = tips
        .iter()
        .map(|t| {
            let n = -t.z_axis();
            (0..6u8)
                .max_by(|&a, &b| face_normal(a).dot(n).total_cmp(&face_normal(b).dot(n)))
                .unwrap_or(0)
        })
        .collect();
    let k = tips.len().max(1) as f32;
    let mean = tips.iter().map(|t| t.pos).sum::<Vec3>() / k;
    let spread = tips
        .iter()
        .map(|t| (t.pos - mean).abs())
        .fold(Vec3::ZERO, Vec3::max);
    let mut center = mean;
    let mut half = Vec3::ZERO;
    for axis in 0..3 {
        let on = |face: u8| {
            let v: Vec<f32> = tips
                .iter()
                .zip(&faces)
                .filter(|(_, &f)| f == face)
                .map(|(t, _)| t.pos[axis])
                .collect();
            (!v.is_empty()).then(|| v.iter().sum::<f32>() / v.len() as f32)
        };
        let default_half = (spread[axis] + 25.0).max(30.0);
        let (plus, minus) = (on(axis as u8 * 2), on(axis as u8 * 2 + 1));
        let (c, h) = match (plus, minus) {
            (Some(p), Some(m)) if p - m > 20.0 => (0.5 * (p + m), 0.5 * (p - m)),
            (Some(p), _) => (p - default_half, default_half),
            (None, Some(m)) => (m + default_half, default_half),
            (None, None) => (mean[axis], default_half),
        };
        center[axis] = c;
        half[axis] = h;
    }
    let object = BoxObject {
        center,
        rot: Mat3::IDENTITY,
        half,
    };
    let points = tips
        .iter()
        .zip(&faces)
        .map(|(t, &face)| {
            let (u, v) = face_tangents(face);
            let l = t.pos - center;
            object.clamp_point(
                GraspPoint {
                    face,
                    uv: Vec2::new(u.dot(l), v.dot(l)),
                },
                0.0,
            )
        })
        .collect();
    GraspScene { object, points }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clock() -> f64 {
        0.0
    }

    #[test]
    fn opening_scene_is_solved_and_a_drag_re_converges() {
        let mut d = Demo::preset(&clock);
        let s = d.run().solution.clone().expect("finished");
        assert!(s.found, "opening grasp found");
        assert!(d.at_end());
        d.camera.viewport = Vec2::new(1000.0, 700.0);
        let k = 1;
        let from = d.point_screen(k, Vec2::ZERO).expect("visible");
        let to = d.point_screen(k, Vec2::new(20.0, 10.0)).expect("visible");
        let before = d.scene.object.world_point(&d.scene.points[k]);
        d.pointer_down(from, 0, false);
        assert!(d.dragging());
        for i in 1..=5 {
            let p = from + (to - from) * (i as f32 / 5.0);
            d.pointer_move(p, 0.0);
            d.tick(16.0, &clock);
        }
        d.pointer_up(0.0);
        // Clock never advances: the budget check never stops a step loop early; one tick runs
        // the solve to the end.
        d.budget_ms = f64::INFINITY;
        d.tick(16.0, &clock);
        let after = d.scene.object.world_point(&d.scene.points[k]);
        assert!(
            (after - before).length() > 10.0,
            "target moved {before} → {after}"
        );
        let sol = d.run().solution.clone().expect("finished");
        assert!(sol.found, "re-converged: F = {}", sol.objective);
        assert!(sol.fingers[k].position_mm < 1.0);
    }

    #[test]
    fn a_loaded_model_gets_a_reachable_scene() {
        let mut spec = crate::rx90_mai().to_spec().clone();
        spec.fingers.truncate(3);
        spec.arm[1].a = 600.0;
        let json = serde_json::to_string(&spec).expect("json");
        let mut d = Demo::preset(&clock);
        d.load_model(&json, 0.0).expect("loads");
        assert_eq!(d.scene.points.len(), 3);
        d.budget_ms = f64::INFINITY;
        d.tick(16.0, &clock);
        let s = d.run().solution.clone().expect("finished");
        assert!(
            s.found,
            "F = {} after {} iterations",
            s.objective, s.iterations
        );
    }

    #[test]
    fn dragging_the_box_moves_it_and_turning_turns_it() {
        let mut d = Demo::preset(&clock);
        d.camera.viewport = Vec2::new(1000.0, 700.0);
        d.budget_ms = f64::INFINITY;
        let o = d.scene.object;
        // A spot on the box's front, away from the grasp points.
        let spot = o.center + o.rot * Vec3::new(0.0, -o.half.y, -o.half.z * 0.5);
        let px = d.camera.project(spot).expect("visible");
        let n_before = d.scene.object.center;
        d.pointer_down(px, 0, false);
        d.pointer_move(px + Vec2::new(40.0, 0.0), 0.0);
        d.pointer_up(0.0);
        let moved = d.scene.object.center - n_before;
        assert!(moved.length() > 5.0, "moved by {moved}");
        let t = d.scene.targets();
        assert_eq!(
            d.run().solver.targets(),
            t.as_slice(),
            "re-solving for the new targets"
        );
        let yaw = d.object_pose().yaw;
        let px = d
            .camera
            .project(d.scene.object.center + o.rot * Vec3::new(0.0, -o.half.y, -o.half.z * 0.5));
        d.pointer_down(px.expect("visible"), 0, true);
        d.pointer_move(px.expect("visible") + Vec2::new(25.0, 0.0), 0.0);
        d.pointer_up(0.0);
        assert!((d.object_pose().yaw - yaw).abs() > 5.0);
        d.tick(16.0, &clock);
        assert!(d.run().solution.is_some());
    }

    #[test]
    fn a_grasp_point_dragged_over_an_edge_takes_the_new_face_and_its_normal() {
        let mut d = Demo::preset(&clock);
        d.camera.viewport = Vec2::new(1000.0, 700.0);
        let o = d.scene.object;
        let k = 0;
        let from_face = d.scene.points[k].face;
        // A visible side face: the ray through its centre enters the box through it.
        let (face, px) = (0..6u8)
            .filter(|&f| f != from_face)
            .find_map(|f| {
                let p = GraspPoint {
                    face: f,
                    uv: Vec2::ZERO,
                };
                let px = d.camera.project(o.world_point(&p))?;
                let hit = o.intersect(&d.camera.ray(px))?;
                (hit.point.face == f).then_some((f, px))
            })
            .expect("some other face is visible");
        let start = d.point_screen(k, Vec2::ZERO).expect("visible");
        d.pointer_down(start, 0, false);
        d.pointer_move(start + (px - start) * 0.5, 0.0);
        d.pointer_move(px, 0.0);
        d.pointer_up(0.0);
        let p = d.scene.points[k];
        assert_eq!(p.face, face, "the point is on the face under the pointer");
        let t = d.scene.object.target_frame(&p);
        let n = d.scene.object.rot * face_normal(face);
        assert!(
            (t.z_axis() + n).length() < 1e-5,
            "target z is into the new face"
        );
        assert_eq!(
            d.run().solver.targets()[k],
            t,
            "the solver aims at the new target"
        );
    }

    #[test]
    fn recording_decimates_past_the_cap() {
        let mut r = Recording::new(2, 1);
        for i in 0..(RECORD_CAP as u32 * 3) {
            r.push(i, &[i as f32, 0.0], 1.0, &[]);
        }
        assert!(r.len() <= RECORD_CAP);
        assert!(r.stride >= 2);
        assert_eq!(r.iterations[0], 0);
        assert!(r.iterations.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn euler_round_trip() {
        let p = ObjectPose {
            center: [0.0; 3],
            yaw: 30.0,
            pitch: -20.0,
            roll: 10.0,
        };
        let (y, pi, r) = euler_zyx(p.rotation());
        assert!((y - 30.0).abs() < 1e-3 && (pi + 20.0).abs() < 1e-3 && (r - 10.0).abs() < 1e-3);
    }
}
