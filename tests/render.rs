//! Native render test on a software adapter (lavapipe, or llvmpipe GL with `WGPU_BACKEND=gl`):
//! renders the preset offscreen and checks the silhouette against forward kinematics computed
//! here independently (a plain DH product with `Mat4`), plus a second model loaded from JSON.
//!
//! Run by `tests/render.sh` (installs `mesa-vulkan-drivers` when missing). The images are
//! written to `target/render-test/*.ppm` for inspection.
#![cfg(all(feature = "render", not(target_arch = "wasm32")))]

use std::future::Future;
use std::pin::pin;
use std::task::{Context, Poll, Waker};

use glam::{Mat4, Vec2, Vec3};
use graspik::demo::camera::OrbitCamera;
use graspik::demo::draw::{build_frame, fingertip_sphere, DrawList, Highlight, RobotStyle};
use graspik::demo::meshes::MeshLibrary;
use graspik::demo::scene::GraspScene;
use graspik::kinematics::HandArmSpec;
use graspik::render::{gpu, Renderer};
use graspik::{rx90_mai, HandArm, IkSolver, PaperSolver, Params, Start};

const W: u32 = 640;
const H: u32 = 480;

/// wgpu's native futures resolve at once: poll until ready.
fn block_on<F: Future>(f: F) -> F::Output {
    let mut f = pin!(f);
    let mut cx = Context::from_waker(Waker::noop());
    loop {
        if let Poll::Ready(v) = f.as_mut().poll(&mut cx) {
            return v;
        }
        std::thread::yield_now();
    }
}

fn gpu() -> (wgpu::Device, wgpu::Queue, String) {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    if std::env::var("WGPU_BACKEND").is_err() {
        desc.backends = wgpu::Backends::VULKAN | wgpu::Backends::GL;
    }
    let instance = wgpu::Instance::new(desc);
    let adapter = block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::LowPower,
        force_fallback_adapter: false,
        compatible_surface: None,
        ..Default::default()
    }))
    .expect("no wgpu adapter: install mesa-vulkan-drivers (lavapipe), see tests/render.sh");
    let info = adapter.get_info();
    let name = format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type);
    let (device, queue) = block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("render test"),
        required_features: wgpu::Features::empty(),
        required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
        ..Default::default()
    }))
    .expect("request_device");
    (device, queue, name)
}

/// Independent forward kinematics of the arm: origins of F0..F(A−1) and each finger's frames,
/// by `Rz(θ)·Tz(d)·Tx(a)·Rx(α)` with glam's `Mat4` (not the library's `Pose`).
fn fk_points(spec: &HandArmSpec, q_deg: &[f32]) -> (Vec<Vec3>, Vec<Vec<Vec3>>) {
    let row = |alpha: f64, a: f64, d: f64, theta_deg: f32| {
        Mat4::from_rotation_z(theta_deg.to_radians())
            * Mat4::from_translation(Vec3::new(a as f32, 0.0, d as f32))
            * Mat4::from_rotation_x((alpha as f32).to_radians())
    };
    let mut t = Mat4::IDENTITY;
    let mut arm = vec![Vec3::ZERO];
    for (j, s) in spec.arm.iter().enumerate() {
        t *= row(s.alpha, s.a, s.d, q_deg[j] + s.theta as f32);
        arm.push(t.w_axis.truncate());
    }
    let a = spec.arm.len() + 1;
    let mut fingers = Vec::new();
    let mut start = a;
    for f in &spec.fingers {
        let mut tf = t * row(
            f.wrist.alpha,
            f.wrist.a,
            f.wrist.d,
            q_deg[a - 1] + (f.wrist_offset + f.wrist.theta) as f32,
        );
        let mut pts = vec![tf.w_axis.truncate()];
        for (i, s) in f.joints.iter().enumerate() {
            tf *= row(s.alpha, s.a, s.d, q_deg[start + i] + s.theta as f32);
            pts.push(tf.w_axis.truncate());
        }
        start += f.joints.len();
        fingers.push(pts);
    }
    (arm, fingers)
}

/// Where the camera puts world point `p` on the image, computed here as a plain pinhole in
/// `f64` from the camera's pose and field of view (not with the library's matrices).
fn pinhole(camera: &OrbitCamera, p: Vec3) -> Option<Vec2> {
    let v = |a: Vec3| [f64::from(a.x), f64::from(a.y), f64::from(a.z)];
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let unit = |a: [f64; 3]| {
        let n = dot(a, a).sqrt();
        [a[0] / n, a[1] / n, a[2] / n]
    };
    let (yaw, pitch) = (f64::from(camera.yaw), f64::from(camera.pitch));
    let target = v(camera.target);
    let d = f64::from(camera.distance);
    let eye = [
        target[0] + d * pitch.cos() * yaw.cos(),
        target[1] + d * pitch.cos() * yaw.sin(),
        target[2] + d * pitch.sin(),
    ];
    let forward = unit(sub(target, eye));
    let right = unit(cross(forward, [0.0, 0.0, 1.0]));
    let up = cross(right, forward);
    let rel = sub(v(p), eye);
    let depth = dot(rel, forward);
    if depth <= 0.0 {
        return None;
    }
    let (w, h) = (f64::from(camera.viewport.x), f64::from(camera.viewport.y));
    let focal = 0.5 * h / (0.5 * f64::from(camera.fov_y)).tan();
    Some(Vec2::new(
        (0.5 * w + focal * dot(rel, right) / depth) as f32,
        (0.5 * h - focal * dot(rel, up) / depth) as f32,
    ))
}

fn pixel(img: &[u8], p: Vec2) -> [u8; 3] {
    let x = (p.x as i64).clamp(0, i64::from(W) - 1) as usize;
    let y = (p.y as i64).clamp(0, i64::from(H) - 1) as usize;
    let i = (y * W as usize + x) * 4;
    [img[i], img[i + 1], img[i + 2]]
}

fn is_background(c: [u8; 3], bg: [u8; 3]) -> bool {
    c.iter()
        .zip(bg)
        .all(|(a, b)| (i32::from(*a) - i32::from(b)).abs() <= 6)
}

/// Background as stored in an sRGB target.
fn background_srgb() -> [u8; 3] {
    gpu::BACKGROUND.map(|c| {
        let s = if c <= 0.003_130_8 {
            c * 12.92
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    })
}

/// Some pixel within `r` px of `p` is not background (tolerance for edges and thin links).
fn near_foreground(img: &[u8], p: Vec2, r: i32, bg: [u8; 3]) -> bool {
    (-r..=r).any(|dy| {
        (-r..=r).any(|dx| !is_background(pixel(img, p + Vec2::new(dx as f32, dy as f32)), bg))
    })
}

fn write_ppm(name: &str, img: &[u8]) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/render-test");
    std::fs::create_dir_all(&dir).expect("create target/render-test");
    let mut out = format!("P6\n{W} {H}\n255\n").into_bytes();
    for px in img.chunks(4) {
        out.extend_from_slice(&px[..3]);
    }
    std::fs::write(dir.join(name), out).expect("write ppm");
}

/// Renders `model` at `q` (radians) without the scene; returns the image and the camera.
fn render_robot(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    model: &HandArm,
    q: &[f32],
    scene: Option<&GraspScene>,
) -> (Vec<u8>, OrbitCamera) {
    let frames = model.forward(q);
    let style = RobotStyle::for_model(model);
    let mut list = DrawList::default();
    build_frame(
        &mut list,
        model,
        &frames,
        &style,
        &MeshLibrary::default(),
        scene,
        &Highlight::default(),
    );
    let mut camera = OrbitCamera {
        viewport: Vec2::new(W as f32, H as f32),
        ..OrbitCamera::default()
    };
    let pts: Vec<Vec3> = frames
        .arm
        .iter()
        .chain(frames.fingers.iter().flatten())
        .map(|p| p.pos)
        .collect();
    let lo = pts.iter().fold(Vec3::splat(f32::MAX), |a, b| a.min(*b));
    let hi = pts.iter().fold(Vec3::splat(f32::MIN), |a, b| a.max(*b));
    camera.frame(0.5 * (lo + hi), 0.5 * (hi - lo).length() + 80.0);
    let mut renderer = Renderer::new(device, queue, wgpu::TextureFormat::Rgba8UnormSrgb, 1, W, H);
    renderer.floor_z = style.floor_z;
    renderer.floor_fade = (1e6, [0.0, 0.0]);
    let img = gpu::render_to_rgba(device, queue, &mut renderer, &list, &camera)
        .expect("offscreen render");
    (img, camera)
}

/// Checks the silhouette: every long enough link's midpoint (independent FK) is drawn, the
/// image corners are background, and the robot covers a sane share of the image.
fn check_silhouette(
    img: &[u8],
    camera: &OrbitCamera,
    spec: &HandArmSpec,
    q_deg: &[f32],
    what: &str,
) {
    let bg = background_srgb();
    let (arm, fingers) = fk_points(spec, q_deg);
    let mut checked = 0;
    let chains = std::iter::once(&arm).chain(fingers.iter());
    for chain in chains {
        for w in chain.windows(2) {
            if (w[1] - w[0]).length() < 30.0 {
                continue;
            }
            let mid = 0.5 * (w[0] + w[1]);
            let px = pinhole(camera, mid).expect("in front of the camera");
            if px.x < 0.0 || px.y < 0.0 || px.x >= W as f32 || px.y >= H as f32 {
                continue;
            }
            assert!(
                near_foreground(img, px, 2, bg),
                "{what}: link midpoint {mid} projects to {px} but the pixel there is background"
            );
            checked += 1;
        }
    }
    assert!(
        checked >= 4,
        "{what}: only {checked} link midpoints checked"
    );
    for corner in [
        Vec2::new(2.0, 2.0),
        Vec2::new(W as f32 - 3.0, 2.0),
        Vec2::new(2.0, H as f32 - 3.0),
        Vec2::new(W as f32 - 3.0, H as f32 - 3.0),
    ] {
        let c = pixel(img, corner);
        assert!(
            c.iter().all(|&v| v < 70),
            "{what}: corner {corner} is {c:?}, expected the dark background or floor"
        );
    }
    let fg = img
        .chunks(4)
        .filter(|p| !is_background([p[0], p[1], p[2]], bg) && p.iter().take(3).any(|&v| v > 70))
        .count();
    let share = fg as f32 / (W * H) as f32;
    assert!(
        (0.02..0.6).contains(&share),
        "{what}: bright foreground covers {:.1}% of the image",
        share * 100.0
    );
}

#[test]
fn preset_renders_where_forward_kinematics_says() {
    let (device, queue, name) = gpu();
    eprintln!("adapter: {name}");
    let model = rx90_mai();
    let q_deg: Vec<f32> = vec![
        20.0, -60.0, 100.0, 0.0, 30.0, 0.0, 90.0, 30.0, 30.0, 20.0, 45.0, -90.0, 0.0, 90.0, 30.0,
        30.0, 20.0, 45.0, -90.0, 0.0, 90.0, 30.0, 30.0, 20.0, 45.0, -90.0, 0.0, -56.0, 30.0, 30.0,
        20.0, 45.0, -90.0, 0.0,
    ];
    let q = graspik::to_radians(&q_deg);
    model
        .check_joints(&q, 0.0)
        .expect("test configuration inside the limits");
    let (img, camera) = render_robot(&device, &queue, &model, &q, None);
    write_ppm("preset.ppm", &img);
    check_silhouette(
        &img,
        &camera,
        model.to_spec().dh().unwrap(),
        &q_deg,
        "preset",
    );

    // Fingertip spheres are drawn in their finger's colour (reddish for finger 1).
    let frames = model.forward(&q);
    let style = RobotStyle::for_model(&model);
    let (c, _) = fingertip_sphere(&model, &frames, 0, &style);
    let px = pinhole(&camera, c).expect("in front");
    let rgb = pixel(&img, px);
    assert!(
        rgb[0] > rgb[1] && rgb[0] > rgb[2],
        "finger 1's fingertip at {px} should be red-ish, got {rgb:?}"
    );
}

#[test]
fn a_model_loaded_from_json_renders_too() {
    let (device, queue, _) = gpu();
    // Three fingers, longer links: not the preset.
    let mut spec = graspik::kinematics::rx90_mai_spec();
    spec.name = "three-finger test hand".into();
    spec.fingers.truncate(3);
    spec.arm[1].a = 600.0;
    for f in &mut spec.fingers {
        for j in &mut f.joints {
            j.a *= 1.5;
        }
    }
    let model = HandArm::from_json(&serde_json::to_string(&spec).expect("serialise"))
        .expect("a valid model");
    let q = model.mid_configuration();
    let q_deg = graspik::to_degrees(&q);
    let (img, camera) = render_robot(&device, &queue, &model, &q, None);
    write_ppm("three-finger.ppm", &img);
    check_silhouette(&img, &camera, &spec, &q_deg, "three-finger model");
}

#[test]
fn default_scene_is_reachable_and_renders() {
    let model = rx90_mai();
    let scene = GraspScene::rx90_mai_default();
    let grasp = scene.grasp().expect("valid targets");
    let solution = PaperSolver::new(&model, &grasp, Params::default(), Start::Sequence)
        .expect("solver")
        .run();
    assert!(
        solution.found,
        "the demo's opening grasp must be reachable from scratch (F = {:.3e} after {} iterations)",
        solution.objective, solution.iterations
    );
    for (k, e) in solution.fingers.iter().enumerate() {
        assert!(e.position_mm < 1.0, "finger {k}: {} mm", e.position_mm);
    }
    let (device, queue, _) = gpu();
    let (img, camera) = render_robot(&device, &queue, &model, &solution.joints, Some(&scene));
    write_ppm("default-scene.ppm", &img);
    // The box is drawn where it is: its centre's pixel is the box's colour (tan: red above
    // blue, whatever the lighting), and every grasp point shows its finger's marker or the
    // fingertip touching it, not the background.
    let bg = background_srgb();
    let centre = pinhole(&camera, scene.object.center).expect("box in front of the camera");
    let [r, _, b] = pixel(&img, centre);
    assert!(
        r > b + 15 && r > 60,
        "box centre at {centre} is {:?}, not the box's tan",
        pixel(&img, centre)
    );
    for (k, t) in scene.targets().iter().enumerate() {
        let px = pinhole(&camera, t.pos).expect("grasp point in front of the camera");
        assert!(
            near_foreground(&img, px, 2, bg),
            "grasp point {k} at {px}: background"
        );
    }
    // And the robot holding it is drawn where independent FK puts it.
    let q_deg = graspik::to_degrees(&solution.joints);
    check_silhouette(
        &img,
        &camera,
        model.to_spec().dh().unwrap(),
        &q_deg,
        "default scene",
    );
}

/// UR5 + Allegro from their URDF files with the Allegro's STL meshes: the meshes are drawn at
/// the links' frames. Each fingertip link's mesh (a 24 mm white ball around its contact
/// sphere's centre) shows white at the centre's projection, found by the model's forward
/// kinematics (which tests/urdf.rs checks against an independent FK of the URDF text).
#[cfg(feature = "urdf")]
#[test]
fn imported_meshes_render_at_their_links() {
    use graspik::kinematics::urdf::{from_urdf_mounted, Mount, UrdfOptions};
    let (device, queue, _) = gpu();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
    let read = |p: &str| std::fs::read_to_string(dir.join(p)).expect("robot file");
    let spec = from_urdf_mounted(
        &read("ur5/ur5.urdf"),
        &read("allegro_hand_right/allegro_hand_description_right.urdf"),
        &Mount {
            link: "ee_link".into(),
            xyz_mm: [0.0; 3],
            rpy_deg: [0.0, 90.0, 0.0],
        },
        &UrdfOptions::default(),
    )
    .expect("import");
    let model = spec.build().expect("model");
    let mut meshes = MeshLibrary::default();
    for e in std::fs::read_dir(dir.join("allegro_hand_right/meshes")).expect("meshes") {
        let p = e.expect("entry").path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        meshes
            .add(&name, &std::fs::read(&p).expect("stl"))
            .expect("a valid STL");
    }
    let q = model.mid_configuration();
    let frames = model.forward(&q);
    let style = RobotStyle::for_model(&model);
    let mut list = DrawList::default();
    build_frame(
        &mut list,
        &model,
        &frames,
        &style,
        &meshes,
        None,
        &Highlight::default(),
    );
    assert!(
        list.meshes.len() >= 21,
        "{} mesh instances",
        list.meshes.len()
    );
    let tips: Vec<Vec3> = (0..4)
        .map(|k| {
            let t = frames.tip(k);
            t.pos - t.z_axis() * 12.0
        })
        .collect();
    let centre = tips.iter().sum::<Vec3>() / 4.0;
    let mut camera = OrbitCamera {
        viewport: Vec2::new(W as f32, H as f32),
        ..OrbitCamera::default()
    };
    camera.frame(centre, 160.0);
    let mut renderer = Renderer::new(
        &device,
        &queue,
        wgpu::TextureFormat::Rgba8UnormSrgb,
        1,
        W,
        H,
    );
    renderer.sync_meshes(&meshes);
    renderer.floor_z = style.floor_z;
    renderer.floor_fade = (1e6, [0.0, 0.0]);
    let img = gpu::render_to_rgba(&device, &queue, &mut renderer, &list, &camera).expect("render");
    write_ppm("ur5-allegro.ppm", &img);
    let bg = background_srgb();
    let mut seen = 0;
    for (k, c) in tips.iter().enumerate() {
        let Some(px) = pinhole(&camera, *c) else {
            continue;
        };
        seen += 1;
        assert!(
            near_foreground(&img, px, 1, bg),
            "fingertip {k}'s mesh at {px} is drawn"
        );
    }
    assert!(seen >= 3, "the fingertips are in view");
}
