//! What each step of the fast solver did, in the order it did it ([`FastStep`]): the trials
//! it began, the LM step it took and whether it kept it, the decrement test, the rounds of the
//! race, the rigid palm's test. The page's stepper lights the fast solver's outline from
//! these; recording them changes no answer.

/// One thing a step of the fast solver did.
#[derive(Clone, Debug, PartialEq)]
pub enum FastEvent {
    /// The rigid palm's test ran (after [`super::FastParams::certify_after`] iterations without
    /// an answer); `proved`: it proved the grasp unreachable, and the solve ended.
    Certificate {
        /// Whether it proved the grasp unreachable.
        proved: bool,
    },
    /// A trial began: the lead (the warm start and the starts fitted to the grasp, each run
    /// alone for the lead's iterations) or a race of a batch of starts.
    Trial {
        /// The trial's number (1: the first).
        trial: u32,
        /// Whether it is the lead.
        lead: bool,
        /// Starts racing in it.
        starts: usize,
        /// Of them, points of the start sequence (the rest: the lead's best, given starts).
        drawn: usize,
        /// Of them, in a scene's lead, other arm branches of the colliding kinematic answer.
        branches: usize,
        /// Iterations each start gets in the first round (0: the one start runs to the end).
        round: u32,
    },
    /// The kinematic race's answer collides (or it ran out of its iterations): the race
    /// begins again in the scene, led by that answer when there is one.
    IntoScene {
        /// Whether the colliding answer leads.
        led: bool,
    },
    /// In a scene, the last `trials` trials lowered the best score by less than 1%: the
    /// solve gave up, in the kinematic race (F alone: the targets out of its reach) or in
    /// the collision-aware one (F plus the penalty: the same compromise again).
    GaveUp {
        /// How many trials in a row.
        trials: u32,
        /// Whether it was the kinematic race.
        kinematic: bool,
    },
    /// One LM iteration of start `slot`.
    Lm {
        /// The pool slot of the start stepped.
        slot: usize,
        /// Starts racing this round.
        racing: usize,
        /// Its iterations this round before this one.
        used: u32,
        /// The round's length (0: the one start left runs to the end).
        round: u32,
        /// λ used.
        lambda: f32,
        /// λ after the step.
        lambda_after: f32,
        /// Whether the step lowered the error and was kept.
        accepted: bool,
        /// The start's score (F, plus the penalty's share in a scene) before and after.
        before: f32,
        /// The score after.
        after: f32,
    },
    /// The decrement test of the start stepped, every ten of its iterations.
    Decrement {
        /// `(F_ant − F)/F`, when there was an `F_ant`.
        relative: Option<f32>,
        /// Whether the start stalls (it leaves the race).
        stalled: bool,
    },
    /// The start reached ε (and is clear of the scene): the answer.
    Found,
    /// The start stepped has had its round (or stalled): the next start's turn.
    NextStart,
    /// Every start has had its round: the better half goes on.
    Round {
        /// Starts kept.
        kept: usize,
        /// Their next round's length (0: the one left runs to the end).
        next: u32,
    },
    /// The iteration budget is spent.
    Exhausted,
}

/// What one step did: the iteration count after it and its events, in order (the first step
/// also holds what the solver did before it: its first trial).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FastStep {
    /// Iterations after the step.
    pub iteration: u32,
    /// What it did.
    pub events: Vec<FastEvent>,
}
