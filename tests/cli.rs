#![cfg(not(target_arch = "wasm32"))]
//! The `graspik` command line: a file made by `graspik gen` round-trips through `graspik solve`
//! (checked by forward kinematics, independently of the solver), malformed grasps are reported
//! by index and field while the others are still solved, and bad arguments give clear errors.

use std::path::PathBuf;
use std::process::{Command, Output};

use graspik::io::parse_grasp_file;
use graspik::solver::metric;
use graspik::Grasp;
use serde_json::Value;

fn graspik(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_graspik"))
        .args(args)
        .output()
        .expect("the graspik binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn lines(out: &Output) -> Vec<Value> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON: {l}: {e}")))
        .collect()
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
    let q = graspik::to_radians(&deg);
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
