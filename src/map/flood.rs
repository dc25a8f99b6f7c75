//! A map's second pass: every cell its slab's serpentine did not find is tried again from
//! each of its neighbours that was found (one step along x, y, z or the yaw), and every cell
//! found so opens its own neighbours to the next round, until a round finds nothing.
//!
//! The grasp is the same in every cell, in the object's frame, so a neighbour's answer holds
//! the hand nearly as this cell needs it; what the serpentine misses is mostly a neighbour it
//! never started from (the one above, or at the next yaw, or on the other side of the row).
//! Each retry is a short warm-started solve without the certificate (the first pass ran it).
//! A round's retries start only from answers found before the round, so the threads that
//! share a round out cannot change its answers: the map is the same for any number.
//!
//! Where the arm allows it ([`Turns`]), a cell's images turned about the base's z axis by
//! steps of the yaw count as neighbours too: their answers, turned back, take it.
//!
//! When a round has no warm retries left, some of the cells still open with at least
//! [`SEED_NEIGHBOURS`] found neighbours are solved once more, cold: from the method's own
//! starts, with [`ReachMap::seed_iterations`]. Such a cell sits in a found region whose
//! answers lie on another branch than the one it needs (at the edge of the reach, the wrist
//! turned and the fingers folded otherwise); one cold answer there opens its neighbours to
//! the warm rounds again, and they fill the rest of that branch. A cold round takes every
//! [`SEED_STRIDE`]-th such cell; the cold rounds end when one finds fewer than one cell in
//! [`SEED_YIELD`], where the rest would mostly cost their whole budget for nothing.

use super::turns::Turns;
use super::{Arrays, CellStatus, Grid, ReachMap};
use crate::error::Result;
use crate::kinematics::{HandArm, JointKind};

/// Iterations of each retry: the warm start's lead alone and a short race after it.
pub const RETRY_ITERATIONS: u32 = 30;

/// Iterations of a cold retry, by default ([`ReachMap::seed_iterations`]).
pub const SEED_ITERATIONS: u32 = 1000;

/// The found neighbours (of a cell's eight on the grid) that make an open cell worth a cold
/// retry. Fewer are mostly cells past the edge of the reach: of 300 cold solves of the
/// UR5 + Allegro's 50 mm map with 10,000 iterations, those with 1, 2, 3 and 4 or more found
/// neighbours were found 2%, 5%, 13% and 31% of the time.
pub const SEED_NEIGHBOURS: usize = 4;

/// A cold round takes every `SEED_STRIDE`-th cell (in index order) of those it may take, so
/// that the warm rounds after it reach the rest of a branch it opens before they are retried
/// cold themselves, and so that a round that finds little costs little.
pub const SEED_STRIDE: usize = 8;

/// The cold rounds end after one that finds fewer than one cell in `SEED_YIELD` of those it
/// retried. On the 50 mm maps of the README, cold solves of 400 cells with 4 found neighbours
/// found 24 (6%) for the UR5 + Allegro, each then opening several more to the warm rounds,
/// and 6 (1.5%) for the RX90 + MA-I.
pub const SEED_YIELD: usize = 50;

/// The bit of [`Flood`]'s `tried` that marks a cell retried cold.
const SEEDED: u16 = 1 << 15;

/// One retry: a cell and, in order, the found neighbours' answers it starts from.
#[derive(Clone, Debug, PartialEq)]
pub struct Retry {
    /// The cell's flat index.
    pub cell: usize,
    /// The found neighbours' answers (radians), in order.
    pub starts: Vec<Vec<f32>>,
    /// Whether it is a cold retry: from the method's own starts (`starts` is empty), with
    /// [`ReachMap::seed_iterations`].
    pub cold: bool,
}

/// What a retry gave: the cell, whether found (its answer) and its cost.
#[derive(Clone, Debug, PartialEq)]
pub struct Retried {
    /// The cell's flat index.
    pub cell: usize,
    /// The configuration found, if any.
    pub joints: Option<Vec<f32>>,
    /// Iterations of its solves.
    pub iterations: u32,
    /// Their wall time (µs).
    pub micros: f32,
}

/// The rounds of the second pass: which neighbours each cell has been retried from, and the
/// cells of the next round.
#[derive(Clone, Debug, Default)]
pub struct Flood {
    /// Per cell, a bit per neighbour (in [`Grid::neighbours`] order, then bit 8 + t for its
    /// image under the t-th of [`Turns::steps`]) already started from, and [`SEEDED`].
    tried: Vec<u16>,
    /// The cells of the next round so far (unsorted, maybe repeated or found since).
    next: Vec<usize>,
    /// The slabs it may retry cells of: `[first, end)`.
    slabs: (usize, usize),
    /// The turns that map the problem onto itself, if any ([`ReachMap::flood_within`]).
    turns: Option<Turns>,
    /// Whether a round that has no warm retries retries cells cold ([`Flood::with_seeds`]):
    /// false again once a cold round found too few.
    seeds: bool,
    /// The last cold round's retries and how many of them found their cells.
    cold: (usize, usize),
    /// Whether the round being applied is a cold one.
    cold_now: bool,
}

/// Whether a cell may be found by a retry: not found, or (in a scene) reaching but colliding.
fn open(status: u8) -> bool {
    status == CellStatus::NotFound as u8 || status == CellStatus::Collides as u8
}

/// `q` with each revolute joint beyond ±π turned a whole turn toward zero where its limits
/// allow: the same configuration by other joint values. A joint that spans more than a turn
/// (the UR5's ±360°) may hold a neighbour's answer near its limit where this cell needs it
/// past the limit; the other value has room. `None` when no joint turns.
fn unwound(model: &HandArm, q: &[f32]) -> Option<Vec<f32>> {
    let mut out = q.to_vec();
    let mut turned = false;
    for (j, v) in out.iter_mut().enumerate() {
        if model.kind(j) != JointKind::Revolute || v.abs() <= std::f32::consts::PI {
            continue;
        }
        let w = *v - std::f32::consts::TAU * v.signum();
        let (lo, hi) = model.limits(j);
        if (lo..=hi).contains(&w) {
            *v = w;
            turned = true;
        }
    }
    turned.then_some(out)
}

impl Grid {
    /// Cell `i`'s neighbours one step along ±x, ±y, ±z and ±yaw (the yaws wrap around 360°),
    /// each once, as (its bit, its flat index).
    #[must_use]
    pub fn neighbours(&self, i: usize) -> Vec<(u8, usize)> {
        let here = self.at(i);
        let shape = self.shape();
        let mut out: Vec<(u8, usize)> = Vec::with_capacity(8);
        for axis in 0..4 {
            let (n, c) = (shape[axis], here[axis]);
            for (k, up) in [false, true].into_iter().enumerate() {
                let next = match (up, axis == 3) {
                    (false, false) if c > 0 => c - 1,
                    (true, false) if c + 1 < n => c + 1,
                    (false, true) if n > 1 => (c + n - 1) % n,
                    (true, true) if n > 1 => (c + 1) % n,
                    _ => continue,
                };
                let mut at = here;
                at[axis] = next;
                let j = self.index(at[0], at[1], at[2], at[3]);
                if j != i && !out.iter().any(|&(_, o)| o == j) {
                    out.push(((2 * axis + k) as u8, j));
                }
            }
        }
        out
    }
}

impl Flood {
    /// The first round: every open cell with a found neighbour (or, with `turns`, a found
    /// image).
    #[must_use]
    pub fn new(grid: &Grid, status: &[u8], turns: Option<Turns>) -> Flood {
        Flood::within(grid, status, (0, grid.slabs()), turns)
    }

    /// [`Flood::new`] for the cells of slabs `[first, end)` alone (slab `iz · nyaw + iyaw`),
    /// retried from their neighbours in those slabs alone: what a page's worker that solves
    /// those slabs has.
    #[must_use]
    pub fn within(
        grid: &Grid,
        status: &[u8],
        slabs: (usize, usize),
        turns: Option<Turns>,
    ) -> Flood {
        let mut flood = Flood {
            tried: vec![0; status.len()],
            next: Vec::new(),
            slabs,
            turns,
            seeds: false,
            cold: (0, 0),
            cold_now: false,
        };
        flood.next = flood.first_round(grid, status);
        flood
    }

    /// This flood, with cold retries when `on` (the rounds without warm retries: every
    /// [`SEED_STRIDE`]-th open cell of its slabs with [`SEED_NEIGHBOURS`] found neighbours
    /// there, each once, until a cold round finds fewer than one in [`SEED_YIELD`]).
    #[must_use]
    pub fn with_seeds(self, on: bool) -> Flood {
        Flood { seeds: on, ..self }
    }

    /// Every open cell of its slabs with a found neighbour (or image).
    fn first_round(&self, grid: &Grid, status: &[u8]) -> Vec<usize> {
        (0..status.len())
            .filter(|&i| {
                self.holds(grid, i)
                    && open(status[i])
                    && self
                        .sources(grid, i)
                        .any(|(_, j)| self.holds(grid, j) && status[j] == CellStatus::Found as u8)
            })
            .collect()
    }

    /// The cells that may start from cell `c`'s answer: its neighbours, and the cells whose
    /// images it is ([`Grid::turned_from`]).
    fn starters(&self, grid: &Grid, c: usize) -> Vec<usize> {
        let mut out: Vec<usize> = grid.neighbours(c).into_iter().map(|(_, j)| j).collect();
        if let Some(t) = &self.turns {
            for &m in &t.steps {
                out.extend(grid.turned_from(c, m).into_iter().filter(|&i| i != c));
            }
        }
        out
    }

    /// The cells whose answers cell `i` may start from, each with its bit: its neighbours,
    /// then its images under the turns (bit 8 + t for the t-th turn).
    fn sources<'s>(&'s self, grid: &'s Grid, i: usize) -> impl Iterator<Item = (u16, usize)> + 's {
        let images = self.turns.iter().flat_map(move |t| {
            t.steps
                .iter()
                .enumerate()
                .filter_map(move |(k, &m)| Some((8 + k as u16, grid.turned(i, m)?)))
        });
        grid.neighbours(i)
            .into_iter()
            .map(|(b, j)| (u16::from(b), j))
            .chain(images)
            .filter(move |&(_, j)| j != i)
    }

    /// Whether cell `i` is in its slabs.
    fn holds(&self, grid: &Grid, i: usize) -> bool {
        let [_, _, iz, iyaw] = grid.at(i);
        let slab = iz * grid.yaw_deg.len() + iyaw;
        (self.slabs.0..self.slabs.1).contains(&slab)
    }

    /// The next round's retries in index order (none: the pass is over), each from the found
    /// neighbours it has not been started from yet, which are marked tried; when there are
    /// none and it seeds, the cold retries of every [`SEED_STRIDE`]-th cell of those that
    /// have [`SEED_NEIGHBOURS`] found neighbours and were not retried cold yet, unless the
    /// last cold round found fewer than one in [`SEED_YIELD`] of its cells.
    pub fn round(&mut self, grid: &Grid, m: &Arrays) -> Vec<Retry> {
        self.cold_now = false;
        let warm = self.warm_round(grid, m);
        if !warm.is_empty() || !self.seeds {
            return warm;
        }
        let (last, found) = self.cold;
        if last > 0 && found * SEED_YIELD < last {
            self.seeds = false;
            return Vec::new();
        }
        self.cold_round(grid, m)
    }

    /// The cold retries of a round ([`Flood::round`]), marked, and counted.
    fn cold_round(&mut self, grid: &Grid, m: &Arrays) -> Vec<Retry> {
        let found = |j: usize| m.status[j] == CellStatus::Found as u8 && self.holds(grid, j);
        let cells: Vec<usize> = (0..m.status.len())
            .filter(|&i| {
                self.holds(grid, i)
                    && open(m.status[i])
                    && self.tried[i] & SEEDED == 0
                    && grid
                        .neighbours(i)
                        .iter()
                        .filter(|&&(_, j)| found(j))
                        .count()
                        >= SEED_NEIGHBOURS
            })
            .step_by(SEED_STRIDE)
            .collect();
        self.cold = (cells.len(), 0);
        self.cold_now = true;
        cells
            .into_iter()
            .map(|i| {
                self.tried[i] |= SEEDED;
                Retry {
                    cell: i,
                    starts: Vec::new(),
                    cold: true,
                }
            })
            .collect()
    }

    /// The warm retries of a round ([`Flood::round`]).
    fn warm_round(&mut self, grid: &Grid, m: &Arrays) -> Vec<Retry> {
        let dof = m.dof();
        let mut cells = std::mem::take(&mut self.next);
        cells.sort_unstable();
        cells.dedup();
        let mut out = Vec::new();
        // A cell found since it was added is not open any more.
        for i in cells.into_iter().filter(|&i| open(m.status[i])) {
            let mut starts = Vec::new();
            let sources: Vec<(u16, usize)> = self.sources(grid, i).collect();
            for (bit, j) in sources {
                let found = m.status[j] == CellStatus::Found as u8 && self.holds(grid, j);
                if found && self.tried[i] & (1 << bit) == 0 {
                    self.tried[i] |= 1 << bit;
                    let q = &m.joints[j * dof..(j + 1) * dof];
                    // An image's answer, turned back.
                    let start = match (bit.checked_sub(8), &self.turns) {
                        (Some(k), Some(t)) => t.start(grid, q, t.steps[usize::from(k)]),
                        _ => Some(q.to_vec()),
                    };
                    starts.extend(start);
                }
            }
            if !starts.is_empty() {
                out.push(Retry {
                    cell: i,
                    starts,
                    cold: false,
                });
            }
        }
        out
    }

    /// Writes answers of the current round into `m` (costs added to the first pass's); the
    /// open neighbours of the cells found join the next round. A round's answers may be
    /// written all at once or one by one: its retries' starts were taken when it began.
    pub fn apply(&mut self, grid: &Grid, m: &mut Arrays, done: &[Retried]) {
        let dof = m.dof();
        for r in done {
            m.iterations[r.cell] = m.iterations[r.cell].saturating_add(r.iterations);
            m.micros[r.cell] += r.micros;
            if let Some(q) = &r.joints {
                if self.cold_now {
                    self.cold.1 += 1;
                }
                m.status[r.cell] = CellStatus::Found as u8;
                m.joints[r.cell * dof..(r.cell + 1) * dof].copy_from_slice(q);
                for j in self.starters(grid, r.cell) {
                    if open(m.status[j]) && self.holds(grid, j) {
                        self.next.push(j);
                    }
                }
            }
        }
    }
}

impl ReachMap<'_> {
    /// One retry: a solve of the cell from each found neighbour's answer in turn,
    /// [`RETRY_ITERATIONS`] each (at most the map's budget) and no certificate, until one is
    /// found, with or without [`ReachMap::miss_iterations`]. A cold retry is one solve from
    /// the method's own starts with [`ReachMap::seed_iterations`] (at least 1) and no
    /// certificate.
    pub fn retry(&self, r: &Retry) -> Result<Retried> {
        let [ix, iy, iz, iyaw] = self.grid.at(r.cell);
        let grasp = super::place(self.grasp, &self.grid.pose(ix, iy, iz, iyaw))?;
        let mut out = Retried {
            cell: r.cell,
            joints: None,
            iterations: 0,
            micros: 0.0,
        };
        if r.cold {
            let cold = ReachMap {
                config: self
                    .config
                    .with_certify_after(0)
                    .with_max_iterations(self.seed_iterations.max(1)),
                collider: self.collider.clone(),
                ..*self
            };
            let cell = cold.cell(&grasp, None)?;
            out.iterations = cell.iterations;
            out.micros = cell.micros;
            out.joints = cell.joints.filter(|_| cell.status == CellStatus::Found);
            return Ok(out);
        }
        let budget = self.config.tolerances().max_iterations;
        let short = ReachMap {
            config: self
                .config
                .with_certify_after(0)
                .with_max_iterations(RETRY_ITERATIONS.min(budget)),
            collider: self.collider.clone(),
            ..*self
        };
        for q in &r.starts {
            for start in std::iter::once(q.clone()).chain(unwound(self.model, q)) {
                let cell = short.cell(&grasp, Some(start))?;
                out.iterations = out.iterations.saturating_add(cell.iterations);
                out.micros += cell.micros;
                if cell.status == CellStatus::Found {
                    out.joints = cell.joints;
                    return Ok(out);
                }
            }
        }
        Ok(out)
    }

    /// The second pass over slabs `[first, end)` of a map whose first pass gave `status`
    /// ([`Flood::within`]), turning where [`ReachMap::turns`] asks and the arm allows it, and
    /// retrying cold unless [`ReachMap::seed_iterations`] is 0.
    #[must_use]
    pub fn flood_within(&self, status: &[u8], slabs: (usize, usize)) -> Flood {
        let turns = self
            .turns
            .then(|| Turns::of(self.model, self.grid))
            .flatten();
        Flood::within(self.grid, status, slabs, turns).with_seeds(self.seed_iterations > 0)
    }

    /// The whole second pass, each round's retries solved by `solve` (in order; the command
    /// line shares them out to threads): the number of rounds.
    pub fn flood_with<F>(&self, m: &mut Arrays, mut solve: F) -> Result<usize>
    where
        F: FnMut(&[Retry]) -> Result<Vec<Retried>>,
    {
        let mut flood = self.flood_within(&m.status, (0, self.grid.slabs()));
        let mut rounds = 0;
        loop {
            let round = flood.round(self.grid, m);
            if round.is_empty() {
                return Ok(rounds);
            }
            rounds += 1;
            let done = solve(&round)?;
            flood.apply(self.grid, m, &done);
        }
    }

    /// The whole second pass on this thread: the number of rounds.
    pub fn flood(&self, m: &mut Arrays) -> Result<usize> {
        self.flood_with(m, |round| round.iter().map(|r| self.retry(r)).collect())
    }
}
