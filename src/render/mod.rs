//! The wgpu renderer of the demo (feature `render`), native and wasm alike: only what needs the
//! GPU. The pipelines, the unit meshes and the WGSL shaders turn a [`crate::demo::draw::DrawList`]
//! (built by the GPU-free [`crate::demo`] layer) into a frame.
//!
//! Shaders live in `shaders/*.wgsl` and are compiled in with `include_str!`, each after the
//! shared uniform block `shaders/globals.wgsl`. Nothing here touches the DOM: the browser side
//! is [`crate::wasm::viewer`] (feature `viewer`).

pub mod gpu;
pub mod mesh;

pub use gpu::Renderer;
