#!/usr/bin/env bash
# Builds the wasm package (web/build.sh) and serves the demo on http://127.0.0.1:PORT/
# (default 8080). Everything is served from this repository: no CDN, no network fetch.
#   web/demo.sh [PORT]
set -euo pipefail
cd "$(dirname "$0")/.."
port="${1:-8080}"
bash web/build.sh
command -v python3 >/dev/null || { echo "python3 is needed to serve the page" >&2; exit 1; }
echo "graspik demo: http://127.0.0.1:${port}/   (Ctrl-C to stop)"
exec python3 -m http.server "$port" --bind 127.0.0.1
