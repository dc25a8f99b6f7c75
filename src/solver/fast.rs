//! The fast solver, beyond the paper: bounded Levenberg–Marquardt on the stacked fingertip
//! errors, solved through the tree's arrowhead structure, raced over a batch of deterministic
//! starts, the first of them taken from the grasp itself.
//!
//! * **Step.** The normal equations `(JᵀJ + λI)Δq = Jᵀe` of a hand-arm tree are an arrowhead:
//!   the arm's joints couple with every finger, a finger's joints only with the arm and
//!   themselves. Eliminating each finger's block (a Schur complement) leaves an A × A system;
//!   an iteration costs one forward kinematics, one Jacobian and K + 1 small Cholesky solves
//!   (`f64`), with no allocation. Joints at a limit that the step would push further out are
//!   held; every step is clamped into the limits; a step is kept only when it lowers the error.
//! * **Starts.** [`grasp_starts`]: the palm's pose fitted to the targets (Horn's quaternion
//!   method on the fingertips of a few finger postures), the arm alone solved for that pose,
//!   fingers at mid-range: for any model with three fingers or more. Then points of the start
//!   sequence (Halton, as the paper's retrials). A warm start comes first when given. In a
//!   scene a colliding kinematic answer leads with other branches of its arm, the hand
//!   where it is.
//! * **Race.** A batch of starts gets a few iterations each; the better half goes on with
//!   twice as many, and so on until one is left, which runs until it converges or stalls (λ
//!   past its maximum, or the paper's relative-decrement test every ten of its iterations).
//!   Then a new batch from the sequence (a retrial). Found as soon as any start has F < ε.
//!
//! Deterministic: the schedule depends only on the objective values, ties broken by order.

use std::borrow::Borrow;

use super::arrowhead::{dot, solve_step, Workspace};
use super::common::{Ending, IkSolver, Solution, Start, Status};
use super::fast_outline::{FastEvent, FastStep};

mod race;
pub use super::fast_params::{
    Certify, FastParams, CERTIFY_AFTER, FAST_MAX_ITERATIONS, GIVE_UP_AFTER, KINEMATIC_FIRST,
    SEQUENCE_LAMBDA,
};
use super::fast_params::{BRANCH_STARTS, GAIN, KINEMATIC_PATIENCE};
use super::lsq::{errors, ROWS};
use super::palm::grasp_starts;
use super::penalty::{collision_rows, penalty};
use crate::collision::{Environment, Proximity};
use crate::error::Result;
use crate::grasp::Grasp;
use crate::kinematics::{HandArm, OutOfReach, Pose, ReachBounds, TreeFrames};

/// One start of the race and where its iterations have taken it.
#[derive(Clone, Debug)]
struct Candidate {
    q: Vec<f32>,
    frames: TreeFrames,
    err: Vec<f32>,
    /// `|e|²` and the mean objective F of `q`.
    e2: f32,
    f: f32,
    lambda: f32,
    /// F ten of its iterations ago, for the decrement test.
    f_ant: Option<f32>,
    age: u32,
    stalled: bool,
    /// With an environment: the checked pairs within the activation margin at `q`, the sum
    /// of their squared penalty residuals, the smallest of their distances (mm; infinite when
    /// none is within the margin) and the score `f + pen/K` that the race ranks by. Without
    /// one: no pairs, 0, infinite and `f`.
    prox: Vec<Proximity>,
    pen: f32,
    clear: f32,
    score: f32,
}

/// The state of one solve of the fast solver.
#[derive(Clone, Debug)]
pub struct FastSolver<M: Borrow<HandArm>> {
    model: M,
    targets: Vec<Pose>,
    params: FastParams,
    inv_l2: f32,
    candidates: Vec<Candidate>,
    /// Candidates still in the current round, best first after each round.
    members: Vec<usize>,
    /// Iterations each member gets this round; 0 = the last one left runs to the end.
    round: u32,
    /// Next member to step and the iterations it has had this round.
    cursor: usize,
    used: u32,
    /// The next index of the start sequence to draw.
    next_start: u64,
    iterations: u32,
    batches: u32,
    /// Whether the lead is running; whether its best start waits in slot 0 for the race;
    /// whether the grasp's starts still have to lead (after a warm start's lead).
    leading: bool,
    carried: bool,
    deferred: bool,
    status: Status,
    /// The reach bound the grasp breaks, if any (then no iteration runs).
    unreachable: Option<OutOfReach>,
    /// The candidate that converged, or the best configuration seen.
    best_q: Vec<f32>,
    best_f: f32,
    work: Workspace,
    /// The scene and object the answer must not collide with (`None` while the kinematic
    /// race runs first, the environment waiting in `pending`).
    env: Option<Environment>,
    pending: Option<Environment>,
    /// The best score when it last fell by [`GAIN`], retrials since, and whether the solve
    /// gave up ([`FastParams::give_up_after`]).
    gain_ref: f32,
    stale: u32,
    gave_up: bool,
    /// What the last step did ([`FastSolver::last_step`]).
    outline: FastStep,
    /// Whether the solve began from a given configuration.
    warm: bool,
}

impl<M: Borrow<HandArm>> FastSolver<M> {
    /// Prepares a solve of `grasp` with `params` from `start`.
    pub fn new(model: M, grasp: &Grasp, params: FastParams, start: Start) -> Result<Self> {
        Self::new_in(model, grasp, params, start, None)
    }

    /// Prepares a collision-aware solve: as [`FastSolver::new`], with the penalty residuals of
    /// `env`'s pairs within the activation margin added to the least-squares problem, and
    /// found only when the fingertips meet ε and no checked pair is closer than the
    /// tolerance ([`crate::collision::CollisionTolerances`]). `None` is [`FastSolver::new`].
    pub fn new_in(
        model: M,
        grasp: &Grasp,
        params: FastParams,
        start: Start,
        env: Option<Environment>,
    ) -> Result<Self> {
        params.validate()?;
        let m: &HandArm = model.borrow();
        grasp.check_for(m)?;
        let warm = match start {
            Start::From(q) => Some(Start::From(q).configuration(m)?),
            Start::Sequence => None,
        };
        let n = m.dof();
        let a = m.arm_dof();
        let rows = ROWS * m.finger_count();
        let sizes: Vec<usize> = m.fingers().iter().map(|f| f.joints.len()).collect();
        let work = Workspace {
            arm: sizes.iter().map(|_| vec![[0.0; ROWS]; a]).collect(),
            fingers: sizes.iter().map(|&k| vec![[0.0; ROWS]; k]).collect(),
            ga: vec![0.0; a],
            gf: sizes.iter().map(|&k| vec![0.0; k]).collect(),
            s: vec![0.0; a * a],
            d: sizes.iter().map(|&k| vec![0.0; k * k]).collect(),
            w: sizes.iter().map(|&k| vec![0.0; k * a]).collect(),
            z: sizes.iter().map(|&k| vec![0.0; k]).collect(),
            rhs: vec![0.0; a],
            dq: vec![0.0; n],
            q_try: vec![0.0; n],
            frames_try: TreeFrames::default(),
            err_try: vec![0.0; rows],
            crow: Vec::new(),
            ce: Vec::new(),
            prox_try: Vec::new(),
        };
        let mut s = FastSolver {
            targets: grasp.targets().to_vec(),
            inv_l2: params.tolerances.inv_l2(),
            params,
            candidates: Vec::new(),
            members: Vec::new(),
            round: params.first_round,
            cursor: 0,
            used: 0,
            next_start: 1,
            iterations: 0,
            batches: 0,
            leading: false,
            carried: false,
            deferred: false,
            status: Status::Running,
            unreachable: None,
            best_q: vec![0.0; n],
            best_f: f32::INFINITY,
            work,
            model,
            env: None,
            pending: None,
            gain_ref: f32::INFINITY,
            stale: 0,
            gave_up: false,
            outline: FastStep::default(),
            warm: warm.is_some(),
        };
        if params.kinematic_first > 0 {
            s.pending = env;
        } else {
            s.env = env;
        }
        // A grasp beyond the model's reach bounds is answered at once.
        let slack = params.tolerances.slack(s.targets.len()).position_mm;
        if let Some(why) = ReachBounds::of(s.model.borrow()).check(&s.targets, slack) {
            s.best_q = warm.unwrap_or_else(|| s.model.borrow().mid_configuration());
            s.unreachable = Some(why);
            s.status = Status::NotFound;
            return Ok(s);
        }
        // A warm start leads alone (a path step converges in a few iterations); the starts
        // fitted to the grasp lead otherwise, or after a warm start that did not converge.
        let first: Vec<Vec<f32>> = match warm {
            Some(q) => {
                s.deferred = params.grasp_starts;
                vec![q]
            }
            None if params.grasp_starts => s.grasp_starts(),
            None => Vec::new(),
        };
        s.open(first, 0);
        Ok(s)
    }

    /// What the last step did, in order (the first step's also holds the first trial).
    #[must_use]
    pub fn last_step(&self) -> &FastStep {
        &self.outline
    }

    /// The starts fitted to the grasp ([`grasp_starts`]).
    fn grasp_starts(&self) -> Vec<Vec<f32>> {
        grasp_starts(
            self.model.borrow(),
            &self.targets,
            self.params.tolerances.weight_l,
        )
    }

    /// Puts a fresh start `q` in pool slot `slot`, its λ `lambda`.
    fn load(&mut self, slot: usize, q: &[f32], lambda: f32) {
        let model: &HandArm = self.model.borrow();
        if slot == self.candidates.len() {
            self.candidates.push(Candidate {
                q: q.to_vec(),
                frames: TreeFrames::default(),
                err: vec![0.0; ROWS * model.finger_count()],
                e2: 0.0,
                f: 0.0,
                lambda: 0.0,
                f_ant: None,
                age: 0,
                stalled: false,
                prox: Vec::new(),
                pen: 0.0,
                clear: f32::INFINITY,
                score: 0.0,
            });
        }
        let c = &mut self.candidates[slot];
        c.q.copy_from_slice(q);
        model.forward_into(&c.q, &mut c.frames);
        let (e2, f) = errors(
            &c.frames,
            &self.targets,
            self.params.tolerances.weight_l,
            self.inv_l2,
            &mut c.err,
        );
        c.e2 = e2;
        c.f = f;
        c.lambda = lambda;
        c.f_ant = None;
        c.age = 0;
        c.stalled = !f.is_finite();
        c.score = f;
        if let Some(env) = &self.env {
            let (pen, clear) = penalty(env, &c.frames, &mut c.prox);
            c.pen = pen;
            c.clear = clear;
            c.score = f + pen / model.finger_count() as f32;
        }
    }

    fn keep_best(&mut self, i: usize) {
        let c = &self.candidates[i];
        if let Some(env) = &self.env {
            // Found: the fingertips meet ε and nothing collides; otherwise the best score.
            let found =
                c.f < self.params.tolerances.epsilon && c.clear >= env.tolerances().required_mm();
            if found || c.score < self.best_f {
                self.best_f = c.score;
                self.best_q.copy_from_slice(&c.q);
                if found {
                    self.status = Status::Found;
                }
            }
            return;
        }
        if c.f < self.best_f {
            self.best_f = c.f;
            self.best_q.copy_from_slice(&c.q);
            if c.f < self.params.tolerances.epsilon {
                self.status = Status::Found;
            }
        }
    }

    /// One LM iteration of candidate `i`; returns whether the step was kept.
    fn lm_step(&mut self, i: usize) -> bool {
        let model: &HandArm = self.model.borrow();
        let p = &self.params;
        let w = &mut self.work;
        let c = &mut self.candidates[i];
        let n = model.dof();
        let a = model.arm_dof();
        let l = p.tolerances.weight_l;
        let half_pi = std::f32::consts::FRAC_PI_2;
        let column = |i: usize, axis: &Pose, tip: &Pose| {
            let (dp, dr) = super::lsq::motion(model.kind(i), axis, tip.pos);
            let dp = dp / l;
            let dr = dr * half_pi;
            [dp.x, dp.y, dp.z, dr.x, dr.y, dr.z]
        };
        let err = |k: usize| -> [f32; ROWS] {
            let e = &c.err[ROWS * k..ROWS * (k + 1)];
            [e[0], e[1], e[2], e[3], e[4], e[5]]
        };
        // The Jacobian's columns and Jᵀe.
        w.ga.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..model.finger_count() {
            let tip = *c.frames.tip(k);
            let ek = err(k);
            for j in 0..a {
                w.arm[k][j] = column(j, &c.frames.arm[j], &tip);
                w.ga[j] += dot(&w.arm[k][j], &ek);
            }
            let start = model.finger_start(k);
            for (ii, col) in w.fingers[k].iter_mut().enumerate() {
                *col = column(start + ii, &c.frames.fingers[k][ii], &tip);
                w.gf[k][ii] = dot(col, &ek);
            }
        }
        // With an environment, the penalty rows of the pairs within the margin.
        w.crow.clear();
        w.ce.clear();
        if let Some(env) = &self.env {
            collision_rows(model, env, &c.frames, &c.prox, &mut w.crow, &mut w.ce);
            let rows = w.ce.len();
            for r in 0..rows {
                let row = &w.crow[r * n..(r + 1) * n];
                let e = f64::from(w.ce[r]);
                for (g, v) in w.ga.iter_mut().zip(&row[..a]) {
                    *g += f64::from(*v) * e;
                }
                for k in 0..model.finger_count() {
                    let start = model.finger_start(k);
                    for (ii, g) in w.gf[k].iter_mut().enumerate() {
                        *g += f64::from(row[start + ii]) * e;
                    }
                }
            }
        }
        // Joints at a limit that the descent direction pushes further out are held: their
        // columns are removed for this step.
        for j in 0..a {
            let (lo, hi) = model.limits(j);
            if (c.q[j] <= lo && w.ga[j] < 0.0) || (c.q[j] >= hi && w.ga[j] > 0.0) {
                w.arm.iter_mut().for_each(|cols| cols[j] = [0.0; ROWS]);
                w.ga[j] = 0.0;
                w.crow.iter_mut().skip(j).step_by(n).for_each(|v| *v = 0.0);
            }
        }
        for k in 0..model.finger_count() {
            let start = model.finger_start(k);
            for ii in 0..w.fingers[k].len() {
                let (lo, hi) = model.limits(start + ii);
                let q = c.q[start + ii];
                let g = w.gf[k][ii];
                if (q <= lo && g < 0.0) || (q >= hi && g > 0.0) {
                    w.fingers[k][ii] = [0.0; ROWS];
                    w.gf[k][ii] = 0.0;
                    w.crow
                        .iter_mut()
                        .skip(start + ii)
                        .step_by(n)
                        .for_each(|v| *v = 0.0);
                }
            }
        }
        if !solve_step(model, w, f64::from(c.lambda)) {
            c.lambda *= 4.0;
            return false;
        }
        for col in 0..n {
            let (lo, hi) = model.limits(col);
            w.q_try[col] = (c.q[col] + w.dq[col] as f32).clamp(lo, hi);
        }
        model.forward_into(&w.q_try, &mut w.frames_try);
        let (e2, f) = errors(&w.frames_try, &self.targets, l, self.inv_l2, &mut w.err_try);
        let (pen, clear) = match &self.env {
            Some(env) => penalty(env, &w.frames_try, &mut w.prox_try),
            None => (0.0, f32::INFINITY),
        };
        let better = match &self.env {
            None => e2 < c.e2,
            Some(_) => e2 + pen < c.e2 + c.pen,
        };
        if better {
            std::mem::swap(&mut c.q, &mut w.q_try);
            std::mem::swap(&mut c.frames, &mut w.frames_try);
            std::mem::swap(&mut c.err, &mut w.err_try);
            c.e2 = e2;
            c.f = f;
            c.score = f;
            if self.env.is_some() {
                std::mem::swap(&mut c.prox, &mut w.prox_try);
                c.pen = pen;
                c.clear = clear;
                c.score = f + pen / model.finger_count() as f32;
            }
            c.lambda = (c.lambda / 3.0).max(p.lambda_min);
            true
        } else {
            c.lambda *= 4.0;
            false
        }
    }
}

impl<M: Borrow<HandArm>> IkSolver for FastSolver<M> {
    /// One LM iteration of the start whose turn it is in the race.
    fn step(&mut self) -> Status {
        if self.status != Status::Running {
            return self.status;
        }
        if self.iterations > 0 {
            self.outline.events.clear();
        }
        if self.iterations == self.params.certify_after && self.params.certify_after > 0 {
            // Not found yet: a grasp the rigid palm proves unreachable ends here (the distance
            // bounds were tested before the first iteration).
            let slack = self.params.tolerances.slack(self.targets.len());
            let palm = self.model.borrow().palm_bounds();
            let verdict = if self.params.certify_workspaces {
                palm.certify_workspaces(&self.targets, slack)
            } else {
                palm.certify_with(&self.targets, slack, self.params.certify_normals)
            };
            let proved = verdict.proof();
            self.outline.events.push(FastEvent::Certificate {
                proved: proved.is_some(),
            });
            if let Some(why) = proved {
                self.unreachable = Some(why);
                self.status = Status::NotFound;
                self.outline.iteration = self.iterations;
                return self.status;
            }
        }
        if self.members.is_empty() {
            self.new_batch(Vec::new(), 0);
            if self.status != Status::Running {
                return self.status;
            }
        }
        let i = self.members[self.cursor];
        let (before, lambda) = (self.candidates[i].score, self.candidates[i].lambda);
        let accepted = self.lm_step(i);
        self.iterations += 1;
        self.outline.iteration = self.iterations;
        self.outline.events.push(FastEvent::Lm {
            slot: i,
            racing: self.members.len(),
            used: self.used,
            round: self.round,
            lambda,
            lambda_after: self.candidates[i].lambda,
            accepted,
            before,
            after: self.candidates[i].score,
        });
        let delta = self.params.tolerances.delta;
        let lambda_max = self.params.lambda_max;
        {
            let c = &mut self.candidates[i];
            c.age += 1;
            if c.lambda > lambda_max {
                c.stalled = true;
            }
            if c.age % 10 == 0 {
                let relative = c.f_ant.map(|fa| (fa - c.score) / c.score);
                let stalls = relative.is_some_and(|r| r < delta);
                if stalls {
                    c.stalled = true;
                }
                c.f_ant = Some(c.score);
                self.outline.events.push(FastEvent::Decrement {
                    relative,
                    stalled: stalls,
                });
            }
        }
        // F < ε makes it the best seen (nothing before was below ε) and the answer.
        self.keep_best(i);
        if self.pending.is_some() {
            // The kinematic race: a clear answer is the answer; a colliding one, or none in
            // its iterations, hands over to the collision-aware race.
            if self.status == Status::Found {
                let env = self.pending.take().expect("pending");
                let mut prox = Vec::new();
                let (_, clear) = penalty(&env, &self.candidates[i].frames, &mut prox);
                let free = clear >= env.tolerances().required_mm();
                self.env = Some(env);
                if free {
                    self.outline.events.push(FastEvent::Found);
                    return self.status;
                }
                let q = self.best_q.clone();
                self.restart_in_scene(Some(q));
                return self.status;
            }
            if self.iterations >= self.params.kinematic_first
                && self.iterations < self.params.tolerances.max_iterations
            {
                self.env = self.pending.take();
                self.restart_in_scene(None);
                return self.status;
            }
        }
        if self.status == Status::Found {
            self.outline.events.push(FastEvent::Found);
            return self.status;
        }
        if self.iterations >= self.params.tolerances.max_iterations {
            self.outline.events.push(FastEvent::Exhausted);
            self.status = Status::NotFound;
            return self.status;
        }
        // The schedule: this member's turn goes on, passes to the next, or the round ends.
        self.used += 1;
        let stalled = self.candidates[i].stalled;
        if self.round == 0 {
            if stalled {
                self.members.clear(); // the last one left stalled: a new batch next step
            }
        } else if stalled || self.used >= self.round {
            self.outline.events.push(FastEvent::NextStart);
            self.cursor += 1;
            self.used = 0;
            if self.cursor >= self.members.len() {
                self.end_round();
            }
        }
        self.status
    }

    fn status(&self) -> Status {
        self.status
    }

    fn fast_step(&self) -> Option<&FastStep> {
        Some(&self.outline)
    }

    fn iterations(&self) -> u32 {
        self.iterations
    }

    /// Batches after the first.
    fn retrials(&self) -> u32 {
        self.batches.saturating_sub(1)
    }

    fn joints(&self) -> &[f32] {
        &self.best_q
    }

    fn objective(&self) -> f32 {
        self.best_f
    }

    fn solution(&self) -> Solution {
        let mut s = Solution::judge(
            self.model.borrow(),
            &self.targets,
            self.best_q.clone(),
            self.iterations,
            self.retrials(),
            &self.params.tolerances,
        );
        if let Some(why) = &self.unreachable {
            s.ended = Ending::Unreachable(why.to_string());
        } else if self.gave_up && !s.found {
            s.ended = Ending::Stalled;
        }
        if let Some(env) = self.env.as_ref().or(self.pending.as_ref()) {
            super::common::judge_collisions(self.model.borrow(), env, &mut s);
        }
        s
    }
}

/// Solves `grasp` with the fast solver: [`FastSolver`] run to the end.
pub fn solve_fast(
    model: &HandArm,
    grasp: &Grasp,
    params: FastParams,
    start: Start,
) -> Result<Solution> {
    Ok(FastSolver::new(model, grasp, params, start)?.run())
}
