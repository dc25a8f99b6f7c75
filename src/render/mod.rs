//! The wgpu renderer of the demo (feature `render`), native and wasm alike: meshes generated
//! from any [`crate::HandArm`] and its frames, a floor grid, the box object with its grasp
//! points and target frames, an orbit camera, picking math and simple lighting.
//!
//! Shaders live in `shaders/*.wgsl` and are compiled in with `include_str!`, each after the
//! shared uniform block `shaders/globals.wgsl`. Nothing here touches the DOM: the browser side is [`crate::viewer`] (feature `viewer`).

pub mod camera;
pub mod demo;
pub mod gpu;
pub mod mesh;
pub mod scene;

pub use camera::OrbitCamera;
pub use gpu::Renderer;
pub use mesh::{DrawList, Highlight, RobotStyle};
pub use scene::{BoxObject, GraspPoint, GraspScene, Ray};
