//! The fast solver's parameters (its race, damping and, in a scene, when it gives up) and
//! the race's start sequence.

use serde::{Deserialize, Serialize};

use super::common::{start_configuration, Tolerances};
use super::lsq::check_damping;
use crate::error::{Error, Result};
use crate::kinematics::HandArm;

/// Parameters of the fast solver.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FastParams {
    /// L, ε and δ as in the paper; I_max counts LM iterations over every start
    /// ([`FAST_MAX_ITERATIONS`] by default).
    #[serde(flatten)]
    pub tolerances: Tolerances,
    /// Starts raced in each batch.
    pub batch: u32,
    /// Iterations each start of a batch gets in the first round (doubled every round).
    pub first_round: u32,
    /// Whether the starts fitted to the grasp ([`grasp_starts`](super::grasp_starts)) lead the first batch.
    pub grasp_starts: bool,
    /// Iterations the warm start and the grasp's starts get alone before the race (0: none).
    pub lead: u32,
    /// λ of the starts given to the race: the warm start, the starts fitted to the grasp and,
    /// in a scene, the lead's arm branches. Each is near an answer, where a Gauss–Newton step
    /// is the fast one.
    pub lambda_start: f32,
    /// λ of every start drawn from the race's start sequence ([`SEQUENCE_LAMBDA`] by default).
    pub lambda_sequence: f32,
    /// λ never goes below this.
    pub lambda_min: f32,
    /// A start whose λ grows past this has stalled.
    pub lambda_max: f32,
    /// In a scene: at most this many iterations of a kinematic race (no penalty) first. A
    /// kinematic answer that is collision-free is the answer; one that collides, or none
    /// within these iterations, starts the collision-aware race (the colliding answer
    /// leading). 0: the collision-aware race from the start.
    pub kinematic_first: u32,
    /// In a scene: retrials in a row that lower the best score (F plus the penalty) by less
    /// than 1% before the solve gives up, `"ended": "stalled"`; the kinematic race that comes
    /// first gives up after twice as many (of F alone), since no race finds a clear answer
    /// where it finds none at all (0: neither gives up, only I_max ends the solve).
    pub give_up_after: u32,
    /// Iterations after which a grasp not yet found is tested by the rigid-palm certificate
    /// ([`crate::kinematics::PalmBounds::certify`]); one it proves unreachable ends at once, `"ended":
    /// "unreachable"` (0: never). The distance bounds are tested before any iteration.
    pub certify_after: u32,
    /// Whether a grasp the rigid palm leaves undecided is searched again with each fingertip
    /// coupled to its contact normal ([`crate::kinematics::PalmBounds::certify_with`]): more
    /// proofs, each costing up to tens of ms (worth it with the default budget, not always
    /// with a small one).
    pub certify_normals: bool,
    /// Whether a grasp neither search proves unreachable is searched once more against each
    /// finger's voxel table of its real workspace
    /// ([`crate::kinematics::PalmBounds::certify_workspaces`]): more proofs again, but the
    /// tables take 0.7–0.8 s a MA-I finger (more for larger hands) to build on first use, so
    /// it is off by default.
    pub certify_workspaces: bool,
}

/// The default [`FastParams::certify_after`]: most reachable grasps are found within it, so
/// they never pay for the certificate (tens of µs to a few ms).
pub const CERTIFY_AFTER: u32 = 60;

/// The default [`FastParams::kinematic_first`]: the default budget
/// ([`FAST_MAX_ITERATIONS`]), so that with it the kinematic race ends with an answer or by
/// giving up ([`FastParams::give_up_after`]); a larger I_max leaves the rest to the
/// collision-aware race. Most kinematic answers
/// of the box grasps are collision-free already (three in four of the RX90 + MA-I's), a
/// kinematic iteration costs a fraction of a collision-aware one, and a grasp the kinematic
/// race cannot reach is seldom reached by the collision-aware one: on the 1,000 box grasps of
/// `graspik gen --boxes --n 1000` (seed 1) in their scenes, the RX90 + MA-I found 905
/// collision-free in 1.11 s of solving with 300 kinematic iterations and then the
/// collision-aware race, 901, 909, 912 and 913 in 0.71, 0.79, 0.84 and 0.97 s with the
/// kinematic race giving up after 4, 6, 8 and 12 retrials; the UR5 + Allegro 977 each time.
pub const KINEMATIC_FIRST: u32 = FAST_MAX_ITERATIONS;

/// The default [`FastParams::lambda_sequence`]. A point of the start sequence is far from any
/// answer, where a step damped this much (nearly a gradient step, a short one) gets further
/// than a Gauss–Newton step, which jumps across the joint box. On the 300 grasps of
/// `graspik gen --n 300` (seed 1), against 0.1 (the given starts' λ): 30% fewer iterations in
/// all for the UR5 + Allegro and 20% fewer for the RX90 + MA-I, the median solve's unchanged
/// and every grasp found (README, *The start sequence damped more*).
pub const SEQUENCE_LAMBDA: f32 = 100.0;

/// How many times [`FastParams::give_up_after`] the kinematic race of a scene's solve waits.
pub(super) const KINEMATIC_PATIENCE: u32 = 2;

/// The default [`FastParams::give_up_after`]. On `validate --boxes 1000` (RX90 + MA-I, one
/// thread, measured with a 2 mm penalty margin) 2, 3, 4 and 6 retrials found 889, 895, 904
/// and 906 of the 914 grasps found collision-free with 20× I_max and no giving up, at 698,
/// 609, 579 and 489 collision-free grasps a second.
pub const GIVE_UP_AFTER: u32 = 4;

/// In a scene, the other arm branches of a colliding kinematic answer (the hand where it
/// is, so the fingertips on their targets) that lead the collision-aware race beside it, the
/// penalty's favourites first. On the 1,000 box grasps of `graspik gen --boxes --n 1000`
/// (seed 1) in their scenes, 0, 1, 2, 3 and all (up to 8) found 922, 976, 977, 977 and 977
/// of the UR5 + Allegro's collision-free (p95 15.2, 2.4, 2.4, 2.6 and 2.5 ms) and 904, 905,
/// 905, 905 and 905 of the RX90 + MA-I's.
pub const BRANCH_STARTS: usize = 2;

/// The gain of the best score that counts as progress for [`FastParams::give_up_after`].
pub(super) const GAIN: f32 = 0.01;

/// The default iteration budget of the fast solver: a few milliseconds.
pub const FAST_MAX_ITERATIONS: u32 = 10_000;

impl Default for FastParams {
    fn default() -> Self {
        FastParams::with_tolerances(Tolerances {
            max_iterations: FAST_MAX_ITERATIONS,
            ..Tolerances::default()
        })
    }
}

impl FastParams {
    /// These tolerances with the default race and damping.
    #[must_use]
    pub fn with_tolerances(tolerances: Tolerances) -> Self {
        FastParams {
            tolerances,
            batch: 8,
            first_round: 3,
            grasp_starts: true,
            lead: 30,
            certify_after: CERTIFY_AFTER,
            certify_normals: true,
            certify_workspaces: false,
            lambda_start: 1e-1,
            lambda_sequence: SEQUENCE_LAMBDA,
            lambda_min: 1e-9,
            lambda_max: 1e4,
            kinematic_first: KINEMATIC_FIRST,
            give_up_after: GIVE_UP_AFTER,
        }
    }

    /// Checks every parameter's domain.
    pub fn validate(&self) -> Result<()> {
        self.tolerances.validate()?;
        if !(1..=256).contains(&self.batch) {
            return Err(Error::params(
                "batch",
                format!("must be from 1 to 256 starts, got {}", self.batch),
            ));
        }
        if !(1..=10_000).contains(&self.first_round) {
            return Err(Error::params(
                "first_round",
                format!(
                    "must be from 1 to 10000 iterations, got {}",
                    self.first_round
                ),
            ));
        }
        for (name, start) in [
            ("lambda_start", self.lambda_start),
            ("lambda_sequence", self.lambda_sequence),
        ] {
            check_damping(name, start, self.lambda_min, self.lambda_max)?;
        }
        Ok(())
    }
}

/// Start `index` of the race: the paper's StartConfiguration (arm from the Halton sequence,
/// fingers at mid-range) for odd indices; for even ones the fingers too are spread over their
/// ranges, by the additive recurrence `frac(0.5 + index·αᵢ)` with αᵢ the fractional parts of
/// square roots of primes (a deterministic low-discrepancy sequence), so that grasps whose
/// fingers sit near their limits get starts near there.
pub(super) fn race_start(model: &HandArm, index: u64) -> Vec<f32> {
    let mut q = start_configuration(model, index);
    if index % 2 == 0 {
        const ROOTS: [f64; 8] = [
            std::f64::consts::SQRT_2,
            1.732_050_807_568_877,
            2.236_067_977_499_79,
            2.645_751_311_064_591,
            3.316_624_790_355_4,
            3.605_551_275_463_989,
            4.123_105_625_617_661,
            4.358_898_943_540_674,
        ];
        for (j, v) in q.iter_mut().enumerate().skip(model.arm_dof()) {
            let alpha =
                ROOTS[j % ROOTS.len()] * (1.0 + (j / ROOTS.len()) as f64 * 0.618_033_988_749_895);
            let x = (0.5 + index as f64 * alpha).fract();
            let (lo, hi) = model.limits(j);
            *v = (lo + (hi - lo) * x as f32).clamp(lo, hi);
        }
    }
    q
}

/// How far the fast solver goes to prove a grasp unreachable, one name for the three
/// certificate fields of [`FastParams`]: what Python's and JavaScript's `certify` option take.
/// Every level tests the distance bounds before the first iteration; each next one proves
/// more grasps and costs more (`validate --unreachable`, README).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Certify {
    /// The distance bounds alone: no rigid palm (`certify_after` 0).
    Bounds,
    /// The rigid palm's search with the fingers' hulls (positions alone).
    Palm,
    /// Then, where that proves nothing, with the contact normals (the default).
    #[default]
    Normals,
    /// Then against the fingers' voxel tables of their real workspaces
    /// ([`FastParams::certify_workspaces`]; built on first use).
    Workspaces,
}

impl Certify {
    /// Every level, from the cheapest.
    pub const ALL: [Certify; 4] = [
        Certify::Bounds,
        Certify::Palm,
        Certify::Normals,
        Certify::Workspaces,
    ];

    /// `bounds`, `palm`, `normals` or `workspaces`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Certify::Bounds => "bounds",
            Certify::Palm => "palm",
            Certify::Normals => "normals",
            Certify::Workspaces => "workspaces",
        }
    }

    /// The levels' names as an error lists them: `"bounds", "palm", "normals" or "workspaces"`.
    #[must_use]
    pub fn choices() -> String {
        let quoted: Vec<String> = Certify::ALL
            .iter()
            .map(|c| format!("{:?}", c.name()))
            .collect();
        let (last, rest) = quoted.split_last().expect("levels");
        format!("{} or {last}", rest.join(", "))
    }

    /// Parses a level's name; the error names `certify` and the levels there are.
    pub fn parse(text: &str) -> Result<Certify> {
        Certify::ALL
            .into_iter()
            .find(|c| c.name() == text)
            .ok_or_else(|| {
                Error::params(
                    "certify",
                    format!("must be {}, got {text:?}", Certify::choices()),
                )
            })
    }

    /// The level these parameters run.
    #[must_use]
    pub fn of(p: &FastParams) -> Certify {
        if p.certify_after == 0 {
            Certify::Bounds
        } else if p.certify_workspaces {
            Certify::Workspaces
        } else if p.certify_normals {
            Certify::Normals
        } else {
            Certify::Palm
        }
    }

    /// `p` with this level: the rigid palm after `p.certify_after` iterations
    /// ([`CERTIFY_AFTER`] where that was 0), or never for [`Certify::Bounds`].
    pub fn apply(self, p: &mut FastParams) {
        if self == Certify::Bounds {
            p.certify_after = 0;
            return;
        }
        if p.certify_after == 0 {
            p.certify_after = CERTIFY_AFTER;
        }
        p.certify_normals = self != Certify::Palm;
        p.certify_workspaces = self == Certify::Workspaces;
    }
}

#[cfg(test)]
mod certify_tests {
    use super::*;

    #[test]
    fn each_level_is_what_its_fields_run() {
        for level in Certify::ALL {
            assert_eq!(Certify::parse(level.name()).unwrap(), level);
            for start in [0, 1, CERTIFY_AFTER, 500] {
                let mut p = FastParams {
                    certify_after: start,
                    ..FastParams::default()
                };
                level.apply(&mut p);
                assert_eq!(Certify::of(&p), level, "{level:?} from {start}");
                if level != Certify::Bounds && start > 0 {
                    assert_eq!(
                        p.certify_after, start,
                        "the iteration it runs after is kept"
                    );
                }
            }
        }
        assert_eq!(Certify::of(&FastParams::default()), Certify::default());
        assert_eq!(
            Certify::choices(),
            "\"bounds\", \"palm\", \"normals\" or \"workspaces\""
        );
        let e = Certify::parse("Normals").unwrap_err().to_string();
        assert!(e.contains("certify") && e.contains("\"Normals\""), "{e}");
    }
}
