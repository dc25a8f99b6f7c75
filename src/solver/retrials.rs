//! The outer loop of Section IV, shared by every solver: iterations counted over all trials,
//! the relative-decrement test every tenth iteration, the retrial (a new trial from the next
//! point of the start sequence), and the best configuration seen (the answer when nothing is
//! found).
//!
//! One word throughout: a *trial* is a run from one start; a *retrial* is every trial after
//! the first, as in the paper's "retrials" of Section V.

use serde::Serialize;

/// The [`super::IkSolver`] methods of a solver that keeps its configuration in `q`, its mean
/// objective in `f`, its outer loop in `retrials` and its model, targets and
/// `params.tolerances`: status, counts, joints, objective and the answer judged by a fresh
/// forward kinematics (the current configuration when found, otherwise the best one seen).
macro_rules! retrial_accessors {
    () => {
        fn status(&self) -> Status {
            self.retrials.status()
        }

        fn iterations(&self) -> u32 {
            self.retrials.iterations()
        }

        fn retrials(&self) -> u32 {
            self.retrials.retrials()
        }

        fn joints(&self) -> &[f32] {
            &self.q
        }

        fn objective(&self) -> f32 {
            self.f
        }

        fn solution(&self) -> Solution {
            self.retrials.solution(
                self.model.borrow(),
                &self.targets,
                &self.q,
                &self.params.tolerances,
            )
        }
    };
}
pub(crate) use retrial_accessors;

use super::common::{Solution, Status, Tolerances};
use crate::kinematics::{HandArm, Pose};

/// The relative-decrement test of an iteration that is a multiple of ten.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DecrementCheck {
    /// F ten iterations ago (`None` at the first check of a trial).
    pub previous: Option<f32>,
    /// `(F_ant − F)/F`, when there is an F_ant.
    pub relative: Option<f32>,
    /// Whether it was below δ, which asks for a retrial.
    pub retrial: bool,
}

/// Bookkeeping of one solve's trials.
#[derive(Clone, Debug)]
pub(crate) struct Retrials {
    iteration: u32,
    trial: u32,
    f_ant: Option<f32>,
    status: Status,
    best_q: Vec<f32>,
    best_f: f32,
    epsilon: f32,
    delta: f32,
    max_iterations: u32,
}

impl Retrials {
    /// Starts at configuration `q` with mean objective `f`; found at once when `f < ε`.
    pub(crate) fn new(q: &[f32], f: f32, tolerances: &Tolerances) -> Self {
        let Tolerances {
            epsilon,
            delta,
            max_iterations,
            ..
        } = *tolerances;
        let mut t = Retrials {
            iteration: 0,
            trial: 0,
            f_ant: None,
            status: Status::Running,
            best_q: q.to_vec(),
            best_f: f32::INFINITY,
            epsilon,
            delta,
            max_iterations,
        };
        t.track_best(q, f);
        if f < epsilon {
            t.status = Status::Found;
        }
        t
    }

    /// Keeps `q` if its objective `f` is the lowest seen.
    pub(crate) fn track_best(&mut self, q: &[f32], f: f32) {
        if f < self.best_f {
            self.best_f = f;
            self.best_q.copy_from_slice(q);
        }
    }

    /// Ends an iteration that left configuration `q` at mean objective `f`: counts it, keeps the
    /// best, runs the decrement test on every tenth iteration (`stuck` forces a retrial), then
    /// decides: found (F < ε), not found (I_max reached), or a retrial. Returns the test, when
    /// run, and whether the caller must start the next trial from the start sequence's point
    /// [`Retrials::next_start`].
    pub(crate) fn end_iteration(
        &mut self,
        q: &[f32],
        f: f32,
        stuck: bool,
    ) -> (Option<DecrementCheck>, bool) {
        self.iteration += 1;
        self.track_best(q, f);
        let mut retrial = stuck;
        let mut check = None;
        if self.iteration % 10 == 0 {
            let relative = self.f_ant.map(|fa| (fa - f) / f);
            let below = relative.is_some_and(|r| r < self.delta);
            retrial |= below;
            check = Some(DecrementCheck {
                previous: self.f_ant,
                relative,
                retrial: below,
            });
            self.f_ant = Some(f);
        }
        let new_trial = if f < self.epsilon {
            self.status = Status::Found;
            false
        } else if self.iteration >= self.max_iterations {
            self.status = Status::NotFound;
            false
        } else if retrial {
            self.trial += 1;
            self.f_ant = None;
            true
        } else {
            false
        };
        (check, new_trial)
    }

    /// Index in the start sequence of the current trial's start (1 for the first).
    pub(crate) fn next_start(&self) -> u64 {
        u64::from(self.trial) + 1
    }

    /// The answer: `q` when found, otherwise the best configuration seen.
    pub(crate) fn answer(&self, q: &[f32]) -> Vec<f32> {
        if self.status == Status::Found {
            q.to_vec()
        } else {
            self.best_q.clone()
        }
    }

    /// The solve's answer with the solver at `q`: [`Retrials::answer`], judged by a fresh
    /// forward kinematics against `targets` ([`Solution::judge`]).
    pub(crate) fn solution(
        &self,
        model: &HandArm,
        targets: &[Pose],
        q: &[f32],
        tolerances: &Tolerances,
    ) -> Solution {
        Solution::judge(
            model,
            targets,
            self.answer(q),
            self.iteration,
            self.trial,
            tolerances,
        )
    }

    pub(crate) fn iterations(&self) -> u32 {
        self.iteration
    }

    pub(crate) fn retrials(&self) -> u32 {
        self.trial
    }

    pub(crate) fn status(&self) -> Status {
        self.status
    }
}
