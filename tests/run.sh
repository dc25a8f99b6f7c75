#!/usr/bin/env bash
# Runs every test of graspik: lint (and the layers' dependency check), native, wasm under
# Node.js, cross-target determinism, the npm package (its example and a TypeScript check), a
# short run of every fuzz target, the native render test (lavapipe) and the browser tests
# (headless Chromium, WebGL2 and WebGPU).
# Installs whatever is missing first (tests/install.sh). Prints one line per step and ends
# with "N passed, M failed".
#   tests/run.sh              everything
#   tests/run.sh native wasm  only the named steps (lint native wasm determinism package python fuzz render browser)
set -uo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
export CARGO_TERM_COLOR=never

all=(lint native wasm determinism package python fuzz render browser)
steps=("${@:-${all[@]}}")
[ $# -eq 0 ] && steps=("${all[@]}")

bash tests/install.sh || { echo "install failed"; exit 1; }

passed=0; failed=0; report=()
run_step() {
  local name=$1; shift
  local t0=$SECONDS
  printf '\n\033[1m== %s ==\033[0m\n' "$name"
  if "$@"; then
    passed=$((passed + 1)); report+=("ok     $name ($((SECONDS - t0)) s)")
  else
    failed=$((failed + 1)); report+=("FAILED $name ($((SECONDS - t0)) s)")
  fi
}

# The library alone depends on no CLI, wasm or GPU crate (what a dependent compiles).
core_deps() {
  local extra core
  extra=$(cargo tree -e normal -p graspik --prefix none | grep -E '^(clap|indicatif|wgpu|wasm-bindgen|web-sys|js-sys|tsify|criterion) ' || true)
  [ -z "$extra" ] || { echo "the library's own dependencies include: $extra"; return 1; }
  # The solver core without the default URDF import: exactly these six.
  core=$(cargo tree -e normal -p graspik --no-default-features --depth 1 --prefix none | tail -n +2 | cut -d' ' -f1 | sort -u | tr '\n' ' ')
  [ "$core" = "glam libm parry3d serde serde_json serde_path_to_error " ] || { echo "the solver core depends on: $core"; return 1; }
  cargo check --quiet --no-default-features --lib || return 1
  echo "core dependencies: $core(+ urdf-rs for the default URDF import)"
}
lint() {
  cargo fmt --all -- --check &&
    (cd fuzz && cargo fmt -- --check) &&
    core_deps &&
    cargo clippy --quiet --all-targets -- -D warnings &&
    cargo clippy --quiet --all-targets --features cli,render -- -D warnings &&
    cargo clippy --quiet -p graspik-benches --all-targets -- -D warnings &&
    cargo clippy --quiet --lib --target wasm32-unknown-unknown --features viewer -- -D warnings &&
    cargo clippy --quiet --lib --target wasm32-unknown-unknown --no-default-features --features wasm -- -D warnings &&
    cargo clippy --quiet -p graspik-wasm-bench --target wasm32-unknown-unknown -- -D warnings &&
    (cd python && cargo fmt -- --check && cargo clippy --quiet --release -- -D warnings)
}
# Plain `cargo test` (the core, the GPU-free demo layer, the layers check), then the CLI's.
native() { cargo test --quiet && cargo test --quiet --features cli --bin graspik --test cli --test hostile --test scene_cli --test reach_cli; }
wasm() { wasm-pack test --node -- --features wasm; }
determinism() { bash tests/determinism.sh; }
# A short run of every fuzz target (cargo-fuzz, nightly), from the corpora in fuzz/corpus:
# no panic, no hang, every "found" re-checked by FK (fuzz/fuzz_targets/*.rs).
# New inputs go to a scratch directory (libFuzzer writes into its first corpus), so that a
# test run leaves the committed corpora as they are.
fuzz() {
  local t scratch
  for t in model_json grasp_file solve urdf urdf_structure scene; do
    scratch=$(mktemp -d)
    (cd fuzz && cargo +nightly fuzz run "$t" "$scratch" "corpus/$t" -- -runs="${FUZZ_RUNS:-20000}" \
      -max_total_time=120 -timeout=10 -rss_limit_mb=2048 2>&1 | tail -n 3) || { rm -rf "$scratch"; return 1; }
    rm -rf "$scratch"
  done
}
# The npm package as a web developer gets it: wasm-pack's pkg/, the Node example, tsc.
package() {
  bash web/pkg.sh lib &&
    (cd examples && npm ci --no-audit --no-fund --silent && node solve.mjs && node boundary.mjs 20000 1 && npx tsc --noEmit -p .)
}
# The Python package (python/: PyO3 + maturin) as a Python user installs it (`pip install
# ./python`), its pytest suite (pinocchio's FK of the URDF robots as the independent check, the
# command line's answers, a Ray job killed and resumed) and mypy on its examples (mypy checks
# graspik/ray.py too). Installs what is missing first.
python_package() {
  local need=() m
  for m in maturin:maturin numpy:numpy pytest:pytest pinocchio:pin mypy:mypy ray:ray; do
    python3 -c "import ${m%%:*}" 2>/dev/null || need+=("${m##*:}")
  done
  if [ ${#need[@]} -gt 0 ]; then
    python3 -m pip install -q --disable-pip-version-check "${need[@]}" || return 1
  fi
  python3 -m pip install -q --disable-pip-version-check ./python &&
    cargo build --quiet --release --features cli --bin graspik &&
    python3 -m pytest -q python/tests &&
    (cd python && python3 -m mypy examples python/graspik)
}
render() { bash tests/render.sh; }
browser() { bash tests/browser/run.sh; }

for s in "${steps[@]}"; do
  case "$s" in
    lint|native|wasm|determinism|package|fuzz|render|browser) run_step "$s" "$s" ;;
    python) run_step python python_package ;;
    *) echo "unknown step '$s' (known: ${all[*]})"; failed=$((failed + 1)) ;;
  esac
done

printf '\n'
printf '%s\n' "${report[@]}"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
