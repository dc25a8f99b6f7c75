#!/usr/bin/env bash
# Installs what graspik's build and tests need, skipping whatever is already there.
# Idempotent and quick on a prepared machine; on a fresh one about 10 minutes (2 cores).
#   tests/install.sh            everything (wasm toolchain, chromium, lavapipe, node packages)
#   tests/install.sh --wasm     only what building the wasm packages and serving the demo needs
set -euo pipefail
cd "$(dirname "$0")/.."

WASM_BINDGEN_VERSION=0.2.130   # must equal the wasm-bindgen pin in Cargo.toml
say() { printf '\033[1;34m[install]\033[0m %s\n' "$*" >&2; }
as_root() { if [ "$(id -u)" = 0 ]; then "$@"; else sudo "$@"; fi; }

export PATH="$HOME/.cargo/bin:$PATH"

if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
  say "rustup target add wasm32-unknown-unknown"
  rustup target add wasm32-unknown-unknown
fi
if [ "$(wasm-bindgen --version 2>/dev/null)" != "wasm-bindgen $WASM_BINDGEN_VERSION" ]; then
  say "cargo install wasm-bindgen-cli $WASM_BINDGEN_VERSION (about 3 minutes)"
  cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --force
fi
if ! command -v wasm-pack >/dev/null; then
  say "cargo install wasm-pack (about 4 minutes)"
  cargo install wasm-pack
fi
[ "${1:-}" = "--wasm" ] && exit 0

if ! command -v cargo-fuzz >/dev/null; then
  say "cargo install cargo-fuzz (about 3 minutes; the fuzz targets run on the nightly toolchain)"
  cargo install cargo-fuzz
fi
if ! cargo +nightly --version >/dev/null 2>&1; then
  say "the fuzz step needs the nightly toolchain (rustup toolchain install nightly)"
  rustup toolchain install nightly --profile minimal || true
fi

apt_missing=()
command -v chromium >/dev/null || apt_missing+=(chromium)
for p in mesa-vulkan-drivers libvulkan1; do
  dpkg -s "$p" >/dev/null 2>&1 || apt_missing+=("$p")
done
if [ ${#apt_missing[@]} -gt 0 ]; then
  say "apt-get install ${apt_missing[*]}"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${apt_missing[@]}" >/dev/null
fi

if [ -f tests/browser/package.json ] && [ ! -d tests/browser/node_modules/playwright-core ]; then
  say "npm ci in tests/browser (playwright-core only; no browser download)"
  (cd tests/browser && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --silent)
fi
