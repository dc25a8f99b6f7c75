//! The fast solver's schedule: the lead, the batches of starts (trials), the rounds of the
//! race in which the better half of the starts goes on with twice the iterations, and the
//! collision-aware race that follows a colliding kinematic answer.

use std::borrow::Borrow;

use super::super::fast_outline::FastEvent;
use super::super::fast_params::race_start;
use super::super::palm::arm_branches;
use super::super::penalty::penalty;
use super::{FastSolver, BRANCH_STARTS, GAIN, KINEMATIC_PATIENCE};
use crate::kinematics::HandArm;
use crate::solver::common::Status;

impl<M: Borrow<HandArm>> FastSolver<M> {
    /// The collision-aware race after the kinematic one: the race begins again (the start
    /// sequence from its first point), led by `lead` (the kinematic answer that collides) and
    /// then the grasp's starts; the iterations run on.
    pub(super) fn restart_in_scene(&mut self, lead: Option<Vec<f32>>) {
        let led = lead.is_some();
        self.outline.events.push(FastEvent::IntoScene { led });
        self.status = Status::Running;
        self.best_f = f32::INFINITY;
        // The collision-aware race's progress is counted afresh.
        self.gain_ref = f32::INFINITY;
        self.stale = 0;
        self.next_start = 1;
        self.members.clear();
        self.carried = false;
        self.leading = false;
        let first = match lead {
            Some(q) => {
                self.deferred = self.params.grasp_starts;
                // A warm-started solve (a page drag, a path step) stays on its arm's branch:
                // continuity matters there, and its lead seldom needs another.
                if self.warm {
                    vec![q]
                } else {
                    self.with_branches(q)
                }
            }
            None if self.params.grasp_starts => {
                self.deferred = false;
                self.grasp_starts()
            }
            None => Vec::new(),
        };
        let branches = if led { first.len() - 1 } else { 0 };
        self.open(first, branches);
    }

    /// The first trial: the lead when there are starts to lead (and the lead is on), else a
    /// batch; `branches` of the starts are other arm branches of the first.
    pub(super) fn open(&mut self, first: Vec<Vec<f32>>, branches: usize) {
        if first.is_empty() || self.params.lead == 0 {
            self.new_batch(first, branches);
        } else {
            self.start_lead(first, branches);
        }
    }

    /// Starts a batch: `first` (if any), then points of the start sequence up to the batch
    /// size. The pool's slots are reused: no allocation after the first batch but the
    /// starts'.
    pub(super) fn new_batch(&mut self, first: Vec<Vec<f32>>, branches: usize) {
        if self.params.give_up_after > 0 && (self.env.is_some() || self.pending.is_some()) {
            // In a scene: a grasp whose retrials keep ending in the same compromise (most
            // often a pair pinned at the margin) is given up, and so is one whose kinematic
            // race keeps failing to reach it at all.
            let patience = if self.env.is_some() {
                self.params.give_up_after
            } else {
                self.params.give_up_after.saturating_mul(KINEMATIC_PATIENCE)
            };
            if self.best_f < self.gain_ref * (1.0 - GAIN) {
                self.gain_ref = self.best_f;
                self.stale = 0;
            } else {
                self.stale += 1;
                if self.stale >= patience {
                    self.outline.events.push(FastEvent::GaveUp {
                        trials: patience,
                        kinematic: self.env.is_none(),
                    });
                    self.gave_up = true;
                    self.status = Status::NotFound;
                    return;
                }
            }
        }
        let size = (self.params.batch as usize).max(first.len());
        self.members.clear();
        // The lead's survivor, if any, is in slot 0 and races with the new starts.
        let from = usize::from(self.carried);
        if self.carried {
            self.members.push(0);
        }
        self.load_starts(from, &first, size);
        self.carried = false;
        self.begin(false, self.params.first_round);
        self.trial_event(false, (size - from).saturating_sub(first.len()), branches);
    }

    pub(super) fn trial_event(&mut self, lead: bool, drawn: usize, branches: usize) {
        self.outline.events.push(FastEvent::Trial {
            trial: self.batches,
            lead,
            starts: self.members.len(),
            drawn,
            branches,
            round: self.round,
        });
    }

    /// `q` and the [`BRANCH_STARTS`] other arm branches of it ([`arm_branches`]) that the
    /// penalty likes best, in the penalty's order (`q` first on a tie), the lead running them
    /// one after the other.
    fn with_branches(&self, q: Vec<f32>) -> Vec<Vec<f32>> {
        let model: &HandArm = self.model.borrow();
        let Some(env) = &self.env else {
            return vec![q];
        };
        let mut prox = Vec::new();
        let mut pen = |b: &[f32]| penalty(env, &model.forward(b), &mut prox).0;
        let mut scored: Vec<(f32, Vec<f32>)> =
            arm_branches(model, &q, self.params.tolerances.weight_l)
                .into_iter()
                .map(|b| (pen(&b), b))
                .collect();
        scored.sort_by(|x, y| x.0.total_cmp(&y.0));
        scored.truncate(BRANCH_STARTS);
        scored.insert(0, (pen(&q), q));
        // A stable sort: q, first, stays ahead of a branch the penalty rates the same.
        scored.sort_by(|x, y| x.0.total_cmp(&y.0));
        scored.into_iter().map(|(_, b)| b).collect()
    }

    /// The lead: the warm start and the starts fitted to the grasp run alone first, each for
    /// [`FastParams::lead`] iterations; the best of them then joins the race.
    pub(super) fn start_lead(&mut self, first: Vec<Vec<f32>>, branches: usize) {
        self.members.clear();
        self.load_starts(0, &first, first.len());
        self.begin(true, self.params.lead);
        self.trial_event(true, 0, branches);
    }

    /// Loads pool slots `from..size`: the `given` starts first ([`FastParams::lambda_start`]),
    /// then points of the race's sequence ([`FastParams::lambda_sequence`]); the live ones join
    /// the members.
    ///
    /// [`FastParams::lambda_start`]: crate::solver::FastParams::lambda_start
    /// [`FastParams::lambda_sequence`]: crate::solver::FastParams::lambda_sequence
    pub(super) fn load_starts(&mut self, from: usize, given: &[Vec<f32>], size: usize) {
        for slot in from..size {
            match given.get(slot - from) {
                Some(q) => self.load(slot, q, self.params.lambda_start),
                None => {
                    self.next_start += 1;
                    let q = race_start(self.model.borrow(), self.next_start - 1);
                    self.load(slot, &q, self.params.lambda_sequence);
                }
            }
            if !self.candidates[slot].stalled {
                self.members.push(slot);
            }
            self.keep_best(slot);
        }
    }

    /// A new trial (lead or race) begins, its members getting `round` iterations each.
    pub(super) fn begin(&mut self, leading: bool, round: u32) {
        self.batches += 1;
        self.leading = leading;
        self.round = round;
        self.cursor = 0;
        self.used = 0;
    }

    /// Ends a round: the better half of the members (by F, ties by order) goes on with twice
    /// the iterations; one left runs to the end.
    pub(super) fn end_round(&mut self) {
        let cands = &self.candidates;
        self.members.retain(|&i| !cands[i].stalled);
        self.members
            .sort_by(|&x, &y| cands[x].score.total_cmp(&cands[y].score).then(x.cmp(&y)));
        if self.leading && self.deferred {
            // The warm start's lead is over: the grasp's starts lead next, in the same trial.
            self.deferred = false;
            let starts = self.grasp_starts();
            if !starts.is_empty() {
                self.batches -= 1;
                self.start_lead(starts, 0);
                return;
            }
        }
        if self.leading {
            // The lead is over: its best start, moved to slot 0, races with a new batch.
            self.leading = false;
            if let Some(&best) = self.members.first() {
                self.candidates.swap(0, best);
                self.carried = true;
            }
            self.batches -= 1; // the lead and its race are one trial
            self.new_batch(Vec::new(), 0);
            return;
        }
        let keep = self.members.len().div_ceil(2);
        self.members.truncate(keep);
        self.round = if self.members.len() <= 1 {
            0
        } else {
            self.round.saturating_mul(2)
        };
        self.cursor = 0;
        self.used = 0;
        self.outline.events.push(FastEvent::Round {
            kept: self.members.len(),
            next: self.round,
        });
    }
}
