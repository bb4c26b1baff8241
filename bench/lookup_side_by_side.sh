#!/bin/bash
# Every lookup side by side on every map (the fitted one with 1, 2 and 4 taps): bakes each map at 256 (so that the mirror reads the
# source's own detail; at the source's face size where that is smaller), renders the spheres with all five lookups against one ground truth, and
# prints the markdown tables of docs/render.md (rel_l1 / rel_mean per sphere), plus the
# dielectric with the L2 SH and with the Lambert cube, and every lookup again with the low-band
# correction (--low-band); then, per map and roughness, each fitted
# variant's rel_l1 as a multiple of the best peer lookup's on the same sphere (metal: the best of
# karis, filament, frostbite, hdrp; sheen: the better of the R and n lookups).
#   bench/lookup_side_by_side.sh [BUILD_DIR] [OUT_DIR]     (SAMPLES=1024 SIZE=384 by default)
set -euo pipefail
build=${1:-build}
out=${2:-lookup_bench}
samples=${SAMPLES:-1024}
size=${SIZE:-384}
cli="$build/splitsum"
mapfile -t maps < <("$(dirname "$0")/bake_maps.sh" "$build" "$out")
for m in "${maps[@]}"; do
  "$cli" render "$out/$m" -o "$out/$m.png" --json "$out/$m.json" --size "$size" --samples "$samples" \
    --lookup karis,filament,frostbite,hdrp,fitted > "$out/$m.txt"
  "$cli" render "$out/$m" -o "$out/${m}_n.png" --json "$out/${m}_n.json" --size "$size" --samples "$samples" \
    --materials sheen --sheen-at-normal > /dev/null
  "$cli" render "$out/$m" -o "$out/${m}_2tap.png" --json "$out/${m}_2tap.json" --size "$size" --samples "$samples" \
    --materials metal,sheen --lookup fitted --taps 2 > /dev/null
  "$cli" render "$out/$m" -o "$out/${m}_4tap.png" --json "$out/${m}_4tap.json" --size "$size" --samples "$samples" \
    --materials metal --lookup fitted --taps 4 > /dev/null
  "$cli" render "$out/$m" -o "$out/${m}_cube.png" --json "$out/${m}_cube.json" --size "$size" --samples "$samples" \
    --materials dielectric --diffuse cube > /dev/null
  # the low-band correction on every lookup, then on the fitted 2 and 4 taps
  "$cli" render "$out/$m" -o "$out/${m}_lb.png" --json "$out/${m}_lb.json" --size "$size" --samples "$samples" \
    --materials metal,sheen --lookup karis,filament,frostbite,hdrp,fitted --low-band > /dev/null
  "$cli" render "$out/$m" -o "$out/${m}_lb2.png" --json "$out/${m}_lb2.json" --size "$size" --samples "$samples" \
    --materials metal,sheen --lookup fitted --taps 2 --low-band > /dev/null
  "$cli" render "$out/$m" -o "$out/${m}_lb4.png" --json "$out/${m}_lb4.json" --size "$size" --samples "$samples" \
    --materials metal --lookup fitted --taps 4 --low-band > /dev/null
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
    four = ("fitted, 4 taps", json.load(open(f"{out}/{m}_4tap.json"))["spheres"])
    for mat in ("metal", "sheen"):
        rows = list(looks) + [two, four]
        if mat == "sheen":
            rows = [("R (karis)", looks[0][1]), ("n", json.load(open(f"{out}/{m}_n.json"))["spheres"])] + \
                   [l for l in looks if l[0] == "fitted"] + [two]
        for name, sp in rows:
            cells = [s for s in sp if s["material"] == mat]
            print(f"| {mat} | {name} | " + " | ".join(f"{s['rel_l1']:.3f} / {s['rel_mean']:+.3f}" for s in cells) + " |")
    lbd = json.load(open(f"{out}/{m}_lb.json"))
    lb = [(f"{lbd['lookup']} + low band", lbd["spheres"])] + [(f"{l['name']} + low band", l["spheres"]) for l in lbd.get("lookups", [])]
    lb += [("fitted, 2 taps + low band", json.load(open(f"{out}/{m}_lb2.json"))["spheres"])]
    lb4 = ("fitted, 4 taps + low band", json.load(open(f"{out}/{m}_lb4.json"))["spheres"])
    for mat in ("metal", "sheen"):
        rows = lb + [lb4] if mat == "metal" else [("R (karis) + low band", lb[0][1])] + [l for l in lb if l[0].startswith("fitted")]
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
print("\n### rel_l1 / the best peer's rel_l1 on the same sphere (targets: metal 1 tap <= 0.7 at r >= 0.4, 4 taps <= 0.5; sheen <= 0.5)\n")
print("| map | material | lookup | r = 0.2 | r = 0.4 | r = 0.6 | r = 0.8 | r = 1.0 |")
print("|---|---|---|---|---|---|---|---|")
for m in maps:
    d = json.load(open(f"{out}/{m}.json"))
    looks = dict([(d["lookup"], d["spheres"])] + [(l["name"], l["spheres"]) for l in d.get("lookups", [])])
    two = json.load(open(f"{out}/{m}_2tap.json"))["spheres"]
    four = json.load(open(f"{out}/{m}_4tap.json"))["spheres"]
    nrm = json.load(open(f"{out}/{m}_n.json"))["spheres"]
    def by_r(sp, mat):
        return {round(s["roughness"], 1): s for s in sp if s["material"] == mat}
    rs = [0.2, 0.4, 0.6, 0.8, 1.0]
    peers = [by_r(looks[k], "metal") for k in ("karis", "filament", "frostbite", "hdrp")]
    lbd = json.load(open(f"{out}/{m}_lb.json"))
    lbl = dict([(lbd["lookup"], lbd["spheres"])] + [(l["name"], l["spheres"]) for l in lbd.get("lookups", [])])
    lb2 = json.load(open(f"{out}/{m}_lb2.json"))["spheres"]
    lb4 = json.load(open(f"{out}/{m}_lb4.json"))["spheres"]
    for name, sp in (("fitted, 1 tap", looks["fitted"]), ("fitted, 2 taps", two), ("fitted, 4 taps", four),
                     ("karis + low band", lbl["karis"]), ("fitted, 1 tap + low band", lbl["fitted"]),
                     ("fitted, 2 taps + low band", lb2), ("fitted, 4 taps + low band", lb4)):
        c = by_r(sp, "metal")
        print(f"| {m} | metal | {name} | " + " | ".join(
            f"{c[r]['rel_l1'] / min(p[r]['rel_l1'] for p in peers):.2f} ({c[r]['rel_mean']:+.3f})" for r in rs) + " |")
    speers = [by_r(looks["karis"], "sheen"), by_r(nrm, "sheen")]
    for name, sp in (("fitted, 1 tap", looks["fitted"]), ("fitted, 2 taps", two), ("R + low band", lbl["karis"]),
                     ("fitted, 1 tap + low band", lbl["fitted"]), ("fitted, 2 taps + low band", lb2)):
        c = by_r(sp, "sheen")
        print(f"| {m} | sheen | {name} | " + " | ".join(
            f"{c[r]['rel_l1'] / min(p[r]['rel_l1'] for p in speers):.2f} ({c[r]['rel_mean']:+.3f})" for r in rs) + " |")
PY
