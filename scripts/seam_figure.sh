#!/bin/bash
# The seed's seam, before and after: blender_sunrise prefiltered to a 128 cube with HDRP's
# configuration (--preset hdrp) and with splitsum's default, face +X of level 2 magnified, and
# the seam score (docs/metrics.md) of each against the exact reference of its own configuration.
#
#   scripts/seam_figure.sh [BUILD_DIR] [OUT_DIR]     (defaults: build, docs/figures)
#
# Needs /work/shared/data (SS_SHARED_DATA). About a minute on 2 cores: two exact references.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
figs=${2:-$here/docs/figures}
data=${SS_SHARED_DATA:-$here/../shared/data}
src="$data/env/piz_half/blender_sunrise_1k.exr"
ss="$build/splitsum"
[ -x "$ss" ] || { echo "seam_figure: $ss not built" >&2; exit 1; }
[ -f "$src" ] || { echo "seam_figure: $src not found (set SS_SHARED_DATA)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$figs"

# HDRP's configuration and its exact reference (hdrp mapping, 7 levels, D V n.l weight)
"$ss" prefilter "$src" --preset hdrp --size 128 -o "$tmp/hdrp.ktx2" --quiet
"$ss" reference "$src" --size 128 --mapping hdrp --levels 7 --weight hdrp -o "$tmp/hdrp_ref.ktx2" --quiet
# splitsum's default and its exact reference
"$ss" prefilter "$src" --size 128 -o "$tmp/default.ktx2" --quiet
"$ss" reference "$src" --size 128 -o "$tmp/default_ref.ktx2" --quiet

# the figures, and the full compare tables (temporary paths replaced by the file names)
scores="$figs/seam_scores.txt"
: > "$scores.tmp"
for v in hdrp default; do
    "$ss" preview "$tmp/$v.ktx2" --face +x --level 2 --zoom 8 -o "$figs/seam_${v}_px_l2.png" > /dev/null
    echo "== $v: blender_sunrise_1k.exr, 128 cube, against its exact reference (splitsum compare)" >> "$scores.tmp"
    "$ss" compare "$tmp/$v.ktx2" "$tmp/${v}_ref.ktx2" | sed "s|$tmp/||g" >> "$scores.tmp"
    "$ss" compare "$tmp/$v.ktx2" "$tmp/${v}_ref.ktx2" --json > "$tmp/$v.json"
    seam=$(python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))["results"][2]; s=r["seam"]; print("%.2f (%s), +X %.2f, -X %.2f" % (s["score"], s["face"], s["faces"]["+X"], s["faces"]["-X"]))' "$tmp/$v.json" 2>/dev/null || echo "?")
    echo "$v: level 2 seam score $seam"
done
mv "$scores.tmp" "$scores"
cat "$scores"
