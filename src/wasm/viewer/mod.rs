//! The browser demo (feature `viewer`, wasm32 only): a canvas surface (WebGPU where the
//! browser has it, WebGL2 otherwise), and the `Demo` type the page drives: it forwards DOM
//! events to the GPU-free [`crate::demo::Demo`], steps the solver a time budget per animation
//! frame and draws with [`crate::render::Renderer`]. Its state reaches the page as typed
//! objects ([`DemoState`], [`ModelInfo`]), degrees and millimetres.
//!
//! Nothing here panics on input from the page: every fallible call returns a `JsError` that
//! says what failed and where; a panic hook logs anything unexpected to the console.

use glam::{Vec2, Vec3};
use tsify::{Ts, Tsify};
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

mod heat;
mod state;
mod steps;

pub use heat::ReachRequestView;
pub use state::{
    CameraView, DemoState, MethodCurveView, MethodCurves, ModelInfo, MoveView, ObjectPoseView,
    SolutionView, TargetView,
};

use super::import::UrdfImportOptions;
use super::options::{SolveOptions, SolverMethod};
use crate::demo::draw::DrawList;
use crate::demo::scene::GraspPoint;
use crate::demo::{Demo, ObjectPose, RunKind};
use crate::render::gpu::pick_sample_count;
use crate::render::Renderer;
use crate::Method;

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
    /// The sweep asked for by the last `reachRequest`, painted by `paintMap`.
    reach: Option<crate::demo::heat::ReachRequest>,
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
        self.gpu.renderer.sync_meshes(&self.demo.meshes);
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
            reach: None,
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
        Ok(self.demo_state().into_ts()?)
    }

    /// The model's joints, limits and colours.
    #[wasm_bindgen(js_name = modelInfo)]
    pub fn model_info(&self) -> Result<Ts<ModelInfo>, JsError> {
        Ok(self.info().into_ts()?)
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

    /// The method of solves from scratch (`"paper"` by default: the teaching view) or of the
    /// warm solves of drags and object moves (`"fast"` by default), then solves again.
    #[wasm_bindgen(js_name = setMethod)]
    pub fn set_method(&mut self, method: SolverMethod, for_drags: bool) -> Result<(), JsError> {
        if method == SolverMethod::__Invalid {
            return Err(js_err(
                "setMethod",
                "method must be \"fast\", \"paper\" or \"dls\"",
            ));
        }
        let kind = if for_drags {
            self.demo.drag_method = method.into();
            RunKind::Warm
        } else {
            self.demo.method = method.into();
            RunKind::Scratch
        };
        self.demo
            .solve(kind, now())
            .map_err(|e| js_err("setMethod", e))
    }

    /// Every method on the current grasp from the default start: F at each iteration, for the
    /// overlay of linear against quadratic convergence.
    #[wasm_bindgen(js_name = compareMethods)]
    pub fn compare_methods(&self) -> Result<Ts<MethodCurves>, JsError> {
        let curves = self
            .demo
            .compare(&now)
            .map_err(|e| js_err("compareMethods", e))?;
        Ok(MethodCurves(
            curves
                .into_iter()
                .map(|c| MethodCurveView {
                    method: c.method.name(),
                    found: c.solution.as_ref().is_some_and(|s| s.found),
                    iterations: c.iterations,
                    objective: c.objective,
                    ms: c.ms,
                })
                .collect(),
        )
        .into_ts()?)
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

    /// Turns collision-aware solving on or off (the grasp shown is solved again, warm).
    #[wasm_bindgen(js_name = setCollisions)]
    pub fn set_collisions(&mut self, on: bool) -> Result<(), JsError> {
        self.demo
            .set_collisions(on, now())
            .map_err(|e| js_err("setCollisions", e))
    }

    /// Draws the collision geometry instead of the robot's links, or not.
    #[wasm_bindgen(js_name = setShowGeometry)]
    pub fn set_show_geometry(&mut self, on: bool) {
        self.demo.set_show_geometry(on);
    }

    /// Moves the obstacle to (`x`, `y`) mm on the table; with collisions on, solves again.
    #[wasm_bindgen(js_name = moveObstacle)]
    pub fn move_obstacle(&mut self, x: f32, y: f32) -> Result<(), JsError> {
        self.demo
            .move_obstacle(x, y, now())
            .map_err(|e| js_err("moveObstacle", e))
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

    /// Imports a URDF robot (options as `Model.fromUrdf`: tips, root, continuousRangeDeg,
    /// contactSpheres, attach) and solves for a box near its fingertips; errors name the
    /// element. Meshes added with `addMesh` are drawn at its links.
    #[wasm_bindgen(js_name = loadUrdf)]
    pub fn load_urdf(
        &mut self,
        text: &str,
        options: Option<Ts<UrdfImportOptions>>,
    ) -> Result<(), JsError> {
        let options = UrdfImportOptions::from_js(options, "loadUrdf")?;
        let model = options.import(text).map_err(|e| js_err("loadUrdf", e))?;
        self.demo
            .set_model(model, now())
            .map_err(|e| js_err("loadUrdf", e))
    }

    /// Adds an STL mesh (binary or ASCII bytes) under its file name: the links whose URDF
    /// names a file of that name (`package://…/meshes/NAME`, or a relative path) draw it.
    /// Returns its number of triangles; a file that is not STL is an error naming it.
    #[wasm_bindgen(js_name = addMesh)]
    pub fn add_mesh(&mut self, file: &str, bytes: &[u8]) -> Result<u32, JsError> {
        self.demo
            .add_mesh(file, bytes)
            .map(|n| n as u32)
            .map_err(|e| js_err("addMesh", e))
    }

    /// The mesh files the model's links name that are not loaded: those links show as the
    /// stick figure only.
    #[wasm_bindgen(js_name = missingMeshes)]
    pub fn missing_meshes(&self) -> Vec<String> {
        self.demo.missing_meshes()
    }

    /// The number of mesh files loaded.
    #[wasm_bindgen(js_name = meshCount)]
    pub fn mesh_count(&self) -> u32 {
        self.demo.meshes.len() as u32
    }

    /// How many of the loaded meshes the model's links use (what the robot is drawn with).
    #[wasm_bindgen(js_name = usedMeshCount)]
    pub fn used_mesh_count(&self) -> u32 {
        self.demo.used_meshes().len() as u32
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
