//! The wasm layer (feature `wasm`): the JavaScript API ([`bindings`]: `Model`, `SolveResult`,
//! `Stepper`; [`options`]: `SolveOptions` and the string enums; [`reports`]: the typed plain
//! objects) and, with feature `viewer` on wasm32, the browser demo ([`viewer`]: `Demo`, the
//! canvas and its events). `wasm-pack build` makes the npm package (`web/pkg.sh`).

mod args;
pub mod bindings;
#[cfg(feature = "urdf")]
pub mod import;
pub mod map;
pub mod options;
pub mod reports;
#[cfg(all(feature = "viewer", target_arch = "wasm32"))]
pub mod viewer;

pub use bindings::{Model, SolveResult, Stepper};
#[cfg(feature = "urdf")]
pub use import::{AttachOptions, UrdfImportOptions};
pub use map::{MapGrid, ReachMapRun};
pub use options::{SolveOptions, SolveStatus, SolverMethod};
