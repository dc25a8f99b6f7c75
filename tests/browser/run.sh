#!/usr/bin/env bash
# Headless Chromium tests of the demo page, WebGL2 and WebGPU (both through SwiftShader).
# Installs what is missing (chromium, node/npm, playwright-core without any browser download),
# builds the wasm package (web/build.sh) and runs demo.test.mjs, which serves the repository
# root itself. Screenshots and measurements: target/browser-test/.
#   tests/browser/run.sh [--backend webgl|webgpu|both]
set -euo pipefail
cd "$(dirname "$0")/../.."
sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
updated=""
need() { [ -n "$updated" ] || { $sudo apt-get update; updated=1; }; $sudo apt-get install -y "$@"; }
command -v chromium >/dev/null || need chromium
command -v node >/dev/null && command -v npm >/dev/null || need nodejs npm
command -v python3 >/dev/null || need python3
bash web/build.sh
if [ ! -d tests/browser/node_modules/playwright-core ]; then
  (cd tests/browser && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund)
fi
CHROMIUM="$(command -v chromium)" node tests/browser/demo.test.mjs "$@"
