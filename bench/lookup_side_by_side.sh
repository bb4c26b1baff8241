#!/bin/bash
# Every lookup side by side on every map (the fitted one with 1 and 2 taps): bakes each map at 256 (so that the mirror reads the
# source's own detail; at the source's face size where that is smaller), renders the spheres with all five lookups against one ground truth, and
# prints the markdown tables of docs/render.md (rel_l1 / rel_mean per sphere), plus the
# dielectric with the L2 SH and with the Lambert cube.
#   bench/lookup_side_by_side.sh [BUILD_DIR] [OUT_DIR]     (SAMPLES=1024 SIZE=384 by default)
set -euo pipefail
build=${1:-build}
out=${2:-lookup_bench}
samples=${SAMPLES:-1024}
size=${SIZE:-384}
data="$(dirname "$0")/../../shared/data/env/piz_half"
cli="$build/splitsum"
mkdir -p "$out"
maps=(builtin)
for m in blender_sunrise_1k blender_studio_1k blender_forest_1k pmndrs_studio_512; do
  [ -f "$data/$m.exr" ] && maps+=("$m")
done
[ ${#maps[@]} -gt 1 ] || echo "note: $data not found, the built-in sky only" >&2
for m in "${maps[@]}"; do
  src=builtin:sky
  [ "$m" = builtin ] || src="$data/$m.exr"
  # 256, or the source's own face size when it is smaller (pmndrs_studio_512: 128)
  "$cli" bake "$src" -o "$out/$m" --size 256 --quiet > /dev/null 2>&1 || "$cli" bake "$src" -o "$out/$m" --size 128 --quiet > /dev/null
  "$cli" render "$out/$m" -o "$out/$m.png" --json "$out/$m.json" --size "$size" --samples "$samples" \
    --lookup karis,filament,frostbite,hdrp,fitted > "$out/$m.txt"
  "$cli" render "$out/$m" -o "$out/${m}_n.png" --json "$out/${m}_n.json" --size "$size" --samples "$samples" \
    --materials sheen --sheen-at-normal > /dev/null
  "$cli" render "$out/$m" -o "$out/${m}_2tap.png" --json "$out/${m}_2tap.json" --size "$size" --samples "$samples" \
    --materials metal,sheen --lookup fitted --taps 2 > /dev/null
  "$cli" render "$out/$m" -o "$out/${m}_cube.png" --json "$out/${m}_cube.json" --size "$size" --samples "$samples" \
    --materials dielectric --diffuse cube > /dev/null
done
python3 - "$out" "${maps[@]}" <<'PY'
import json, sys
out, maps = sys.argv[1], sys.argv[2:]
for m in maps:
    d = json.load(open(f"{out}/{m}.json"))
    looks = [(d["lookup"], d["spheres"])] + [(l["name"], l["spheres"]) for l in d.get("lookups", [])]
    print(f"\n### {m} (bake {d['ggx']['size']}, {d['samples']} + {d['samples']} samples, truth source: {d['truth_source']})\n")
    rs = sorted({s["roughness"] for s in d["spheres"]})
    print("| material | lookup | " + " | ".join(f"r = {r:.1f}" for r in rs) + " |")
    print("|---|---|" + "---|" * len(rs))
    two = ("fitted, 2 taps", json.load(open(f"{out}/{m}_2tap.json"))["spheres"])
    for mat in ("metal", "sheen"):
        rows = list(looks) + [two]
        if mat == "sheen":
            rows = [("R (karis)", looks[0][1]), ("n", json.load(open(f"{out}/{m}_n.json"))["spheres"])] + \
                   [l for l in looks if l[0] == "fitted"] + [two]
        for name, sp in rows:
            cells = [s for s in sp if s["material"] == mat]
            print(f"| {mat} | {name} | " + " | ".join(f"{s['rel_l1']:.3f} / {s['rel_mean']:+.3f}" for s in cells) + " |")
    sh = [s for s in looks[0][1] if s["material"] == "dielectric"]
    cube = [s for s in json.load(open(f"{out}/{m}_cube.json"))["spheres"] if s["material"] == "dielectric"]
    print("| dielectric | SH L2 | " + " | ".join(f"{s['rel_l1']:.3f} / {s['rel_mean']:+.3f}" for s in sh) + " |")
    print("| dielectric | Lambert cube | " + " | ".join(f"{s['rel_l1']:.3f} / {s['rel_mean']:+.3f}" for s in cube) + " |")
    print("| truth_noise | metal / sheen / dielectric | " + " | ".join(
        f"{a['truth_noise']:.3f} / {b['truth_noise']:.3f} / {c['truth_noise']:.3f}" for a, b, c in zip(
            [s for s in looks[0][1] if s['material'] == 'metal'], [s for s in looks[0][1] if s['material'] == 'sheen'],
            cube)) + " |")
PY
