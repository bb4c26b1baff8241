#!/usr/bin/env bash
# Installs the Debian 12 packages splitsum needs to build and test. As root it runs apt-get;
# otherwise it prints the apt-get line and fails, so nothing half-configured follows.
set -euo pipefail
# mesa-vulkan-drivers (lavapipe), libvulkan-dev, libvulkan-volk-dev: the Vulkan backend and its tests
# (docs/gpu.md); CI has no GPU, lavapipe runs the shaders on the CPU. vulkan-validationlayers:
# test_gpu_validation checks the library's Vulkan use and synchronisation. python3-numpy,
# python3-pytest: the Python module's tests; chromium: the engines' own renders of our bakes
# (test_engines); libfilament-tools: cmgen, to compare the Filament target with.
pkgs=(build-essential cmake pkg-config clang libclang-rt-dev libstb-dev libopenexr-dev libpng-dev libzstd-dev nodejs npm valgrind glslang-tools
      mesa-vulkan-drivers libvulkan-dev libvulkan-volk-dev vulkan-validationlayers
      python3-numpy python3-pytest chromium libfilament-tools)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# The machine may ship its own node/npm outside Debian's packages: accept those.
if command -v node >/dev/null && command -v npm >/dev/null; then
  keep=(); for p in "${missing[@]}"; do [[ $p == nodejs || $p == npm ]] || keep+=("$p"); done
  missing=("${keep[@]+"${keep[@]}"}")
fi
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -ne 0 ]; then
  echo "splitsum needs these Debian packages: ${missing[*]}" >&2
  echo "run: sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
echo "installing: ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
