//! The browser demo (feature `viewer`, wasm32 only): a canvas surface (WebGPU where the
//! browser has it, WebGL2 otherwise), and the `Demo` type the page drives: it forwards DOM
//! events to the GPU-free [`crate::demo::Demo`], steps the solver a time budget per animation
//! frame and draws with [`crate::render::Renderer`]. Its state reaches the page as typed
//! objects ([`DemoState`], [`ModelInfo`]), degrees and millimetres.
//!
//! Nothing here panics on input from the page: every fallible call returns a `JsError` that
//! says what failed and where; a panic hook logs anything unexpected to the console.

use glam::{Vec2, Vec3};
use serde::Serialize;
use tsify::{Ts, Tsify};
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

use super::bindings::{status_name, FingerErrorView, OptionsView, SolveOptions};
use crate::demo::draw::{finger_color, DrawList, FINGER_COLORS, HIGHLIGHT_COLOR};
use crate::demo::scene::GraspPoint;
use crate::demo::{Demo, ObjectPose, RunKind};
use crate::render::gpu::pick_sample_count;
use crate::render::Renderer;
use crate::{IkSolver, Method};

fn now() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(0.0, |p| p.now())
}

fn js_err(at: &str, e: impl std::fmt::Display) -> JsError {
    JsError::new(&format!("graspik {at}: {e}"))
}

/// Installs the panic hook (once): panics are logged with their message and location.
fn install_panic_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        std::panic::set_hook(Box::new(|info| {
            web_sys::console::error_1(&JsValue::from_str(&format!("graspik panicked: {info}")));
        }));
    });
}

struct Gpu {
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
}

/// The demo app the page drives (`Demo` in JavaScript).
#[wasm_bindgen(js_name = Demo)]
pub struct WebDemo {
    gpu: Gpu,
    canvas: HtmlCanvasElement,
    demo: Demo,
    list: DrawList,
    backend: String,
    adapter: String,
    software: bool,
    last_frame: Option<f64>,
    fps_window: (f64, u32),
    fps: f64,
    render_ms: f64,
}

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
pub struct SolutionView {
    /// Whether forward kinematics of the answer meets ε.
    pub found: bool,
    /// Mean objective F of the answer.
    pub objective: f32,
    /// Iterations over all trials.
    pub iterations: u32,
    /// Retrials.
    pub retrials: u32,
    /// Per-finger errors of the answer.
    pub fingers: Vec<FingerErrorView>,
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
    /// Iterations of the run so far.
    pub iterations: u32,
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
    /// The joints shown (degrees).
    pub joints_deg: Vec<f32>,
    /// The joints moved by the iteration shown: the arm's first, then each finger's.
    pub moves: Vec<MoveView>,
    /// Per-finger errors of the configuration shown.
    pub errors: Vec<FingerErrorView>,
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
    /// `[min, max]` of every joint (degrees).
    pub limits_deg: Vec<[f32; 2]>,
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
    fn configure(&mut self) {
        self.gpu
            .surface
            .configure(&self.gpu.device, &self.gpu.config);
        self.gpu
            .renderer
            .resize(self.gpu.config.width, self.gpu.config.height);
    }

    fn draw(&mut self) -> Result<(), JsError> {
        let t0 = now();
        self.demo.build(&mut self.list);
        let frame = match self.gpu.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.configure();
                self.demo.dirty = true;
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                self.demo.dirty = true;
                return Ok(());
            }
            #[allow(unreachable_patterns)]
            other => {
                return Err(js_err(
                    "frame",
                    format!("the canvas gave no texture ({other:?})"),
                ));
            }
        };
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        self.gpu.renderer.floor_z = self.demo.floor_z();
        self.gpu.renderer.floor_fade = (
            (-self.demo.floor_z() * 6.0).max(2500.0),
            [self.demo.camera.target.x, self.demo.camera.target.y],
        );
        self.gpu
            .renderer
            .render(&view, &self.list, &self.demo.camera);
        self.gpu.queue.present(frame);
        let dt = now() - t0;
        self.render_ms = if self.render_ms == 0.0 {
            dt
        } else {
            self.render_ms * 0.9 + dt * 0.1
        };
        self.fps_window.1 += 1;
        Ok(())
    }
}

#[wasm_bindgen(js_class = Demo)]
impl WebDemo {
    /// Sets up the GPU on `canvas` and solves the opening grasp. `backend`: `"webgpu"`,
    /// `"webgl"` or `"auto"` (WebGPU when the browser has a working adapter, else WebGL2).
    pub async fn create(canvas: HtmlCanvasElement, backend: String) -> Result<WebDemo, JsError> {
        install_panic_hook();
        let want_webgpu = backend != "webgl";
        let want_gl = backend != "webgpu";
        let mut chosen: Option<(wgpu::Surface<'static>, wgpu::Adapter, &'static str)> = None;
        let mut notes = Vec::new();
        if want_webgpu {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
            desc.backends = wgpu::Backends::BROWSER_WEBGPU;
            let instance = wgpu::util::new_instance_with_webgpu_detection(desc).await;
            if wgpu::util::is_browser_webgpu_supported().await {
                // The adapter first: a canvas that gave a WebGPU context can't give WebGL2 after.
                match instance
                    .request_adapter(&wgpu::RequestAdapterOptions::default())
                    .await
                {
                    Ok(adapter) => {
                        let surface = instance
                            .create_surface(wgpu::SurfaceTarget::Canvas(canvas.clone()))
                            .map_err(|e| js_err("create (WebGPU surface)", e))?;
                        chosen = Some((surface, adapter, "WebGPU"));
                    }
                    Err(e) => notes.push(format!("WebGPU adapter: {e}")),
                }
            } else {
                notes.push("WebGPU: navigator.gpu is missing".to_string());
            }
        }
        if chosen.is_none() && want_gl {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
            desc.backends = wgpu::Backends::GL;
            let instance = wgpu::Instance::new(desc);
            let surface = instance
                .create_surface(wgpu::SurfaceTarget::Canvas(canvas.clone()))
                .map_err(|e| js_err("create (WebGL2 surface)", e))?;
            let adapter = instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    compatible_surface: Some(&surface),
                    ..Default::default()
                })
                .await
                .map_err(|e| js_err("create (WebGL2 adapter)", e))?;
            chosen = Some((surface, adapter, "WebGL2"));
        }
        let Some((surface, adapter, name)) = chosen else {
            return Err(js_err(
                "create",
                format!(
                    "no GPU backend available ({}; asked for '{backend}')",
                    notes.join("; ")
                ),
            ));
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("graspik"),
                required_features: wgpu::Features::empty(),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                    .using_resolution(adapter.limits()),
                ..Default::default()
            })
            .await
            .map_err(|e| js_err("create (device)", e))?;
        let caps = surface.get_capabilities(&adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(wgpu::TextureFormat::is_srgb)
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| js_err("create", "the canvas surface offers no texture format"))?;
        let width = canvas.width().max(1);
        let height = canvas.height().max(1);
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width,
            height,
            present_mode: wgpu::PresentMode::Fifo,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&device, &config);
        let info = adapter.get_info();
        // Software rasterisers (SwiftShader, llvmpipe) pay dearly for MSAA: draw single-sampled.
        let software = info.device_type == wgpu::DeviceType::Cpu
            || ["swiftshader", "llvmpipe", "software"]
                .iter()
                .any(|n| info.name.to_lowercase().contains(n));
        let samples = if software {
            1
        } else {
            pick_sample_count(&adapter, format)
        };
        let renderer = Renderer::new(&device, &queue, format, samples, width, height);
        let mut demo = Demo::preset(&now);
        demo.camera.viewport = Vec2::new(width as f32, height as f32);
        Ok(WebDemo {
            gpu: Gpu {
                surface,
                device,
                queue,
                config,
                renderer,
            },
            canvas,
            demo,
            list: DrawList::default(),
            backend: name.to_string(),
            adapter: format!("{} ({:?})", info.name, info.backend),
            software,
            last_frame: None,
            fps_window: (now(), 0),
            fps: 0.0,
            render_ms: 0.0,
        })
    }

    /// The backend in use: `"WebGPU"` or `"WebGL2"`.
    #[must_use]
    pub fn backend(&self) -> String {
        self.backend.clone()
    }

    /// Resizes the drawing buffer to `css_width × css_height` CSS pixels at `dpr` device pixels
    /// each (the camera works in CSS pixels, like the pointer events).
    pub fn resize(&mut self, css_width: f32, css_height: f32, dpr: f32) {
        if !(css_width.is_finite() && css_height.is_finite() && dpr.is_finite()) {
            return;
        }
        let dpr = dpr.clamp(0.5, 3.0);
        let max = self.gpu.device.limits().max_texture_dimension_2d;
        let w = ((css_width * dpr).round() as u32).clamp(1, max);
        let h = ((css_height * dpr).round() as u32).clamp(1, max);
        self.demo.camera.viewport = Vec2::new(css_width.max(1.0), css_height.max(1.0));
        if (w, h) != (self.gpu.config.width, self.gpu.config.height) {
            self.canvas.set_width(w);
            self.canvas.set_height(h);
            self.gpu.config.width = w;
            self.gpu.config.height = h;
            self.configure();
        }
        self.demo.dirty = true;
    }

    /// One animation frame at page time `now_ms`: steps the solver within the budget, advances
    /// playback and draws when something changed. Returns whether it drew.
    pub fn frame(&mut self, now_ms: f64) -> Result<bool, JsError> {
        let dt = self.last_frame.map_or(16.0, |t| now_ms - t);
        self.last_frame = Some(now_ms);
        let changed = self.demo.tick(dt, &now);
        if now_ms - self.fps_window.0 >= 1000.0 {
            self.fps = f64::from(self.fps_window.1) * 1000.0 / (now_ms - self.fps_window.0);
            self.fps_window = (now_ms, 0);
        }
        if changed {
            self.draw()?;
        }
        Ok(changed)
    }

    /// Forces a redraw on the next frame.
    pub fn invalidate(&mut self) {
        self.demo.dirty = true;
    }

    /// Pointer pressed at CSS pixel (`x`, `y`) of the canvas.
    #[wasm_bindgen(js_name = pointerDown)]
    pub fn pointer_down(&mut self, x: f32, y: f32, button: i32, shift: bool) {
        let p = Vec2::new(x, y);
        if p.is_finite() {
            self.demo.pointer_down(p, button, shift);
        }
    }

    /// Pointer moved; returns the CSS cursor to show.
    #[wasm_bindgen(js_name = pointerMove)]
    pub fn pointer_move(&mut self, x: f32, y: f32) -> String {
        self.demo.pointer_move(Vec2::new(x, y), now()).to_string()
    }

    /// Pointer released.
    #[wasm_bindgen(js_name = pointerUp)]
    pub fn pointer_up(&mut self) {
        self.demo.pointer_up(now());
    }

    /// Zoom by `factor` (> 1 zooms out).
    pub fn zoom(&mut self, factor: f32) {
        self.demo.zoom(factor);
    }

    /// Frames the grasp (`true`) or the whole robot (`false`).
    pub fn focus(&mut self, grasp: bool) {
        self.demo.focus(grasp);
    }

    /// Pan by a drag of (`dx`, `dy`) pixels.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        self.demo.pan(Vec2::new(dx, dy));
    }

    /// Everything the panel shows.
    pub fn state(&self) -> Result<Ts<DemoState>, JsError> {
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
                    let (lo, hi) = model.limits(usize::from(m.joint));
                    MoveView {
                        joint: m.joint,
                        name: model.joint_name(usize::from(m.joint)),
                        from_deg: m.from.to_degrees(),
                        to_deg: m.to.to_degrees(),
                        a: m.a,
                        b: m.b,
                        c: m.c,
                        lo_deg: lo.to_degrees(),
                        hi_deg: hi.to_degrees(),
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
        });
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
            iterations: run.solver.iterations(),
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
            joints_deg: crate::to_degrees(&d.shown_joints()),
            moves,
            errors: d.shown_errors().iter().map(FingerErrorView::from).collect(),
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
        Ok(state.into_ts()?)
    }

    /// The model's joints, limits and colours.
    #[wasm_bindgen(js_name = modelInfo)]
    pub fn model_info(&self) -> Result<Ts<ModelInfo>, JsError> {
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
                    [lo.to_degrees(), hi.to_degrees()]
                })
                .collect(),
            finger_colors: (0..m.finger_count().max(FINGER_COLORS.len()))
                .map(|k| hex(finger_color(k)))
                .collect(),
            highlight_color: hex(HIGHLIGHT_COLOR),
        };
        Ok(view.into_ts()?)
    }

    /// The model file (JSON text, mm and degrees), for editing.
    #[wasm_bindgen(js_name = modelJson)]
    pub fn model_json(&self) -> String {
        self.demo.model().to_json()
    }

    /// F of every recorded frame of the current run.
    #[wasm_bindgen(js_name = historyObjective)]
    pub fn history_objective(&self) -> Vec<f32> {
        self.demo.run().recording.objective.clone()
    }

    /// Iteration number of every recorded frame.
    #[wasm_bindgen(js_name = historyIterations)]
    pub fn history_iterations(&self) -> Vec<u32> {
        self.demo.run().recording.iterations.clone()
    }

    /// Iterations that ended with a retrial.
    pub fn retrials(&self) -> Vec<u32> {
        self.demo.run().recording.retrials.clone()
    }

    /// The options of the next solve (a copy: change it and pass it to `setOptions`).
    pub fn options(&self) -> SolveOptions {
        SolveOptions::from_params(&self.demo.params())
    }

    /// Sets the options (checked when they were set) and re-solves from scratch. The teaching
    /// view animates the paper's method: `method` must be `"paper"`.
    #[wasm_bindgen(js_name = setOptions)]
    pub fn set_options(&mut self, options: &SolveOptions) -> Result<(), JsError> {
        if options.config().method() != Method::Paper {
            return Err(js_err(
                "setOptions",
                "the demo animates the paper's method: options.method must be \"paper\"",
            ));
        }
        self.demo
            .set_params(options.paper_params(), now())
            .map_err(|e| js_err("setOptions", e))
    }

    /// Sets the object's pose (centre mm, yaw/pitch/roll degrees); re-solves warm.
    #[wasm_bindgen(js_name = setObjectPose)]
    pub fn set_object_pose(
        &mut self,
        x: f32,
        y: f32,
        z: f32,
        yaw: f32,
        pitch: f32,
        roll: f32,
    ) -> Result<(), JsError> {
        let pose = ObjectPose {
            center: [x, y, z],
            yaw,
            pitch,
            roll,
        };
        self.demo
            .set_object_pose(pose, now())
            .map_err(|e| js_err("setObjectPose", e))
    }

    /// Puts grasp point `k` on `face` (0..6: ±x, ±y, ±z of the box) at (`u`, `v`) mm.
    #[wasm_bindgen(js_name = setPoint)]
    pub fn set_point(&mut self, k: usize, face: u8, u: f32, v: f32) -> Result<(), JsError> {
        self.demo
            .set_point(
                k,
                GraspPoint {
                    face,
                    uv: Vec2::new(u, v),
                },
                now(),
            )
            .map_err(|e| js_err("setPoint", e))
    }

    /// Solves the current grasp from the start sequence.
    #[wasm_bindgen(js_name = solveFromScratch)]
    pub fn solve_from_scratch(&mut self) -> Result<(), JsError> {
        self.demo
            .solve(RunKind::Scratch, now())
            .map_err(|e| js_err("solveFromScratch", e))
    }

    /// Solves the current grasp warm-started from the configuration the solver holds.
    #[wasm_bindgen(js_name = solveWarm)]
    pub fn solve_warm(&mut self) -> Result<(), JsError> {
        self.demo
            .solve(RunKind::Warm, now())
            .map_err(|e| js_err("solveWarm", e))
    }

    /// Back to the opening scene, solved from scratch.
    #[wasm_bindgen(js_name = resetScene)]
    pub fn reset_scene(&mut self) -> Result<(), JsError> {
        self.demo
            .reset_scene(now())
            .map_err(|e| js_err("resetScene", e))
    }

    /// Loads a model from JSON (mm, degrees); errors name the field.
    #[wasm_bindgen(js_name = loadModel)]
    pub fn load_model(&mut self, json: &str) -> Result<(), JsError> {
        self.demo
            .load_model(json, now())
            .map_err(|e| js_err("loadModel", e))
    }

    /// Plays the recording.
    pub fn play(&mut self) {
        if self.demo.at_end() {
            self.demo.seek(0.0);
        }
        self.demo.playing = true;
        self.demo.dirty = true;
    }

    /// Pauses playback.
    pub fn pause(&mut self) {
        self.demo.playing = false;
    }

    /// Iterations per second shown; 0, negative or non-finite = live (follow the solver).
    #[wasm_bindgen(js_name = setSpeed)]
    pub fn set_speed(&mut self, its_per_s: f64) {
        self.demo.speed = if its_per_s.is_finite() && its_per_s > 0.0 {
            its_per_s
        } else {
            f64::INFINITY
        };
        self.demo.dirty = true;
    }

    /// Shows recorded frame `frame` (paused).
    pub fn seek(&mut self, frame: f64) {
        self.demo.seek(frame);
    }

    /// Steps playback by `delta` recorded frames (paused).
    #[wasm_bindgen(js_name = stepFrames)]
    pub fn step_frames(&mut self, delta: i32) {
        self.demo.step_frames(delta);
    }

    /// Solver time budget per animation frame (ms, 1–100).
    #[wasm_bindgen(js_name = setBudget)]
    pub fn set_budget(&mut self, ms: f64) {
        if ms.is_finite() {
            self.demo.budget_ms = ms.clamp(1.0, 100.0);
        }
    }

    /// Screen position (CSS px) of grasp point `k` moved by (`du`, `dv`) mm on its face.
    #[wasm_bindgen(js_name = pointScreen)]
    pub fn point_screen(&self, k: usize, du: f32, dv: f32) -> Option<Vec<f32>> {
        self.demo
            .point_screen(k, Vec2::new(du, dv))
            .filter(|p| p.is_finite())
            .map(|p| p.to_array().to_vec())
    }

    /// Screen position (CSS px) of a base-frame point (mm).
    pub fn project(&self, x: f32, y: f32, z: f32) -> Option<Vec<f32>> {
        self.demo
            .camera
            .project(Vec3::new(x, y, z))
            .filter(|p| p.is_finite())
            .map(|p| p.to_array().to_vec())
    }
}
