//! Reachability maps against independent computations: every found cell's joints put the
//! fingertips on that cell's targets by a fresh forward kinematics; a cell certified
//! unreachable is never solved by any method with 10× its budget; the cell at the grasp's own
//! pose is found; the warm-started map classifies as cold solves of the same cells do, but for
//! a few; the grid's axes and the placed object are what they say.
#![cfg(not(target_arch = "wasm32"))]

use std::sync::Arc;

use glam::{Mat3, Vec3};
use graspik::collision::{Collider, CollisionTolerances, Obstacle, Scene};
use graspik::map::{place, Arrays, CellStatus, Grid, ReachMap};
use graspik::solver::{finger_errors, Method};
use graspik::{rx90_mai, Grasp, Pose, Start};

fn clock() -> f64 {
    0.0
}

/// A grasp made by forward kinematics, expressed in an object frame at `object`.
fn local_grasp(object: &Pose) -> (Grasp, Vec<f32>) {
    let model = rx90_mai();
    let (q, g) = graspik::experiment::random_grasps(&model, 4, 1).remove(0);
    let inv = object.inverse();
    let local = g.targets().iter().map(|t| inv.mul(t)).collect();
    (Grasp::new(local).unwrap(), q)
}

#[test]
fn grid_axes_and_errors() {
    let g = Grid::new((-100.0, 100.0), (0.0, 0.0), (10.0, 35.0), 50.0, 4).unwrap();
    assert_eq!(g.x, vec![-100.0, -50.0, 0.0, 50.0, 100.0]);
    assert_eq!(g.y, vec![0.0]);
    assert_eq!(g.z, vec![10.0]);
    assert_eq!(g.yaw_deg, vec![0.0, 90.0, 180.0, 270.0]);
    assert_eq!(g.shape(), [5, 1, 1, 4]);
    assert_eq!(g.index(1, 0, 0, 3), 7);
    for (bad, field) in [
        (
            Grid::new((0.0, 1.0), (0.0, 1.0), (0.0, 1.0), 0.0, 1),
            "step",
        ),
        (Grid::new((1.0, 0.0), (0.0, 1.0), (0.0, 1.0), 1.0, 1), "x"),
        (
            Grid::new((0.0, 1.0), (0.0, f32::NAN), (0.0, 1.0), 1.0, 1),
            "y",
        ),
        (
            Grid::new((0.0, 1.0), (0.0, 1.0), (0.0, 1.0), 1.0, 0),
            "yaw_steps",
        ),
        (
            Grid::new((0.0, 1e5), (0.0, 1e5), (0.0, 1e5), 1.0, 1),
            "grid",
        ),
    ] {
        let e = bad.unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}

#[test]
fn a_placed_grasp_moves_its_targets_and_its_object_rigidly() {
    let (g, _) = local_grasp(&Pose::IDENTITY);
    let object = Obstacle::from_value(
        &serde_json::json!({"name": "box", "box": {"size_mm": [40, 60, 80],
            "xyz_mm": [10, -20, 30], "rpy_deg": [10, 20, 30]}}),
        "object",
        false,
    )
    .unwrap();
    let g = g.with_object(Some(object.clone()));
    let at = Pose::new(Mat3::from_rotation_z(1.1), Vec3::new(300.0, -200.0, 150.0));
    let placed = place(&g, &at).unwrap();
    for (a, b) in placed.targets().iter().zip(g.targets()) {
        let want = at.mul(b);
        assert!((a.pos - want.pos).length() < 1e-3);
        let d =
            (a.rot.x_axis - want.rot.x_axis).length() + (a.rot.z_axis - want.rot.z_axis).length();
        assert!(d < 1e-5);
    }
    // The moved object's solid is the original solid moved (its pose from the rewritten
    // xyz_mm and rpy_deg, read back).
    let moved = &placed.object().unwrap().solid.local;
    let want = at.mul(&object.solid.local);
    assert!((moved.pos - want.pos).length() < 1e-3, "{moved:?} {want:?}");
    let d = (moved.rot.x_axis - want.rot.x_axis).length()
        + (moved.rot.y_axis - want.rot.y_axis).length()
        + (moved.rot.z_axis - want.rot.z_axis).length();
    assert!(d < 1e-4, "{moved:?} {want:?}");
}

#[test]
fn map_cells_agree_with_independent_checks() {
    let model = rx90_mai();
    // The grasp's object frame at (400, 0, 300): the grid's cell (2, 2, 0, 0) is the grasp
    // itself, the others moved by up to ±600 mm and turned.
    let object = Pose::new(Mat3::IDENTITY, Vec3::new(400.0, 0.0, 300.0));
    let (grasp, _) = local_grasp(&object);
    let grid = Grid::new((-200.0, 1000.0), (-600.0, 600.0), (300.0, 300.0), 300.0, 2).unwrap();
    assert_eq!(grid.x[2], 400.0);
    assert_eq!(grid.y[2], 0.0);
    let config = Method::Fast.default_config();
    let map = ReachMap::new(&model, &grasp, &grid, config, clock);
    let slabs = map.run().unwrap();
    let arrays = Arrays::gather(&grid, model.dof(), &slabs);
    let counts = arrays.counts();
    assert_eq!(counts.iter().sum::<usize>(), grid.cells());
    let at_home = grid.index(2, 2, 0, 0);
    assert_eq!(arrays.status[at_home], CellStatus::Found as u8);
    let (mut found, mut unreachable, mut differ) = (0, 0, 0);
    for ix in 0..grid.x.len() {
        for iy in 0..grid.y.len() {
            for iyaw in 0..grid.yaw_deg.len() {
                let i = grid.index(ix, iy, 0, iyaw);
                let g = place(&grasp, &grid.pose(ix, iy, 0, iyaw)).unwrap();
                let status = arrays.status[i];
                let q = &arrays.joints[i * model.dof()..(i + 1) * model.dof()];
                if status == CellStatus::Found as u8 {
                    found += 1;
                    let err = finger_errors(&model, g.targets(), q, 80.0);
                    let f = err.iter().map(|e| e.objective).sum::<f32>() / err.len() as f32;
                    assert!(f < 1e-5, "cell {i} found with F = {f}");
                } else {
                    assert!(
                        q.iter().all(|v| v.is_nan()),
                        "cell {i}: joints where not found"
                    );
                }
                if status == CellStatus::Unreachable as u8 {
                    unreachable += 1;
                    // The paper's method and DLS (which do not use the bounds) never solve it
                    // with 10× their budgets.
                    if unreachable <= 4 {
                        for m in [Method::Paper, Method::Dls] {
                            let mut t = *m.default_config().tolerances();
                            t.max_iterations *= 10;
                            let s = m
                                .config(t, graspik::LimitMode::Exact)
                                .solve(&model, &g, Start::Sequence)
                                .unwrap();
                            assert!(
                                !s.found,
                                "cell {i} certified unreachable, found by {}",
                                m.name()
                            );
                        }
                    }
                }
                // Cold, from the sequence, as a solve of that grasp alone.
                let cold = config.solve(&model, &g, Start::Sequence).unwrap();
                if cold.found != (status == CellStatus::Found as u8) {
                    differ += 1;
                }
            }
        }
    }
    assert!(
        found >= 3 && unreachable >= 3,
        "found {found}, unreachable {unreachable}"
    );
    assert!(
        differ * 10 <= grid.cells(),
        "the warm-started map differs from cold solves in {differ} of {} cells",
        grid.cells()
    );
}

/// The grasp at (400, 0, 300) on a 3 × 3 grid of 300 mm, and a post around its first
/// fingertip's target at the grasp's own cell (1, 1): it reaches there, but only through the
/// post.
fn post_scene() -> (graspik::HandArm, Grasp, Grid, Arc<Collider>) {
    let model = rx90_mai();
    let object = Pose::new(Mat3::IDENTITY, Vec3::new(400.0, 0.0, 300.0));
    let (grasp, _) = local_grasp(&object);
    let grid = Grid::new((100.0, 700.0), (-300.0, 300.0), (300.0, 300.0), 300.0, 1).unwrap();
    let home = place(&grasp, &grid.pose(1, 1, 0, 0)).unwrap();
    let c = home.targets()[0].pos;
    let scene = Scene::from_json(&format!(
        r#"{{"obstacles": [{{"name": "post", "sphere": {{"radius_mm": 40, "xyz_mm": [{}, {}, {}]}}}}]}}"#,
        c.x, c.y, c.z
    ))
    .unwrap();
    let collider = Arc::new(Collider::new(&model, scene, CollisionTolerances::default()).unwrap());
    (model, grasp, grid, collider)
}

/// The fast solver's map of `grasp` over `grid` in `collider`'s scene, without a time budget.
fn fast_map_in<'a>(
    model: &'a graspik::HandArm,
    grasp: &'a Grasp,
    grid: &'a Grid,
    collider: &Arc<Collider>,
) -> ReachMap<'a> {
    ReachMap {
        collider: Some(collider.clone()),
        ..ReachMap::new(model, grasp, grid, Method::Fast.default_config(), clock)
    }
}

#[test]
fn a_map_in_a_scene_marks_cells_that_reach_but_collide() {
    let (model, grasp, grid, collider) = post_scene();
    let map = fast_map_in(&model, &grasp, &grid, &collider);
    let arrays = Arrays::gather(&grid, model.dof(), &map.run().unwrap());
    assert_eq!(
        arrays.status[grid.index(1, 1, 0, 0)],
        CellStatus::Collides as u8,
        "{:?}",
        arrays.status
    );
    let env = graspik::collision::Environment::new(collider, None);
    for (i, &s) in arrays.status.iter().enumerate() {
        if s == CellStatus::Found as u8 {
            let q = &arrays.joints[i * model.dof()..(i + 1) * model.dof()];
            let c = env.clearance(&model.forward(q)).min_mm;
            assert!(c >= -1.0, "cell {i} found but {c} mm deep");
        }
    }
}

#[test]
fn after_a_cell_nothing_reached_the_kinematic_solve_first_classifies_alike() {
    // A cell after one nothing reached is solved without the scene first (one budget where
    // nothing reaches): on every cell of the post's grid it gives what the scene-first order
    // gives, found cells clear of the post; and a grasp the rigid palm proves unreachable is
    // "unreachable" in either order, in the scene.
    let (model, grasp, grid, collider) = post_scene();
    let map = fast_map_in(&model, &grasp, &grid, &collider);
    let env = graspik::collision::Environment::new(collider, None);
    let mut seen = Vec::new();
    for ix in 0..3 {
        for iy in 0..3 {
            let g = place(&grasp, &grid.pose(ix, iy, 0, 0)).unwrap();
            let first = map.cell(&g, None).unwrap();
            let after = map
                .cell_after(&g, None, Some(CellStatus::NotFound))
                .unwrap();
            assert_eq!(first.status, after.status, "cell ({ix}, {iy})");
            if let Some(q) = &after.joints {
                let c = env.clearance(&model.forward(q)).min_mm;
                assert!(c >= -1.0, "cell ({ix}, {iy}) found but {c} mm deep");
                let worst = finger_errors(&model, g.targets(), q, 80.0)
                    .iter()
                    .map(|e| e.position_mm)
                    .fold(0.0, f32::max);
                assert!(worst < 0.6, "cell ({ix}, {iy}) {worst} mm off");
            }
            seen.push(after.status);
        }
    }
    assert!(seen.contains(&CellStatus::Found) && seen.contains(&CellStatus::Collides));
    let slack = graspik::solver::Tolerances::default().slack(model.finger_count());
    let bounds = graspik::kinematics::ReachBounds::of(&model);
    let (_, proved) = graspik::experiment::unreachable_grasps(&model, 3, 60)
        .into_iter()
        .find(|(kind, g)| {
            *kind == graspik::experiment::Unreachable::FingerNudged
                && bounds.check(g.targets(), slack.position_mm).is_none()
                && model
                    .palm_bounds()
                    .certify(g.targets(), slack)
                    .proof()
                    .is_some()
        })
        .expect("a nudged grasp the palm proves");
    for previous in [None, Some(CellStatus::Unreachable)] {
        let cell = map.cell_after(&proved, None, previous).unwrap();
        assert_eq!(cell.status, CellStatus::Unreachable, "after {previous:?}");
    }
    // After a cell not found the certificate is skipped unless every cell is to be tested.
    let after = |every: bool| {
        let map = ReachMap {
            certify_every_cell: every,
            collider: map.collider.clone(),
            ..map
        };
        map.cell_after(&proved, None, Some(CellStatus::NotFound))
            .unwrap()
            .status
    };
    assert_eq!(after(false), CellStatus::NotFound);
    assert_eq!(after(true), CellStatus::Unreachable);
}

#[test]
fn a_flat_index_gives_back_its_cell() {
    let grid = Grid::new((0.0, 200.0), (0.0, 100.0), (0.0, 300.0), 100.0, 3).unwrap();
    let [nx, ny, nz, nyaw] = grid.shape();
    for ix in 0..nx {
        for iy in 0..ny {
            for iz in 0..nz {
                for iyaw in 0..nyaw {
                    let i = grid.index(ix, iy, iz, iyaw);
                    assert_eq!(grid.at(i), [ix, iy, iz, iyaw]);
                }
            }
        }
    }
}
