#!/usr/bin/env bash
# Installs the Debian 12 packages splitsum needs to build and test. As root it runs apt-get;
# otherwise it prints the apt-get line and fails, so nothing half-configured follows.
set -euo pipefail
pkgs=(build-essential cmake pkg-config clang libclang-rt-dev libstb-dev libopenexr-dev libpng-dev libzstd-dev nodejs npm valgrind glslang-tools python3-numpy python3-pytest chromium libfilament-tools)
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
