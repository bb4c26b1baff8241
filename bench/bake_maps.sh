#!/bin/bash
# Bakes the lookup benchmarks' maps at 256 (so that the mirror reads the source's own detail; at
# the source's face size where that is smaller) into OUT_DIR/<map>/ and prints the map names, the
# built-in sky first, then each of ../shared/data's maps that is present. A bake already there is
# kept.   bench/bake_maps.sh BUILD_DIR OUT_DIR
set -euo pipefail
build=$1
out=$2
data="$(dirname "$0")/../../shared/data/env/piz_half"
mkdir -p "$out"
maps=(builtin)
for m in blender_sunrise_1k blender_studio_1k blender_forest_1k pmndrs_studio_512; do
  [ -f "$data/$m.exr" ] && maps+=("$m")
done
[ ${#maps[@]} -gt 1 ] || echo "note: $data not found, the built-in sky only" >&2
for m in "${maps[@]}"; do
  src=builtin:sky
  [ "$m" = builtin ] || src="$data/$m.exr"
  [ -f "$out/$m/manifest.json" ] && { echo "$m"; continue; }
  # 256, or the source's own face size when it is smaller (pmndrs_studio_512: 128)
  "$build/splitsum" bake "$src" -o "$out/$m" --size 256 --quiet > /dev/null 2>&1 ||
    "$build/splitsum" bake "$src" -o "$out/$m" --size 128 --quiet > /dev/null
  echo "$m"
done
