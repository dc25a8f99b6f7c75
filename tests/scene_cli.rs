//! The collision commands end to end: `graspik solve --scene`, `graspik check`, `validate
//! --boxes`, collision meshes in `graspik model --urdf`, and bad scenes named.
#![cfg(not(target_arch = "wasm32"))]

use std::path::PathBuf;

use graspik::solver::metric;
use serde_json::Value;

#[path = "support/cli.rs"]
mod cli_support;
use cli_support::{graspik, lines, scratch_in, succeed};

fn scratch(name: &str) -> PathBuf {
    scratch_in("scene_cli", name)
}

const TABLE: &str = r#"{"obstacles": [{"name": "table", "halfspace": {"normal": [0, 0, 1], "offset_mm": -420}},
  {"name": "post", "sphere": {"radius_mm": 60, "xyz_mm": [500, 500, 0]}}], "allow": [["base", "table"]]}"#;

#[test]
fn solve_in_a_scene_answers_only_clear_grasps_and_check_agrees() {
    let grasps = scratch("grasps.json");
    let scene = scratch("scene.json");
    std::fs::write(&scene, TABLE).unwrap();
    let out = graspik(&[
        "gen",
        "--n",
        "16",
        "--seed",
        "9",
        "-o",
        grasps.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let model = graspik::rx90_mai();
    let file = graspik::io::parse_grasp_file(&std::fs::read_to_string(&grasps).unwrap()).unwrap();
    let scene_arg = scene.to_str().unwrap();
    for solver in ["fast", "paper", "dls"] {
        let out = succeed(&[
            "solve",
            "--scene",
            scene_arg,
            "--solver",
            solver,
            "--max-iterations",
            "4000",
            "--dls-max-iterations",
            "3000",
            grasps.to_str().unwrap(),
        ]);
        let answers = lines(&out);
        assert_eq!(answers.len(), 16);
        let answers_file = scratch(&format!("answers-{solver}.jsonl"));
        std::fs::write(&answers_file, &out.stdout).unwrap();
        let checked = graspik(&[
            "check",
            "--scene",
            scene_arg,
            answers_file.to_str().unwrap(),
            grasps.to_str().unwrap(),
        ]);
        assert!(
            checked.status.success(),
            "{}",
            String::from_utf8_lossy(&checked.stderr)
        );
        let checked = lines(&checked);
        for (i, (a, c)) in answers.iter().zip(&checked).enumerate() {
            let clearance = a["clearance_mm"]
                .as_f64()
                .expect("a clearance with a scene");
            assert_eq!(a["closest"].as_array().map(Vec::len), Some(2));
            // The same judgement by the check command, from the printed joints.
            assert!(
                (clearance - c["clearance_mm"].as_f64().unwrap()).abs() < 0.05,
                "{solver} {i}: {a} vs {c}"
            );
            let deg: Vec<f32> = a["joints"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap() as f32)
                .collect();
            let q = model.from_units(&deg);
            let tips = model.fingertips(&q);
            let target = file[i].as_ref().unwrap().targets();
            let f: f32 = tips
                .iter()
                .zip(target)
                .map(|(t, g)| metric::objective(t, g, 1.0 / 6400.0))
                .sum::<f32>()
                / 4.0;
            if a["found"] == true {
                assert!(clearance >= -1.0, "{solver} {i}: found but {clearance} mm");
                assert!(f < 1.1e-5, "{solver} {i}: found with F = {f}");
                assert_eq!(c["found"], true, "{solver} {i}: check disagrees: {c}");
            } else if a["ended"] == "collision" {
                assert!(clearance < -1.0 && f < 1.1e-5, "{solver} {i}: {a}");
            }
        }
    }
}

#[test]
fn validate_boxes_reports_collision_free_success() {
    let out = graspik(&[
        "validate",
        "--boxes",
        "3",
        "--solver",
        "fast",
        "--fast-max-iterations",
        "500",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for row in [
        "found without the scene",
        "of those, colliding",
        "found collision-free",
        "found but penetrating",
        "median ms per solve",
    ] {
        assert!(text.contains(row), "{row}: {text}");
    }
    let penetrating = text
        .lines()
        .find(|l| l.contains("found but penetrating"))
        .unwrap();
    assert!(penetrating.trim_end().ends_with(" 0"), "{penetrating}");
}

#[test]
fn bad_scenes_and_tolerances_are_named() {
    let grasps = scratch("g1.json");
    assert!(
        graspik(&["gen", "--n", "1", "-o", grasps.to_str().unwrap()])
            .status
            .success()
    );
    for (scene, expect) in [
        (
            r#"{"obstacles": [{"name": "t", "halfspace": {"normal": [0, 0, 0]}}]}"#,
            "obstacles[0].halfspace.normal",
        ),
        (
            r#"{"obstacles": [], "allow": [["nothing", "table"]]}"#,
            "allow[0]",
        ),
        ("[1, 2]", "a scene is a JSON object"),
    ] {
        let f = scratch("bad-scene.json");
        std::fs::write(&f, scene).unwrap();
        let out = graspik(&[
            "solve",
            "--scene",
            f.to_str().unwrap(),
            grasps.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{scene}: {err}");
        assert!(
            err.contains(expect) && !err.contains("panicked"),
            "{scene}: {err}"
        );
    }
    let f = scratch("ok-scene.json");
    std::fs::write(&f, TABLE).unwrap();
    let out = graspik(&[
        "solve",
        "--scene",
        f.to_str().unwrap(),
        "--penetration-mm=-1",
        grasps.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("penetration_mm"));
    // A grasp's object that is wrong is that grasp's error, the others still solved.
    let text =
        r#"{"grasps": [{"fingertips": [], "object": {"name": "b", "box": {"size_mm": [1, 1]}}}]}"#;
    let g = scratch("bad-object.json");
    std::fs::write(&g, text).unwrap();
    let out = graspik(&["solve", g.to_str().unwrap()]);
    let l = lines(&out);
    assert_eq!(l[0]["found"], false);
    assert!(
        l[0]["error"]["at"]
            .as_str()
            .unwrap()
            .starts_with("grasps[0]"),
        "{}",
        l[0]
    );
}

#[test]
fn collision_meshes_become_spheres_covering_every_vertex() {
    let stl = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("robots/allegro_hand_right/meshes/link_1.0.STL");
    let dir = scratch("mesh-robot");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(&stl, dir.join("finger.stl")).unwrap();
    let yaw = std::f64::consts::FRAC_PI_2;
    let urdf = |mesh: &str| {
        format!(
            r#"<robot name="m"><link name="base"/>
            <link name="tip"><collision><origin xyz="0.01 0 0.02" rpy="0 0 {yaw}"/><geometry><mesh filename="{mesh}" scale="1 1 1"/></geometry></collision></link>
            <joint name="j" type="revolute"><parent link="base"/><child link="tip"/><axis xyz="0 0 1"/>
            <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
        )
    };
    let path = dir.join("robot.urdf");
    std::fs::write(&path, urdf("finger.stl")).unwrap();
    let out = succeed(&["model", "--urdf", path.to_str().unwrap(), "--tip-frames"]);
    let json: Value = serde_json::from_slice(&out.stdout).unwrap();
    let tip = json["links"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["name"] == "tip")
        .unwrap();
    let spheres: Vec<(glam::DVec3, f64)> = tip["collision"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let xyz = c["origin"]["xyz"].as_array().unwrap();
            let v = |i: usize| xyz[i].as_f64().unwrap();
            (
                glam::DVec3::new(v(0), v(1), v(2)),
                c["shape"]["sphere"]["radius"].as_f64().expect("spheres"),
            )
        })
        .collect();
    assert!(!spheres.is_empty() && spheres.len() <= 6, "{tip}");
    // Every vertex, placed as the URDF places the mesh (mm), is inside one of the spheres.
    let mesh =
        graspik::demo::meshes::parse_stl("finger.stl", &std::fs::read(&stl).unwrap()).unwrap();
    let rot = glam::DMat3::from_rotation_z(std::f64::consts::FRAC_PI_2);
    for p in &mesh.positions {
        let v = rot * (glam::DVec3::from(p.map(f64::from)) * 1000.0)
            + glam::DVec3::new(10.0, 0.0, 20.0);
        assert!(
            spheres.iter().any(|(c, r)| (v - *c).length() <= *r + 1e-3),
            "vertex {v} uncovered"
        );
    }
    // A mesh that is not there: said on stderr, the link gets a capsule instead.
    std::fs::write(&path, urdf("missing.stl")).unwrap();
    let out = graspik(&["model", "--urdf", path.to_str().unwrap(), "--tip-frames"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("collision mesh missing.stl"));
    let json: Value = serde_json::from_slice(&out.stdout).unwrap();
    let tip = json["links"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["name"] == "tip")
        .unwrap();
    assert!(
        tip["collision"][0]["shape"].get("sphere").is_some()
            || tip["collision"][0]["shape"].get("capsule").is_some()
    );
}

#[test]
fn a_grasps_object_is_checked_without_a_scene() {
    // The mid configuration's own fingertips, and an object around the whole hand: on target,
    // but through the object, so not found; without the object, found.
    let model = graspik::rx90_mai();
    let g = graspik::Grasp::from_configuration(&model, &model.mid_configuration());
    let spec = serde_json::to_value(graspik::io::GraspSpec::from(&g)).unwrap();
    let p = g.targets()[0].pos;
    let mut with = spec.clone();
    with["object"] = serde_json::json!({"name": "block", "box": {"size_mm": [2000, 2000, 2000], "xyz_mm": [p.x, p.y, p.z]}});
    let file = scratch("object-only.json");
    std::fs::write(
        &file,
        serde_json::json!({"grasps": [spec, with]}).to_string(),
    )
    .unwrap();
    let out = succeed(&[
        "solve",
        "--fast-max-iterations",
        "300",
        file.to_str().unwrap(),
    ]);
    let l = lines(&out);
    assert_eq!(l[0]["found"], true);
    assert!(
        l[0].get("clearance_mm").is_some(),
        "with an object in the file, every answer is judged: {}",
        l[0]
    );
    assert_eq!(l[1]["found"], false);
    assert!(l[1]["clearance_mm"].as_f64().unwrap() < -1.0, "{}", l[1]);
}
