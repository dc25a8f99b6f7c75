#![cfg(not(target_arch = "wasm32"))]
//! The `graspik` command line: a file made by `graspik gen` round-trips through `graspik solve`
//! (checked by forward kinematics, independently of the solver), malformed grasps are reported
//! by index and field while the others are still solved, and bad arguments give clear errors.

use std::path::PathBuf;
use std::process::Output;

use graspik::io::parse_grasp_file;
use graspik::solver::metric;
use graspik::Grasp;
use serde_json::Value;

#[path = "support/cli.rs"]
mod cli_support;
use cli_support::{graspik, lines, scratch_in};

fn scratch(name: &str) -> PathBuf {
    scratch_in("cli", name)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The joints of an answer line (degrees in the line), in radians, checked against the limits.
fn line_joints(model: &graspik::HandArm, line: &Value) -> Vec<f32> {
    let deg: Vec<f32> = line["joints"]
        .as_array()
        .expect("joints")
        .iter()
        .map(|v| v.as_f64().unwrap() as f32)
        .collect();
    assert_eq!(deg.len(), model.dof(), "{line}");
    // Degrees to radians (mm stay mm for a prismatic joint).
    let q = model.from_units(&deg);
    model.check_joints(&q, 1e-4).unwrap();
    q
}

/// Checks that `line`'s joints reach `grasp`'s targets by forward kinematics.
fn assert_reaches(line: &Value, grasp: &Grasp, what: &str) {
    let model = graspik::rx90_mai();
    assert_eq!(line["found"], true, "{what}: {line}");
    let tips = model.fingertips(&line_joints(&model, line));
    for (k, (tip, target)) in tips.iter().zip(grasp.targets()).enumerate() {
        let dp = metric::position_error(tip, target);
        let da = metric::angle(tip, target).to_degrees();
        // F < 1e-5 with L = 80 mm means Δ < 80·√(4e-5) ≈ 0.5 mm and φ < 0.4°; allow degrees
        // written with f32 precision.
        assert!(dp < 1.0 && da < 1.0, "{what} finger {k}: {dp} mm, {da}°");
    }
    for key in ["iterations", "retrials", "objective", "micros"] {
        assert!(line[key].is_number(), "{what}: {key} missing in {line}");
    }
}

/// Mean objective F (L = 80 mm) of `line`'s joints against `grasp`, by forward kinematics.
fn objective_by_fk(line: &Value, grasp: &Grasp) -> f32 {
    let model = graspik::rx90_mai();
    let tips = model.fingertips(&line_joints(&model, line));
    tips.iter()
        .zip(grasp.targets())
        .map(|(t, g)| metric::objective(t, g, 1.0 / (80.0 * 80.0)))
        .sum::<f32>()
        / tips.len() as f32
}

/// `graspik gen --n N --seed S` into a scratch file: the file, its text and its grasps.
fn generated(name: &str, n: u32, seed: u64) -> (PathBuf, String, Vec<Grasp>) {
    let file = scratch(name);
    let (n, seed) = (n.to_string(), seed.to_string());
    let out = graspik(&[
        "gen",
        "--n",
        &n,
        "--seed",
        &seed,
        "--out",
        file.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&file).unwrap();
    let grasps = parse_grasp_file(&text)
        .unwrap()
        .into_iter()
        .map(Result::unwrap)
        .collect();
    (file, text, grasps)
}

#[test]
fn gen_then_solve_round_trips() {
    let (file, _, grasps) = generated("round_trip.json", 5, 11);
    assert_eq!(grasps.len(), 5);

    for extra in [
        &[][..],
        &["--warm-start"][..],
        &["--solver", "dls"][..],
        &["--limits", "paper"][..],
    ] {
        let mut args = vec!["solve"];
        args.extend_from_slice(extra);
        args.push(file.to_str().unwrap());
        let out = graspik(&args);
        let what = format!("solve {extra:?}");
        assert!(out.status.success(), "{what}: {}", stderr(&out));
        let got = lines(&out);
        assert_eq!(got.len(), 5, "{what}: one line per grasp");
        let mut found = 0;
        for (i, (line, g)) in got.iter().zip(&grasps).enumerate() {
            if extra == ["--limits", "paper"] && line["found"] == false {
                // The paper's clamp does not always converge (Section V discussion): it must
                // still say so honestly, judged here by forward kinematics of its answer.
                let f = objective_by_fk(line, g);
                assert!(
                    f >= 1e-5,
                    "{what} grasp {i}: 'not found' but FK gives F = {f}"
                );
                continue;
            }
            assert_reaches(line, g, &format!("{what} grasp {i}"));
            found += 1;
        }
        // Every mode solves most of these grasps (the clamp 4 of 5 with seed 11, the others all).
        assert!(found >= 3, "{what}: only {found} of 5 found");
    }
}

#[test]
fn malformed_grasps_are_reported_and_the_others_solved() {
    let (_, text, grasps) = generated("good.json", 4, 3);

    // JSON has no NaN: grasp 1 gets a number with no f32 value, then a "NaN" string; grasp 2 a
    // matrix that is not a rotation.
    for (bad_value, at1) in [
        (
            serde_json::json!(1e39),
            "grasps[1].fingertips[2].position[1]",
        ),
        (
            serde_json::json!("NaN"),
            "grasps[1].fingertips[2].position[1]",
        ),
    ] {
        let mut doc: Value = serde_json::from_str(&text).unwrap();
        doc["grasps"][1]["fingertips"][2]["position"][1] = bad_value.clone();
        doc["grasps"][2]["fingertips"][0]["rotation"][0] = serde_json::json!([2.0, 0.0, 0.0]);
        let bad = scratch("bad.json");
        std::fs::write(&bad, doc.to_string()).unwrap();
        let out = graspik(&["solve", bad.to_str().unwrap()]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{bad_value}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        let got = lines(&out);
        assert_eq!(got.len(), 4, "one line per grasp, in order");
        assert_eq!(got[1]["found"], false);
        assert_eq!(got[1]["error"]["at"], at1, "{}", got[1]);
        assert_eq!(got[2]["found"], false);
        assert_eq!(
            got[2]["error"]["at"], "grasps[2].fingertips[0].rotation",
            "{}",
            got[2]
        );
        assert!(got[2]["error"]["message"]
            .as_str()
            .unwrap()
            .contains("not a rotation"));
        assert!(
            err.contains("grasp 1:") && err.contains("grasp 2:"),
            "{err}"
        );
        assert_reaches(&got[0], &grasps[0], "grasp 0");
        assert_reaches(&got[3], &grasps[3], "grasp 3");
    }

    // A grasp with the wrong number of fingertips is reported too.
    let mut doc: Value = serde_json::from_str(&text).unwrap();
    doc["grasps"][0]["fingertips"].as_array_mut().unwrap().pop();
    let bad = scratch("three_fingers.json");
    std::fs::write(&bad, doc.to_string()).unwrap();
    let out = graspik(&["solve", bad.to_str().unwrap()]);
    let got = lines(&out);
    assert_eq!(got.len(), 4);
    assert_eq!(got[0]["error"]["at"], "grasps[0].fingertips", "{}", got[0]);
    assert_reaches(&got[1], &grasps[1], "grasp 1");
}

#[test]
fn bad_input_gives_clear_errors_never_a_panic() {
    let not_json = scratch("not_json.json");
    std::fs::write(&not_json, "{\"grasps\": [").unwrap();
    let bad_model = scratch("bad_model.json");
    std::fs::write(&bad_model, "{\"arm\": []}").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["validate", "--n", "0"], "--n"),
        (&["validate", "--limits", "sideways"], "sideways"),
        (&["validate", "--solver", "magic"], "magic"),
        (&["validate", "--n", "ten"], "ten"),
        (&["validate", "--path-span-deg=-3", "--paths"], "path-span"),
        (&["validate", "--max-iterations", "0"], "I_max"),
        (&["solve", "/nonexistent/grasps.json"], "cannot read"),
        (&["solve", not_json.to_str().unwrap()], "invalid JSON"),
        (
            &[
                "solve",
                "--model",
                bad_model.to_str().unwrap(),
                not_json.to_str().unwrap(),
            ],
            "model",
        ),
        (
            &["solve", "--limits", "both", not_json.to_str().unwrap()],
            "both",
        ),
        (&["solve"], "GRASPS.json"),
        (&["frobnicate"], "frobnicate"),
    ];
    for (args, needle) in cases {
        let out = graspik(args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: expected {needle:?} in {err}"
        );
    }
}

#[test]
fn validate_runs_and_writes_records() {
    let json = scratch("validate.json");
    let out = graspik(&[
        "validate",
        "--n",
        "3",
        "--seed",
        "2",
        "--solver",
        "both",
        "--limits",
        "both",
        "--quiet",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "paper/exact",
        "paper/clamp",
        "dls",
        "iterations, median",
        "Fig. 6",
        "Fig. 7",
    ] {
        assert!(text.contains(needle), "{needle} missing:\n{text}");
    }
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let exp = &doc["experiments"][0];
    assert_eq!(exp["name"], "random");
    assert_eq!(
        exp["records"].as_array().unwrap().len(),
        9,
        "3 grasps × 3 solvers"
    );
    assert_eq!(exp["summaries"].as_array().unwrap().len(), 3);

    let out = graspik(&[
        "validate",
        "--unreachable",
        "--unreachable-n",
        "1",
        "--quiet",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", stderr(&out));
    assert!(text.contains("PASS"), "{text}");

    // The paths: every record is a warm step that the library, run here on the same seeded
    // path, solves in exactly the same way (the previous step's answer as the start).
    let json = scratch("paths.json");
    let out = graspik(&[
        "validate",
        "--paths",
        "--path-count",
        "1",
        "--path-steps",
        "6",
        "--seed",
        "3",
        "--solver",
        "paper",
        "--quiet",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let exp = &doc["experiments"][0];
    assert_eq!(exp["name"], "paths");
    let records = exp["records"].as_array().unwrap();
    assert_eq!(records.len(), 5, "5 warm steps of a 6-step path");
    let model = graspik::rx90_mai();
    let path = graspik::experiment::smooth_paths(&model, 3, 1, 6, 30f32.to_radians()).remove(0);
    let params = graspik::Params::default();
    let mut start = graspik::Start::Sequence;
    let mut found = 0;
    for (s, q) in path.iter().enumerate() {
        let grasp = Grasp::from_configuration(&model, q);
        let sol = graspik::solve(&model, &grasp, params, start).unwrap();
        start = graspik::Start::From(sol.joints.clone());
        if s == 0 {
            continue;
        }
        let r = &records[s - 1];
        assert_eq!(r["step"], s, "{r}");
        assert_eq!(r["found"], sol.found, "step {s}: {r}");
        assert_eq!(r["iterations"], sol.iterations, "step {s}: {r}");
        assert_eq!(r["retrials"], sol.retrials, "step {s}: {r}");
        found += usize::from(sol.found);
    }
    assert_eq!(exp["summaries"][0]["found"], found);
}

#[test]
fn model_prints_a_template_that_loads_back() {
    let out = graspik(&["model"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        graspik::HandArm::from_json(&text).unwrap(),
        graspik::rx90_mai()
    );
    // An edited copy is validated, and its error names the field.
    let file = scratch("model.json");
    std::fs::write(&file, text.replacen("\"max\": 100.0", "\"max\": 10.0", 1)).unwrap();
    let out = graspik(&["model", "--model", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("fingers[0].joints[0].min"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn threads_give_the_answers_of_one_thread_in_order() {
    let (file, _, grasps) = generated("threads.json", 12, 17);
    let strip = |out: &Output| -> Vec<Value> {
        lines(out)
            .into_iter()
            .map(|mut v| {
                v.as_object_mut().unwrap().remove("micros");
                v
            })
            .collect()
    };
    let one = graspik(&["solve", "--threads", "1", file.to_str().unwrap()]);
    let two = graspik(&["solve", "--threads", "2", file.to_str().unwrap()]);
    assert!(
        one.status.success() && two.status.success(),
        "{}",
        stderr(&two)
    );
    let (a, b) = (strip(&one), strip(&two));
    assert_eq!(a.len(), 12);
    assert_eq!(a, b, "--threads 2 must give --threads 1's lines, in order");
    for (i, (line, g)) in a.iter().zip(&grasps).enumerate() {
        assert_reaches(&with_micros(line), g, &format!("fast grasp {i}"));
    }
    let out = graspik(&[
        "solve",
        "--threads",
        "2",
        "--warm-start",
        file.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--threads 1"), "{}", stderr(&out));
}

fn with_micros(line: &Value) -> Value {
    let mut v = line.clone();
    v["micros"] = Value::from(0);
    v
}

#[test]
fn unreachable_and_budget_ended_lines_say_why() {
    let (_, text, _) = generated("far.json", 2, 4);
    // Grasp 0 moved five metres: beyond the reach bounds. Grasp 1 kept.
    let mut doc: Value = serde_json::from_str(&text).unwrap();
    for tip in doc["grasps"][0]["fingertips"].as_array_mut().unwrap() {
        let x = tip["position"][0].as_f64().unwrap();
        tip["position"][0] = Value::from(x + 5000.0);
    }
    let file = scratch("far-moved.json");
    std::fs::write(&file, doc.to_string()).unwrap();
    let out = graspik(&["solve", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let got = lines(&out);
    assert_eq!(got[0]["found"], false);
    assert_eq!(got[0]["ended"], "unreachable");
    assert_eq!(got[0]["iterations"], 0);
    assert!(
        got[0]["reason"].as_str().unwrap().contains("from the base"),
        "{}",
        got[0]
    );
    assert_eq!(got[1]["found"], true);
    assert!(got[1].get("ended").is_none(), "{}", got[1]);
    // A budget of a tenth of a millisecond ends the paper's method early, and says so.
    let out = graspik(&[
        "solve",
        "--solver",
        "paper",
        "--budget-ms",
        "0.1",
        file.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let got = lines(&out);
    assert_eq!(got[1]["ended"], "time", "{}", got[1]);
    for bad in ["0", "-3", "nan", "1e9"] {
        let arg = format!("--budget-ms={bad}");
        let out = graspik(&["solve", &arg, file.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "--budget-ms {bad}");
        assert!(
            stderr(&out).contains("budget"),
            "--budget-ms {bad}: {}",
            stderr(&out)
        );
    }
}

// ---- URDF import: a new user's commands, end to end ----

const UR5: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/ur5/ur5.urdf");
const ALLEGRO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/allegro_hand_right/allegro_hand_description_right.urdf"
);
const ALLEGRO_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/allegro_hand_right");
/// The Allegro hand on the UR5's flange, as the README mounts it.
const ON_UR5: [&str; 6] = [
    "--attach",
    ALLEGRO,
    "--at",
    "ee_link",
    "--mount",
    "0,0,0,0,90,0",
];
const ALLEGRO_TIPS: [&str; 4] = [
    "link_3.0_tip",
    "link_7.0_tip",
    "link_11.0_tip",
    "link_15.0_tip",
];

/// `graspik model --urdf URDF ARGS…`, which must succeed: the model its stdout loads as, that
/// stdout as JSON, and the stderr summary.
fn imported(urdf: &str, args: &[&str]) -> (graspik::HandArm, Value, String) {
    let mut all = vec!["model", "--urdf", urdf];
    all.extend_from_slice(args);
    let out = graspik(&all);
    let err = stderr(&out);
    assert!(out.status.success(), "{all:?}: {err}");
    let text = String::from_utf8(out.stdout).unwrap();
    let model = graspik::HandArm::from_json(&text)
        .unwrap_or_else(|e| panic!("{all:?}: stdout does not load as a model: {e}"));
    let json: Value = serde_json::from_str(&text).unwrap();
    (model, json, err)
}

/// A JSON array of strings.
fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|s| s.as_str().expect("a string").to_string())
        .collect()
}

/// Every visual's mesh file name in a model JSON's `links`.
fn mesh_files(json: &Value) -> Vec<String> {
    json["links"]
        .as_array()
        .expect("links")
        .iter()
        .flat_map(|l| l["visuals"].as_array().cloned().unwrap_or_default())
        .filter_map(|v| v["geometry"]["mesh"]["file"].as_str().map(str::to_string))
        .collect()
}

/// An answer line without its timing: the rest of the line, byte for byte.
fn without_micros(line: &str) -> String {
    match line.find(",\"micros\":") {
        Some(start) => {
            let rest = &line[start + 1..];
            let end = rest.find([',', '}']).map_or(line.len(), |e| start + 1 + e);
            format!("{}{}", &line[..start], &line[end..])
        }
        None => line.to_string(),
    }
}

#[test]
fn model_imports_the_ur5_urdf() {
    let (model, json, err) = imported(UR5, &[]);
    let names: Vec<String> = (1..=6).map(|i| format!("joint{i}")).collect();
    assert_eq!(model.dof(), 6);
    assert_eq!(model.arm_dof(), 6);
    assert_eq!(model.finger_count(), 1);
    assert_eq!(model.joint_names(), &names[..]);
    assert_eq!(strings(&json["joint_names"]), names);
    assert_eq!(strings(&json["tips"]), ["ee_link"]);
    assert_eq!(model.name(), "ur5");
    assert!(err.contains("ur5: 6 arm joints"), "{err}");
    // The same model as the library's import of the same text.
    let text = std::fs::read_to_string(UR5).unwrap();
    let lib = graspik::kinematics::urdf::from_urdf(&text, &Default::default())
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(model, lib, "the CLI's import differs from the library's");

    // Continuous joints: ±180° by default, ±R with --continuous-range R.
    for (range, args) in [
        (180.0, &[][..]),
        (360.0, &["--continuous-range", "360"][..]),
    ] {
        let (model, json, _) = imported(UR5, args);
        let arm = json["arm"].as_array().expect("arm");
        assert_eq!(arm.len(), 6, "{args:?}");
        for (i, j) in arm.iter().enumerate() {
            assert_eq!(j["type"], "revolute", "{args:?} joint {i}");
            assert_eq!(j["min"].as_f64(), Some(-range), "{args:?} joint {i}: {j}");
            assert_eq!(j["max"].as_f64(), Some(range), "{args:?} joint {i}: {j}");
            let (lo, hi) = model.limits(i);
            let r = (range as f32).to_radians();
            assert!(
                (lo + r).abs() < 1e-5 && (hi - r).abs() < 1e-5,
                "{args:?} joint {i}: ({lo}, {hi}) rad"
            );
        }
    }
}

#[test]
fn model_mounts_the_allegro_hand_on_the_ur5() {
    let (model, json, err) = imported(UR5, &ON_UR5);
    assert_eq!(
        model.dof(),
        34,
        "6 arm joints + 4 fingers × (4 + 3 virtual)"
    );
    assert_eq!(model.arm_dof(), 6);
    assert_eq!(model.finger_count(), 4);
    assert_eq!(model.name(), "ur5 + allegro_hand_right");
    assert_eq!(strings(&json["tips"]), ALLEGRO_TIPS);
    let names = strings(&json["joint_names"]);
    assert_eq!(names, model.joint_names(), "JSON and model disagree");
    assert_eq!(
        names[..6],
        (1..=6).map(|i| format!("joint{i}")).collect::<Vec<_>>()[..]
    );
    // Each finger: its 4 joints, then its tip's three contact joints.
    for (k, tip) in ALLEGRO_TIPS.iter().enumerate() {
        let start = model.finger_start(k);
        assert_eq!(start, 6 + 7 * k, "finger {k}");
        assert_eq!(names[start], format!("joint_{}.0", 4 * k), "finger {k}");
        for (v, suffix) in ["contact_a", "contact_b", "contact_roll"]
            .iter()
            .enumerate()
        {
            let i = start + 4 + v;
            assert_eq!(names[i], format!("{tip}/{suffix}"), "finger {k}");
            assert!(model.is_virtual(i), "{} is virtual", names[i]);
        }
        assert!(!model.is_virtual(start), "{} is a real joint", names[start]);
    }
    assert!(names.iter().any(|n| n == "link_3.0_tip/contact_a"));
    assert_eq!((0..34).filter(|&i| model.is_virtual(i)).count(), 12);
    assert_eq!(
        err.matches("12 mm sphere").count(),
        4,
        "the summary names each tip's sphere contact: {err}"
    );
    assert!(err.contains("34 joints"), "{err}");
    // The same model as the library's mounting.
    let (arm, hand) = (
        std::fs::read_to_string(UR5).unwrap(),
        std::fs::read_to_string(ALLEGRO).unwrap(),
    );
    let mount = graspik::kinematics::urdf::Mount {
        link: "ee_link".into(),
        xyz_mm: [0.0; 3],
        rpy_deg: [0.0, 90.0, 0.0],
    };
    let lib =
        graspik::kinematics::urdf::from_urdf_mounted(&arm, &hand, &mount, &Default::default())
            .unwrap()
            .build()
            .unwrap();
    assert_eq!(model, lib, "the CLI's mounting differs from the library's");

    // --tip-frames: the tip links' frames, no virtual joints.
    let mut args = ON_UR5.to_vec();
    args.push("--tip-frames");
    let (model, json, err) = imported(UR5, &args);
    assert_eq!(model.dof(), 22, "6 + 4 × 4");
    assert_eq!(strings(&json["tips"]), ALLEGRO_TIPS);
    assert!((0..22).all(|i| !model.is_virtual(i)));
    let names = strings(&json["joint_names"]);
    assert_eq!(names.len(), 22);
    assert!(names.iter().all(|n| !n.contains("/contact")), "{names:?}");
    assert!(!err.contains("sphere"), "{err}");
    assert_eq!(err.matches("its tip frame").count(), 4, "{err}");
}

#[test]
fn model_tips_pick_the_fingers_in_their_order() {
    for tips in [
        ["link_3.0_tip", "link_15.0_tip"],
        ["link_15.0_tip", "link_3.0_tip"],
    ] {
        let list = tips.join(",");
        let (model, json, _) = imported(ALLEGRO, &["--tips", &list]);
        assert_eq!(model.finger_count(), 2, "{list}");
        assert_eq!(model.arm_dof(), 0, "{list}: a hand on a fixed base");
        assert_eq!(model.dof(), 14, "{list}");
        assert_eq!(strings(&json["tips"]), tips, "{list}");
        let names = strings(&json["joint_names"]);
        for (k, tip) in tips.iter().enumerate() {
            assert_eq!(model.fingers()[k].tip, *tip, "{list}");
            // link_3.0_tip ends the chain of joint_0.0, link_15.0_tip that of joint_12.0.
            let first = if *tip == "link_3.0_tip" {
                "joint_0.0"
            } else {
                "joint_12.0"
            };
            assert_eq!(names[model.finger_start(k)], first, "{list}: finger {k}");
            assert_eq!(names[model.finger_start(k) + 4], format!("{tip}/contact_a"));
        }
    }
}

#[test]
fn model_package_dir_resolves_the_mesh_files() {
    let (_, json, _) = imported(ALLEGRO, &[]);
    let plain = mesh_files(&json);
    assert!(
        plain.len() >= 17,
        "the Allegro's links have meshes: {plain:?}"
    );
    assert!(
        plain
            .iter()
            .all(|f| f.starts_with("package://allegro_hand_description/meshes/")),
        "as in the URDF: {plain:?}"
    );

    let (_, json, err) = imported(ALLEGRO, &["--package-dir", ALLEGRO_DIR]);
    let resolved = mesh_files(&json);
    assert_eq!(resolved.len(), plain.len());
    for (file, before) in resolved.iter().zip(&plain) {
        assert!(!file.starts_with("package://"), "{file}");
        assert!(
            std::path::Path::new(file).is_file(),
            "{before} resolved to {file}, which is not a file"
        );
        let name = before.rsplit('/').next().unwrap();
        assert!(file.ends_with(name), "{before} resolved to {file}");
    }
    assert!(!err.contains("not found"), "{err}");

    // A directory without them: the names are kept, and the summary says which are missing.
    let (_, json, err) = imported(ALLEGRO, &["--package-dir", "/nonexistent/meshes"]);
    assert_eq!(mesh_files(&json), plain);
    assert!(
        err.contains("base_link.STL") && err.contains("not found"),
        "{err}"
    );
}

#[test]
fn urdf_gen_then_solve_round_trips() {
    let file = scratch("ur5_allegro.json");
    let mut args = vec!["gen", "--model", UR5];
    args.extend_from_slice(&ON_UR5);
    args.extend(["--n", "5", "--seed", "3", "-o", file.to_str().unwrap()]);
    let out = graspik(&args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    let grasps: Vec<Grasp> = parse_grasp_file(&std::fs::read_to_string(&file).unwrap())
        .unwrap()
        .into_iter()
        .map(Result::unwrap)
        .collect();
    assert_eq!(grasps.len(), 5);

    let (model, _, _) = imported(UR5, &ON_UR5);
    let mut args = vec!["solve", "--model", UR5];
    args.extend_from_slice(&ON_UR5);
    args.push(file.to_str().unwrap());
    let out = graspik(&args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    let by_urdf = String::from_utf8(out.stdout).unwrap();
    let got = by_urdf
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .collect::<Vec<_>>();
    assert_eq!(got.len(), 5, "one line per grasp:\n{by_urdf}");
    for (i, (line, grasp)) in got.iter().zip(&grasps).enumerate() {
        assert_eq!(line["found"], true, "grasp {i}: {line}");
        assert_eq!(grasp.targets().len(), 4, "grasp {i}");
        let q = line_joints(&model, line);
        assert_eq!(q.len(), 34, "grasp {i}");
        let tips = model.fingertips(&q);
        for (k, (tip, target)) in tips.iter().zip(grasp.targets()).enumerate() {
            let dp = metric::position_error(tip, target);
            let da = metric::angle(tip, target).to_degrees();
            assert!(dp < 1.0 && da < 1.0, "grasp {i} finger {k}: {dp} mm, {da}°");
        }
    }

    // The JSON that `model --urdf` prints solves the same grasps in the same way.
    let out = graspik(&[
        "model", "--urdf", UR5, ON_UR5[0], ON_UR5[1], ON_UR5[2], ON_UR5[3], ON_UR5[4], ON_UR5[5],
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let model_json = scratch("ur5_allegro_model.json");
    std::fs::write(&model_json, &out.stdout).unwrap();
    let out = graspik(&[
        "solve",
        "--model",
        model_json.to_str().unwrap(),
        file.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let by_json = String::from_utf8(out.stdout).unwrap();
    let a: Vec<String> = by_urdf.lines().map(without_micros).collect();
    let b: Vec<String> = by_json.lines().map(without_micros).collect();
    assert_eq!(a.len(), 5);
    assert!(a.iter().all(|l| !l.contains("micros")), "{a:?}");
    assert_eq!(a, b, "--model MODEL.json must answer as --model ROBOT.urdf");
}

#[test]
fn urdf_validate_reports_the_model() {
    let mut args = vec!["validate", "--model", UR5];
    args.extend_from_slice(&ON_UR5);
    args.extend(["--n", "5"]);
    let out = graspik(&args);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", stderr(&out));
    assert!(text.contains("5 random reachable grasps"), "{text}");
    assert!(text.contains("model ur5 + allegro_hand_right"), "{text}");
}

#[test]
fn urdf_errors_are_clear() {
    let bad = scratch("missing_parent.urdf");
    let ur5 = std::fs::read_to_string(UR5).unwrap();
    let broken = ur5.replacen(r#"<parent link="link2"/>"#, r#"<parent link="nolink"/>"#, 1);
    assert_ne!(broken, ur5);
    std::fs::write(&bad, broken).unwrap();
    let bad = bad.to_str().unwrap();
    let not_xml = scratch("not_xml.urdf");
    std::fs::write(&not_xml, "not a robot").unwrap();
    let not_xml = not_xml.to_str().unwrap();
    let (grasps, _, _) = generated("urdf_errors.json", 1, 1);
    let grasps = grasps.to_str().unwrap();
    let model_json = scratch("rx90.json");
    std::fs::write(&model_json, graspik::rx90_mai().to_json()).unwrap();
    let model_json = model_json.to_str().unwrap();
    let on = |at: &'static str, mount: &'static str| {
        vec![
            "model", "--urdf", UR5, "--attach", ALLEGRO, "--at", at, "--mount", mount,
        ]
    };
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        (
            vec!["model", "--urdf", "/nonexistent/robot.urdf"],
            &["cannot read", "/nonexistent/robot.urdf"],
        ),
        (
            vec!["solve", "--model", "/nonexistent/robot.urdf", grasps],
            &["cannot read", "/nonexistent/robot.urdf"],
        ),
        (
            vec![
                "model",
                "--urdf",
                UR5,
                "--attach",
                "/nonexistent/hand.urdf",
                "--at",
                "ee_link",
            ],
            &["hand", "/nonexistent/hand.urdf"],
        ),
        (
            vec!["model", "--urdf", bad],
            &["joint \"joint3\"", "\"nolink\""],
        ),
        (
            vec!["gen", "--model", bad],
            &["joint \"joint3\"", "\"nolink\""],
        ),
        (vec!["model", "--urdf", not_xml], &["not_xml.urdf", "URDF"]),
        (on("ee_link", "1,2,3"), &["--mount", "6 numbers", "got 3"]),
        (
            on("ee_link", "0,0,0,0,90,0,0"),
            &["--mount", "6 numbers", "got 7"],
        ),
        (
            on("ee_link", "0,0,0,0,nan,0"),
            &["--mount", "nan", "finite"],
        ),
        (
            on("ee_link", "0,0,0,0,inf,0"),
            &["--mount", "inf", "finite"],
        ),
        (on("ee_link", "0,0,x,0,0,0"), &["--mount", "value 3"]),
        (
            on("no_such_link", "0,0,0,0,90,0"),
            &["\"no_such_link\"", "mount"],
        ),
        (
            vec!["model", "--urdf", UR5, "--tips", "nope"],
            &["\"nope\"", "fingertip"],
        ),
        (
            vec![
                "model",
                "--urdf",
                ALLEGRO,
                "--tips",
                "link_3.0_tip,link_3.0_tip",
            ],
            &["\"link_3.0_tip\"", "twice"],
        ),
        (
            vec!["model", "--urdf", UR5, "--root", "nope"],
            &["\"nope\"", "root"],
        ),
        (
            vec!["model", "--model", "rx90-mai", "--tips", "link_3.0_tip"],
            &["--tips"],
        ),
        (
            vec![
                "solve",
                "--model",
                "rx90-mai",
                "--tips",
                "link_3.0_tip",
                grasps,
            ],
            &["--tips"],
        ),
        (
            vec!["gen", "--model", "rx90-mai", "--package-dir", ALLEGRO_DIR],
            &["--package-dir"],
        ),
        (
            vec!["solve", "--model", model_json, "--tip-frames", grasps],
            &["--tip-frames", "rx90.json"],
        ),
        (
            vec![
                "validate", "--model", model_json, "--attach", ALLEGRO, "--at", "ee_link",
            ],
            &["--attach"],
        ),
        (
            vec!["model", "--urdf", UR5, "--continuous-range", "0"],
            &["continuous", "got 0"],
        ),
        (
            vec!["model", "--urdf", UR5, "--continuous-range=-5"],
            &["continuous", "got -5"],
        ),
        (
            vec!["model", "--urdf", UR5, "--continuous-range", "nan"],
            &["continuous", "NaN"],
        ),
        (
            vec!["model", "--urdf", UR5, "--continuous-range", "abc"],
            &["--continuous-range", "abc"],
        ),
        // A hand without the link to mount it on: our message or clap's, naming --at.
        (vec!["model", "--urdf", UR5, "--attach", ALLEGRO], &["--at"]),
        (
            vec![
                "model",
                "--urdf",
                UR5,
                "--attach",
                ALLEGRO,
                "--mount",
                "0,0,0,0,0,0",
            ],
            &["--at"],
        ),
        // --at or --mount without a hand to mount.
        (
            vec!["model", "--urdf", UR5, "--at", "ee_link"],
            &["--attach"],
        ),
        (
            vec!["model", "--urdf", UR5, "--mount", "0,0,0,0,0,0"],
            &["--attach"],
        ),
    ];
    for (args, needles) in &cases {
        let out = graspik(args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(out.stdout.is_empty(), "{args:?}: nothing on stdout");
        for needle in *needles {
            assert!(
                err.contains(needle),
                "{args:?}: expected {needle:?} in {err}"
            );
        }
    }
}

/// A bad `--continuous-range` is the flag's fault, not the URDF's: the message names the flag
/// as the other flags' messages do (`--mount`, `--budget-ms`, `--max-iterations`).
#[test]
fn continuous_range_errors_name_the_flag() {
    for bad in ["0", "-5", "nan", "4000"] {
        let arg = format!("--continuous-range={bad}");
        let out = graspik(&["model", "--urdf", UR5, &arg]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{arg}: {err}");
        assert!(
            err.contains("--continuous-range"),
            "{arg}: expected the flag named in {err}"
        );
    }
}
