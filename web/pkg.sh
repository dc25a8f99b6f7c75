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
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# wasm-pack's one outside call, a version check, fails here and says so: not worth showing.
if ! wasm-pack --quiet build --target web --release --out-dir "$out" --out-name graspik . \
  --features "$features" >"$log" 2>&1; then
  grep -v 'failed to get wasm-pack version' "$log" >&2
  echo "wasm-pack build of $out failed" >&2
  exit 1
fi
grep -v 'failed to get wasm-pack version' "$log" >&2 || true
echo "built $out ($(du -h "$out/graspik_bg.wasm" | cut -f1) wasm)" >&2
