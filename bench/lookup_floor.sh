#!/bin/bash
# The floor under every 1-tap lookup on the lookup benchmark's maps (bench_lookup_floor.c): bakes
# them as bench/lookup_side_by_side.sh does, renders metal and sheen with every lookup at 1024 +
# 1024 samples (the same seed, so the same truth as that script's runs), and fits the floor to
# each map alone, to all of them, to all the others, and to all of them keeping the mean.
#   bench/lookup_floor.sh [BUILD_DIR] [OUT_DIR]     (BINS=128 BIAS=4 SAMPLES=1024 SIZE=384)
set -euo pipefail
build=${1:-build}
out=${2:-lookup_bench}
mapfile -t maps < <("$(dirname "$0")/bake_maps.sh" "$build" "$out")
dirs=()
for m in "${maps[@]}"; do dirs+=("$out/$m"); done
"$build/bench_lookup_floor" "${dirs[@]}" --bins "${BINS:-128}" --bias "${BIAS:-4}" --samples "${SAMPLES:-1024}" \
  --size "${SIZE:-384}"
