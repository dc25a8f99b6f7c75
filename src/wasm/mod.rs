//! The wasm layer (feature `wasm`): the JavaScript API ([`bindings`]: `Model`, `SolveOptions`,
//! `SolveResult`, `Stepper`, typed reports) and, with feature `viewer` on wasm32, the browser
//! demo ([`viewer`]: `Demo`, the canvas and its events). `wasm-pack build` makes the npm package.

pub mod bindings;
#[cfg(all(feature = "viewer", target_arch = "wasm32"))]
pub mod viewer;
