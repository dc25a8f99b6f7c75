//! The second pass's turns (`graspik::map::Turns`): a cell retried from the answer of a cell
//! turned about the base's z axis, that answer's first joint turned back. Checked against
//! brute force (the nearest turned cell), a fresh forward kinematics (the turned answer takes
//! the turned targets; every cell found) and the pass without turns (the first pass equal).
#![cfg(not(target_arch = "wasm32"))]

mod support;

use std::f32::consts::TAU;

use glam::{Mat3, Vec3};
use graspik::kinematics::HandArm;
use graspik::map::{place, turns_about_base_z, Arrays, CellStatus, Flood, Grid, ReachMap, Turns};
use graspik::solver::{finger_errors, Method};
use graspik::{rx90_mai, Grasp, Pose};
use support::grasp_in_frame;

/// Pseudo-random numbers in [0, 1) (a fixed LCG: the test is the same every run).
fn lcg(seed: &mut u64) -> f32 {
    *seed = seed
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*seed >> 40) as f32 / (1u64 << 24) as f32
}

fn random_q(model: &HandArm, seed: &mut u64) -> Vec<f32> {
    (0..model.dof())
        .map(|j| {
            let (lo, hi) = model.limits(j);
            lo + (hi - lo) * lcg(seed)
        })
        .collect()
}

#[cfg(feature = "urdf")]
use support::ur5_allegro;

/// The largest distance (mm) between `a`'s fingertips turned by Rz(`turn`) and `b`'s, and
/// the largest distance between their frames' axes (unit vectors; about the angle between
/// them in radians).
fn turned_gap(a: &[Pose], b: &[Pose], turn: f32) -> (f32, f32) {
    let r = Mat3::from_rotation_z(turn);
    a.iter().zip(b).fold((0.0f32, 0.0f32), |(d, w), (p, t)| {
        let rot = r * p.rot;
        let axes = [
            rot.x_axis - t.rot.x_axis,
            rot.y_axis - t.rot.y_axis,
            rot.z_axis - t.rot.z_axis,
        ];
        let axis = axes.iter().map(|v| v.length()).fold(0.0f32, f32::max);
        (d.max((r * p.pos - t.pos).length()), w.max(axis))
    })
}

/// Whether turning the first joint by `turn` turns every fingertip by Rz(`turn`), on 200
/// random configurations.
fn first_joint_turns_the_tree(model: &HandArm, turn: f32) -> bool {
    let mut seed = 7;
    (0..200).all(|_| {
        let q = random_q(model, &mut seed);
        let mut t = q.clone();
        t[0] += turn;
        let (d, w) = turned_gap(&model.fingertips(&q), &model.fingertips(&t), turn);
        d < 0.05 && w < 1e-4
    })
}

#[test]
fn the_rx90s_first_joint_turns_the_tree_about_the_base_z_axis() {
    let model = rx90_mai();
    assert!(turns_about_base_z(&model));
    for turn in [0.3f32, 1.0, -2.0] {
        assert!(first_joint_turns_the_tree(&model, turn), "turn {turn}");
    }
}

#[cfg(feature = "urdf")]
#[test]
fn a_base_off_the_z_axis_turns_nothing_and_forward_kinematics_agrees() {
    let model = ur5_allegro();
    assert!(turns_about_base_z(&model));
    assert!(first_joint_turns_the_tree(&model, 0.7));
    // The same robot with its base moved off the axis, or tilted: its first joint turns the
    // tree about another axis, and no turn is offered.
    for (xyz, rpy) in [([120.0, 0.0, 0.0], [0.0; 3]), ([0.0; 3], [0.0, 20.0, 0.0])] {
        let mut spec = model.to_spec().tree().expect("a tree model").clone();
        spec.base.xyz = xyz;
        spec.base.rpy = rpy;
        let moved = spec.build().unwrap();
        assert!(!turns_about_base_z(&moved), "{xyz:?} {rpy:?}");
        assert!(!first_joint_turns_the_tree(&moved, 0.7), "{xyz:?} {rpy:?}");
        let grid = Grid::new((-100.0, 100.0), (-100.0, 100.0), (0.0, 0.0), 100.0, 4).unwrap();
        assert_eq!(Turns::of(&moved, &grid), None);
    }
}

#[test]
fn turned_cells_are_the_nearest_cells_to_the_turned_poses_by_brute_force() {
    let model = rx90_mai();
    let grids = [
        // Symmetric about the axis: quarter and half turns land on cells.
        Grid::new((-200.0, 200.0), (-200.0, 200.0), (0.0, 100.0), 100.0, 8).unwrap(),
        // Off the axis: most turns land outside it.
        Grid::new((300.0, 700.0), (-100.0, 200.0), (0.0, 0.0), 100.0, 4).unwrap(),
        Grid::new((-100.0, 100.0), (-100.0, 100.0), (0.0, 0.0), 100.0, 3).unwrap(),
    ];
    for grid in &grids {
        let turns = Turns::of(&model, grid).expect("the RX90 turns");
        let n = grid.yaw_deg.len();
        let want: Vec<usize> = if n == 8 {
            (1..8).collect()
        } else {
            (1..n).collect()
        };
        assert_eq!(turns.steps, want);
        for i in 0..grid.cells() {
            let [ix, iy, iz, iw] = grid.at(i);
            for &m in &turns.steps {
                let turn = (360.0 * m as f32 / n as f32).to_radians();
                let p = grid.pose(ix, iy, iz, iw);
                let target = Mat3::from_rotation_z(turn) * p.pos;
                // Brute force: the cell of the same height and yaw m steps on nearest the
                // turned position, if within half a step (50 mm) along x and y.
                let best = (0..grid.cells())
                    .filter(|&j| {
                        let b = grid.at(j);
                        b[2] == iz && b[3] == (iw + m) % n
                    })
                    .min_by(|&a, &b| {
                        let d = |j: usize| {
                            let c = grid.at(j);
                            let q = grid.pose(c[0], c[1], c[2], c[3]).pos;
                            (q - target).length()
                        };
                        d(a).total_cmp(&d(b))
                    })
                    .unwrap();
                let c = grid.at(best);
                let q = grid.pose(c[0], c[1], c[2], c[3]);
                let within =
                    (q.pos.x - target.x).abs() <= 50.01 && (q.pos.y - target.y).abs() <= 50.01;
                assert_eq!(
                    grid.turned(i, m),
                    within.then_some(best),
                    "cell {i} turn {m}"
                );
                if within && n == 8 && m % 2 == 0 {
                    // A quarter or a half turn of the symmetric grid: the turned pose itself.
                    let turned = Pose::new(Mat3::from_rotation_z(turn), Vec3::ZERO).mul(&p);
                    assert!((q.pos - turned.pos).length() < 1e-3, "cell {i} turn {m}");
                    let r = q.rot.transpose() * turned.rot;
                    assert!((r.x_axis - Vec3::X).length() < 1e-5, "cell {i} turn {m}");
                }
            }
        }
    }
    // The inverse, by brute force: every cell that turns to a cell, and no other.
    for grid in &grids {
        let turns = Turns::of(&model, grid).unwrap();
        for c in 0..grid.cells() {
            for &m in &turns.steps {
                let want: Vec<usize> = (0..grid.cells())
                    .filter(|&i| grid.turned(i, m) == Some(c))
                    .collect();
                let mut got = grid.turned_from(c, m);
                got.sort_unstable();
                assert_eq!(got, want, "cell {c} turn {m}");
            }
        }
    }
    // Yaws not spread evenly over 360°, or one yaw: no turns.
    let mut odd = grids[0].clone();
    odd.yaw_deg[1] += 3.0;
    assert_eq!(Turns::of(&model, &odd), None);
    let one = Grid::new((-100.0, 100.0), (-100.0, 100.0), (0.0, 0.0), 100.0, 1).unwrap();
    assert_eq!(Turns::of(&model, &one), None);
}

/// The mean fingertip objective F of `q` for `targets`, by a fresh forward kinematics.
fn mean_f(model: &HandArm, targets: &[Pose], q: &[f32], weight_l: f32) -> f32 {
    let err = finger_errors(model, targets, q, weight_l);
    err.iter().map(|e| e.objective).sum::<f32>() / err.len() as f32
}

/// A forward-kinematics grasp, given in an object frame at (500, 0, 300), and a grid symmetric
/// about the base's z axis around that frame's ring (8 yaws).
fn ring() -> (HandArm, Grasp, Grid) {
    let (model, grasp, grid, _) = ring_with_answer();
    (model, grasp, grid)
}

/// [`ring`], and the configuration the grasp was made from (it takes cell (500, 0, 300, 0°)).
fn ring_with_answer() -> (HandArm, Grasp, Grid, Vec<f32>) {
    let model = rx90_mai();
    let (q, grasp) = grasp_in_frame(&model, 4, Vec3::new(500.0, 0.0, 300.0));
    let grid = Grid::new((-500.0, 500.0), (-500.0, 500.0), (300.0, 300.0), 250.0, 8).unwrap();
    (model, grasp, grid, q)
}

#[test]
fn the_first_round_retries_a_found_cells_neighbours_and_images_from_its_answer() {
    let (model, _, grid, q) = ring_with_answer();
    let dof = model.dof();
    let home = grid.index(4, 2, 0, 0);
    let mut m = Arrays::empty(grid.cells(), dof);
    m.status[home] = CellStatus::Found as u8;
    m.joints[home * dof..(home + 1) * dof].copy_from_slice(&q);
    let turns = Turns::of(&model, &grid).unwrap();
    for turning in [false, true] {
        let mut flood = Flood::new(&grid, &m.status, turning.then(|| turns.clone()));
        let round = flood.round(&grid, &m);
        // By brute force: each neighbour from q itself, and (turning) each cell whose
        // turn by m steps is the home cell from q turned back, where its range allows.
        let mut want: Vec<(usize, Vec<f32>)> = grid
            .neighbours(home)
            .into_iter()
            .map(|(_, i)| (i, q.clone()))
            .collect();
        if turning {
            for i in 0..grid.cells() {
                for &s in &turns.steps {
                    if grid.turned(i, s) == Some(home) && i != home {
                        if let Some(start) = turns.start(&grid, &q, s) {
                            want.push((i, start));
                        }
                    }
                }
            }
        }
        want.sort_by_key(|w| w.0);
        let got: Vec<(usize, Vec<f32>)> = round
            .iter()
            .flat_map(|r| r.starts.iter().map(|s| (r.cell, s.clone())))
            .collect();
        assert_eq!(got, want, "turning {turning}");
        assert!(want.len() >= if turning { 8 } else { 3 }, "{}", want.len());
    }
}

#[test]
fn a_turned_answer_takes_the_cell_it_is_turned_back_to_by_forward_kinematics() {
    let (model, grasp, grid) = ring();
    let config = Method::Fast.default_config();
    let tol = config.tolerances();
    let map = ReachMap::new(&model, &grasp, &grid, config, || 0.0);
    let turns = Turns::of(&model, &grid).unwrap();
    let dof = model.dof();
    let arrays = Arrays::gather(&grid, dof, &map.run().unwrap());
    let mut checked = 0;
    for j in 0..grid.cells() {
        if arrays.status[j] != CellStatus::Found as u8 {
            continue;
        }
        let q = &arrays.joints[j * dof..(j + 1) * dof];
        for &m in turns.steps.iter().filter(|&&m| m % 2 == 0) {
            // Cell j is cell i turned by m steps: i is j turned by the rest of the circle.
            let i = grid.turned(j, 8 - m).unwrap();
            assert_eq!(grid.turned(i, m), Some(j));
            let Some(start) = turns.start(&grid, q, m) else {
                // Only where the first joint's range has no room for the turn.
                let (lo, hi) = model.limits(0);
                let v = q[0] - (45.0 * m as f32).to_radians();
                assert!([v, v + TAU, v - TAU].iter().all(|w| !(lo..=hi).contains(w)));
                continue;
            };
            let [ix, iy, iz, iw] = grid.at(i);
            let cell = place(&grasp, &grid.pose(ix, iy, iz, iw)).unwrap();
            let f = mean_f(&model, cell.targets(), &start, tol.weight_l);
            assert!(f < tol.epsilon, "cell {i} from {j}: F = {f}");
            model.check_joints(&start, 0.0).unwrap();
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked} turned answers checked");
}

#[test]
fn the_pass_with_turns_finds_cells_by_forward_kinematics_and_keeps_the_first_pass() {
    // Sixty iterations a cell: the serpentine misses cells that a turned answer takes.
    let (model, grasp, grid) = ring();
    let config = Method::Fast.default_config().with_max_iterations(60);
    let tol = *config.tolerances();
    let dof = model.dof();
    let mut counts = Vec::new();
    for turns in [false, true] {
        let map = ReachMap {
            turns,
            ..ReachMap::new(&model, &grasp, &grid, config, || 0.0)
        };
        let first = Arrays::gather(&grid, dof, &map.run().unwrap());
        let mut m = first.clone();
        map.flood(&mut m).unwrap();
        for i in 0..grid.cells() {
            if first.status[i] == CellStatus::Found as u8 {
                assert_eq!(
                    m.joints[i * dof..(i + 1) * dof],
                    first.joints[i * dof..(i + 1) * dof]
                );
            }
            if m.status[i] == CellStatus::Found as u8 {
                let [ix, iy, iz, iw] = grid.at(i);
                let cell = place(&grasp, &grid.pose(ix, iy, iz, iw)).unwrap();
                let q = &m.joints[i * dof..(i + 1) * dof];
                model.check_joints(q, 0.0).unwrap();
                let f = mean_f(&model, cell.targets(), q, tol.weight_l);
                assert!(f < tol.epsilon, "cell {i}: F = {f}");
            } else {
                assert_ne!(first.status[i], CellStatus::Found as u8, "cell {i}");
            }
        }
        counts.push(m.counts()[CellStatus::Found as usize]);
    }
    // On this ring the turned answers find more.
    assert!(counts[1] > counts[0], "{counts:?}");
}
