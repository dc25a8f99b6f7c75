//! `Model.reachMap` under Node.js: the map a page's worker paints is the library's map (the
//! computation of `graspik reach`) cell for cell, every found cell checked by forward
//! kinematics through the same API, and bad grids are errors naming what is wrong.
#![cfg(all(target_arch = "wasm32", feature = "wasm"))]

use glam::{Mat3, Vec3};
use graspik::map::{Arrays, Grid, ReachMap};
use graspik::wasm::{Model, SolveOptions};
use graspik::{Grasp, Method, Pose};
use wasm_bindgen::JsValue;
use wasm_bindgen_test::wasm_bindgen_test;

fn floats(v: &[f32]) -> JsValue {
    js_sys::Float32Array::from(v).into()
}

fn message(e: JsValue) -> String {
    js_sys::Error::from(e).message().into()
}

/// The mid configuration's fingertips, in a frame at their centroid (flat, 12 a finger), and
/// that centroid.
fn grasp_in_object_frame(model: &Model) -> (Vec<f32>, Vec3) {
    let t = model
        .fingertips(floats(&model.mid_configuration_deg()))
        .unwrap();
    let k = model.finger_count();
    let c = (0..k)
        .map(|f| Vec3::new(t[12 * f], t[12 * f + 1], t[12 * f + 2]))
        .sum::<Vec3>()
        / k as f32;
    let mut local = t.clone();
    for f in 0..k {
        for i in 0..3 {
            local[12 * f + i] -= c[i];
        }
    }
    (local, c)
}

/// Flat fingertip frames (12 floats a finger: position, then the rotation's rows) as poses.
fn targets_of(local: &[f32]) -> Vec<Pose> {
    local
        .chunks_exact(12)
        .map(|v| {
            let rows = Mat3::from_cols(
                Vec3::from_slice(&v[3..6]),
                Vec3::from_slice(&v[6..9]),
                Vec3::from_slice(&v[9..12]),
            );
            Pose::new(rows.transpose(), Vec3::from_slice(&v[0..3]))
        })
        .collect()
}

/// The grid of [`grid_js`], for the library.
fn library_grid(c: Vec3) -> Grid {
    Grid::new(
        (c.x - 50.0, c.x + 50.0),
        (c.y - 50.0, c.y + 50.0),
        (c.z, c.z),
        50.0,
        2,
    )
    .unwrap()
}

/// The library's map of `grasp` over `grid`, as `Model.reachMap` solves it by default.
fn library_map<'a>(inner: &'a graspik::HandArm, grasp: &'a Grasp, grid: &'a Grid) -> ReachMap<'a> {
    ReachMap::new(inner, grasp, grid, Method::Fast.default_config(), || 0.0)
}

fn grid_js(c: Vec3) -> JsValue {
    js_sys::JSON::parse(&format!(
        r#"{{"x": [{}, {}], "y": [{}, {}], "z": [{}, {}], "stepMm": 50, "yawSteps": 2}}"#,
        c.x - 50.0,
        c.x + 50.0,
        c.y - 50.0,
        c.y + 50.0,
        c.z,
        c.z
    ))
    .unwrap()
}

#[wasm_bindgen_test]
fn the_js_map_is_the_librarys_map_and_its_found_cells_reach() {
    let model = Model::new();
    let (local, c) = grasp_in_object_frame(&model);
    let options = SolveOptions::new();
    let mut run = model
        .reach_map(floats(&local), grid_js(c), &options, None)
        .unwrap();
    assert_eq!(run.shape(), vec![3, 3, 1, 2]);
    let mut seen = vec![false; 18];
    while !run.finished() {
        // A step solves the sweep's cells first, then retries (the second pass).
        let sweep_left = (run.cells() - run.solved()) as usize;
        for (k, i) in run.step(JsValue::from(5)).unwrap().into_iter().enumerate() {
            if k < sweep_left {
                assert!(!seen[i as usize], "cell {i} solved twice");
                seen[i as usize] = true;
            } else {
                assert!(seen[i as usize], "cell {i} retried before it was solved");
            }
        }
    }
    assert!(seen.iter().all(|&s| s));
    assert_eq!(run.solved(), 18);
    let status = run.status();
    let joints = run.joints_deg();
    let dof = model.dof();
    let (x, y, z, yaw) = (run.x(), run.y(), run.z(), run.yaw_deg());
    let mut found = 0;
    for ix in 0..3 {
        for iy in 0..3 {
            for iyaw in 0..2 {
                let i = (ix * 3 + iy) * 2 + iyaw;
                assert!(status[i] <= 2, "status {} without a scene", status[i]);
                if status[i] != 1 {
                    assert!(joints[i * dof].is_nan());
                    continue;
                }
                found += 1;
                // The targets placed by hand: Rz(yaw)·t + (x, y, z).
                let r = Mat3::from_rotation_z(yaw[iyaw].to_radians());
                let at = Vec3::new(x[ix], y[iy], z[0]);
                let back = model
                    .fingertips(floats(&joints[i * dof..(i + 1) * dof]))
                    .unwrap();
                for f in 0..model.finger_count() {
                    let p = r * Vec3::from_slice(&local[12 * f..12 * f + 3]) + at;
                    let d = Vec3::from_slice(&back[12 * f..12 * f + 3]).distance(p);
                    assert!(d < 0.6, "cell {i} finger {f}: {d} mm off");
                }
            }
        }
    }
    assert!(found >= 3, "only {found} cells found");
    // The library's map of the same grasp and grid: the same classification and joints.
    let targets = targets_of(&local);
    let inner = graspik::rx90_mai();
    let grasp = Grasp::new(targets).unwrap();
    let grid = library_grid(c);
    let map = library_map(&inner, &grasp, &grid);
    // The library's map and its second pass (a round at a time; the page retries a cell a
    // step).
    let mut arrays = Arrays::gather(&grid, dof, &map.run().unwrap());
    map.flood(&mut arrays).unwrap();
    assert_eq!(arrays.status, status);
    for (i, q) in arrays.joints.chunks_exact(dof).enumerate() {
        if status[i] == 1 {
            assert_eq!(inner.to_units(q), joints[i * dof..(i + 1) * dof].to_vec());
        }
    }
    assert_eq!(run.counts().iter().sum::<u32>(), 18);
}

#[wasm_bindgen_test]
fn workers_that_split_the_slabs_paint_the_whole_map() {
    // Slab 0 in one run, slab 1 in another (as the page's workers share a map): each solves
    // only its own cells, and retries them from its own cells alone; together they are the
    // library's first pass and its second pass over each slab, cell for cell.
    let model = Model::new();
    let (local, c) = grasp_in_object_frame(&model);
    let options = SolveOptions::new();
    let solve = |grid: JsValue| {
        let mut run = model
            .reach_map(floats(&local), grid, &options, None)
            .unwrap();
        let mut cells = Vec::new();
        while !run.finished() {
            cells.extend(run.step(JsValue::from(4)).unwrap());
        }
        assert_eq!(run.solved(), run.cells());
        (cells, run.status(), run.joints_deg())
    };
    let part = |first: u32, end: u32| {
        let g = grid_js(c);
        js_sys::Reflect::set(
            &g,
            &"slabs".into(),
            &js_sys::JSON::parse(&format!("[{first}, {end}]")).unwrap(),
        )
        .unwrap();
        g
    };
    let (all, _, _) = solve(grid_js(c));
    let (a, sa, ja) = solve(part(0, 1));
    let (b, sb, jb) = solve(part(1, 2));
    // Each run's first pass and its second over its own slabs, by the library.
    let inner = graspik::rx90_mai();
    let grasp = Grasp::new(targets_of(&local)).unwrap();
    let grid = library_grid(c);
    let map = library_map(&inner, &grasp, &grid);
    let dof = model.dof();
    let mut lib = Arrays::gather(&grid, dof, &map.run().unwrap());
    for slab in 0..2 {
        let mut flood = map.flood_within(&lib.status, (slab, slab + 1));
        loop {
            let round = flood.round(&grid, &lib);
            if round.is_empty() {
                break;
            }
            let done: Vec<_> = round.iter().map(|r| map.retry(r).unwrap()).collect();
            flood.apply(&grid, &mut lib, &done);
        }
    }
    let status = lib.status.clone();
    let joints: Vec<f32> = lib
        .joints
        .chunks_exact(dof)
        .flat_map(|q| inner.to_units(q))
        .collect();
    assert!(all.len() >= 18 && a.len() >= 9 && b.len() >= 9);
    // Slab s holds the cells with iyaw = s (flat index i = (ix·3 + iy)·2 + iyaw), retries too.
    assert!(a.iter().all(|i| i % 2 == 0) && b.iter().all(|i| i % 2 == 1));
    for i in 0..18 {
        let (s, j) = if i % 2 == 0 { (&sa, &ja) } else { (&sb, &jb) };
        assert_eq!(s[i], status[i], "cell {i}");
        let q = |v: &Vec<f32>| {
            v[i * dof..(i + 1) * dof]
                .iter()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(q(j), q(&joints), "cell {i}");
    }
    for (first, end) in [(1, 1), (0, 3), (2, 2)] {
        let e = message(
            model
                .reach_map(floats(&local), part(first, end), &options, None)
                .err()
                .unwrap(),
        );
        assert!(e.contains("grid.slabs"), "{e}");
    }
}

#[wasm_bindgen_test]
fn a_smaller_budget_after_a_miss_is_the_librarys() {
    // A grid 1.2 m across at 300 mm, so that slabs miss: `missIterations` caps the cells after
    // a miss in the page's map as `ReachMap::miss_iterations` does in the library's.
    let model = Model::new();
    let (local, c) = grasp_in_object_frame(&model);
    let json = format!(
        r#"{{"x": [{}, {}], "y": [{}, {}], "z": [{}, {}], "stepMm": 300, "missIterations": 3}}"#,
        c.x - 600.0,
        c.x + 600.0,
        c.y - 600.0,
        c.y + 600.0,
        c.z,
        c.z
    );
    let grid_js = js_sys::JSON::parse(&json).unwrap();
    let mut run = model
        .reach_map(floats(&local), grid_js, &SolveOptions::new(), None)
        .unwrap();
    while !run.finished() {
        run.step(JsValue::from(50)).unwrap();
    }
    let inner = graspik::rx90_mai();
    let grasp = Grasp::new(targets_of(&local)).unwrap();
    let grid = Grid::new(
        (c.x - 600.0, c.x + 600.0),
        (c.y - 600.0, c.y + 600.0),
        (c.z, c.z),
        300.0,
        1,
    )
    .unwrap();
    let map = ReachMap {
        miss_iterations: Some(3),
        ..library_map(&inner, &grasp, &grid)
    };
    let mut arrays = Arrays::gather(&grid, inner.dof(), &map.run().unwrap());
    map.flood(&mut arrays).unwrap();
    assert_eq!(arrays.status, run.status());
    assert_eq!(arrays.iterations, run.iterations());
    let counts = run.counts();
    assert!(counts[0] + counts[2] > 0 && counts[1] > 0, "{counts:?}");
}

/// The page's map of `local` over `json` with `o`, solved to the end, and the library's map
/// `map` of the same grid (both passes): their statuses and iterations must agree.
fn js_and_library(
    model: &Model,
    local: &[f32],
    json: &str,
    o: &SolveOptions,
    map: &ReachMap,
) -> graspik::wasm::ReachMapRun {
    let mut run = model
        .reach_map(floats(local), js_sys::JSON::parse(json).unwrap(), o, None)
        .unwrap();
    while !run.finished() {
        run.step(JsValue::from(50)).unwrap();
    }
    let mut arrays = Arrays::gather(map.grid, map.model.dof(), &map.run().unwrap());
    map.flood(&mut arrays).unwrap();
    assert_eq!(arrays.status, run.status(), "{json}");
    assert_eq!(arrays.iterations, run.iterations(), "{json}");
    run
}

#[wasm_bindgen_test]
fn the_turned_retries_are_the_librarys_and_turn_off() {
    // A grid symmetric about the base's z axis, 5 iterations a cell: the turned answers find
    // cells that the neighbours' do not, in the page's map as in the library's.
    let model = Model::new();
    let (local, c) = grasp_in_object_frame(&model);
    let mut o = SolveOptions::new();
    o.set_max_iterations(JsValue::from(5)).unwrap();
    let inner = graspik::rx90_mai();
    let grasp = Grasp::new(targets_of(&local)).unwrap();
    let grid = Grid::new((-500.0, 500.0), (-500.0, 500.0), (c.z, c.z), 250.0, 8).unwrap();
    let mut found = Vec::new();
    for turns in [true, false] {
        let json = format!(
            r#"{{"x": [-500, 500], "y": [-500, 500], "z": [{0}, {0}], "stepMm": 250,
                "yawSteps": 8, "turns": {turns}}}"#,
            c.z
        );
        let map = ReachMap {
            turns,
            ..ReachMap::new(&inner, &grasp, &grid, o.config(), || 0.0)
        };
        let run = js_and_library(&model, &local, &json, &o, &map);
        found.push(run.counts()[1]);
    }
    assert!(found[0] > found[1], "{found:?}");
}

#[wasm_bindgen_test]
fn the_cold_retries_are_the_librarys_and_turn_off() {
    // 5 iterations a cell on a 300 mm grid: the warm rounds stall where cold solves reach,
    // in the page's map as in the library's.
    let model = Model::new();
    let (local, _) = grasp_in_object_frame(&model);
    let mut o = SolveOptions::new();
    o.set_max_iterations(JsValue::from(5)).unwrap();
    let inner = graspik::rx90_mai();
    let grasp = Grasp::new(targets_of(&local)).unwrap();
    let grid = Grid::new((-200.0, 1000.0), (-600.0, 600.0), (0.0, 600.0), 300.0, 4).unwrap();
    let mut found = Vec::new();
    for seeds in [None, Some(0)] {
        let json = format!(
            r#"{{"x": [-200, 1000], "y": [-600, 600], "z": [0, 600], "stepMm": 300,
                "yawSteps": 4{}}}"#,
            seeds.map_or(String::new(), |n| format!(r#", "seedIterations": {n}"#))
        );
        let map = ReachMap {
            seed_iterations: seeds.unwrap_or(graspik::map::SEED_ITERATIONS),
            ..ReachMap::new(&inner, &grasp, &grid, o.config(), || 0.0)
        };
        let run = js_and_library(&model, &local, &json, &o, &map);
        // Its counts of cold retries, apart from the warm ones.
        let cold = (run.cold_retried(), run.found_by_cold_retry());
        if seeds.is_none() {
            assert!(cold.0 >= cold.1 && cold.1 > 0, "{cold:?}");
        } else {
            assert_eq!(cold, (0, 0));
        }
        found.push(run.counts()[1]);
    }
    assert!(found[0] > found[1], "{found:?}");
}

#[wasm_bindgen_test]
fn bad_maps_are_errors_naming_what_is_wrong() {
    let model = Model::new();
    let (local, c) = grasp_in_object_frame(&model);
    let o = SolveOptions::new();
    let bad = |json: &str| {
        let g = js_sys::JSON::parse(json).unwrap();
        message(model.reach_map(floats(&local), g, &o, None).err().unwrap())
    };
    let e = bad(r#"{"x": [0, 1], "y": [0, 1], "z": [0, 1], "stepmm": 5}"#);
    assert!(e.contains("stepmm"), "{e}");
    let e = bad(r#"{"x": [0, 1], "y": [0, 1], "z": [0, 1], "stepMm": 0}"#);
    assert!(e.contains("step"), "{e}");
    let e = bad(r#"{"x": [1, 0], "y": [0, 1], "z": [0, 1], "stepMm": 5}"#);
    assert!(e.contains("x"), "{e}");
    let e = bad(r#"{"x": [0, 1], "y": [0, 1], "z": [0, 1], "stepMm": 5, "yawSteps": 0}"#);
    assert!(e.contains("yaw"), "{e}");
    let e = bad(r#"{"x": [0, 1], "y": [0, 1], "z": [0, 1], "stepMm": 5, "missIterations": 0}"#);
    assert!(e.contains("missIterations"), "{e}");
    let e = bad(r#"{"x": [0, 1], "y": [0, 1], "z": [0, 1], "stepMm": 5, "turns": 1}"#);
    assert!(e.contains("grid") && e.contains("bool"), "{e}");
    let e = bad(r#"{"x": [0, 1], "y": [0, 1], "z": [0, 1], "stepMm": 5, "seedIterations": -1}"#);
    assert!(e.contains("grid") && e.contains("-1"), "{e}");
    let e = message(
        model
            .reach_map(floats(&local[..12]), grid_js(c), &o, None)
            .err()
            .unwrap(),
    );
    assert!(e.contains("targets"), "{e}");
    let e = message(
        model
            .reach_map(floats(&local), JsValue::from(3), &o, None)
            .err()
            .unwrap(),
    );
    assert!(e.contains("grid"), "{e}");
    let mut run = model
        .reach_map(floats(&local), grid_js(c), &o, None)
        .unwrap();
    let e = message(run.step(JsValue::from(-1)).err().unwrap());
    assert!(e.contains("ReachMapRun.step: n"), "{e}");
}
