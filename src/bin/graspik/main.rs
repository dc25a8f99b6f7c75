//! `graspik`: the paper's Section V as commands, and batch solving of grasp files.
//!
//! ```text
//! graspik validate [--n 1000] [--seed S] [--limits exact|paper|both] [--solver paper|dls|both] [--json OUT]
//! graspik validate --paths        # warm-started smooth paths
//! graspik validate --unreachable  # grasps no configuration reaches
//! graspik validate --boxes 1000   # box grasps on a table, collision-aware
//! graspik solve --scene S.json GRASPS.json   # collision-free answers only
//! graspik check --scene S.json ANSWERS.jsonl GRASPS.json   # clearance of given answers
//! graspik gen [--n 10] [--seed S] [--out FILE]
//! graspik solve [--model rx90-mai|MODEL.json] [--warm-start] [--limits exact|paper] GRASPS.json
//! graspik bench [--n 20] [--seed S] [--solver paper|dls|both]
//! graspik model [--model rx90-mai|MODEL.json]   # print (and check) a model as JSON
//! ```
//!
//! Millimetres and degrees at every interface; the joint vector is the 34-value layout of
//! `shared/paper/NOTES.md`.

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
mod batch;
#[cfg(not(target_arch = "wasm32"))]
mod bench;
#[cfg(not(target_arch = "wasm32"))]
mod boxes;
#[cfg(not(target_arch = "wasm32"))]
mod cli;
#[cfg(not(target_arch = "wasm32"))]
mod commands;
#[cfg(not(target_arch = "wasm32"))]
mod reach;
#[cfg(not(target_arch = "wasm32"))]
mod stats;
#[cfg(not(target_arch = "wasm32"))]
mod validate;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    commands::main()
}
