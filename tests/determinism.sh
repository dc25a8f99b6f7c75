#!/usr/bin/env bash
# Same input, same output, native and wasm: solves one seeded grasp file with the native CLI
# (`graspik solve`) and with the npm package (pkg/, what `wasm-pack build` ships) under Node.js
# (`Model.solveGraspFile`), for every method, cold and warm-started, and for the paper's method
# both limit modes, and requires every joint value, iteration count and objective to be
# identical; the same for the UR5 + Allegro imported from their URDF files (natively by
# `--model ur5.urdf --attach …`, in wasm by `Model.fromUrdf`), and every method in a scene
# (clearance and closest pair too). Then times the same solves on
# both (benches/wasm).
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-12}
TARGET_DIR=${CARGO_TARGET_DIR:-target}
cargo build --quiet --release --features cli --bin graspik
bash web/pkg.sh lib
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cli="$TARGET_DIR/release/graspik"
"$cli" gen --n "$N" --seed 42 -o "$work/grasps.json"
for run in "fast exact" "paper exact" "paper paper" "dls exact"; do
  set -- $run
  for warm in "" --warm-start; do
    out="$work/native-$1-$2$warm.jsonl"
    "$cli" solve --solver "$1" --limits "$2" $warm "$work/grasps.json" >"$out"
    node tests/determinism.mjs pkg "$work/grasps.json" "$1" "$2" "${warm:-cold}" "$out"
  done
done
urdf=(--model robots/ur5/ur5.urdf --attach robots/allegro_hand_right/allegro_hand_description_right.urdf
  --at ee_link --mount 0,0,95,0,0,0 --continuous-range 360)
"$cli" gen "${urdf[@]}" --n "$N" --seed 43 -o "$work/ua-grasps.json"
"$cli" model "${urdf[@]}" >"$work/ua-model.json"
for method in fast paper dls; do
  for warm in "" --warm-start; do
    out="$work/ua-native-$method$warm.jsonl"
    "$cli" solve "${urdf[@]}" --solver "$method" $warm "$work/ua-grasps.json" >"$out"
    NATIVE_MODEL="$work/ua-model.json" node tests/determinism.mjs pkg "$work/ua-grasps.json" "$method" exact "${warm:-cold}" "$out" ur5-allegro
  done
done
# In a scene: the RX90 on a table beside a post (the collision layer's distances and the fast
# solver's penalty residuals, bit for bit; the paper's method and DLS judged the same way).
printf '%s\n' '{"obstacles": [{"name": "table", "halfspace": {"normal": [0, 0, 1], "offset_mm": -420}},' \
  '  {"name": "post", "capsule": {"radius_mm": 40, "from_mm": [600, -600, -420], "to_mm": [600, -600, 600]}}],' \
  ' "allow": [["base", "table"]]}' >"$work/scene.json"
"$cli" gen --n "$N" --seed 44 -o "$work/scene-grasps.json"
for method in fast paper dls; do
  out="$work/scene-native-$method.jsonl"
  "$cli" solve --scene "$work/scene.json" --solver "$method" --fast-max-iterations 3000 \
    --dls-max-iterations 3000 --max-iterations 3000 "$work/scene-grasps.json" >"$out"
  IMAX=3000 node tests/determinism.mjs pkg "$work/scene-grasps.json" "$method" exact cold "$out" rx90-mai "$work/scene.json"
done
bash benches/wasm/run.sh 20 1 1
