#!/bin/bash
# splitsum render on the built-in sky at a small size, from the environment and from a bake:
# the PNG (three panels) and the JSON exist, every error is finite, the metal mirror sphere
# matches its ground truth closely while the rough spheres do not (the errors are measured, not
# all zero), a white furnace gives no bias (also at r = 1, with the bake's end-point FGD table), output is identical for 1 and 2 threads, and bad
# inputs fail with exit != 0 and leave no output file. Several lookups give one strip each over
# one truth, the first one's spheres those of a run with it alone.
set -u
: "${SPLITSUM:?}" "${SS_TEST_TMP:?}"
out="$SS_TEST_TMP/test_render"
rm -rf "$out"
mkdir -p "$out"
fail=0
check() { if ! eval "$1"; then echo "FAIL: $1"; fail=1; fi; }
command -v python3 > /dev/null || { echo "test_render: python3 needed to read the JSON; skipped"; exit 77; }
size=96 samples=64 env=32 lut=32
[ "${SS_SANITIZED:-0}" = 1 ] && size=48 samples=16 env=16 lut=16

"$SPLITSUM" render builtin:sky --env-size $env --lut-size $lut -o "$out/a.png" --json "$out/a.json" --size $size --samples $samples \
    --oracle-bins 16 --threads 1 > "$out/a.log" 2>&1
rc=$?
check "[ $rc -eq 0 ]"
[ $rc -eq 0 ] || cat "$out/a.log"
check "[ -s '$out/a.png' ] && head -c 8 '$out/a.png' | od -An -c | grep -q 'P   N   G'"
check "grep -q '^metal' '$out/a.log'"
# PNG width = 3 panels + 2 gaps of 4 pixels; height = 3 rows of cells
check "python3 -c 'import struct,sys; d=open(sys.argv[1],\"rb\").read(24); w,h=struct.unpack(\">II\",d[16:24]); c=$size//6; sys.exit(0 if (w,h)==(3*6*c+8,3*c) else 1)' '$out/a.png'"
cat > "$out/check.py" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))
s = d["spheres"]
assert len(s) == 18, len(s)
for e in s:
    for k in ("rel_l1", "rel_mean", "truth_noise"):
        assert math.isfinite(e[k]) and e[k] >= (-1.0 if k == "rel_mean" else 0.0), e
    assert e["pixels"] > 0, e
metal = [e for e in s if e["material"] == "metal"]
assert metal[0]["roughness"] == 0.0 and metal[0]["rel_l1"] < 0.02, metal[0]   # mirror: same lookup both sides
assert max(e["rel_l1"] for e in s) > 0.02, "every error near zero: the truth is not independent"
if sys.argv[2] == "sky":  # the split-sum's known loss on rough metal (lobe fetched around R)
    assert metal[-1]["rel_mean"] < -0.05, metal[-1]
else:                     # white furnace: split-sum and truth agree in the mean
    for e in s:
        if e["material"] != "sheen" or e["roughness"] > 0:
            assert abs(e["rel_mean"]) < 0.03 + 0.5 * e["truth_noise"], e  # heavy-tailed sheen noise at few samples
PY
check "python3 '$out/check.py' '$out/a.json' sky"
# the 1-tap floor (--oracle-bins): metal and sheen spheres, 16 bins each, never above karis
check "grep -q '^1-tap floor' '$out/a.log'"
check "python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); o=d[\"oracle\"]; k={(e[\"material\"],e[\"roughness\"]):e[\"rel_l1\"] for e in d[\"spheres\"]}; sys.exit(0 if o[\"bins\"]==16 and len(o[\"spheres\"])==12 and all(len(e[\"s\"])==16 and e[\"rel_l1\"]<=k[(e[\"material\"],e[\"roughness\"])]+1e-5 for e in o[\"spheres\"]) else 1)' '$out/a.json'"
for b in 0 129; do
  "$SPLITSUM" render builtin:sky -o "$out/bado$b.png" --oracle-bins $b > /dev/null 2>&1
  check "[ $? -eq 2 ] && [ ! -e '$out/bado$b.png' ]"
done

# bit-identical for another thread count
"$SPLITSUM" render builtin:sky --env-size $env --lut-size $lut -o "$out/b.png" --json "$out/b.json" --size $size --samples $samples \
    --oracle-bins 16 --threads 2 > /dev/null 2>&1
check "cmp -s '$out/a.png' '$out/b.png'"
check "diff <(grep -v seconds '$out/a.json') <(grep -v seconds '$out/b.json') > /dev/null"

# Filament's dominant direction removes most of the rough-metal loss (measured, docs/render.md)
"$SPLITSUM" render builtin:sky --env-size $env --lut-size $lut -o "$out/d.png" --json "$out/d.json" --size $size --samples $samples \
    --materials metal --dominant-direction > /dev/null 2>&1
check "python3 -c 'import json,sys; a=json.load(open(sys.argv[1]))[\"spheres\"][5]; d=json.load(open(sys.argv[2]))[\"spheres\"][5]; sys.exit(0 if abs(d[\"rel_mean\"]) < 0.5 * abs(a[\"rel_mean\"]) else 1)' '$out/a.json' '$out/d.json'"

# several lookups: one strip each, one truth; the first lookup's "spheres" are those of a run with
# that lookup alone; the fitted lookup and the Lambert cube render
"$SPLITSUM" render builtin:sky --env-size $env --lut-size $lut -o "$out/l.png" --json "$out/l.json" --size $size --samples $samples \
    --lookup karis,fitted,hdrp --diffuse cube > "$out/l.log" 2>&1
check "[ $? -eq 0 ] && grep -q '^lookup: fitted' '$out/l.log'"
check "python3 -c 'import struct,sys; d=open(sys.argv[1],\"rb\").read(24); w,h=struct.unpack(\">II\",d[16:24]); c=$size//6; sys.exit(0 if (w,h)==(3*6*c+8,3*(3*c)+8) else 1)' '$out/l.png'"
check "python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if [l[\"name\"] for l in d[\"lookups\"]]==[\"fitted\",\"hdrp\"] and len(d[\"lookups\"][0][\"spheres\"])==18 and d[\"diffuse\"]==\"lambert cube\" else 1)' '$out/l.json'"
"$SPLITSUM" render builtin:sky --env-size $env --lut-size $lut -o "$out/k.png" --json "$out/k.json" --size $size --samples $samples \
    --diffuse cube > /dev/null 2>&1
check "python3 -c 'import json,sys; a=json.load(open(sys.argv[1]))[\"spheres\"]; b=json.load(open(sys.argv[2]))[\"spheres\"]; sys.exit(0 if a==b else 1)' '$out/k.json' '$out/l.json'"
"$SPLITSUM" render builtin:sky -o "$out/bad4.png" --lookup karis,nope > /dev/null 2>&1
check "[ $? -eq 2 ] && [ ! -e '$out/bad4.png' ]"
"$SPLITSUM" render builtin:sky -o "$out/bad5.png" --lookup fitted,fitted > /dev/null 2>&1
check "[ $? -eq 2 ] && [ ! -e '$out/bad5.png' ]"
"$SPLITSUM" render builtin:sky -o "$out/bad6.png" --lookup fitted --taps 3 > /dev/null 2>&1
check "[ $? -eq 2 ] && [ ! -e '$out/bad6.png' ]"
"$SPLITSUM" render builtin:sky -o "$out/bad7.png" --lookup fitted --dominant-direction > /dev/null 2>&1
check "[ $? -eq 2 ] && [ ! -e '$out/bad7.png' ]"
# the 2-tap variant: a different split-sum, the same truth
"$SPLITSUM" render builtin:sky --env-size $env --lut-size $lut -o "$out/t2.png" --json "$out/t2.json" --size $size --samples $samples \
    --lookup fitted --taps 2 > "$out/t2.log" 2>&1
check "[ $? -eq 0 ] && grep -q '^lookup: fitted, 2 taps' '$out/t2.log' && grep -q '\"taps\": 2' '$out/t2.json'"
check "python3 -c 'import json,sys; a=json.load(open(sys.argv[1]))[\"lookups\"][0][\"spheres\"]; b=json.load(open(sys.argv[2]))[\"spheres\"]; sys.exit(0 if a!=b and all(x[\"truth_noise\"]==y[\"truth_noise\"] for x,y in zip(a,b)) else 1)' '$out/l.json' '$out/t2.json'"
# the 4-tap variant (GGX): another split-sum, the same truth
"$SPLITSUM" render builtin:sky --env-size $env --lut-size $lut -o "$out/t4.png" --json "$out/t4.json" --size $size --samples $samples \
    --lookup fitted --taps 4 > "$out/t4.log" 2>&1
check "[ $? -eq 0 ] && grep -q '^lookup: fitted, 4 taps' '$out/t4.log' && grep -q '\"taps\": 4' '$out/t4.json'"
check "python3 -c 'import json,sys; a=json.load(open(sys.argv[1]))[\"spheres\"]; b=json.load(open(sys.argv[2]))[\"spheres\"]; sys.exit(0 if a!=b and all(x[\"truth_noise\"]==y[\"truth_noise\"] for x,y in zip(a,b)) else 1)' '$out/t2.json' '$out/t4.json'"

# a white furnace (constant radiance 1, written as a flat RGBE .hdr)
python3 - "$out/white.hdr" <<'PY'
import sys
w, h = 32, 16
with open(sys.argv[1], "wb") as f:
    f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (h, w))
    f.write(bytes([128, 128, 128, 129]) * (w * h))
PY
"$SPLITSUM" render "$out/white.hdr" --env-size 8 --lut-size $lut -o "$out/w.png" --json "$out/w.json" --size $size \
    --samples $samples --lookup fitted > /dev/null 2>&1
check "[ -s '$out/w.png' ] && python3 '$out/check.py' '$out/w.json' white"
# the bake's FGD table at its end points is exact at r = 1 too; a 16-texel table at texel centres
# (read at (n.v, r), as a shader does) clamps r = 1 to 31/32 and lights that sphere ~7 % bright
texels="endpoints centres"
[ -n "${SS_VALGRIND:-}" ] && texels=endpoints # one bake is enough for memcheck
for t in $texels; do
  "$SPLITSUM" bake "$out/white.hdr" -o "$out/w_$t" --lut-size 16 --lut-texel $t --quiet > /dev/null 2>&1
  "$SPLITSUM" render "$out/w_$t" -o "$out/w_$t.png" --json "$out/w_$t.json" --size 96 --samples 64 --materials metal > /dev/null 2>&1
  check "[ $? -eq 0 ]"
done
check "grep -q '\"i / (N - 1)\"' '$out/w_endpoints/manifest.json'"
check "python3 -c 'import json,sys; m=[e[\"rel_mean\"] for e in json.load(open(sys.argv[1]))[\"spheres\"]]; sys.exit(0 if max(map(abs, m)) < 0.02 else 1)' '$out/w_endpoints.json'"
if [ -z "${SS_VALGRIND:-}" ]; then
  check "! grep -q '\"i / (N - 1)\"' '$out/w_centres/manifest.json'"
  check "python3 -c 'import json,sys; m=[e[\"rel_mean\"] for e in json.load(open(sys.argv[1]))[\"spheres\"]]; sys.exit(0 if m[-1] > 0.04 else 1)' '$out/w_centres.json'"
fi
"$SPLITSUM" bake "$out/white.hdr" -o "$out/w_bad" --lut-texel middle > /dev/null 2>&1
check "[ $? -eq 2 ] && [ ! -e '$out/w_bad' ]"

# from a bake folder
"$SPLITSUM" bake -o "$out/bake" --size 16 --lut-size $lut --quiet > /dev/null 2>&1
"$SPLITSUM" render "$out/bake" -o "$out/c.png" --json "$out/c.json" --size 48 --samples 16 > "$out/c.log" 2>&1
rc=$?
check "[ $rc -eq 0 ] && [ -s '$out/c.png' ] && grep -q '\"spheres\"' '$out/c.json'"
[ $rc -eq 0 ] || cat "$out/c.log"

# bad inputs: nonzero exit, no output
"$SPLITSUM" render "$out/missing.hdr" -o "$out/bad.png" --json "$out/bad.json" > /dev/null 2>&1
check "[ $? -ne 0 ] && [ ! -e '$out/bad.png' ] && [ ! -e '$out/bad.json' ]"
mkdir -p "$out/brokenbake" && echo '{"files": []}' > "$out/brokenbake/manifest.json"
"$SPLITSUM" render "$out/brokenbake" -o "$out/bad2.png" > /dev/null 2>&1
check "[ $? -ne 0 ] && [ ! -e '$out/bad2.png' ]"
"$SPLITSUM" render builtin:sky -o "$out/bad3.png" --materials chrome > /dev/null 2>&1
check "[ $? -eq 2 ] && [ ! -e '$out/bad3.png' ]"
"$SPLITSUM" render builtin:sky > /dev/null 2>&1
check "[ $? -eq 2 ]"

exit $fail
