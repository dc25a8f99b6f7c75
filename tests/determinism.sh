#!/usr/bin/env bash
# Same input, same output, native and wasm: solves one seeded grasp file with the native CLI
# (`graspik solve`) and with the wasm package under Node.js (`Model.solveGraspFile`), cold and
# warm-started, exact limits and the paper's clamp, and requires every joint value, iteration
# count and objective to be identical. Then times the same solves on both (benches/wasm).
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-12}
TARGET_DIR=${CARGO_TARGET_DIR:-target}
PKG="$TARGET_DIR/bench-wasm"
cargo build --quiet --release --bin graspik
cargo build --quiet --release --lib --target wasm32-unknown-unknown --features wasm
wasm-bindgen --target nodejs --out-dir "$PKG" "$TARGET_DIR/wasm32-unknown-unknown/release/graspik.wasm"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cli="$TARGET_DIR/release/graspik"
"$cli" gen --n "$N" --seed 42 -o "$work/grasps.json"
for limits in exact paper; do
  for warm in "" --warm-start; do
    "$cli" solve --limits "$limits" $warm "$work/grasps.json" >"$work/native-$limits$warm.jsonl"
    node tests/determinism.mjs "$PKG" "$work/grasps.json" "$limits" "${warm:-cold}" "$work/native-$limits$warm.jsonl"
  done
done
bash benches/wasm/run.sh 20 1 1
