#!/usr/bin/env bash
# Builds the browser demo's wasm package into web/pkg with wasm-pack (feature viewer), installing
# only what is missing. See web/pkg.sh.
set -euo pipefail
exec bash "$(dirname "$0")/pkg.sh" viewer
