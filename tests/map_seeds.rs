//! The second pass's cold retries (`graspik::map::Flood::with_seeds`): when a round has no
//! warm retries left, every `SEED_STRIDE`-th cell still open with `SEED_NEIGHBOURS` found
//! neighbours is solved once from the method's own starts, until a cold round finds fewer
//! than one in `SEED_YIELD`. Checked against brute force (which cells, once each, only after
//! the warm rounds, and when they end), a direct cold solve (what a cold retry gives), the
//! map without them (whose every answer it keeps) and a fresh forward kinematics (every cell
//! it adds).
#![cfg(not(target_arch = "wasm32"))]

mod support;

use glam::Vec3;
use graspik::map::{
    place, Arrays, CellStatus, Flood, Grid, ReachMap, Retried, Retry, SEED_ITERATIONS,
    SEED_NEIGHBOURS, SEED_STRIDE, SEED_YIELD,
};
use graspik::solver::sampling::SplitMix64;
use graspik::solver::{finger_errors, Method};
use graspik::{rx90_mai, Start};
use support::{brute_neighbours, grasp_in_frame};

fn clock() -> f64 {
    0.0
}

#[test]
fn cold_rounds_come_after_the_warm_ones_take_every_eighth_cell_with_enough_found_neighbours_once_and_end_when_they_find_too_few(
) {
    let grid = Grid::new((0.0, 1100.0), (0.0, 1100.0), (0.0, 100.0), 100.0, 4).unwrap();
    let dof = rx90_mai().dof();
    let open = |s: u8| s == CellStatus::NotFound as u8 || s == CellStatus::Collides as u8;
    let mut rng = SplitMix64::new(7);
    let mut ended_by_yield = 0;
    for trial in 0..12 {
        // Random statuses, three found cells in five, so that many cells have 4 or more found
        // neighbours and many fewer.
        let mut m = Arrays::empty(grid.cells(), dof);
        for i in 0..grid.cells() {
            let r = rng.range(0.0, 1.0);
            m.status[i] = if r < 0.6 {
                CellStatus::Found as u8
            } else if r < 0.7 {
                CellStatus::Unreachable as u8
            } else if r < 0.8 {
                CellStatus::Collides as u8
            } else {
                CellStatus::NotFound as u8
            };
            if m.status[i] == CellStatus::Found as u8 {
                m.joints[i * dof..(i + 1) * dof].fill(0.1);
            }
        }
        // A retry finds its cell with this chance (a warm one half as often), drawn here.
        let p_cold = [0.0, 0.02, 0.3][trial % 3];
        for seeds in [false, true] {
            let mut flood = Flood::new(&grid, &m.status, None).with_seeds(seeds);
            let mut m = m.clone();
            let mut seeded = vec![false; grid.cells()];
            let mut last_cold: Option<(usize, usize)> = None;
            let mut cold_rounds = 0;
            for round in 0.. {
                assert!(round < 2000, "trial {trial}: the rounds never end");
                // What brute force says a cold round takes now.
                let mut want: Vec<usize> = (0..grid.cells())
                    .filter(|&i| {
                        open(m.status[i])
                            && !seeded[i]
                            && brute_neighbours(&grid, i)
                                .iter()
                                .filter(|&&j| m.status[j] == CellStatus::Found as u8)
                                .count()
                                >= SEED_NEIGHBOURS
                    })
                    .collect();
                want = want.into_iter().step_by(SEED_STRIDE).collect();
                let r = flood.round(&grid, &m);
                if r.is_empty() {
                    // Over: not seeding, nothing left to seed, or the last cold round found
                    // too few.
                    let too_few = last_cold.is_some_and(|(n, f)| f * SEED_YIELD < n);
                    assert!(
                        !seeds || want.is_empty() || too_few,
                        "trial {trial}: ended with {} cells to seed",
                        want.len()
                    );
                    if seeds && too_few && !want.is_empty() {
                        ended_by_yield += 1;
                    }
                    break;
                }
                let cold: Vec<bool> = r.iter().map(|r| r.cold).collect();
                if cold.iter().any(|&c| c) {
                    assert!(seeds, "trial {trial}: a cold round without seeds");
                    assert!(cold.iter().all(|&c| c), "trial {trial}: a mixed round");
                    assert!(r.iter().all(|r| r.starts.is_empty()));
                    let cells: Vec<usize> = r.iter().map(|r| r.cell).collect();
                    assert_eq!(cells, want, "trial {trial} round {round}");
                    assert!(
                        last_cold.is_none_or(|(n, f)| f * SEED_YIELD >= n),
                        "trial {trial}: a cold round after one that found too few"
                    );
                    for &c in &cells {
                        assert!(!seeded[c], "trial {trial}: cell {c} seeded twice");
                        seeded[c] = true;
                    }
                    cold_rounds += 1;
                }
                let done: Vec<Retried> = r
                    .iter()
                    .map(|r| {
                        let p = if r.cold { p_cold } else { p_cold / 2.0 };
                        let hit = rng.range(0.0, 1.0) < p;
                        Retried {
                            cell: r.cell,
                            joints: hit.then(|| vec![0.1; dof]),
                            iterations: 1,
                            micros: 0.0,
                        }
                    })
                    .collect();
                if r[0].cold {
                    let f = done.iter().filter(|d| d.joints.is_some()).count();
                    last_cold = Some((r.len(), f));
                }
                flood.apply(&grid, &mut m, &done);
            }
            if seeds {
                assert!(cold_rounds >= 1, "trial {trial}: no cold round");
            } else {
                assert_eq!(cold_rounds, 0, "trial {trial}");
            }
        }
    }
    // Some trials end by the yield, not by running out of cells.
    assert!(
        ended_by_yield >= 4,
        "{ended_by_yield} trials ended by the yield"
    );
}

#[test]
fn a_cold_retry_is_a_cold_solve_of_its_cell() {
    let model = rx90_mai();
    let (_, grasp) = grasp_in_frame(&model, 4, Vec3::new(400.0, 0.0, 300.0));
    let grid = Grid::new((-200.0, 1000.0), (-600.0, 600.0), (300.0, 300.0), 300.0, 2).unwrap();
    let config = Method::Fast.default_config().with_max_iterations(5);
    for n in [1, 40, SEED_ITERATIONS] {
        let map = ReachMap {
            seed_iterations: n,
            ..ReachMap::new(&model, &grasp, &grid, config, clock)
        };
        let direct = config.with_certify_after(0).with_max_iterations(n);
        let mut found = 0;
        for cell in 0..grid.cells() {
            let got = map
                .retry(&Retry {
                    cell,
                    starts: Vec::new(),
                    cold: true,
                })
                .unwrap();
            let [ix, iy, iz, iw] = grid.at(cell);
            let g = place(&grasp, &grid.pose(ix, iy, iz, iw)).unwrap();
            let sol = direct.solve(&model, &g, Start::Sequence).unwrap();
            assert_eq!(
                got.iterations, sol.iterations,
                "{n} iterations, cell {cell}"
            );
            assert!(got.iterations <= n, "{n} iterations, cell {cell}");
            assert_eq!(
                got.joints.is_some(),
                sol.found,
                "{n} iterations, cell {cell}"
            );
            if let Some(q) = got.joints {
                found += 1;
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&q), bits(&sol.joints), "cell {cell}");
            }
        }
        if n == SEED_ITERATIONS {
            assert!(found > 0, "no cell found cold with {n} iterations");
        }
    }
}

#[test]
fn cold_retries_keep_every_answer_of_the_map_without_them_and_add_cells_forward_kinematics_confirms(
) {
    // Five iterations a cell (and so a retry): the warm rounds stall where a cold solve of
    // SEED_ITERATIONS reaches. A 9 × 9 × 5 grid of 150 mm around a forward-kinematics grasp.
    let model = rx90_mai();
    let (_, grasp) = grasp_in_frame(&model, 4, Vec3::new(400.0, 0.0, 300.0));
    let grid = Grid::new((-200.0, 1000.0), (-600.0, 600.0), (0.0, 600.0), 150.0, 4).unwrap();
    let config = Method::Fast.default_config().with_max_iterations(5);
    let with = ReachMap::new(&model, &grasp, &grid, config, clock);
    let without = ReachMap {
        seed_iterations: 0,
        ..ReachMap::new(&model, &grasp, &grid, config, clock)
    };
    let dof = model.dof();
    let first = Arrays::gather(&grid, dof, &with.run().unwrap());
    let (mut a, mut b) = (first.clone(), first.clone());
    let rounds_a = with.flood(&mut a).unwrap();
    let rounds_b = without.flood(&mut b).unwrap();
    assert!(rounds_a > rounds_b, "{rounds_a} rounds against {rounds_b}");
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let mut added = 0;
    for i in 0..grid.cells() {
        let (qa, qb) = (
            &a.joints[i * dof..(i + 1) * dof],
            &b.joints[i * dof..(i + 1) * dof],
        );
        if b.status[i] == CellStatus::Found as u8 {
            // The map without them is the one with them up to its first cold round.
            assert_eq!(a.status[i], b.status[i], "cell {i}");
            assert_eq!(bits(qa), bits(qb), "cell {i}");
            assert_eq!(a.iterations[i], b.iterations[i], "cell {i}");
        } else if a.status[i] == CellStatus::Found as u8 {
            added += 1;
            let [ix, iy, iz, iw] = grid.at(i);
            let g = place(&grasp, &grid.pose(ix, iy, iz, iw)).unwrap();
            let err = finger_errors(&model, g.targets(), qa, 80.0);
            let f = err.iter().map(|e| e.objective).sum::<f32>() / err.len() as f32;
            assert!(f < 1e-5, "cell {i} added with F = {f}");
            for (j, v) in qa.iter().enumerate() {
                let (lo, hi) = model.limits(j);
                assert!(
                    (lo..=hi).contains(v),
                    "cell {i} joint {j}: {v} outside its limits"
                );
            }
        } else {
            assert_eq!(a.status[i], b.status[i], "cell {i}");
        }
    }
    // 19 when written.
    assert!(added >= 5, "the cold retries added {added}");
}
