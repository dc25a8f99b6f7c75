#![cfg(not(target_arch = "wasm32"))]
//! `graspik reach` from the command line: its summary agrees with its own counts, and wrong
//! arguments and files are named (exit status 2, never a panic). The map's arrays themselves
//! are checked against NumPy forward kinematics in python/tests.

#[path = "support/cli.rs"]
mod cli_support;
use cli_support::{graspik, scratch_in, succeed};

/// `graspik reach` of `gen`'s seed-4 grasp over x = -100, 1400, 2900 mm and 2 yaws, with
/// `extra` flags, in scratch directory `dir`: its summary and the map's path.
fn reach_map(dir: &str, extra: &[&str]) -> (serde_json::Value, std::path::PathBuf) {
    let grasp = scratch_in(dir, "g.json");
    let out = scratch_in(dir, "map.npz");
    succeed(&[
        "gen",
        "--n",
        "1",
        "--seed",
        "4",
        "-o",
        grasp.to_str().unwrap(),
    ]);
    let mut args = vec![
        "reach",
        "--grasp",
        grasp.to_str().unwrap(),
        "--x",
        "-100:2900",
        "--y",
        "0:0",
        "--z",
        "0:0",
        "--step",
        "1500",
        "--yaw-steps",
        "2",
        "-q",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let run = succeed(&args);
    (serde_json::from_slice(&run.stdout).unwrap(), out)
}

#[test]
fn reach_writes_a_map_and_a_summary() {
    let (s, out) = reach_map("reach", &[]);
    assert_eq!(s["cells"], 6);
    assert_eq!(s["shape"], serde_json::json!([3, 1, 1, 2]));
    let sum: u64 = ["found", "unreachable", "collides", "not_found"]
        .iter()
        .map(|k| s[k].as_u64().unwrap())
        .sum();
    assert_eq!(sum, 6, "{s}");
    // x = 2900 mm is beyond the RX90 + MA-I's reach: certified at both yaws.
    assert!(s["unreachable"].as_u64().unwrap() >= 2, "{s}");
    // By the distance bounds, before any iteration; the second pass only adds found cells.
    let by_bounds = s["unreachable_by_bounds"].as_u64().unwrap();
    assert!(
        by_bounds >= 2 && by_bounds <= s["unreachable"].as_u64().unwrap(),
        "{s}"
    );
    assert!(
        s["found_first_pass"].as_u64().unwrap() <= s["found"].as_u64().unwrap(),
        "{s}"
    );
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..2], b"PK", "an .npz is a zip archive");
    // Without the turned retries, or without the cold retries (which only add cells), the
    // first pass is the same; only the second may differ.
    for (dir, flags) in [
        ("reach-no-turns", &["--no-turns"][..]),
        ("reach-no-seeds", &["--seed-iterations", "0"][..]),
    ] {
        let (t, _) = reach_map(dir, flags);
        assert_eq!(t["found_first_pass"], s["found_first_pass"], "{t} {s}");
        assert_eq!(
            t["unreachable_by_bounds"], s["unreachable_by_bounds"],
            "{t} {s}"
        );
        if dir == "reach-no-seeds" {
            assert!(t["found"].as_u64() <= s["found"].as_u64(), "{t} {s}");
        }
    }
}

#[test]
fn reach_audits_its_not_found_and_unreachable_cells() {
    // A map solved with one iteration a cell marks reachable cells "not found"; the audit's
    // heavy solves find them solvable after all, and none of the cells the bounds certified.
    let (s, _) = reach_map(
        "reach-audit",
        &[
            "--fast-max-iterations",
            "1",
            "--no-flood",
            "--audit",
            "2",
            "--audit-ms",
            "300",
        ],
    );
    let audit = &s["audit"];
    let nf = &audit["not_found"];
    assert_eq!(nf["of"], s["not_found"], "{s}");
    let asked = s["not_found"].as_u64().unwrap().min(2);
    assert_eq!(nf["cells"].as_u64().unwrap(), asked, "{s}");
    assert!(nf["solvable"].as_u64().unwrap() >= 1, "{s}");
    let un = &audit["unreachable"];
    assert!(un["cells"].as_u64().unwrap() >= 1, "{s}");
    assert_eq!(un["solvable"], 0, "{s}");
}

#[test]
fn reach_names_what_is_wrong() {
    let grasp = scratch_in("reach", "g2.json");
    succeed(&["gen", "--n", "1", "-o", grasp.to_str().unwrap()]);
    let empty = scratch_in("reach", "empty.json");
    std::fs::write(&empty, r#"{"grasps": []}"#).unwrap();
    let g = grasp.to_str().unwrap();
    let base = |extra: &[&'static str]| -> Vec<String> {
        let mut v: Vec<String> = [
            "reach", "--grasp", g, "--x", "0:100", "--y", "0:0", "--z", "0:0", "--step", "50", "-o",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        v.push(scratch_in("reach", "bad.npz").to_str().unwrap().to_string());
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let with = |args: Vec<String>, from: &str, to: &str| -> Vec<String> {
        args.into_iter()
            .map(|a| if a == from { to.to_string() } else { a })
            .collect()
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (with(base(&[]), "0:100", "0-100"), "A:B"),
        (with(base(&[]), "0:100", "100:0"), "x"),
        (with(base(&[]), "50", "0"), "step"),
        (base(&["--yaw-steps", "0"]), "yaw_steps"),
        (with(base(&[]), g, empty.to_str().unwrap()), "no grasp"),
        (with(base(&[]), g, "/nonexistent/g.json"), "cannot read"),
        (base(&["--solver", "all"]), "one solver"),
        (base(&["--budget-ms=-1"]), "budget"),
        (base(&["--miss-iterations", "0"]), "miss-iterations"),
        (base(&["--seed-iterations=-5"]), "seed-iterations"),
    ];
    for (args, needle) in cases {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = graspik(&refs);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: expected {needle:?} in {err}"
        );
    }
}
