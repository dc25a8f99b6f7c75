#!/usr/bin/env bash
# Builds the native CLI and a `wasm-bindgen --target nodejs` package of the timing crate
# (benches/wasm: `benchSolves`, kept out of the shipped package), then times the same seeded
# solves on both in one run (benches/wasm/bench.mjs) and prints wasm/native.
#   benches/wasm/run.sh [N] [SEED] [REPEAT] [BOXES]   (defaults: 20 1 1 0; the README used
#   100 1 3, and 100 1 3 1 for the box grasps in the table scene)
# Needs: rustup target wasm32-unknown-unknown, wasm-bindgen 0.2.130, node ≥ 16.
set -euo pipefail
N=${1:-20}
SEED=${2:-1}
REPEAT=${3:-1}
BOXES=${4:-0}
cd "$(dirname "$0")/../.."
TARGET_DIR=${CARGO_TARGET_DIR:-target}
cargo build --quiet --release --features cli --bin graspik
cargo build --quiet --release --target wasm32-unknown-unknown -p graspik-wasm-bench
wasm-bindgen --target nodejs --out-dir "$TARGET_DIR/bench-wasm" \
  "$TARGET_DIR/wasm32-unknown-unknown/release/graspik_wasm_bench.wasm"
node benches/wasm/bench.mjs --native "$TARGET_DIR/release/graspik" --pkg "$TARGET_DIR/bench-wasm" \
  --n "$N" --seed "$SEED" --repeat "$REPEAT" --boxes "$BOXES" ${BENCH_JSON:+--json "$BENCH_JSON"}
