//! The recording of a run's iterations, for the scrubber and the teaching panel: every
//! iteration's joints, objective and moves, decimated past a cap.

use serde::Serialize;

/// Most iterations kept for the scrubber; beyond it every other one is dropped and the stride
/// doubles (about 6 MB for the preset at the cap).
pub const RECORD_CAP: usize = 25_000;

/// One joint move of a recorded iteration: what the teaching panel draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MoveRecord {
    /// Joint-vector index.
    pub joint: u16,
    /// Value before and after (radians).
    pub from: f32,
    /// Value after (radians).
    pub to: f32,
    /// F(θ) = a cos θ + b sin θ + c over the joint (absolute θ).
    pub a: f32,
    /// Coefficient of sin θ.
    pub b: f32,
    /// Constant term.
    pub c: f32,
    /// A prismatic joint's quadratic `a d² + b d + c` instead.
    pub quadratic: bool,
}

/// The iterations of one solve, for replay.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    dof: usize,
    /// Iterations between kept frames (1, 2, 4, …).
    pub stride: u32,
    /// Iteration number of each kept frame (0 = the start).
    pub iterations: Vec<u32>,
    /// Joints of each kept frame, `dof` values each (radians).
    pub joints: Vec<f32>,
    /// Mean objective F of each kept frame.
    pub objective: Vec<f32>,
    /// The moves of each kept frame: the arm's, then each finger's (`1 + K` each).
    pub moves: Vec<MoveRecord>,
    /// Iterations that ended with a retrial.
    pub retrials: Vec<u32>,
    moves_per_frame: usize,
    /// The paper's method's step report of each of the first [`RECORD_CAP`] iterations (not
    /// strided): what the pseudocode stepper shows.
    pub reports: Vec<crate::solver::StepReport>,
    /// Whether the run began from a given configuration rather than `StartConfiguration()`.
    pub started_warm: bool,
    /// The fast solver's report of each of its first [`RECORD_CAP`] steps (not strided): what
    /// the stepper shows of its outline.
    pub fast_steps: Vec<crate::solver::FastStep>,
}

impl Recording {
    pub(super) fn new(dof: usize, fingers: usize) -> Recording {
        Recording {
            dof,
            stride: 1,
            moves_per_frame: fingers + 1,
            ..Recording::default()
        }
    }

    /// A recording of joints and F only, for methods that report no joint moves.
    pub(super) fn without_moves(dof: usize) -> Recording {
        Recording {
            dof,
            stride: 1,
            moves_per_frame: 0,
            ..Recording::default()
        }
    }

    /// Number of kept frames.
    #[must_use]
    pub fn len(&self) -> usize {
        self.iterations.len()
    }

    /// Whether nothing is recorded.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.iterations.is_empty()
    }

    /// Joints of frame `i`.
    #[must_use]
    pub fn frame(&self, i: usize) -> &[f32] {
        &self.joints[i * self.dof..(i + 1) * self.dof]
    }

    /// Moves of frame `i` (empty for the start frame and for methods other than the paper's).
    #[must_use]
    pub fn frame_moves(&self, i: usize) -> &[MoveRecord] {
        &self.moves[i * self.moves_per_frame..(i + 1) * self.moves_per_frame]
    }

    pub(super) fn push(&mut self, iteration: u32, q: &[f32], f: f32, moves: &[MoveRecord]) {
        if iteration % self.stride != 0 {
            return;
        }
        if self.len() >= RECORD_CAP {
            self.decimate();
            if iteration % self.stride != 0 {
                return;
            }
        }
        self.iterations.push(iteration);
        self.joints.extend_from_slice(q);
        self.objective.push(f);
        let mut m = moves.to_vec();
        m.resize(self.moves_per_frame, MoveRecord::default());
        self.moves.extend_from_slice(&m);
    }

    /// Keeps the start frame and every frame whose iteration is a multiple of the doubled stride.
    fn decimate(&mut self) {
        self.stride *= 2;
        let keep: Vec<usize> = (0..self.len())
            .filter(|&i| i == 0 || self.iterations[i] % self.stride == 0)
            .collect();
        let (d, m) = (self.dof, self.moves_per_frame);
        self.joints = keep
            .iter()
            .flat_map(|&i| self.joints[i * d..(i + 1) * d].to_vec())
            .collect();
        self.moves = keep
            .iter()
            .flat_map(|&i| self.moves[i * m..(i + 1) * m].to_vec())
            .collect();
        self.objective = keep.iter().map(|&i| self.objective[i]).collect();
        self.iterations = keep.iter().map(|&i| self.iterations[i]).collect();
    }
}
