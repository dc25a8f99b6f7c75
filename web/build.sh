#!/usr/bin/env bash
# Builds the browser demo's wasm package into web/pkg, installing only what is missing:
# the wasm32 target and wasm-bindgen-cli 0.2.130 (it must match the crate's pinned version).
# No wasm-opt: Debian's binaryen breaks wgpu modules (see shared/TOOLCHAIN.md).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"

rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown \
  || rustup target add wasm32-unknown-unknown
if [ "$(wasm-bindgen --version 2>/dev/null)" != "wasm-bindgen 0.2.130" ]; then
  cargo install wasm-bindgen-cli --version 0.2.130
fi

cargo build --release --target wasm32-unknown-unknown --lib --features viewer
target_dir=$(cargo metadata --format-version 1 --no-deps 2>/dev/null \
  | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])' 2>/dev/null || echo target)
wasm-bindgen --target web --out-dir web/pkg "$target_dir/wasm32-unknown-unknown/release/graspik.wasm"
echo "built web/pkg ($(du -h web/pkg/graspik_bg.wasm | cut -f1) wasm)"
