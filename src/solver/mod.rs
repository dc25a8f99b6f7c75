//! Solver layer: the metric, the per-joint closed form, the optimiser of Section IV, the
//! damped-least-squares baseline, and what they share.
//!
//! Every solver is an [`IkSolver`]: a state machine advanced one iteration at a time, with the
//! outer loop of Section IV (trials, the decrement test, retrials from the start sequence, the
//! best configuration seen) and one success test, a fresh forward kinematics of the answer
//! ([`Solution::judge`]). [`SolverConfig`] picks a method and carries its parameters.

mod arrowhead;
mod common;
pub mod dls;
pub mod fast;
mod fast_outline;
mod fast_params;
mod lsq;
pub mod metric;
mod objective;
mod palm;
pub mod paper;
mod penalty;
mod retrials;
pub mod sampling;

use std::borrow::Borrow;

#[cfg(not(target_arch = "wasm32"))]
pub use common::system_clock_ms;
pub use common::{
    finger_errors, judge_collisions, start_configuration, Deadline, Ending, FingerError, IkSolver,
    Solution, Start, Status, Tolerances, DEADLINE_STRIDE, MAX_BUDGET_MS, MAX_DELTA, MAX_EPSILON,
    MAX_ITERATIONS, MAX_WEIGHT_L_MM, MIN_EPSILON, MIN_WEIGHT_L_MM,
};
pub use dls::{solve_dls, DlsParams, DlsSolver};
pub use fast::{solve_fast, Certify, FastParams, FastSolver};
pub use fast_outline::{FastEvent, FastStep};
pub use objective::{Curve, Fingertip, Harmonic, LimitMode};
pub use palm::grasp_starts;
pub(crate) use palm::solve_arm;
pub use paper::{move_joint, solve, JointMove, PaperSolver, Params, StepReport};
pub use penalty::{COLLISION_BUFFER_MM, COLLISION_SCALE_MM};
pub use retrials::DecrementCheck;

use crate::collision::{Collider, Environment};
use crate::error::{Error, Result};
use crate::grasp::Grasp;
use crate::kinematics::HandArm;

/// Which solver: the fast solver (the default), the paper's single-joint method or the
/// damped-least-squares baseline.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Bounded LM raced over starts fitted to the grasp ([`FastSolver`]).
    #[default]
    Fast,
    /// Rosell et al., Section IV ([`PaperSolver`]).
    Paper,
    /// Damped least squares / Levenberg–Marquardt ([`DlsSolver`]).
    Dls,
}

impl Method {
    /// Every method, in the order of the tables.
    pub const ALL: [Method; 3] = [Method::Paper, Method::Dls, Method::Fast];

    /// The name used on the command line, in records and in JavaScript: `paper`, `dls` or
    /// `fast`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Dls => "dls",
            Method::Fast => "fast",
        }
    }

    /// Parses `paper` or `dls`; the error says which names there are.
    pub fn parse(text: &str) -> Result<Method> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == text)
            .ok_or_else(|| {
                Error::params(
                    "method",
                    format!("unknown solver `{text}` (known: fast, paper, dls)"),
                )
            })
    }

    /// This method with its default parameters: the paper's Section V (exact limits) for the
    /// paper's method, [`DlsParams::default`] (I_max = [`dls::DLS_MAX_ITERATIONS`]) for DLS,
    /// [`FastParams::default`] (I_max = [`fast::FAST_MAX_ITERATIONS`]) for the fast solver.
    #[must_use]
    pub fn default_config(self) -> SolverConfig {
        match self {
            Method::Paper => SolverConfig::Paper(Params::default()),
            Method::Dls => SolverConfig::Dls(DlsParams::default()),
            Method::Fast => SolverConfig::Fast(FastParams::default()),
        }
    }

    /// This method's own I_max: 25,000 for the paper's, 7,000 for DLS, 10,000 for the fast
    /// solver.
    #[must_use]
    pub fn default_max_iterations(self) -> u32 {
        self.default_config().tolerances().max_iterations
    }

    /// This method with the paper's parameters `params` (L, ε, δ, the limit mode) and its own
    /// I_max: how a run of any method follows the settings the teaching view edits.
    #[must_use]
    pub fn like(self, params: &Params) -> SolverConfig {
        match self {
            Method::Paper => SolverConfig::Paper(*params),
            other => other.config(
                Tolerances {
                    max_iterations: other.default_max_iterations(),
                    ..params.tolerances
                },
                params.limits,
            ),
        }
    }

    /// This method with these tolerances (L, ε, δ and I_max) and, for the paper's method, this
    /// limit mode.
    #[must_use]
    pub fn config(self, tolerances: Tolerances, limits: LimitMode) -> SolverConfig {
        match self {
            Method::Paper => SolverConfig::Paper(Params { tolerances, limits }),
            Method::Dls => SolverConfig::Dls(DlsParams::with_tolerances(tolerances)),
            Method::Fast => SolverConfig::Fast(FastParams::with_tolerances(tolerances)),
        }
    }
}

/// A method and its parameters: what a solve needs besides the model, the grasp and the start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolverConfig {
    /// The paper's method.
    Paper(Params),
    /// The damped-least-squares baseline.
    Dls(DlsParams),
    /// The fast solver.
    Fast(FastParams),
}

impl Default for SolverConfig {
    fn default() -> Self {
        Method::default().default_config()
    }
}

impl SolverConfig {
    /// Which method.
    #[must_use]
    pub fn method(&self) -> Method {
        match self {
            SolverConfig::Paper(_) => Method::Paper,
            SolverConfig::Dls(_) => Method::Dls,
            SolverConfig::Fast(_) => Method::Fast,
        }
    }

    /// This configuration with the fast solver's [`FastParams::give_up_after`] set to `n`
    /// (the other methods never give up early: unchanged).
    #[must_use]
    pub fn with_give_up_after(self, n: u32) -> SolverConfig {
        self.with_fast(|f| f.give_up_after = n)
    }

    /// This configuration with the fast solver's [`FastParams::certify_after`] set to `n`
    /// (the other methods run no certificate: unchanged).
    #[must_use]
    pub fn with_certify_after(self, n: u32) -> SolverConfig {
        self.with_fast(|f| f.certify_after = n)
    }

    /// The fast solver with its rigid palm's second, contact-normal search on or off
    /// ([`FastParams::certify_normals`]); other methods unchanged.
    #[must_use]
    pub fn with_certify_normals(self, on: bool) -> SolverConfig {
        self.with_fast(|f| f.certify_normals = on)
    }

    /// The fast solver with its rigid palm's search against the fingers' voxel tables on or
    /// off ([`FastParams::certify_workspaces`]); other methods unchanged.
    #[must_use]
    pub fn with_certify_workspaces(self, on: bool) -> SolverConfig {
        self.with_fast(|f| f.certify_workspaces = on)
    }

    /// The fast solver with its certificates at `level` ([`Certify::apply`]); other methods,
    /// which prove nothing unreachable, unchanged.
    #[must_use]
    pub fn with_certify(self, level: Certify) -> SolverConfig {
        self.with_fast(|f| level.apply(f))
    }

    /// The fast solver with `change` made to its parameters; other methods unchanged.
    fn with_fast(self, change: impl FnOnce(&mut FastParams)) -> SolverConfig {
        match self {
            SolverConfig::Fast(mut f) => {
                change(&mut f);
                SolverConfig::Fast(f)
            }
            other => other,
        }
    }

    /// This configuration with its iteration budget (I_max) set to `n`.
    #[must_use]
    pub fn with_max_iterations(mut self, n: u32) -> SolverConfig {
        match &mut self {
            SolverConfig::Paper(p) => p.tolerances.max_iterations = n,
            SolverConfig::Dls(p) => p.tolerances.max_iterations = n,
            SolverConfig::Fast(p) => p.tolerances.max_iterations = n,
        }
        self
    }

    /// L, ε, δ and I_max.
    #[must_use]
    pub fn tolerances(&self) -> &Tolerances {
        match self {
            SolverConfig::Paper(p) => &p.tolerances,
            SolverConfig::Dls(d) => &d.tolerances,
            SolverConfig::Fast(f) => &f.tolerances,
        }
    }

    /// Checks every parameter's domain.
    pub fn validate(&self) -> Result<()> {
        match self {
            SolverConfig::Paper(p) => p.validate(),
            SolverConfig::Dls(d) => d.validate(),
            SolverConfig::Fast(f) => f.validate(),
        }
    }

    /// A solver of `grasp` from `start`, to step or run.
    pub fn solver<'m, M: Borrow<HandArm> + 'm>(
        &self,
        model: M,
        grasp: &Grasp,
        start: Start,
    ) -> Result<Box<dyn IkSolver + 'm>> {
        Ok(match self {
            SolverConfig::Paper(p) => Box::new(PaperSolver::new(model, grasp, *p, start)?),
            SolverConfig::Dls(d) => Box::new(DlsSolver::new(model, grasp, *d, start)?),
            SolverConfig::Fast(f) => Box::new(FastSolver::new(model, grasp, *f, start)?),
        })
    }

    /// A solver of `grasp` from `start` that must not collide in `collider`'s scene (with
    /// the grasp's object, if it carries one). The fast solver avoids the collisions (penalty
    /// residuals); the paper's method and DLS run as published and their answer is judged
    /// ([`judge_collisions`]). `None`: [`SolverConfig::solver`].
    pub fn solver_in<'m, M: Borrow<HandArm> + Clone + 'm>(
        &self,
        model: M,
        grasp: &Grasp,
        start: Start,
        collider: Option<&std::sync::Arc<Collider>>,
    ) -> Result<Box<dyn IkSolver + 'm>> {
        let Some(collider) = collider else {
            return self.solver(model, grasp, start);
        };
        let env = Environment::new(collider.clone(), grasp.object().cloned());
        Ok(match self {
            SolverConfig::Fast(f) => {
                Box::new(FastSolver::new_in(model, grasp, *f, start, Some(env))?)
            }
            other => {
                let inner = other.solver(model.clone(), grasp, start)?;
                Box::new(Judged {
                    inner,
                    model: Box::new(model),
                    env,
                })
            }
        })
    }

    /// [`SolverConfig::solve_within`] in `collider`'s scene ([`SolverConfig::solver_in`]).
    pub fn solve_in(
        &self,
        model: &HandArm,
        grasp: &Grasp,
        start: Start,
        collider: Option<&std::sync::Arc<Collider>>,
        deadline: Option<&Deadline>,
    ) -> Result<Solution> {
        match collider {
            None => self.solve_within(model, grasp, start, deadline),
            Some(_) => Ok(self
                .solver_in(model, grasp, start, collider)?
                .run_until(deadline)),
        }
    }

    /// Solves `grasp` from `start` to the end, or until `deadline` (then `ended: Time`).
    pub fn solve_within(
        &self,
        model: &HandArm,
        grasp: &Grasp,
        start: Start,
        deadline: Option<&Deadline>,
    ) -> Result<Solution> {
        match deadline {
            None => self.solve(model, grasp, start),
            Some(d) => Ok(self.solver(model, grasp, start)?.run_until(Some(d))),
        }
    }

    /// Solves `grasp` from `start` to the end.
    pub fn solve(&self, model: &HandArm, grasp: &Grasp, start: Start) -> Result<Solution> {
        match self {
            SolverConfig::Paper(p) => solve(model, grasp, *p, start),
            SolverConfig::Dls(d) => solve_dls(model, grasp, *d, start),
            SolverConfig::Fast(f) => solve_fast(model, grasp, *f, start),
        }
    }
}

/// A solver run as it is, its answer judged against an environment (the paper's method and
/// DLS with a scene).
struct Judged<'m> {
    inner: Box<dyn IkSolver + 'm>,
    model: Box<dyn Borrow<HandArm> + 'm>,
    env: Environment,
}

impl IkSolver for Judged<'_> {
    fn step(&mut self) -> Status {
        self.inner.step()
    }
    fn status(&self) -> Status {
        self.inner.status()
    }
    fn iterations(&self) -> u32 {
        self.inner.iterations()
    }
    fn retrials(&self) -> u32 {
        self.inner.retrials()
    }
    fn joints(&self) -> &[f32] {
        self.inner.joints()
    }
    fn objective(&self) -> f32 {
        self.inner.objective()
    }
    fn solution(&self) -> Solution {
        let mut s = self.inner.solution();
        judge_collisions((*self.model).borrow(), &self.env, &mut s);
        s
    }
}
