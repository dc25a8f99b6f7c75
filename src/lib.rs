#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod collision;
pub mod demo;
pub mod error;
pub mod experiment;
pub mod grasp;
pub mod io;
pub mod json;
pub mod kinematics;
pub mod map;
#[cfg(feature = "render")]
pub mod render;
pub mod solver;
#[cfg(feature = "wasm")]
pub mod wasm;

pub use error::{Error, Result};
pub use grasp::Grasp;
pub use kinematics::{rx90_mai, HandArm, Pose};
pub use solver::{
    solve, IkSolver, LimitMode, Method, PaperSolver, Params, Solution, SolverConfig, Start, Status,
    Tolerances,
};

/// Degrees to radians for a whole joint vector (the interfaces use degrees).
#[must_use]
pub fn to_radians(deg: &[f32]) -> Vec<f32> {
    deg.iter().map(|d| d.to_radians()).collect()
}

/// Radians to degrees for a whole joint vector.
#[must_use]
pub fn to_degrees(rad: &[f32]) -> Vec<f32> {
    rad.iter().map(|r| r.to_degrees()).collect()
}
