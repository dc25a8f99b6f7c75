//! The demo layer's tests: the page's state machine driven as the pointer and the panel
//! would, natively.

use super::scene::{face_normal, GraspPoint};
use super::*;

fn clock() -> f64 {
    0.0
}

#[test]
fn opening_scene_is_solved_and_a_drag_re_converges() {
    let mut d = Demo::preset(&clock);
    let s = d.run().solution.clone().expect("finished");
    assert!(s.found, "opening grasp found");
    assert!(d.at_end());
    d.camera.viewport = Vec2::new(1000.0, 700.0);
    let k = 1;
    let from = d.point_screen(k, Vec2::ZERO).expect("visible");
    let to = d.point_screen(k, Vec2::new(20.0, 10.0)).expect("visible");
    let before = d.scene.object.world_point(&d.scene.points[k]);
    d.pointer_down(from, 0, false);
    assert!(d.dragging());
    for i in 1..=5 {
        let p = from + (to - from) * (i as f32 / 5.0);
        d.pointer_move(p, 0.0);
        d.tick(16.0, &clock);
    }
    d.pointer_up(0.0);
    // Clock never advances: the budget check never stops a step loop early; one tick runs
    // the solve to the end.
    d.budget_ms = f64::INFINITY;
    d.tick(16.0, &clock);
    let after = d.scene.object.world_point(&d.scene.points[k]);
    assert!(
        (after - before).length() > 10.0,
        "target moved {before} → {after}"
    );
    let sol = d.run().solution.clone().expect("finished");
    assert!(sol.found, "re-converged: F = {}", sol.objective);
    assert!(sol.fingers[k].position_mm < 1.0);
}

#[test]
fn a_loaded_model_gets_a_reachable_scene() {
    let mut spec = crate::kinematics::rx90_mai_spec();
    spec.fingers.truncate(3);
    spec.arm[1].a = 600.0;
    let json = serde_json::to_string(&spec).expect("json");
    let mut d = Demo::preset(&clock);
    d.load_model(&json, 0.0).expect("loads");
    assert_eq!(d.scene.points.len(), 3);
    d.budget_ms = f64::INFINITY;
    d.tick(16.0, &clock);
    let s = d.run().solution.clone().expect("finished");
    assert!(
        s.found,
        "F = {} after {} iterations",
        s.objective, s.iterations
    );
}

#[test]
fn dragging_the_box_moves_it_and_turning_turns_it() {
    let mut d = Demo::preset(&clock);
    d.camera.viewport = Vec2::new(1000.0, 700.0);
    d.budget_ms = f64::INFINITY;
    // A spot on a visible face of the box, away from the grasp points and the obstacle.
    let spot_on = |d: &Demo| {
        let o = d.scene.object;
        (0..6u8).find_map(|face| {
            let p = GraspPoint {
                face,
                uv: d.scene.object.face_half(face) * 0.4,
            };
            let w = o.world_point(&p);
            let px = d.camera.project(w)?;
            let hit = o.intersect(&d.camera.ray(px))?;
            let free = d.pick_point(px).is_none() && d.pick_obstacle(px).is_none();
            (free && hit.point.face == face).then_some((w - o.center, px))
        })
    };
    let (offset, px) = spot_on(&d).expect("a free spot on the box is visible");
    let n_before = d.scene.object.center;
    d.pointer_down(px, 0, false);
    d.pointer_move(px + Vec2::new(40.0, 0.0), 0.0);
    d.pointer_up(0.0);
    let moved = d.scene.object.center - n_before;
    assert!(moved.length() > 5.0, "moved by {moved}");
    let t = d.scene.targets();
    assert_eq!(
        &d.run().targets,
        t.as_slice(),
        "re-solving for the new targets"
    );
    let yaw = d.object_pose().yaw;
    let px = d.camera.project(d.scene.object.center + offset);
    d.pointer_down(px.expect("visible"), 0, true);
    d.pointer_move(px.expect("visible") + Vec2::new(25.0, 0.0), 0.0);
    d.pointer_up(0.0);
    assert!((d.object_pose().yaw - yaw).abs() > 5.0);
    d.tick(16.0, &clock);
    assert!(d.run().solution.is_some());
}

#[test]
fn a_grasp_point_dragged_over_an_edge_takes_the_new_face_and_its_normal() {
    let mut d = Demo::preset(&clock);
    d.camera.viewport = Vec2::new(1000.0, 700.0);
    let o = d.scene.object;
    let k = 0;
    let from_face = d.scene.points[k].face;
    // A visible side face: the ray through its centre enters the box through it.
    let (face, px) = (0..6u8)
        .filter(|&f| f != from_face)
        .find_map(|f| {
            let p = GraspPoint {
                face: f,
                uv: Vec2::ZERO,
            };
            let px = d.camera.project(o.world_point(&p))?;
            let hit = o.intersect(&d.camera.ray(px))?;
            (hit.point.face == f).then_some((f, px))
        })
        .expect("some other face is visible");
    let start = d.point_screen(k, Vec2::ZERO).expect("visible");
    d.pointer_down(start, 0, false);
    d.pointer_move(start + (px - start) * 0.5, 0.0);
    d.pointer_move(px, 0.0);
    d.pointer_up(0.0);
    let p = d.scene.points[k];
    assert_eq!(p.face, face, "the point is on the face under the pointer");
    let t = d.scene.object.target_frame(&p);
    let n = d.scene.object.rot * face_normal(face);
    assert!(
        (t.z_axis() + n).length() < 1e-5,
        "target z is into the new face"
    );
    assert_eq!(d.run().targets[k], t, "the solver aims at the new target");
}

#[test]
fn the_methods_are_compared_on_the_grasp_shown() {
    let d = Demo::preset(&clock);
    let curves = d.compare(&clock).unwrap();
    let names: Vec<&str> = curves.iter().map(|c| c.method.name()).collect();
    assert_eq!(names, ["paper", "dls", "fast"]);
    for c in &curves {
        let s = c.solution.as_ref().unwrap();
        assert!(s.found, "{}", c.method.name());
        assert_eq!(c.iterations.len(), c.objective.len());
        assert_eq!(*c.iterations.last().unwrap(), s.iterations);
        assert!(*c.objective.last().unwrap() < 1e-5);
    }
    // The paper's descent is linear, the fast solver's polish quadratic: far fewer
    // iterations for the same ε.
    assert!(curves[2].iterations.len() * 10 < curves[0].iterations.len());
}

#[test]
fn drags_use_the_fast_solver_and_solves_from_scratch_the_paper() {
    let mut d = Demo::preset(&clock);
    assert_eq!(d.run().method, Method::Paper);
    d.solve(RunKind::Warm, 0.0).unwrap();
    assert_eq!(d.run().method, Method::Fast);
    d.method = Method::Dls;
    d.solve(RunKind::Scratch, 0.0).unwrap();
    assert_eq!(d.run().method, Method::Dls);
}

#[test]
fn recording_decimates_past_the_cap() {
    let mut r = Recording::new(2, 1);
    for i in 0..(RECORD_CAP as u32 * 3) {
        r.push(i, &[i as f32, 0.0], 1.0, &[]);
    }
    assert!(r.len() <= RECORD_CAP);
    assert!(r.stride >= 2);
    assert_eq!(r.iterations[0], 0);
    assert!(r.iterations.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn euler_round_trip() {
    let p = ObjectPose {
        center: [0.0; 3],
        yaw: 30.0,
        pitch: -20.0,
        roll: 10.0,
    };
    let (y, pi, r) = euler_zyx(p.rotation());
    assert!((y - 30.0).abs() < 1e-3 && (pi + 20.0).abs() < 1e-3 && (r - 10.0).abs() < 1e-3);
}

#[test]
fn a_long_run_replays_within_the_cap_and_a_short_one_at_the_chosen_speed() {
    // The opening solve is the paper's method from scratch: thousands of iterations, more
    // than MAX_REPLAY_S seconds at 250 it/s.
    let mut d = Demo::preset(&clock);
    let its = d.run().solver.iterations();
    d.speed = 250.0;
    assert!(f64::from(its) / d.speed > MAX_REPLAY_S, "{its} iterations");
    assert!((d.replay_speed() - f64::from(its) / MAX_REPLAY_S).abs() < 1e-9);
    // Played from the start with 16 ms frames, it reaches the end within the cap.
    d.seek(0.0);
    d.playing = true;
    let mut t = 0.0;
    while !d.at_end() {
        d.tick(16.0, &clock);
        t += 0.016;
        assert!(t <= MAX_REPLAY_S + 0.1, "still replaying after {t} s");
    }
    assert!(t > MAX_REPLAY_S - 0.5, "ended after {t} s");
    // A faster slider is kept as it is; live stays live.
    d.speed = 1e6;
    assert_eq!(d.replay_speed(), 1e6);
    d.speed = f64::INFINITY;
    assert!(d.replay_speed().is_infinite());
}

#[test]
fn a_drag_whose_answer_jumps_holds_the_last_good_configuration_until_release() {
    let mut d = Demo::preset(&clock);
    d.camera.viewport = Vec2::new(1000.0, 700.0);
    d.budget_ms = f64::INFINITY;
    d.speed = f64::INFINITY;
    let before = d.shown_joints();
    // Any answer that turns a joint more than 0.5° counts as a jump here: every drag
    // sample's answer does, so each is held back.
    d.max_drag_jump_deg = 0.5;
    let k = 1;
    let from = d.point_screen(k, Vec2::ZERO).expect("visible");
    let to = d.point_screen(k, Vec2::new(30.0, 10.0)).expect("visible");
    d.pointer_down(from, 0, false);
    for i in 1..=4 {
        d.pointer_move(from + (to - from) * (i as f32 / 4.0), 0.0);
        d.tick(16.0, &clock);
    }
    let held = d.run().held.expect("the jump is held");
    let sol = d.run().solution.clone().expect("finished");
    assert!(sol.found);
    let start = d.run().recording.frame(0).to_vec();
    assert_eq!(
        d.shown_joints(),
        start,
        "the configuration the solve started from is shown"
    );
    assert_eq!(
        start, before,
        "every sample started from the last good configuration"
    );
    let biggest = (0..sol.joints.len())
        .filter(|&j| {
            !d.model().is_virtual(j) && d.model().kind(j) == crate::kinematics::JointKind::Revolute
        })
        .map(|j| (sol.joints[j] - start[j]).abs())
        .fold(0.0f32, f32::max);
    assert!((held.turn.abs() - biggest).abs() < 1e-6 && biggest.to_degrees() > 0.5);
    // Released there: the answer is taken and shown.
    d.pointer_up(0.0);
    d.tick(16.0, &clock);
    assert!(d.run().held.is_none());
    assert_ne!(d.shown_joints(), start);
    // With the default bound the same small drag is not a jump.
    let mut e = Demo::preset(&clock);
    e.camera.viewport = Vec2::new(1000.0, 700.0);
    e.budget_ms = f64::INFINITY;
    e.pointer_down(from, 0, false);
    e.pointer_move(to, 0.0);
    e.tick(16.0, &clock);
    assert!(e.run().held.is_none());
}

#[test]
fn a_map_painted_on_the_table_is_the_librarys_and_a_click_takes_a_tile() {
    use crate::map::{Arrays, Grid, ReachMap};
    let mut d = Demo::preset(&clock);
    d.camera.viewport = Vec2::new(1000.0, 700.0);
    d.budget_ms = f64::INFINITY;
    d.set_collisions(false, 0.0).unwrap();
    d.tick(16.0, &clock);
    // The library's map of the page's grasp (object frame: the box centre, base axes) over
    // a few cells around the box, two yaws, as the page's worker computes it.
    let c = d.scene.object.center;
    let grasp = crate::Grasp::new(d.grasp_in_object_frame()).unwrap();
    let step = 150.0;
    let grid = Grid::new(
        (c.x - step, c.x + step),
        (c.y - step, c.y + step),
        (c.z, c.z),
        step,
        2,
    )
    .unwrap();
    let map = ReachMap::new(
        d.model(),
        &grasp,
        &grid,
        crate::Method::Fast.default_config(),
        clock,
    );
    let dof = d.model().dof();
    let a = Arrays::gather(&grid, dof, &map.run().unwrap());
    let top = c.z - d.scene.object.half.z;
    let mut heat = heat::HeatMap::of_cells(
        top,
        step,
        &grid.x,
        &grid.y,
        &grid.yaw_deg,
        &a.status,
        &a.joints,
        dof,
    )
    .unwrap();
    heat.made_for = Some(heat::MadeFor {
        grasp: d.grasp_in_object_frame(),
        box_z: c.z,
        yaws: grid.yaw_deg.clone(),
        obstacle: None,
    });
    assert_eq!(heat.tiles.len(), 9, "{:?}", heat.counts());
    // Each tile is what its cells say, aggregated over the yaws by hand.
    for (ix, &x) in grid.x.iter().enumerate() {
        for (iy, &y) in grid.y.iter().enumerate() {
            let codes: Vec<u8> = (0..2).map(|w| a.status[grid.index(ix, iy, 0, w)]).collect();
            let (_, tile, _) = heat.tiles[heat.tile_at(Vec2::new(x, y)).unwrap()].clone();
            assert_eq!(matches!(tile, heat::Tile::Found { .. }), codes.contains(&1));
        }
    }
    // A found tile away from the box that nothing else covers on the screen.
    let free = |d: &Demo, p: Vec2| {
        let px = d.camera.project(glam::Vec3::new(p.x, p.y, top))?;
        let ray = d.camera.ray(px);
        (d.pick_point(px).is_none()
            && d.pick_obstacle(px).is_none()
            && d.scene.object.intersect(&ray).is_none())
        .then_some(px)
    };
    let (target, px) = heat
        .tiles
        .iter()
        .filter(|(p, t, _)| matches!(t, heat::Tile::Found { .. }) && p.distance(c.truncate()) > 1.0)
        .find_map(|(p, _, _)| free(&d, *p).map(|px| (*p, px)))
        .expect("a found tile away from the box, in view");
    d.set_heat(Some(heat));
    assert!(d.heat().is_some());
    let mut list = DrawList::default();
    d.build(&mut list);
    // A click on the tile (press and release without moving) moves the box there and shows
    // a found grasp; the map still holds for the moved box.
    d.pointer_down(px, 0, false);
    d.pointer_up(0.0);
    d.tick(16.0, &clock);
    assert!((d.scene.object.center.truncate() - target).length() < 1e-3);
    let sol = d.run().solution.clone().expect("finished");
    assert!(sol.found, "F = {}", sol.objective);
    assert!(d.heat().is_some(), "the map still describes the moved box");
    // Moving a grasp point makes it another grasp: the map is no longer shown.
    let p = d.scene.points[0];
    let moved = GraspPoint {
        uv: p.uv + Vec2::new(10.0, 0.0),
        ..p
    };
    d.set_point(0, moved, 0.0).unwrap();
    assert!(d.heat().is_none());
}

#[test]
fn the_pseudocode_lines_follow_the_algorithm_on_a_recorded_solve() {
    use pseudocode::{line, LINES};
    let mut d = Demo::preset(&clock);
    d.budget_ms = f64::INFINITY;
    d.method = Method::Paper;
    d.solve(RunKind::Scratch, 0.0).unwrap();
    d.tick(16.0, &clock);
    let sol = d.run().solution.clone().expect("finished");
    let n = d.pseudocode_iterations();
    assert_eq!(n as u32, sol.iterations);
    assert!(
        sol.retrials >= 1,
        "a solve with a retrial: {} retrials",
        sol.retrials
    );
    let rec = &d.run().recording;
    assert_eq!(rec.stride, 1);
    let delta = d.params().tolerances.delta;
    let arm = d.model().arm_dof();
    let (mut trial, mut f_ant): (u32, Option<f32>) = (0, None);
    let mut retrials_seen = 0;
    for i in 1..=n {
        let lines = d.pseudocode_lines(i).unwrap();
        let lit = |l: u8| lines.iter().filter(|r| r.line == l).count();
        assert!(lines
            .iter()
            .all(|r| (r.line as usize) < LINES.len() && r.iteration == i as u32));
        // The algorithm, from the recorded F alone: the test every tenth iteration, a retrial
        // when F fell by less than δ relative since the last test of the trial.
        let f = rec.objective[i];
        let tested = i % 10 == 0;
        assert_eq!(lit(line::MOD10), 1);
        assert_eq!(lit(line::DECREMENT), usize::from(tested), "iteration {i}");
        let retry = tested && f_ant.is_some_and(|fa| (fa - f) / f < delta);
        let last = i == n;
        let found_here = last && sol.found;
        assert_eq!(
            lit(line::START),
            usize::from(i == 1) + usize::from(retry && !last),
            "iteration {i}: StartConfiguration lit exactly when a retrial begins"
        );
        assert_eq!(lines.last().unwrap().line == line::RETURN, found_here);
        // The arm joint OptimizeArm chose is the one arm joint that changed in the recording.
        let changed: Vec<usize> = (0..arm)
            .filter(|&j| rec.frame(i)[j] != rec.frame(i - 1)[j])
            .collect();
        let shown = &lines.iter().find(|r| r.line == line::ARM).unwrap().watch[0].1;
        if let [j] = changed[..] {
            assert_eq!(*shown, d.model().joint_name(j), "iteration {i}");
        }
        assert!(lines.iter().all(|r| r.trial == trial));
        if tested {
            f_ant = Some(f);
        }
        if retry && !last {
            trial += 1;
            f_ant = None;
            retrials_seen += 1;
        }
    }
    assert_eq!(retrials_seen, sol.retrials);
}

#[test]
fn the_fast_outline_follows_the_fast_solvers_run() {
    use outline::{fast_line, FAST_LINES};
    let mut d = Demo::preset(&clock);
    d.budget_ms = f64::INFINITY;
    d.method = Method::Fast;
    // A grasp point moved far along its face: a solve of several trials.
    let p = d.scene.points[0];
    d.set_point(
        0,
        GraspPoint {
            uv: p.uv + Vec2::new(60.0, 0.0),
            ..p
        },
        0.0,
    )
    .unwrap();
    d.solve(RunKind::Scratch, 0.0).unwrap();
    d.tick(16.0, &clock);
    let sol = d.run().solution.clone().expect("finished");
    assert_eq!(d.pseudocode_text(), &FAST_LINES[..]);
    let n = d.pseudocode_iterations();
    assert_eq!(n as u32, sol.iterations, "one recorded step per iteration");
    let rec = &d.run().recording;
    let (mut newest, mut trials, mut lambdas) = (0u32, 0u32, 0u32);
    let mut lead_lambda = None;
    // The number a line's watch shows under `k`.
    let shown = |r: &crate::demo::pseudocode::LineRun, k: &str| {
        r.watch
            .iter()
            .find(|(n, _)| n == k)
            .map(|(_, v)| v.parse::<f32>().unwrap())
    };
    for i in 1..=n {
        let lines = d.pseudocode_lines(i).unwrap();
        let lit = |l: u8| lines.iter().filter(|r| r.line == l).count();
        assert!(lines
            .iter()
            .all(|r| (r.line as usize) < FAST_LINES.len() && r.iteration == i as u32));
        assert_eq!(lit(fast_line::INCREMENT), 1, "step {i}: i = i + 1 once");
        assert_eq!(lit(fast_line::REPEAT), 1);
        // A new trial's line exactly where the solver's retrial count rose (and at the start).
        let begun: Vec<u32> = lines
            .iter()
            .filter(|r| r.line == fast_line::TRIAL)
            .map(|r| r.watch[0].1.parse().unwrap())
            .filter(|&t| t > newest)
            .collect();
        if let Some(&t) = begun.last() {
            newest = t;
            trials += 1;
        }
        // The λ a lead says its starts begin with is the λ its first LM step uses. (A race's
        // start sequence points: `tests/fast.rs`, each_start_begins_with_its_own_damping.)
        for r in &lines {
            if r.line == fast_line::TRIAL {
                lead_lambda = shown(r, "λ of each start");
            } else if r.line == fast_line::STEP {
                if let Some(want) = lead_lambda.take() {
                    assert_eq!(shown(r, "λ"), Some(want), "step {i}");
                    lambdas += 1;
                }
            }
        }
        let retrial_here = rec.retrials.contains(&(i as u32));
        assert_eq!(
            !begun.is_empty(),
            i == 1 || retrial_here,
            "step {i}: a new trial shown exactly when one began"
        );
        // What the step shows of its LM iteration agrees with the values it shows.
        let keep = lines.iter().find(|r| r.line == fast_line::KEEP).unwrap();
        let value = |k: &str| shown(keep, k).unwrap();
        let kept = keep.watch[1].1 == "yes";
        if kept {
            assert!(value("F_s now") <= value("F_s before"), "step {i}");
        } else {
            assert_eq!(value("F_s now"), value("F_s before"), "step {i}");
        }
        let last = i == n;
        let returned = lines
            .iter()
            .any(|r| r.line == fast_line::RETURN && r.watch.iter().any(|(_, v)| v == "true"));
        assert_eq!(returned, last && sol.found, "step {i}");
        assert_eq!(lit(fast_line::NOT_FOUND), usize::from(last && !sol.found));
    }
    assert_eq!(trials, sol.retrials + 1, "every trial shown once");
    assert!(lambdas >= 1, "{lambdas} leads' λ checked");
    assert!(sol.retrials >= 1, "a run with a retrial");
    assert!(sol.found);
}
