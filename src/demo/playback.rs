//! The run and its playback: stepping the solver a time budget per animation frame, recording
//! every iteration, and the cursor that replays them (play, pause, seek, step).

use super::gestures::Gesture;
use super::recording::MoveRecord;
use super::{now_or, Demo, RunSolver};
use crate::solver::{IkSolver, Status};

/// The default of [`Demo::max_drag_jump_deg`].
pub const MAX_DRAG_JUMP_DEG: f32 = 90.0;

/// Why a drag's answer is held back: the joint that would turn the most, and by how much.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Held {
    /// The joint (index into the joint vector).
    pub joint: usize,
    /// Its change (radians).
    pub turn: f32,
}

/// The longest a replay lasts (s): a longer run is shown faster, so that a student never
/// waits a minute for a failure to play out (⏮ and the scrubber still reach every frame).
pub const MAX_REPLAY_S: f64 = 8.0;

impl Demo {
    /// Iterations shown per second now: the chosen speed, or faster when the run recorded so
    /// far would take longer than [`MAX_REPLAY_S`] to replay at it (infinite: live).
    #[must_use]
    pub fn replay_speed(&self) -> f64 {
        if !self.speed.is_finite() {
            return self.speed;
        }
        let rec = &self.run.recording;
        let total = f64::from(rec.iterations[rec.len() - 1]);
        self.speed.max(total / MAX_REPLAY_S)
    }

    /// Steps the solver until done (used for the opening solve).
    pub(super) fn finish_now(&mut self, now: f64) {
        while self.run.solver.status() == Status::Running {
            self.step_once();
        }
        self.finish(now);
    }

    fn step_once(&mut self) {
        let retrials = self.run.solver.retrials();
        self.run.solver.step();
        let mut moves = Vec::new();
        let (iteration, retrial, f) = match &self.run.solver {
            RunSolver::Paper(s) => {
                let r = s.last_step();
                for m in r.arm.iter().chain(r.fingers.iter().flatten()) {
                    moves.push(MoveRecord {
                        joint: m.joint as u16,
                        from: m.from,
                        to: m.to,
                        a: m.curve.a,
                        b: m.curve.b,
                        c: m.curve.c,
                        quadratic: m.curve.quadratic,
                    });
                }
                let out = (r.iteration, r.retrial, r.objective_after);
                if self.run.recording.reports.len() < super::RECORD_CAP {
                    self.run.recording.reports.push(r.clone());
                }
                out
            }
            RunSolver::Other(s) => {
                if let Some(r) = s.fast_step() {
                    if self.run.recording.fast_steps.len() < super::RECORD_CAP {
                        self.run.recording.fast_steps.push(r.clone());
                    }
                }
                (s.iterations(), s.retrials() > retrials, s.objective())
            }
        };
        if retrial {
            self.run.recording.retrials.push(iteration);
        }
        let q = self.run.solver.joints().to_vec();
        self.run.recording.push(iteration, &q, f, &moves);
    }

    pub(super) fn finish(&mut self, now: f64) {
        if self.run.finished_at.is_none() && self.run.solver.status() != Status::Running {
            self.run.finished_at = Some(now);
            let sol = super::answer(&self.model, &self.run.solver, self.run.env.as_ref());
            if self.run.kind == super::RunKind::Warm && self.dragging() && sol.found {
                self.run.held = self.jump(&sol.joints);
            }
            self.run.solution = Some(sol);
            self.dirty = true;
        }
    }

    /// The largest turn of a revolute, non-virtual joint from the run's start to `q`, if past
    /// [`Demo::max_drag_jump_deg`].
    fn jump(&self, q: &[f32]) -> Option<Held> {
        let start = self.run.recording.frame(0);
        (0..q.len())
            .filter(|&j| {
                !self.model.is_virtual(j)
                    && self.model.kind(j) == crate::kinematics::JointKind::Revolute
            })
            .map(|j| Held {
                joint: j,
                turn: q[j] - start[j],
            })
            .max_by(|a, b| a.turn.abs().total_cmp(&b.turn.abs()))
            .filter(|h| h.turn.abs().to_degrees() > self.max_drag_jump_deg)
    }

    /// One animation frame: steps the solver for up to [`Demo::budget_ms`] (timed by `clock`,
    /// ms), advances playback by `dt_ms`. Returns whether the picture changed.
    pub fn tick(&mut self, dt_ms: f64, clock: &dyn Fn() -> f64) -> bool {
        let t0 = clock();
        // When frames are slow (a software GPU), give the solver a share of the frame anyway.
        let budget = self.budget_ms.max((0.4 * now_or(dt_ms)).min(40.0));
        if self.run.solver.status() == Status::Running {
            let mut n = 0u32;
            while self.run.solver.status() == Status::Running {
                self.step_once();
                n += 1;
                if n % 16 == 0 && clock() - t0 >= budget {
                    break;
                }
            }
            let t1 = clock();
            self.run.compute_ms += t1 - t0;
            self.finish(t1);
            self.dirty = true;
        }
        let last = (self.run.recording.len() - 1) as f64;
        let live = self.speed.is_infinite()
            || matches!(
                self.gesture,
                Gesture::Point(_) | Gesture::Move(_) | Gesture::Turn | Gesture::Obstacle(_)
            );
        let before = self.cursor;
        if live {
            self.cursor = last;
        } else if self.playing && self.cursor < last {
            let dt = now_or(dt_ms).clamp(0.0, 250.0);
            let frames = self.replay_speed() * dt / 1000.0 / f64::from(self.run.recording.stride);
            self.cursor = (self.cursor + frames).min(last);
        }
        if self.cursor != before {
            self.dirty = true;
        }
        self.dirty
    }

    /// The frame index shown.
    #[must_use]
    pub fn shown_frame(&self) -> usize {
        (self.cursor.floor().max(0.0) as usize).min(self.run.recording.len() - 1)
    }

    /// Whether playback is at the newest frame of a finished run (the answer is shown).
    #[must_use]
    pub fn at_end(&self) -> bool {
        self.run.solution.is_some() && self.shown_frame() + 1 == self.run.recording.len()
    }

    /// Moves playback to `frame` (clamped) and pauses.
    pub fn seek(&mut self, frame: f64) {
        if frame.is_finite() {
            let last = (self.run.recording.len() - 1) as f64;
            self.cursor = frame.clamp(0.0, last).floor();
            self.playing = false;
            self.dirty = true;
        }
    }

    /// One recorded iteration forward (or back with `delta` < 0), paused.
    pub fn step_frames(&mut self, delta: i32) {
        let f = self.shown_frame() as f64 + f64::from(delta);
        self.seek(f);
    }

    /// The joints shown: the frame under the cursor, or the solution (best found when not
    /// found) at the end of a finished run.
    #[must_use]
    pub fn shown_joints(&self) -> Vec<f32> {
        if self.run.held.is_some() && self.at_end() {
            // The last good configuration, where the solve started.
            return self.run.recording.frame(0).to_vec();
        }
        match (&self.run.solution, self.at_end()) {
            (Some(s), true) => s.joints.clone(),
            _ => self.run.recording.frame(self.shown_frame()).to_vec(),
        }
    }
}
