//! The fast solver's outline (beyond the paper: its own listing, not the paper's) and the lines
//! one recorded iteration of it ran, each with the values it used: what the page's stepper
//! lights when the fast solver ran. The sequence is read off the solver's own report of each
//! step ([`FastStep`]: the trial begun, the LM step and whether it was kept, the decrement
//! test, the rounds of the race, the rigid palm's test), not simulated. A lit line is the one
//! that has just run.

use super::pseudocode::LineRun;
use crate::solver::{FastEvent, FastParams, FastStep};

/// The fast solver's outline, line by line.
pub const FAST_LINES: [&str; 17] = [
    "FastSolve(F*₁, …, F*_K)",
    "  IF a bound fails RETURN unreachable",
    "  i = 0",
    "  REPEAT",
    "    IF i = C AND no palm pose: unreachable",
    "    IF none racing: new trial, round = R₀",
    "    s = the start whose turn it is",
    "    Δθ = (JᵀJ + λI)⁻¹ Jᵀe",
    "    keep Δθ IF it lowers |e|: λ/3, else 4λ",
    "    i = i + 1",
    "    10th of s: (F_ant−F)/F < δ ⇒ s stalls",
    "    IF F_s < ε (clear) THEN RETURN θ_s",
    "    IF its round is done: next start",
    "    IF all had their round: keep best half",
    "  UNTIL i ≥ I_max",
    "  RETURN solution not found",
    "  (scene) collides: race again in the scene",
];

/// Indices into [`FAST_LINES`], each named after its line.
#[allow(missing_docs)]
pub mod fast_line {
    pub const HEAD: u8 = 0;
    pub const BOUNDS: u8 = 1;
    pub const I0: u8 = 2;
    pub const REPEAT: u8 = 3;
    pub const PALM: u8 = 4;
    pub const TRIAL: u8 = 5;
    pub const TURN: u8 = 6;
    pub const STEP: u8 = 7;
    pub const KEEP: u8 = 8;
    pub const INCREMENT: u8 = 9;
    pub const DECREMENT: u8 = 10;
    pub const RETURN: u8 = 11;
    pub const NEXT: u8 = 12;
    pub const ROUND: u8 = 13;
    pub const UNTIL: u8 = 14;
    pub const NOT_FOUND: u8 = 15;
    pub const SCENE: u8 = 16;
}

fn kv(k: &str, v: String) -> (String, String) {
    (k.to_string(), v)
}

fn round_words(round: u32) -> String {
    if round == 0 {
        "to the end (one start left)".into()
    } else {
        format!("{round} iterations each")
    }
}

/// Builds the lines of one step in the order they ran.
struct Lines<'a> {
    out: Vec<LineRun>,
    iteration: u32,
    trial: u32,
    params: &'a FastParams,
    /// After the step's LM iteration: which of the checks that follow it have been shown.
    after_lm: bool,
    decrement: bool,
    returned: bool,
    next: bool,
}

impl Lines<'_> {
    fn push(&mut self, line: u8, watch: Vec<(String, String)>) {
        self.out.push(LineRun {
            line,
            iteration: self.iteration,
            trial: self.trial,
            watch,
        });
    }

    /// The checks after the LM iteration that ran without effect, up to (not including) the
    /// decrement test (`upto` 0), the return (1) or the turn (2).
    fn checks_before(&mut self, upto: u8) {
        if !self.after_lm {
            return;
        }
        if upto >= 1 && !self.decrement {
            self.decrement = true;
            self.push(
                fast_line::DECREMENT,
                vec![kv("10 more iterations of s", "no".into())],
            );
        }
        if upto >= 2 && !self.returned {
            self.returned = true;
            let eps = self.params.tolerances.epsilon;
            self.push(
                fast_line::RETURN,
                vec![kv("ε", format!("{eps}")), kv("returns", "false".into())],
            );
        }
    }
}

/// The lines step `r` of the fast solver ran, in order (`first`: it is the first step, which
/// also holds the solver's first trial). `trial` is the trial the step began in.
#[must_use]
pub fn fast_iteration_lines(
    r: &FastStep,
    params: &FastParams,
    first: bool,
    trial: u32,
) -> Vec<LineRun> {
    use fast_line as l;
    let i = r.iteration;
    let tol = &params.tolerances;
    let mut s = Lines {
        out: Vec::new(),
        iteration: i,
        trial,
        params,
        after_lm: false,
        decrement: false,
        returned: false,
        next: false,
    };
    if first {
        s.push(l::HEAD, Vec::new());
        s.push(l::BOUNDS, vec![kv("a bound fails", "no".into())]);
        s.push(l::I0, vec![kv("i", "0".into())]);
    }
    // The iteration number before the step (the palm's test runs before i = i + 1).
    let ran_lm = r.events.iter().any(|e| matches!(e, FastEvent::Lm { .. }));
    let before = if ran_lm { i.saturating_sub(1) } else { i };
    let palm = |proved: Option<bool>| {
        let mut w = vec![
            kv("i", before.to_string()),
            kv("C", params.certify_after.to_string()),
        ];
        match proved {
            None => w.push(kv("the palm's test runs", "no (i ≠ C)".into())),
            Some(p) => {
                w.push(kv("the palm's test runs", "yes (i = C)".into()));
                w.push(kv(
                    "it proves the grasp unreachable",
                    if p { "yes: RETURN unreachable" } else { "no" }.into(),
                ));
            }
        }
        w
    };
    // The solver's first trial begins before its first iteration: its lines come first.
    let mut events = r.events.iter().peekable();
    if first {
        while let Some(FastEvent::Trial { .. }) = events.peek() {
            let e = events.next().expect("peeked");
            trial_lines(&mut s, e);
        }
    }
    s.push(l::REPEAT, Vec::new());
    if !matches!(events.peek(), Some(FastEvent::Certificate { .. })) {
        s.push(l::PALM, palm(None));
    }
    for e in events {
        match *e {
            FastEvent::Certificate { proved } => s.push(l::PALM, palm(Some(proved))),
            FastEvent::Trial { .. } | FastEvent::GaveUp { .. } => {
                s.checks_before(2);
                trial_lines(&mut s, e);
            }
            FastEvent::IntoScene { led } => {
                s.checks_before(1);
                if s.after_lm && !s.returned {
                    s.returned = true;
                    let why = if led {
                        "F_s < ε, but s collides"
                    } else {
                        "the kinematic race's iterations are spent"
                    };
                    s.push(l::RETURN, vec![kv("returns", format!("false: {why}"))]);
                }
                let by = if led {
                    "the kinematic answer, which collides"
                } else {
                    "the grasp's starts (the kinematic race found nothing in its iterations)"
                };
                s.push(l::SCENE, vec![kv("led by", by.into())]);
            }
            FastEvent::Lm {
                slot,
                racing,
                used,
                round,
                lambda,
                lambda_after,
                accepted,
                before: b,
                after,
            } => {
                let its = if round == 0 {
                    format!("{used} (runs to the end)")
                } else {
                    format!("{used} of {round}")
                };
                s.push(
                    l::TURN,
                    vec![
                        kv("s", format!("start {slot}")),
                        kv("racing", racing.to_string()),
                        kv("its iterations this round", its),
                    ],
                );
                s.push(l::STEP, vec![kv("λ", format!("{lambda:.3e}"))]);
                let mut keep = vec![
                    kv("F_s before", format!("{b:.4e}")),
                    kv("kept", if accepted { "yes" } else { "no" }.into()),
                    kv("F_s now", format!("{after:.4e}")),
                    kv("λ now", format!("{lambda_after:.3e}")),
                ];
                if lambda_after > params.lambda_max {
                    keep.push(kv("λ past its maximum", "s stalls".into()));
                }
                s.push(l::KEEP, keep);
                s.push(l::INCREMENT, vec![kv("i", i.to_string())]);
                s.after_lm = true;
            }
            FastEvent::Decrement { relative, stalled } => {
                s.decrement = true;
                let rel = relative.map_or("— (no F_ant yet)".into(), |v| format!("{v:.4}"));
                s.push(
                    l::DECREMENT,
                    vec![
                        kv("10 more iterations of s", "yes".into()),
                        kv("(F_ant − F)/F", rel),
                        kv("δ", format!("{}", tol.delta)),
                        kv("s stalls", if stalled { "yes" } else { "no" }.into()),
                    ],
                );
            }
            FastEvent::Found => {
                s.checks_before(1);
                s.returned = true;
                s.push(
                    l::RETURN,
                    vec![
                        kv("ε", format!("{}", tol.epsilon)),
                        kv("returns", "true".into()),
                    ],
                );
            }
            FastEvent::NextStart => {
                s.checks_before(2);
                s.next = true;
                s.push(l::NEXT, vec![kv("the next start's turn", "yes".into())]);
            }
            FastEvent::Round { kept, next } => s.push(
                l::ROUND,
                vec![kv("kept", kept.to_string()), kv("round", round_words(next))],
            ),
            FastEvent::Exhausted => {
                s.checks_before(2);
                let until = format!("true ({i} ≥ {})", tol.max_iterations);
                s.push(l::UNTIL, vec![kv("i ≥ I_max", until)]);
                s.push(l::NOT_FOUND, vec![kv("i", i.to_string())]);
            }
        }
    }
    let ended = r.events.iter().any(|e| {
        matches!(
            e,
            FastEvent::Found
                | FastEvent::Exhausted
                | FastEvent::GaveUp { .. }
                | FastEvent::Certificate { proved: true }
        )
    });
    if !ended {
        s.checks_before(2);
        if s.after_lm && !s.next {
            s.push(l::NEXT, vec![kv("the next start's turn", "no".into())]);
        }
        let until = format!("false ({i} < {})", tol.max_iterations);
        s.push(l::UNTIL, vec![kv("i ≥ I_max", until)]);
    }
    s.out
}

/// The lines of a trial begun, or of a scene solve given up.
fn trial_lines(s: &mut Lines, e: &FastEvent) {
    match *e {
        FastEvent::Trial {
            trial,
            lead,
            starts,
            drawn,
            branches,
            round,
        } => {
            s.trial = trial;
            let what = if lead && branches > 0 {
                format!(
                    "the lead: {starts} starts (the colliding kinematic answer and {branches} \
                     other branch{} of its arm, the hand where it is), each run alone",
                    if branches == 1 { "" } else { "es" }
                )
            } else if lead {
                format!(
                    "the lead: {starts} start{} (a warm start, the starts fitted to the grasp), \
                     each run alone",
                    if starts == 1 { "" } else { "s" }
                )
            } else {
                format!(
                    "a race of {starts} starts, {drawn} of them the start sequence's next points"
                )
            };
            let mut watch = vec![
                kv("trial", trial.to_string()),
                kv("starts", what),
                kv("round", round_words(round)),
            ];
            // The λ each new start begins with (a lead's survivor keeps its own).
            if lead {
                watch.push(kv(
                    "λ of each start",
                    format!("{:.3e}", s.params.lambda_start),
                ));
            } else if drawn > 0 {
                watch.push(kv(
                    "λ of each start sequence point",
                    format!("{:.3e}", s.params.lambda_sequence),
                ));
            }
            s.push(fast_line::TRIAL, watch);
        }
        FastEvent::GaveUp { trials, kinematic } => {
            let why = if kinematic {
                format!(
                    "the last {trials} trials of the kinematic race came no closer to the \
                     targets (F down by less than 1%): not found"
                )
            } else {
                format!(
                    "the last {trials} trials ended in the same compromise (F + penalty/K \
                     down by less than 1%): not found"
                )
            };
            s.push(fast_line::TRIAL, vec![kv("gave up", why)]);
        }
        _ => {}
    }
}
