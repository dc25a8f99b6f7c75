//! What the command-line tests share: running the `graspik` binary, scratch files, answer lines.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

/// Runs the `graspik` binary with `args`.
pub fn graspik(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_graspik"))
        .args(args)
        .output()
        .expect("the graspik binary runs")
}

/// Runs the `graspik` binary with `args`, which must succeed (the panic shows its stderr).
pub fn succeed(args: &[&str]) -> Output {
    let out = graspik(args);
    assert!(
        out.status.success(),
        "graspik {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A path in the test target's scratch folder `dir`.
pub fn scratch_in(dir: &str, name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Stdout's JSON lines.
pub fn lines(out: &Output) -> Vec<Value> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON: {l}: {e}")))
        .collect()
}
