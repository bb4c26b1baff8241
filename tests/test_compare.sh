#!/bin/bash
# splitsum compare: table and JSON output, identical inputs, shape mismatches, usage errors;
# and splitsum convert's --quiet, on the way to compare's inputs. Input: the built-in sky, plus
# a real map when the shared data is there.
set -u
: "${SPLITSUM:?}" "${SS_TEST_TMP:?}"
real="${SS_SHARED_DATA:-}/env/rgbe/pmndrs_studio_512.hdr"
[ -f "$real" ] || { echo "note: $real absent: built-in sky only"; real=; }
dir="$SS_TEST_TMP/compare"
rm -rf "$dir"; mkdir -p "$dir"
fail=0
check() { if ! eval "$1"; then echo "FAIL: $2"; fail=1; fi; }

# convert --quiet prints nothing and still writes; without it, one summary line
"$SPLITSUM" convert builtin:sky -o "$dir/quiet.ktx2" --size 16 --pixel rgba32f --quiet >"$dir/quiet.txt" 2>&1; rc=$?
check "[ $rc -eq 0 ] && [ -s '$dir/quiet.ktx2' ]" "convert --quiet exits 0 and writes its output (got $rc)"
check "[ ! -s '$dir/quiet.txt' ]" "convert --quiet prints nothing: $(cat "$dir/quiet.txt")"
out=$("$SPLITSUM" convert builtin:sky -o "$dir/loud.ktx2" --size 16); rc=$?
check "[ $rc -eq 0 ] && printf '%s' \"\$out\" | grep -q '16 x 16 faces, 5 levels'" "without --quiet, convert prints its summary: $out"

compares() { # $1 = input
    local map=$1 out rows nonzero json err rc
    "$SPLITSUM" convert "$map" -o "$dir/f32.ktx2" --size 32 --pixel rgba32f --quiet || { echo "FAIL: $map: convert"; fail=1; return; }
    "$SPLITSUM" convert "$map" -o "$dir/f16.ktx2" --size 32 --pixel rgba16f --quiet || { echo "FAIL: $map: convert"; fail=1; return; }
    "$SPLITSUM" convert "$map" -o "$dir/small.ktx2" --size 16 --pixel rgba32f --quiet || { echo "FAIL: $map: convert"; fail=1; return; }

    # identical: every rel_l1 is exactly 0, seam exactly 1 on the 32-wide level
    out=$("$SPLITSUM" compare "$dir/f32.ktx2" "$dir/f32.ktx2"); rc=$?
    check "[ $rc -eq 0 ]" "$map: identical compare exits 0 (got $rc)"
    rows=$(printf '%s\n' "$out" | awk '$1 ~ /^[0-9]+$/' | wc -l)
    check "[ $rows -eq 6 ]" "$map: one table row per level (6 levels for 32), got $rows"
    nonzero=$(printf '%s\n' "$out" | awk '$1 ~ /^[0-9]+$/ && $4 != "0.000e+00"' | wc -l)
    check "[ $nonzero -eq 0 ]" "$map: identical files give rel_l1 = 0 on every level"
    check "printf '%s\n' \"\$out\" | awk '\$1 == 0 && \$10 == \"1.00\"' | grep -q ." "$map: seam of identical level 0 is 1.00"

    # half vs float: small but nonzero error; JSON well-formed with the documented keys
    json=$("$SPLITSUM" compare "$dir/f16.ktx2" "$dir/f32.ktx2" --json); rc=$?
    check "[ $rc -eq 0 ]" "$map: json compare exits 0 (got $rc)"
    if command -v python3 >/dev/null 2>&1; then
        printf '%s' "$json" | python3 -c '
import json, sys
d = json.load(sys.stdin)
assert d["size"] == 32 and d["levels"] == 6 and len(d["results"]) == 6, "shape"
for r in d["results"]:
    for k in ("level", "width", "roughness", "rel_l1", "rel_l1_rgb", "rmse", "max_abs", "max_rel", "mean", "mean_ref",
              "energy", "energy_ref", "seam", "edge", "edge_ref"):
        assert k in r, k
    assert 0 < r["rel_l1"] < 1e-3, ("half rounding", r["rel_l1"])
    assert abs(r["energy_ref"] - r["energy"]) < 1e-3
assert d["results"][0]["seam"]["face"] in ("+X", "-X", "+Y", "-Y", "+Z", "-Z")
assert d["results"][1]["seam"] is None  # 16 wide: undefined
' || { echo "FAIL: $map: JSON output"; fail=1; }
    else
        check "printf '%s' \"\$json\" | grep -q '\"results\"'" "$map: JSON has results"
    fi
    out=$("$SPLITSUM" compare "$dir/f16.ktx2" "$dir/f32.ktx2" --channels); rc=$?
    check "[ $rc -eq 0 ] && printf '%s' \"\$out\" | grep -q rel_l1_B" "$map: --channels adds per-channel columns"

    # shape mismatch: clear error, exit 1
    err=$("$SPLITSUM" compare "$dir/f32.ktx2" "$dir/small.ktx2" 2>&1 >/dev/null); rc=$?
    check "[ $rc -eq 1 ]" "$map: size mismatch exits 1 (got $rc)"
    check "printf '%s' \"\$err\" | grep -q 'same size and level count'" "$map: size mismatch message: $err"
}
compares builtin:sky
[ -n "$real" ] && compares "$real"

# usage errors: exit 2; unreadable file: exit 1
"$SPLITSUM" compare "$dir/f32.ktx2" >/dev/null 2>&1; rc=$?
check "[ $rc -eq 2 ]" "one argument exits 2 (got $rc)"
"$SPLITSUM" compare "$dir/f32.ktx2" "$dir/f32.ktx2" --bogus >/dev/null 2>&1; rc=$?
check "[ $rc -eq 2 ]" "unknown option exits 2 (got $rc)"
"$SPLITSUM" compare "$dir/f32.ktx2" "$dir/absent.ktx2" >/dev/null 2>&1; rc=$?
check "[ $rc -eq 1 ]" "missing file exits 1 (got $rc)"

[ $fail -eq 0 ] && echo "test_compare: ok"
exit $fail
