#!/usr/bin/env bash
# Builds a wasm package with wasm-pack (no wasm-opt: see shared/TOOLCHAIN.md), installing only
# what is missing (the wasm32 target, wasm-bindgen-cli and wasm-pack; tests/install.sh --wasm).
#   web/pkg.sh            the npm package of the library (feature wasm) into pkg/
#   web/pkg.sh viewer     the demo page's package (feature viewer: + wgpu, web-sys) into web/pkg/
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
bash tests/install.sh --wasm
case "${1:-lib}" in
  lib) features=wasm out=pkg ;;
  viewer) features=viewer out=web/pkg ;;
  *) echo "usage: web/pkg.sh [lib|viewer]" >&2; exit 2 ;;
esac
# Say what is happening: a first build compiles every crate (minutes); cargo's and wasm-pack's
# progress goes to stderr as it comes. wasm-pack's one outside call, a version check, fails here
# and says so: not worth showing.
echo "graspik: building $out (wasm-pack, release, feature $features; a first build compiles every crate and takes a few minutes)…" >&2
set +e
wasm-pack build --target web --release --out-dir "$out" --out-name graspik . \
  --features "$features" 2>&1 | grep --line-buffered -v 'failed to get wasm-pack version' >&2
status=${PIPESTATUS[0]}
set -e
if [ "$status" -ne 0 ]; then
  echo "wasm-pack build of $out failed" >&2
  exit 1
fi
echo "built $out ($(du -h "$out/graspik_bg.wasm" | cut -f1) wasm)" >&2
