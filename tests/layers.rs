//! The layers, enforced: every `crate::` path in `src/` may only reach down, never up or
//! sideways, and the solver's files form no circle. A new import that breaks the architecture
//! fails here, with the file and the line.
//!
//! ```text
//! wasm     (bindings, viewer)        → everything below
//! render   (wgpu only)               → demo, kinematics, error
//! demo     (GPU-free page state)     → map, solver, grasp, kinematics, error
//! io, experiment, map                → solver, grasp, kinematics, error
//! solver                             → grasp, collision, kinematics, error
//! grasp                              → collision (the grasped object), kinematics, error
//! collision (bodies, scenes, parry3d) → kinematics, json, error
//! kinematics                         → json (strict reading), error
//! ```
#![cfg(not(target_arch = "wasm32"))]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// What each layer may use (besides itself and the crate root's helpers).
fn allowed(layer: &str) -> &'static [&'static str] {
    match layer {
        "error" => &[],
        "json" => &["error"],
        "kinematics" => &["error", "json"],
        "collision" => &["error", "json", "kinematics"],
        "grasp" => &["error", "kinematics", "collision"],
        "solver" => &["error", "kinematics", "collision", "grasp"],
        "io" | "experiment" | "map" => &[
            "error",
            "json",
            "kinematics",
            "collision",
            "grasp",
            "solver",
        ],
        "demo" => &["error", "kinematics", "collision", "grasp", "solver", "map"],
        "render" => &["error", "kinematics", "demo"],
        "wasm" => &[
            "error",
            "json",
            "kinematics",
            "collision",
            "grasp",
            "solver",
            "io",
            "experiment",
            "map",
            "demo",
            "render",
        ],
        other => panic!("src/{other}: a module the layer table does not know; add it there"),
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// Identifiers following `prefix` in `text`: `crate::solver::x` gives `solver`; a group
/// `crate::{a, b::c}` gives `a` and `b`.
fn paths_after(text: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find(prefix) {
        rest = &rest[i + prefix.len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let name: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.push(name);
                }
            }
        } else {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

/// The crate root's re-exports (`pub use solver::{Params, ...}` in lib.rs): name → layer.
fn root_exports(lib: &str) -> BTreeMap<String, String> {
    let mut map = BTreeMap::new();
    let mut text = lib;
    while let Some(i) = text.find("pub use ") {
        text = &text[i + 8..];
        let stmt = &text[..text.find(';').unwrap()];
        let layer: String = stmt
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        for name in paths_after(stmt, &format!("{layer}::")) {
            map.insert(name, layer.clone());
        }
    }
    map
}

fn code_only(text: &str) -> String {
    // Doc and line comments may name any layer.
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_layer_uses_only_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let exports = root_exports(&lib);
    assert!(exports.get("Params").is_some_and(|l| l == "solver"));
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut problems = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        if first == "lib.rs" || first == "bin" {
            continue; // the root declares the layers; the CLI uses the public API
        }
        let layer = first.trim_end_matches(".rs").to_string();
        let text = code_only(&std::fs::read_to_string(file).unwrap());
        for (n, line) in text.lines().enumerate() {
            for name in paths_after(line, "crate::") {
                let target = match exports.get(&name) {
                    Some(l) => l.clone(),
                    None => name.clone(),
                };
                if target == layer
                    || ["to_degrees", "to_radians", "rx90_mai"].contains(&name.as_str())
                {
                    continue;
                }
                if !allowed(&layer).contains(&target.as_str()) {
                    problems.push(format!(
                        "src/{}:{}: {layer} uses crate::{name} ({target})",
                        rel.display(),
                        n + 1
                    ));
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "imports against the layers:\n{}",
        problems.join("\n")
    );
}

/// The file-level import graph of the module in `dir` (its files but `root`, which only
/// declares and re-exports; a sub-directory module counts as one node, read from its
/// `mod.rs`): file → the files it imports through one of `prefixes` (`super::`,
/// `crate::kinematics::`, ...).
fn file_graph(dir: &Path, root: &str, prefixes: &[&str]) -> BTreeMap<String, BTreeSet<String>> {
    let mut nodes: Vec<(String, PathBuf)> = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        let name = p.file_stem().unwrap().to_string_lossy().to_string();
        if p.is_dir() && p.join("mod.rs").exists() {
            nodes.push((name, p.join("mod.rs")));
        } else if p.extension().is_some_and(|e| e == "rs") && name != root {
            nodes.push((name, p));
        }
    }
    let names: BTreeSet<String> = nodes.iter().map(|n| n.0.clone()).collect();
    let mut edges = BTreeMap::new();
    for (name, path) in nodes {
        let text = code_only(&std::fs::read_to_string(&path).unwrap());
        let deps: BTreeSet<String> = prefixes
            .iter()
            .flat_map(|p| paths_after(&text, p))
            .filter(|d| d != &name && names.contains(d))
            .collect();
        edges.insert(name, deps);
    }
    edges
}

/// Panics on a circle in `edges` (a depth-first search for a back edge).
fn assert_no_circle(what: &str, edges: &BTreeMap<String, BTreeSet<String>>) {
    fn visit(
        what: &str,
        n: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) {
        if done.contains(n) {
            return;
        }
        if let Some(i) = path.iter().position(|p| p == n) {
            panic!("a circle in {what}: {} → {n}", path[i..].join(" → "));
        }
        path.push(n.to_string());
        for d in edges.get(n).into_iter().flatten() {
            visit(what, d, edges, path, done);
        }
        path.pop();
        done.insert(n.to_string());
    }
    let mut done = BTreeSet::new();
    for n in edges.keys() {
        visit(what, n, edges, &mut Vec::new(), &mut done);
    }
}

#[test]
fn no_module_has_a_circle_between_its_files() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for (module, root, prefixes, at_least) in [
        (
            "kinematics",
            "mod",
            vec!["super::", "crate::kinematics::"],
            7,
        ),
        ("collision", "mod", vec!["super::", "crate::collision::"], 4),
        ("demo", "mod", vec!["super::", "crate::demo::"], 8),
        (
            "experiment",
            "mod",
            vec!["super::", "crate::experiment::"],
            1,
        ),
        ("bin/graspik", "main", vec!["crate::"], 6),
    ] {
        let edges = file_graph(&src.join(module), root, &prefixes);
        assert!(edges.len() >= at_least, "src/{module}: {edges:?}");
        assert_no_circle(&format!("src/{module}"), &edges);
    }
    // The graph sees imports: the model's specs are read by the builder.
    let k = file_graph(
        &src.join("kinematics"),
        "mod",
        &["super::", "crate::kinematics::"],
    );
    assert!(
        k["tree"].contains("spec") && k["tree"].contains("model"),
        "{k:?}"
    );
}

#[test]
fn the_solver_files_form_no_circle() {
    // File-level imports inside src/solver (`super::x`), mod.rs aside (it only re-exports and
    // picks a method), must be a DAG.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/solver");
    let edges = file_graph(&dir, "mod", &["super::"]);
    assert!(edges.len() >= 6, "{edges:?}");
    assert_no_circle("src/solver", &edges);
    // The two methods stand side by side: neither uses the other.
    assert!(
        !edges["dls"].contains("paper") && !edges["paper"].contains("dls"),
        "{edges:?}"
    );
}
