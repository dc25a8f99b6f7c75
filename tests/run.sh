#!/usr/bin/env bash
# Runs every test of graspik: native, wasm under Node.js, cross-target determinism, the native
# render test (lavapipe) and the browser tests (headless Chromium, WebGL2 and WebGPU).
# Installs whatever is missing first (tests/install.sh). Prints one line per step and ends
# with "N passed, M failed".
#   tests/run.sh              everything
#   tests/run.sh native wasm  only the named steps (native wasm determinism render browser lint)
set -uo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
export CARGO_TERM_COLOR=never

all=(lint native wasm determinism render browser)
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

lint() {
  cargo fmt --all -- --check &&
    cargo clippy --quiet --all-targets -- -D warnings &&
    cargo clippy --quiet --all-targets --features render -- -D warnings &&
    cargo clippy --quiet --lib --target wasm32-unknown-unknown --features viewer -- -D warnings
}
native() { cargo test --quiet; }
wasm() { wasm-pack test --node -- --features wasm; }
determinism() { bash tests/determinism.sh; }
render() { bash tests/render.sh; }
browser() { bash tests/browser/run.sh; }

for s in "${steps[@]}"; do
  case "$s" in
    lint|native|wasm|determinism|render|browser) run_step "$s" "$s" ;;
    *) echo "unknown step '$s' (known: ${all[*]})"; failed=$((failed + 1)) ;;
  esac
done

printf '\n'
printf '%s\n' "${report[@]}"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
