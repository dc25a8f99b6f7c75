//! Hostile input and bounded work, each reproducer of the hostile-input issue as a test: output
//! errors, huge counts, out-of-range numbers, lenient JSON, a one-finger model, size bounds.
#![cfg(not(target_arch = "wasm32"))]

use std::io::{Read, Write};
use std::process::{Command, Stdio};

use serde_json::Value;

fn graspik() -> Command {
    Command::new(env!("CARGO_BIN_EXE_graspik"))
}

fn run(args: &[&str]) -> std::process::Output {
    graspik().args(args).output().expect("graspik runs")
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("hostile");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn no_panic(out: &std::process::Output, what: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{what}: {err}");
    assert_ne!(out.status.code(), Some(101), "{what}");
    assert_ne!(out.status.code(), Some(134), "{what}");
}

/// Runs `args` with stdout a pipe that is closed after `keep` bytes.
fn closed_pipe(args: &[&str], keep: usize) -> std::process::Output {
    let mut child = graspik()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = child.stdout.take().unwrap();
    let mut buf = vec![0u8; keep];
    out.read_exact(&mut buf).unwrap();
    drop(out);
    child.wait_with_output().unwrap()
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_an_error() {
    // (An output smaller than the pipe's buffer, as `model`'s, is written before the reader
    // closes: that ends with 0.)
    for args in [
        &["gen", "--n", "200"][..],
        &["gen", "--n", "4294967295"][..],
    ] {
        let out = closed_pipe(args, 10);
        no_panic(&out, &format!("{args:?} | head -c 10"));
        assert_eq!(
            out.status.code(),
            Some(141),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.stderr.is_empty() || !String::from_utf8_lossy(&out.stderr).contains("error"),
            "{args:?}"
        );
    }
    if std::path::Path::new("/dev/full").exists() {
        for args in [
            &["model"][..],
            &["gen", "--n", "5"][..],
            &["validate", "--n", "2", "--quiet", "--solver", "fast"][..],
        ] {
            let full = std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap();
            let out = graspik().args(args).stdout(full).output().unwrap();
            no_panic(&out, &format!("{args:?} > /dev/full"));
            assert_eq!(out.status.code(), Some(2), "{args:?}");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(
                err.contains("cannot write stdout") && err.contains("space"),
                "{args:?}: {err}"
            );
        }
    }
}

#[test]
fn huge_counts_are_refused_before_any_allocation() {
    for args in [
        &["validate", "--n", "4294967295"][..],
        &["bench", "--n", "4294967295"][..],
        &["validate", "--paths", "--path-count", "4294967295"][..],
        &["validate", "--paths", "--path-steps", "4294967295"][..],
        &["validate", "--unreachable", "--unreachable-n", "4294967295"][..],
        &[
            "validate",
            "--paths",
            "--path-count",
            "10000",
            "--path-steps",
            "100000",
        ][..],
        &["validate", "--max-iterations", "4294967295"][..],
        &["solve", "--threads", "100000", "-"][..],
    ] {
        let out = run(args);
        no_panic(&out, &format!("{args:?}"));
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!out.stderr.is_empty(), "{args:?} says why");
    }
}

fn grasp_file_with(edit: impl FnOnce(&mut Value)) -> std::path::PathBuf {
    let out = run(&["gen", "--n", "2", "--seed", "3"]);
    let mut doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    edit(&mut doc);
    let file = scratch(&format!(
        "g{}.json",
        std::process::id() as u64 + rand_suffix()
    ));
    std::fs::write(&file, doc.to_string()).unwrap();
    file
}

fn rand_suffix() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}

#[test]
fn numbers_beyond_the_accepted_ranges_are_errors_not_null_objectives() {
    for (v, word) in [(2e19, "beyond"), (3.5e38, "beyond"), (1e300, "beyond")] {
        let file =
            grasp_file_with(|d| d["grasps"][0]["fingertips"][1]["position"][2] = Value::from(v));
        let out = run(&["solve", file.to_str().unwrap()]);
        no_panic(&out, "big position");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(!text.contains("null"), "{text}");
        let first: Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
        let e = &first["error"];
        assert_eq!(e["at"], "grasps[0].fingertips[1].position[2]", "{first}");
        assert!(e["message"].as_str().unwrap().contains(word), "{first}");
        let second: Value = serde_json::from_str(text.lines().nth(1).unwrap()).unwrap();
        assert_eq!(second["found"], true, "the other grasp is still solved");
    }
}

#[test]
fn json_shapes_are_strict_and_duplicated_keys_refused() {
    // A grasp file whose last key repeats "grasps": refused, not silently emptied.
    let file = scratch("dup.json");
    let good = String::from_utf8(run(&["gen", "--n", "1"]).stdout).unwrap();
    let dup = good.trim_end().trim_end_matches('}').to_string() + ", \"grasps\": []}";
    std::fs::write(&file, dup).unwrap();
    let out = run(&["solve", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("duplicate key `grasps`"));
    // A duplicated key inside a grasp.
    let file = grasp_file_with(|d| d["grasps"][0]["fingertips"][0]["extra"] = Value::from(1));
    let text =
        std::fs::read_to_string(&file)
            .unwrap()
            .replacen("\"extra\":1", "\"position\":[0,0,0]", 1);
    std::fs::write(&file, text).unwrap();
    let out = run(&["solve", file.to_str().unwrap()]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("duplicate key `position`"));

    // Models: arrays where objects are documented.
    let model: Value = serde_json::from_slice(&run(&["model"]).stdout).unwrap();
    for (edit, at) in [
        (
            Box::new(|m: &mut Value| m["wrist"] = serde_json::json!([90, 100, 5]))
                as Box<dyn Fn(&mut Value)>,
            "wrist",
        ),
        (
            Box::new(|m: &mut Value| m["arm"][1] = serde_json::json!([0, 450, 0, 0, -90, 90])),
            "arm[1]",
        ),
        (
            Box::new(|m: &mut Value| m["fingers"][2]["wrist"] = serde_json::json!([0, 0, 0])),
            "fingers[2].wrist",
        ),
        (
            Box::new(|m: &mut Value| *m = serde_json::json!([m.clone()])),
            "a JSON object",
        ),
    ] {
        let mut m = model.clone();
        edit(&mut m);
        let f = scratch(&format!("model{}.json", rand_suffix()));
        std::fs::write(&f, m.to_string()).unwrap();
        let out = run(&["model", "--model", f.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{at}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(at), "{at}: {err}");
    }
}

#[test]
fn a_one_finger_model_gets_honest_unreachable_grasps() {
    let mut model: Value = serde_json::from_slice(&run(&["model"]).stdout).unwrap();
    let one = model["fingers"][0].clone();
    model["fingers"] = Value::Array(vec![one]);
    let f = scratch("one-finger.json");
    std::fs::write(&f, model.to_string()).unwrap();
    let out = run(&[
        "validate",
        "--model",
        f.to_str().unwrap(),
        "--unreachable",
        "--unreachable-n",
        "3",
        "--solver",
        "fast",
        "--quiet",
    ]);
    no_panic(&out, "one finger");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("PASS"), "{text}");
}

#[test]
fn a_model_reaching_the_coordinate_bound_gets_valid_grasps_and_unreachable_sets() {
    // `validate --unreachable` on a model the CLI accepted (an arm row d = −10⁶) panicked on a
    // grasp past the ±10⁶ mm bound, and `gen` wrote grasps `solve` then refused.
    let preset: Value = serde_json::from_slice(&run(&["model"]).stdout).unwrap();
    let with_d = |d: f64, name: &str| {
        let mut m = preset.clone();
        m["arm"][0]["d"] = d.into();
        let f = scratch(name);
        std::fs::write(&f, m.to_string()).unwrap();
        f
    };
    let far = with_d(-1.0e6, "far.json");
    let out = run(&["model", "--model", far.to_str().unwrap()]);
    no_panic(&out, "far model");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("arm[0].d: -1000000 is out of the accepted range ±100000"),
        "{err}"
    );
    // Every link at 9·10⁴ mm: each row is accepted, the sum is not.
    let mut m = preset.clone();
    for row in m["arm"].as_array_mut().unwrap() {
        row["d"] = 9.0e4.into();
    }
    let sum = scratch("sum.json");
    std::fs::write(&sum, m.to_string()).unwrap();
    let out = run(&["model", "--model", sum.to_str().unwrap()]);
    no_panic(&out, "long model");
    assert!(String::from_utf8_lossy(&out.stderr).contains("positions are accepted within ±1e5 mm"));
    // 97 m down: accepted; the moved grasps past the bound are left out, the rest not found.
    let near = with_d(-9.7e4, "near.json");
    let out = run(&[
        "validate",
        "--model",
        near.to_str().unwrap(),
        "--unreachable",
        "--unreachable-n",
        "5",
        "--solver",
        "fast",
        "--quiet",
    ]);
    no_panic(&out, "near model");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("5 with one fingertip moved") && text.contains("PASS"),
        "{text}"
    );
    let grasps = scratch("near-grasps.json");
    let out = run(&[
        "gen",
        "--model",
        near.to_str().unwrap(),
        "--n",
        "5",
        "-o",
        grasps.to_str().unwrap(),
    ]);
    no_panic(&out, "gen");
    let out = run(&[
        "solve",
        "--model",
        near.to_str().unwrap(),
        "--solver",
        "fast",
        grasps.to_str().unwrap(),
    ]);
    no_panic(&out, "solve");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        lines.lines().filter(|l| l.contains("\"found\":")).count(),
        5,
        "{lines}"
    );
    assert!(!lines.contains("\"error\""), "{lines}");
}

#[test]
fn inputs_and_models_are_bounded() {
    // A file over the bound is refused, whatever it holds.
    let big = scratch("big.json");
    let mut f = std::fs::File::create(&big).unwrap();
    let chunk = vec![b' '; 1 << 20];
    for _ in 0..3 {
        f.write_all(&chunk).unwrap();
    }
    drop(f);
    let out = run(&["solve", "--max-input-mb", "2", big.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("larger than 2 MiB"));
    if std::path::Path::new("/dev/urandom").exists() {
        let out = run(&["solve", "--max-input-mb", "1", "/dev/urandom"]);
        assert_eq!(out.status.code(), Some(2));
    }
    // A model of too many joints.
    let mut model: Value = serde_json::from_slice(&run(&["model"]).stdout).unwrap();
    let joint = model["fingers"][0]["joints"][0].clone();
    model["fingers"][0]["joints"] = Value::Array(vec![joint; 65]);
    let f = scratch("many.json");
    std::fs::write(&f, model.to_string()).unwrap();
    let out = run(&["model", "--model", f.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("at most 64 joints a finger"));
}
