//! Solver layer: the metric, the per-joint closed form, the optimiser of Section IV, sampling.

pub mod dls;
pub mod experiment;
pub mod metric;
mod objective;
mod optimizer;
pub mod sampling;
mod trials;

pub use dls::{solve_dls, DlsParams, DlsSolver};
pub use objective::{Curve, Fingertip, Harmonic, LimitMode};
pub use optimizer::{
    finger_errors, solve, start_configuration, DecrementCheck, FingerError, JointMove, Params,
    Solution, Solver, Start, Status, StepReport,
};
