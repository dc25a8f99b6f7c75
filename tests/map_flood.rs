//! A map's second pass (`graspik::map::Flood`): each cell not found is retried from its
//! found neighbours, round after round. Checked against brute force (the neighbours), a fresh
//! forward kinematics (every cell it finds), the first pass (which it never overrules) and
//! itself solved in another order (what threads change).
#![cfg(not(target_arch = "wasm32"))]

mod support;

use glam::Vec3;
use graspik::map::{place, Arrays, CellStatus, Grid, ReachMap, Retried, Retry};
use graspik::solver::{finger_errors, Method};
use graspik::{rx90_mai, Grasp};
use support::{brute_neighbours, grasp_in_frame};

fn clock() -> f64 {
    0.0
}

#[test]
fn neighbours_are_one_step_along_one_axis_and_the_yaw_wraps_around() {
    for yaws in [1, 2, 4] {
        let grid = Grid::new((0.0, 200.0), (0.0, 100.0), (0.0, 100.0), 100.0, yaws).unwrap();
        let shape = grid.shape();
        for i in 0..grid.cells() {
            let a = grid.at(i);
            let mut want = brute_neighbours(&grid, i);
            let mut got: Vec<usize> = grid.neighbours(i).into_iter().map(|(_, j)| j).collect();
            got.sort_unstable();
            want.sort_unstable();
            assert_eq!(got, want, "cell {a:?} of {shape:?}");
            let bits: Vec<u8> = grid.neighbours(i).into_iter().map(|(b, _)| b).collect();
            assert!(bits.iter().all(|&b| b < 8), "{bits:?}");
        }
    }
}

/// A forward-kinematics grasp in an object frame at (400, 0, 300), a 9 × 9 grid of 150 mm
/// around it at 4 yaws, and the fast solver with `iterations` a cell.
fn setup(iterations: u32) -> (graspik::HandArm, Grasp, Grid, graspik::SolverConfig) {
    let model = rx90_mai();
    let (_, grasp) = grasp_in_frame(&model, 4, Vec3::new(400.0, 0.0, 300.0));
    let grid = Grid::new((-200.0, 1000.0), (-600.0, 600.0), (300.0, 300.0), 150.0, 4).unwrap();
    let config = Method::Fast
        .default_config()
        .with_max_iterations(iterations);
    (model, grasp, grid, config)
}

/// The map of `grasp` over `grid` with `config`, no scene and no time budget.
fn map_of<'a>(
    model: &'a graspik::HandArm,
    grasp: &'a Grasp,
    grid: &'a Grid,
    config: graspik::SolverConfig,
) -> ReachMap<'a> {
    ReachMap::new(model, grasp, grid, config, clock)
}

#[test]
fn the_second_pass_finds_cells_the_first_missed_by_forward_kinematics_and_overrules_nothing() {
    // Five iterations a cell: the serpentine misses reachable cells that a neighbour's
    // answer reaches.
    let (model, grasp, grid, config) = setup(5);
    let map = map_of(&model, &grasp, &grid, config);
    let dof = model.dof();
    let first = Arrays::gather(&grid, dof, &map.run().unwrap());
    let mut second = first.clone();
    let rounds = map.flood(&mut second).unwrap();
    let (before, after) = (first.counts(), second.counts());
    let gained = after[CellStatus::Found as usize] - before[CellStatus::Found as usize];
    assert!(
        gained >= 30 && rounds >= 2,
        "{before:?} -> {after:?} in {rounds} rounds"
    );
    assert_eq!(
        before[CellStatus::Unreachable as usize],
        after[CellStatus::Unreachable as usize]
    );
    let mut retried = 0;
    for i in 0..grid.cells() {
        let q = &second.joints[i * dof..(i + 1) * dof];
        match (first.status[i], second.status[i]) {
            (a, b) if a == CellStatus::Found as u8 || a == CellStatus::Unreachable as u8 => {
                // The first pass's answers and proofs stand, joints and cost alike.
                assert_eq!(a, b, "cell {i}");
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&first.joints[i * dof..(i + 1) * dof]),
                    bits(q),
                    "cell {i}"
                );
                assert_eq!(first.iterations[i], second.iterations[i], "cell {i}");
            }
            (_, b) => {
                if second.iterations[i] > first.iterations[i] {
                    retried += 1;
                }
                if b == CellStatus::Found as u8 {
                    // Found by the second pass: a neighbour was found, the retry cost more,
                    // and a fresh forward kinematics puts the fingertips on the cell's targets.
                    assert!(grid
                        .neighbours(i)
                        .iter()
                        .any(|&(_, j)| second.status[j] == CellStatus::Found as u8));
                    assert!(second.iterations[i] > first.iterations[i], "cell {i}");
                    let [ix, iy, iz, iw] = grid.at(i);
                    let g = place(&grasp, &grid.pose(ix, iy, iz, iw)).unwrap();
                    let err = finger_errors(&model, g.targets(), q, 80.0);
                    let f = err.iter().map(|e| e.objective).sum::<f32>() / err.len() as f32;
                    assert!(f < 1e-5, "cell {i} found by the second pass with F = {f}");
                } else {
                    assert!(
                        q.iter().all(|v| v.is_nan()),
                        "cell {i}: joints where not found"
                    );
                }
            }
        }
    }
    assert!(retried >= gained, "{retried} retried, {gained} found");
}

#[test]
fn a_rounds_answers_do_not_depend_on_the_order_its_retries_are_solved_in() {
    // Threads share a round out: solving each round backwards (and putting the answers back
    // in order) gives the same map as solving it forwards.
    let (model, grasp, grid, config) = setup(5);
    let map = map_of(&model, &grasp, &grid, config);
    let first = Arrays::gather(&grid, model.dof(), &map.run().unwrap());
    let mut forwards = first.clone();
    let mut backwards = first.clone();
    let a = map.flood(&mut forwards).unwrap();
    let b = map
        .flood_with(&mut backwards, |round| {
            let mut done: Vec<Retried> = round
                .iter()
                .rev()
                .map(|r| map.retry(r))
                .collect::<graspik::Result<_>>()?;
            done.reverse();
            Ok(done)
        })
        .unwrap();
    assert_eq!(a, b);
    assert_eq!(forwards.status, backwards.status);
    assert_eq!(forwards.iterations, backwards.iterations);
    let same = forwards
        .joints
        .iter()
        .zip(&backwards.joints)
        .all(|(x, y)| x.to_bits() == y.to_bits());
    assert!(same, "the joints differ");
}

#[test]
fn a_smaller_budget_after_a_miss_holds_only_for_cells_after_a_miss() {
    // 40 iterations a cell, 5 after a cell nothing reached: along each slab's serpentine the
    // map is the same as without the smaller budget up to and including its first miss; a
    // cell after a miss spends at most 5 iterations; every cell found is on its targets.
    let (model, grasp, grid, config) = setup(40);
    let plain = map_of(&model, &grasp, &grid, config);
    let short = ReachMap {
        miss_iterations: Some(5),
        ..map_of(&model, &grasp, &grid, config)
    };
    let (a, b) = (plain.run().unwrap(), short.run().unwrap());
    let [nx, ny, _, _] = grid.shape();
    let (mut misses, mut capped) = (0, 0);
    for (s, (pa, pb)) in a.iter().zip(&b).enumerate() {
        // The serpentine: row ix along iy, every other row backwards.
        let order = (0..nx * ny).map(|k| {
            let (ix, j) = (k / ny, k % ny);
            ix * ny + if ix % 2 == 0 { j } else { ny - 1 - j }
        });
        let mut missed = false;
        let mut previous: Option<CellStatus> = None;
        for k in order {
            let (ca, cb) = (&pa[k], &pb[k]);
            let nothing_reached = matches!(
                previous,
                Some(CellStatus::NotFound | CellStatus::Unreachable)
            );
            if !missed {
                assert_eq!(
                    (ca.status, ca.iterations, &ca.joints),
                    (cb.status, cb.iterations, &cb.joints),
                    "slab {s} cell {k} before its first miss"
                );
            }
            if nothing_reached {
                assert!(cb.iterations <= 5, "slab {s} cell {k}: {}", cb.iterations);
                capped += 1;
            }
            if cb.status == CellStatus::Found {
                let (ix, iy) = (k / ny, k % ny);
                let (iz, iw) = (s / grid.yaw_deg.len(), s % grid.yaw_deg.len());
                let g = place(&grasp, &grid.pose(ix, iy, iz, iw)).unwrap();
                let q = cb.joints.as_ref().unwrap();
                let err = finger_errors(&model, g.targets(), q, 80.0);
                let f = err.iter().map(|e| e.objective).sum::<f32>() / err.len() as f32;
                assert!(f < 1e-5, "slab {s} cell {k} found with F = {f}");
            }
            if cb.status != CellStatus::Found {
                missed = true;
                misses += 1;
            }
            previous = Some(cb.status);
        }
    }
    assert!(misses > 0 && capped > 0, "{misses} misses, {capped} capped");
}

#[test]
fn every_warm_retry_has_retry_iterations_a_start_with_or_without_a_smaller_budget() {
    // A map of 40 iterations, 5 after a miss: each start of a warm retry has RETRY_ITERATIONS
    // (not the map's 40, nor the 5 after a miss), as in the map without the smaller budget.
    // Counted on a cell that no retry finds, started twice from the mid configuration (every
    // joint within ±180°, so no whole-turn start is added): each solve then runs out its
    // budget.
    let (model, grasp, grid, config) = setup(40);
    let short = ReachMap {
        miss_iterations: Some(5),
        ..map_of(&model, &grasp, &grid, config)
    };
    let plain = map_of(&model, &grasp, &grid, config);
    let mid = model.mid_configuration();
    assert!(mid.iter().all(|v| v.abs() <= std::f32::consts::PI));
    let retry = |map: &ReachMap, cell: usize| {
        map.retry(&Retry {
            cell,
            starts: vec![mid.clone(), mid.clone()],
            cold: false,
        })
        .unwrap()
    };
    let m = Arrays::gather(&grid, model.dof(), &short.run().unwrap());
    let cell = (0..grid.cells())
        .filter(|&i| m.status[i] == CellStatus::NotFound as u8)
        .find(|&i| retry(&short, i).joints.is_none() && retry(&plain, i).joints.is_none())
        .expect("a cell no retry finds");
    let r = graspik::map::RETRY_ITERATIONS;
    assert!(r < 40 && r != 5);
    assert_eq!(retry(&short, cell).iterations, 2 * r);
    assert_eq!(retry(&plain, cell).iterations, 2 * r);
}
