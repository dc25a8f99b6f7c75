//! What the page's stepper reads of the current run: the paper's algorithm and the lines each
//! iteration ran ([`super::pseudocode`]), or, when the fast solver ran, its own outline and
//! the lines of each of its steps ([`super::outline`]).

use super::outline;
use super::pseudocode::{iteration_lines, LineRun, LINES};

impl super::Demo {
    /// Whether the stepper shows the fast solver's outline (the fast solver ran), not the
    /// paper's algorithm.
    #[must_use]
    pub fn pseudocode_is_fast(&self) -> bool {
        !self.run.recording.fast_steps.is_empty()
    }

    /// The listing the stepper shows for the current run: the paper's algorithm, or the fast
    /// solver's outline when it ran.
    #[must_use]
    pub fn pseudocode_text(&self) -> &'static [&'static str] {
        if self.pseudocode_is_fast() {
            &outline::FAST_LINES
        } else {
            &LINES
        }
    }

    /// Iterations of the run whose lines can be shown (the paper's method's or the fast
    /// solver's; 0 for DLS).
    #[must_use]
    pub fn pseudocode_iterations(&self) -> usize {
        let rec = &self.run.recording;
        rec.reports.len().max(rec.fast_steps.len())
    }

    /// The lines iteration `i` (1-based) of the run ran, if it was recorded.
    #[must_use]
    pub fn pseudocode_lines(&self, i: usize) -> Option<Vec<LineRun>> {
        let steps = &self.run.recording.fast_steps;
        if !steps.is_empty() {
            let r = steps.get(i.checked_sub(1)?)?;
            let crate::SolverConfig::Fast(params) =
                super::page_config(crate::Method::Fast, &self.params)
            else {
                return None;
            };
            // The trial the step began in: the last one begun before it.
            let trial = steps[..i - 1]
                .iter()
                .rev()
                .flat_map(|s| s.events.iter().rev())
                .find_map(|e| match e {
                    crate::solver::FastEvent::Trial { trial, .. } => Some(*trial),
                    _ => None,
                })
                .unwrap_or(0);
            return Some(outline::fast_iteration_lines(r, &params, i == 1, trial));
        }
        let reports = &self.run.recording.reports;
        let r = reports.get(i.checked_sub(1)?)?;
        // F_ant: F at the last decrement test of this trial before iteration i.
        let f_ant = reports[..i - 1]
            .iter()
            .rev()
            .take_while(|p| p.trial == r.trial)
            .find(|p| p.check.is_some())
            .map(|p| p.objective_after);
        Some(iteration_lines(
            &self.model,
            r,
            &self.params.tolerances,
            f_ant,
            self.run.recording.started_warm,
        ))
    }
}
