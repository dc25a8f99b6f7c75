#!/usr/bin/env bash
# Native render test (feature `render`) on a software adapter: lavapipe (Vulkan), or llvmpipe
# GL with WGPU_BACKEND=gl. Installs mesa-vulkan-drivers + libvulkan1 when missing. Also runs
# nothing else: the GPU-free demo layer's tests run in plain `cargo test`.
# Images: target/render-test/*.ppm.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
if ! dpkg -s mesa-vulkan-drivers >/dev/null 2>&1 || ! dpkg -s libvulkan1 >/dev/null 2>&1; then
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update && $sudo apt-get install -y mesa-vulkan-drivers libvulkan1
fi

cargo test --features render --test render
