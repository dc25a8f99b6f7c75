//! The demo's state as the page reads it (`demo.state()`, `demo.modelInfo()`): plain objects
//! in degrees and millimetres, camelCase, with TypeScript interfaces generated from these
//! structs.

use serde::Serialize;
use tsify::Tsify;

use glam::Vec2;

use super::{now, WebDemo};
use crate::demo::draw::{finger_color, FINGER_COLORS, HIGHLIGHT_COLOR};
use crate::demo::RunKind;
use crate::wasm::options::{status_name, OptionsView, SolveOptions};
use crate::wasm::reports::FingerErrorView;
use crate::IkSolver;

/// A joint moved by the iteration shown, with its objective curve
/// `F(θ) = a cos θ + b sin θ + c` over its range (degrees).
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct MoveView {
    /// Joint-vector index.
    pub joint: u16,
    /// The joint's name.
    pub name: String,
    /// Value before and after the move (degrees).
    pub from_deg: f32,
    /// See `fromDeg`.
    pub to_deg: f32,
    /// Coefficients of the curve in the joint's absolute angle.
    pub a: f32,
    /// See `a`.
    pub b: f32,
    /// See `a`.
    pub c: f32,
    /// The joint's range (degrees).
    pub lo_deg: f32,
    /// See `loDeg`.
    pub hi_deg: f32,
    /// A prismatic joint: the values are in mm and the curve is `a d² + b d + c`.
    pub prismatic: bool,
}

/// A grasp point or a fingertip: where it is and where it shows on the canvas.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
#[tsify(missing_as_null)]
pub struct TargetView {
    /// Position (mm, base frame).
    pub pos: [f32; 3],
    /// Outward normal of the surface (unit).
    pub normal: [f32; 3],
    /// Face of the box (0–5: ±x, ±y, ±z), 0 for fingertips.
    pub face: u8,
    /// Position on the face (mm), zero for fingertips.
    pub uv: [f32; 2],
    /// Position on the canvas (CSS px), `null` when behind the camera.
    pub screen: Option<[f32; 2]>,
}

/// The answer of the finished run.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
#[tsify(missing_as_null)]
pub struct SolutionView {
    /// Whether forward kinematics of the answer meets ε.
    pub found: bool,
    /// What ended the solve: `"converged"`, `"iterations"`, `"time"` or `"unreachable"`.
    pub ended: &'static str,
    /// Why the grasp is unreachable (fingers, distance and bound in mm), when it is.
    pub reason: Option<String>,
    /// Mean objective F of the answer.
    pub objective: f32,
    /// Iterations over all trials.
    pub iterations: u32,
    /// Retrials.
    pub retrials: u32,
    /// Per-finger errors of the answer.
    pub fingers: Vec<FingerErrorView>,
    /// The answer's clearance (mm) when collisions were checked, `null` otherwise.
    pub clearance_mm: Option<f32>,
    /// The link and the obstacle, object or link of the answer's closest pair.
    pub closest: Option<[String; 2]>,
}

/// A box of the scene (the table, the obstacle): centre and half sizes (mm).
#[derive(Clone, Copy, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct BoxView {
    /// Centre (mm).
    pub center: [f32; 3],
    /// Half sizes (mm).
    pub half: [f32; 3],
}

/// Why a drag's answer is held back ([`crate::demo::Held`]).
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct HeldView {
    /// The joint that would turn the most.
    pub joint: String,
    /// By how much (degrees).
    pub turn_deg: f32,
}

/// Collisions of the configuration shown, and the scene around the grasp.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
#[tsify(missing_as_null)]
pub struct CollisionView {
    /// Whether solves avoid collisions (the fast solver) or are judged by them.
    pub enabled: bool,
    /// Whether the collision geometry is drawn instead of the links.
    pub show_geometry: bool,
    /// The smallest signed distance of the configuration shown over every checked pair
    /// (mm; negative = penetrating), `null` when nothing is checked.
    pub clearance_mm: Option<f32>,
    /// The two names of that pair.
    pub closest: Option<[String; 2]>,
    /// Links closer to something than the allowed penetration (drawn red).
    pub colliding: Vec<String>,
    /// The allowed penetration (mm): a link is in collision past it.
    pub penetration_mm: f32,
    /// The table the box stands on.
    pub table: BoxView,
    /// The obstacle.
    pub obstacle: BoxView,
    /// Where the obstacle's top centre shows on the canvas (CSS px).
    pub obstacle_screen: Option<[f32; 2]>,
    /// Why an imported robot's opening grasp may collide (no clear box was found for it).
    pub note: Option<String>,
}

/// Everything the panel shows, and what the tests read (`window.graspik.state()`).
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
#[tsify(missing_as_null)]
pub struct DemoState {
    /// `WebGPU` or `WebGL2`.
    pub backend: String,
    /// The adapter's name and backend.
    pub adapter: String,
    /// Whether the adapter is a software rasteriser.
    pub software: bool,
    /// MSAA samples.
    pub samples: u32,
    /// The canvas's texture format.
    pub format: String,
    /// Where the current run stands.
    #[tsify(type = "SolveStatus")]
    pub status: &'static str,
    /// How the run started.
    #[tsify(type = "\"scratch\" | \"warm\"")]
    pub kind: &'static str,
    /// The method of the run.
    #[tsify(type = "SolverMethod")]
    pub method: &'static str,
    /// The method of solves from scratch (the selector) and of drags.
    #[tsify(type = "SolverMethod")]
    pub scratch_method: &'static str,
    /// See `scratchMethod`.
    #[tsify(type = "SolverMethod")]
    pub drag_method: &'static str,
    /// Iterations of the run so far.
    pub iterations: u32,
    /// The most iterations the run's method runs (its own I_max: the paper's is the
    /// option, DLS's and the fast solver's their defaults).
    pub run_max_iterations: u32,
    /// A drag's answer held back because it jumped to another branch: the page shows the
    /// configuration the solve started from until the pointer is released.
    pub held: Option<HeldView>,
    /// The largest turn of a joint between two drag samples before the answer is held (°).
    pub max_drag_jump_deg: f32,
    /// Retrials of the run so far.
    pub retrials: u32,
    /// Mean objective F of the solver's current configuration.
    pub objective: f32,
    /// Solver time of the run (ms).
    pub compute_ms: f64,
    /// Page time of the run (ms).
    pub wall_ms: f64,
    /// The answer, once the run has finished.
    pub solution: Option<SolutionView>,
    /// Recorded frame shown.
    pub frame: usize,
    /// Recorded frames.
    pub frames: usize,
    /// Iterations per recorded frame (1 until the recording is decimated).
    pub stride: u32,
    /// Iteration of the frame shown.
    pub shown_iteration: u32,
    /// F of the frame shown.
    pub shown_objective: f32,
    /// Whether the answer of a finished run is shown.
    pub at_end: bool,
    /// Whether playback advances.
    pub playing: bool,
    /// Iterations shown per second, `null` = live.
    pub speed: Option<f64>,
    /// Iterations shown per second now: `speed`, or faster so that the replay lasts at most
    /// `maxReplayS` seconds; `null` = live.
    pub replay_speed: Option<f64>,
    /// The longest a replay lasts (s).
    pub max_replay_s: f64,
    /// The joints shown (degrees).
    pub joints_deg: Vec<f32>,
    /// The joints moved by the iteration shown: the arm's first, then each finger's.
    pub moves: Vec<MoveView>,
    /// Per-finger errors of the configuration shown.
    pub errors: Vec<FingerErrorView>,
    /// Collisions of the configuration shown and the scene around the grasp.
    pub collision: CollisionView,
    /// The grasp points.
    pub targets: Vec<TargetView>,
    /// The fingertips of the configuration shown.
    pub tips: Vec<TargetView>,
    /// Canvas positions (CSS px) of the arm's frames and long links' midpoints.
    pub arm_screen: Vec<[f32; 2]>,
    /// The options of the next solve.
    pub options: OptionsView,
    /// The box's pose (centre mm, Z–Y–X angles degrees).
    pub object: ObjectPoseView,
    /// The box's half sizes (mm).
    pub half: [f32; 3],
    /// Whether a drag is in progress.
    pub dragging: bool,
    /// The orbit camera.
    pub camera: CameraView,
    /// Frames drawn per second.
    pub fps: f64,
    /// Time to draw a frame (ms, smoothed).
    pub render_ms: f64,
    /// The canvas's size (CSS px).
    pub viewport: [f32; 2],
}

/// The box's pose as the panel edits it.
#[derive(Clone, Copy, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct ObjectPoseView {
    /// Centre (mm).
    pub center: [f32; 3],
    /// Yaw about z (degrees).
    pub yaw: f32,
    /// Pitch about y (degrees).
    pub pitch: f32,
    /// Roll about x (degrees).
    pub roll: f32,
}

/// The orbit camera.
#[derive(Clone, Copy, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct CameraView {
    /// The point it orbits (mm).
    pub target: [f32; 3],
    /// Distance from it (mm).
    pub distance: f32,
    /// Yaw (degrees).
    pub yaw_deg: f32,
    /// Pitch (degrees).
    pub pitch_deg: f32,
    /// Vertical field of view (degrees).
    pub fov_y_deg: f32,
}

/// The model's joints, limits and colours, for the panel.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct ModelInfo {
    /// Display name.
    pub name: String,
    /// Number of joints.
    pub dof: usize,
    /// Number of arm joints.
    pub arm_dof: usize,
    /// Index of each finger's first joint.
    pub finger_starts: Vec<usize>,
    /// Joint names in joint-vector order.
    pub joint_names: Vec<String>,
    /// `[min, max]` of every joint (degrees; mm for a prismatic joint).
    pub limits_deg: Vec<[f32; 2]>,
    /// Whether each joint is prismatic (values in mm).
    pub prismatic: Vec<bool>,
    /// The fingertip links of an imported model (empty names otherwise).
    pub tips: Vec<String>,
    /// The fingers' colours (CSS hex).
    pub finger_colors: Vec<String>,
    /// Colour of the joints moved by the iteration shown.
    pub highlight_color: String,
}

fn hex(c: u32) -> String {
    format!("#{c:06x}")
}

fn screen(v: Option<Vec2>) -> Option<[f32; 2]> {
    v.filter(|p| p.is_finite()).map(|p| p.to_array())
}

impl WebDemo {
    /// Everything the panel shows, read off the demo, the renderer and the camera.
    pub(super) fn demo_state(&self) -> DemoState {
        let d = &self.demo;
        let run = d.run();
        let model = d.model();
        let frame = d.shown_frame();
        let rec = &run.recording;
        let moves = if frame == 0 {
            Vec::new()
        } else {
            rec.frame_moves(frame)
                .iter()
                .map(|m| {
                    let j = usize::from(m.joint);
                    let (lo, hi) = model.limits(j);
                    MoveView {
                        joint: m.joint,
                        name: model.joint_name(j),
                        from_deg: model.to_unit(j, m.from),
                        to_deg: model.to_unit(j, m.to),
                        a: m.a,
                        b: m.b,
                        c: m.c,
                        lo_deg: model.to_unit(j, lo),
                        hi_deg: model.to_unit(j, hi),
                        prismatic: m.quadratic,
                    }
                })
                .collect()
        };
        let cam = &d.camera;
        let targets = d
            .scene
            .points
            .iter()
            .map(|p| {
                let w = d.scene.object.world_point(p);
                TargetView {
                    pos: w.to_array(),
                    normal: d.scene.object.world_normal(p).to_array(),
                    face: p.face,
                    uv: p.uv.to_array(),
                    screen: screen(cam.project(w)),
                }
            })
            .collect();
        let frames = d.frames();
        let tips = (0..model.finger_count())
            .filter(|&k| k < frames.fingers.len())
            .map(|k| {
                let t = frames.tip(k);
                TargetView {
                    pos: t.pos.to_array(),
                    normal: (-t.z_axis()).to_array(),
                    face: 0,
                    uv: [0.0, 0.0],
                    screen: screen(cam.project(t.pos)),
                }
            })
            .collect();
        let mut arm_screen: Vec<[f32; 2]> = frames
            .arm
            .iter()
            .skip(1)
            .filter_map(|f| screen(cam.project(f.pos)))
            .collect();
        for w in frames.arm.windows(2) {
            if (w[1].pos - w[0].pos).length() > 50.0 {
                if let Some(s) = screen(cam.project(0.5 * (w[0].pos + w[1].pos))) {
                    arm_screen.push(s);
                }
            }
        }
        let solution = run.solution.as_ref().map(|s| SolutionView {
            found: s.found,
            objective: s.objective,
            iterations: s.iterations,
            retrials: s.retrials,
            fingers: s.fingers.iter().map(FingerErrorView::from).collect(),
            ended: s.ended.name(),
            reason: s.ended.reason().map(str::to_string),
            clearance_mm: s.clearance_mm,
            closest: s.closest.clone(),
        });
        let contacts = d.contacts();
        let world = &d.world;
        let box_view = |b: &crate::demo::scene::BoxObject| BoxView {
            center: b.center.to_array(),
            half: b.half.to_array(),
        };
        let collision = CollisionView {
            enabled: world.collisions,
            show_geometry: world.show_geometry,
            clearance_mm: contacts
                .clearance_mm
                .is_finite()
                .then_some(contacts.clearance_mm),
            closest: contacts.closest.clone(),
            colliding: contacts.colliding_links.clone(),
            penetration_mm: world.collider().tolerances().penetration_mm,
            table: box_view(&world.table),
            obstacle: box_view(&world.obstacle),
            obstacle_screen: screen(
                cam.project(world.obstacle.center + glam::Vec3::Z * world.obstacle.half.z),
            ),
            note: d.opening_note.clone(),
        };
        let t = now();
        let pose = d.object_pose();
        let state = DemoState {
            backend: self.backend.clone(),
            adapter: self.adapter.clone(),
            software: self.software,
            samples: self.gpu.renderer.sample_count(),
            format: format!("{:?}", self.gpu.config.format),
            status: status_name(run.solver.status()),
            kind: match run.kind {
                RunKind::Scratch => "scratch",
                RunKind::Warm => "warm",
            },
            method: run.method.name(),
            scratch_method: d.method.name(),
            drag_method: d.drag_method.name(),
            iterations: run.solver.iterations(),
            run_max_iterations: run.max_iterations,
            held: run.held.map(|h| HeldView {
                joint: d.model().joint_name(h.joint),
                turn_deg: h.turn.to_degrees(),
            }),
            max_drag_jump_deg: d.max_drag_jump_deg,
            retrials: run.solver.retrials(),
            objective: run.solver.objective(),
            compute_ms: run.compute_ms,
            wall_ms: run.finished_at.unwrap_or(t) - run.started_at,
            solution,
            frame,
            frames: rec.len(),
            stride: rec.stride,
            shown_iteration: rec.iterations[frame],
            shown_objective: rec.objective[frame],
            at_end: d.at_end(),
            playing: d.playing,
            speed: d.speed.is_finite().then_some(d.speed),
            replay_speed: d.replay_speed().is_finite().then_some(d.replay_speed()),
            max_replay_s: crate::demo::MAX_REPLAY_S,
            joints_deg: d.model().to_units(&d.shown_joints()),
            moves,
            errors: d.shown_errors().iter().map(FingerErrorView::from).collect(),
            collision,
            targets,
            tips,
            arm_screen,
            options: SolveOptions::from_params(&d.params()).view(),
            object: ObjectPoseView {
                center: pose.center,
                yaw: pose.yaw,
                pitch: pose.pitch,
                roll: pose.roll,
            },
            half: d.scene.object.half.to_array(),
            dragging: d.dragging(),
            camera: CameraView {
                target: cam.target.to_array(),
                distance: cam.distance,
                yaw_deg: cam.yaw.to_degrees(),
                pitch_deg: cam.pitch.to_degrees(),
                fov_y_deg: cam.fov_y.to_degrees(),
            },
            fps: self.fps,
            render_ms: self.render_ms,
            viewport: cam.viewport.to_array(),
        };
        state
    }

    /// The model's joints, limits and colours.
    pub(super) fn info(&self) -> ModelInfo {
        let m = self.demo.model();
        let view = ModelInfo {
            name: m.name().to_string(),
            dof: m.dof(),
            arm_dof: m.arm_dof(),
            finger_starts: (0..m.finger_count()).map(|k| m.finger_start(k)).collect(),
            joint_names: (0..m.dof()).map(|i| m.joint_name(i)).collect(),
            limits_deg: (0..m.dof())
                .map(|i| {
                    let (lo, hi) = m.limits(i);
                    [m.to_unit(i, lo), m.to_unit(i, hi)]
                })
                .collect(),
            prismatic: (0..m.dof())
                .map(|i| m.kind(i) == crate::kinematics::JointKind::Prismatic)
                .collect(),
            tips: m.fingers().iter().map(|f| f.tip.clone()).collect(),
            finger_colors: (0..m.finger_count().max(FINGER_COLORS.len()))
                .map(|k| hex(finger_color(k)))
                .collect(),
            highlight_color: hex(HIGHLIGHT_COLOR),
        };
        view
    }
}

/// One method's convergence on the current grasp, for the overlay.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct MethodCurveView {
    /// The method.
    #[tsify(type = "SolverMethod")]
    pub method: &'static str,
    /// Iterations, from 0.
    pub iterations: Vec<u32>,
    /// F after each.
    pub objective: Vec<f32>,
    /// Whether it found the grasp.
    pub found: bool,
    /// Solver time (ms).
    pub ms: f64,
}

/// The overlay's curves, one per method.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(transparent)]
pub struct MethodCurves(pub Vec<MethodCurveView>);
