//! `graspik validate --unreachable`: grasps no configuration reaches (and nudged grasps that
//! mostly cannot be reached), what each reach test proves of them before any iteration, and
//! what every solver answers.

use graspik::experiment::{self, Unreachable};
use graspik::kinematics::{PalmVerdict, ReachBounds};
use graspik::HandArm;
use rayon::prelude::*;
use rayon::ThreadPool;

use super::{header, progress, record, timed, Experiment, Record, Summary, ValidateArgs};
use crate::cli::{Failure, Runner};
use crate::stats::Table;

/// Which test proves a grasp unreachable before any iteration, if one does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Proof {
    Distances,
    Palm,
    /// By the rigid palm's search against the fingers' voxel tables alone
    /// (`--fast-certify-workspaces true`).
    Workspaces,
    None,
}

const KINDS: [(Unreachable, &str); 3] = [
    (Unreachable::FingerMoved, "fingertip moved away"),
    (Unreachable::OutOfReach, "grasp out of reach"),
    (Unreachable::FingerNudged, "fingertip nudged 100-300 mm"),
];

/// Runs the experiment; the flag says whether no solver claimed a grasp of the two kinds that
/// are unreachable by construction (a nudged grasp may be reachable: its "found" is reported,
/// not a failure).
pub(super) fn run(
    a: &ValidateArgs,
    model: &HandArm,
    runners: &[Runner],
    pool: &ThreadPool,
) -> Result<(Experiment, bool), Failure> {
    let cases = experiment::unreachable_grasps(model, a.seed, a.unreachable_n as usize);
    // The proofs, with the fingertips allowed the first solver's tolerance.
    let slack = runners
        .first()
        .map(|r| r.config.tolerances())
        .copied()
        .unwrap_or_default()
        .slack(model.finger_count());
    let bounds = ReachBounds::of(model);
    let palm = model.palm_bounds();
    let proofs: Vec<Proof> = pool.install(|| {
        cases
            .par_iter()
            .map(|(_, g)| {
                if bounds.check(g.targets(), slack.position_mm).is_some() {
                    Proof::Distances
                } else if let PalmVerdict::Unreachable { .. } =
                    palm.certify_with(g.targets(), slack, a.opts.fast_certify_normals)
                {
                    Proof::Palm
                } else if a.opts.fast_certify_workspaces
                    && matches!(
                        palm.certify_workspaces(g.targets(), slack),
                        PalmVerdict::Unreachable { .. }
                    )
                {
                    Proof::Workspaces
                } else {
                    Proof::None
                }
            })
            .collect()
    });
    let bar = progress((cases.len() * runners.len()) as u64, a.quiet, "unreachable");
    let per: Vec<Vec<Record>> = runners
        .iter()
        .map(|runner| {
            pool.install(|| {
                cases
                    .par_iter()
                    .enumerate()
                    .map(|(i, (kind, grasp))| {
                        let (sol, us) = timed(runner, model, grasp, graspik::Start::Sequence)?;
                        let mut rec = record(runner, i, &sol, us);
                        rec.kind = Some(*kind);
                        bar.inc(1);
                        Ok(rec)
                    })
                    .collect::<Result<Vec<_>, String>>()
            })
        })
        .collect::<Result<_, String>>()?;
    bar.finish_and_clear();
    let summaries = Summary::per_runner(runners, &per);
    let of_kind = |k: Unreachable| cases.iter().filter(|(c, _)| *c == k).count();
    crate::outln!(
        "graspik validate --unreachable: {} grasps ({} asked of each kind; a moved grasp that \
         would leave the accepted ±{:.0e} mm is left out): {} with one fingertip moved {} mm \
         from the others' centroid; {} with the whole grasp moved {} mm away from the base; \
         {} with one fingertip moved {}-{} mm in a random direction (most, not all, \
         unreachable); seed {}\n",
        cases.len(),
        a.unreachable_n,
        graspik::grasp::MAX_POSITION_MM,
        of_kind(Unreachable::FingerMoved),
        experiment::FINGER_SHIFT_MM,
        of_kind(Unreachable::OutOfReach),
        experiment::ARM_SHIFT_MM,
        of_kind(Unreachable::FingerNudged),
        experiment::NUDGE_MM.0,
        experiment::NUDGE_MM.1,
        a.seed
    )?;
    let workspaces = a.opts.fast_certify_workspaces;
    let mut columns = vec!["distance bounds".into(), "rigid palm".into()];
    if workspaces {
        columns.push("workspaces".into());
    }
    columns.push("none".into());
    let mut proved = Table::new(columns);
    for (kind, words) in KINDS {
        let count = |p: Proof| {
            let n = cases
                .iter()
                .zip(&proofs)
                .filter(|((k, _), q)| *k == kind && **q == p)
                .count();
            format!("{n}/{}", of_kind(kind))
        };
        proved.row(
            &format!("proved before iterating: {words}"),
            [
                Proof::Distances,
                Proof::Palm,
                Proof::Workspaces,
                Proof::None,
            ]
            .into_iter()
            .filter(|p| workspaces || *p != Proof::Workspaces)
            .map(count)
            .collect(),
        );
    }
    crate::outln!("{}", proved.render())?;
    let mut t = Table::new(header(runners));
    let cells = |f: &dyn Fn(&Summary) -> String| summaries.iter().map(f).collect::<Vec<_>>();
    let by_kind = |kind: Unreachable, f: &dyn Fn(&Record) -> bool| {
        per.iter()
            .map(|rec| {
                let k: Vec<&Record> = rec.iter().filter(|r| r.kind == Some(kind)).collect();
                format!("{}/{}", k.iter().filter(|r| f(r)).count(), k.len())
            })
            .collect::<Vec<_>>()
    };
    t.row(
        "found, sure kinds (must be 0)",
        by_kind(Unreachable::FingerMoved, &|r| r.found)
            .into_iter()
            .zip(by_kind(Unreachable::OutOfReach, &|r| r.found))
            .map(|(x, y)| format!("{x} + {y}"))
            .collect(),
    );
    t.row(
        "found, nudged (reachable after all)",
        by_kind(Unreachable::FingerNudged, &|r| r.found),
    );
    for (kind, words) in KINDS {
        t.row(
            &format!("  \"unreachable\", {words}"),
            by_kind(kind, &|r| r.ended == "unreachable"),
        );
    }
    t.row(
        "iterations, mean",
        cells(&|s| format!("{:.0}", s.iterations.mean)),
    );
    t.row(
        "time to \"not found\", median (ms)",
        cells(&|s| format!("{:.3}", s.millis.median)),
    );
    t.row(
        "time to \"not found\", mean (ms)",
        cells(&|s| format!("{:.1}", s.millis.mean)),
    );
    t.row(
        "time to \"not found\", max (ms)",
        cells(&|s| format!("{:.1}", s.millis.max)),
    );
    t.row(
        "total time (s)",
        cells(&|s| format!("{:.2}", s.total_seconds)),
    );
    crate::outln!("{}", t.render())?;
    let honest = per
        .iter()
        .flatten()
        .all(|r| !r.found || r.kind == Some(Unreachable::FingerNudged));
    crate::outln!(
        "{}",
        if honest {
            "PASS: every grasp unreachable by construction came back \"not found\""
        } else {
            "FAIL: some grasp unreachable by construction was reported found"
        }
    )?;
    Ok((
        Experiment {
            name: "unreachable",
            description: format!("{} unreachable grasps, seed {}", cases.len(), a.seed),
            summaries,
            records: per.into_iter().flatten().collect(),
        },
        honest,
    ))
}
