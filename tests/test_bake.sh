#!/bin/bash
# splitsum bake of the built-in sky at a small size: exits 0, writes every file the manifest
# names (and nothing is missing from the manifest), manifest.json and sh.json parse, the KTX2
# files carry their metadata, and a second run over an existing folder succeeds.
set -u
: "${SPLITSUM:?}" "${SS_TEST_TMP:?}"
out="$SS_TEST_TMP/test_bake"
rm -rf "$out"
fail=0
check() { if ! eval "$1"; then echo "FAIL: $1"; fail=1; fi; }

"$SPLITSUM" bake -o "$out" --size 16 --lut-size 16 --threads 2 2> "$out.log"
rc=$?
check "[ $rc -eq 0 ]"
[ $rc -eq 0 ] || cat "$out.log"
check "grep -q 'bake: done' '$out.log'"   # one line per phase when stderr is not a terminal

if command -v python3 > /dev/null; then
    check "python3 -m json.tool '$out/manifest.json' > /dev/null"
    check "python3 -m json.tool '$out/sh.json' > /dev/null"
    files=$(python3 -c 'import json,sys; print("\n".join(f["file"] for f in json.load(open(sys.argv[1]))["files"]))' "$out/manifest.json")
elif command -v node > /dev/null; then
    check "node -e 'JSON.parse(require(\"fs\").readFileSync(process.argv[1]))' '$out/manifest.json'"
    files=$(node -e 'for (const f of JSON.parse(require("fs").readFileSync(process.argv[1])).files) console.log(f.file)' "$out/manifest.json")
else
    echo "test_bake: neither python3 nor node to parse JSON; skipped"
    exit 77
fi
for f in ggx.ktx2 charlie.ktx2 lambert.ktx2 sh.json dfg.ktx2 dfg.exr lookup.ktx2 lookup2.ktx2 lookup4.ktx2 lookup.h lookup_lb.ktx2 lookup_lb2.ktx2 lookup_lb4.ktx2 low_band.ktx2 low_band.json ggx_high.ktx2 charlie_high.ktx2 lambert_high.ktx2 lookup_lb_lambert.ktx2 preview_ggx.png preview_source.png; do
    check "echo '$files' | grep -qx '$f'"
done
for f in $files; do
    check "[ -s '$out/$f' ]"
done
# real formats: KTX2 identifier, PNG and EXR magic, the metadata keys
check "head -c 12 '$out/ggx.ktx2' | od -An -c | grep -q 'K   T   X'"
check "grep -aq 'splitsum.levels' '$out/charlie.ktx2'"
check "grep -aq '\"lobe\": \"charlie\"' '$out/charlie.ktx2'"
check "grep -aq '\"lobe\": \"lambert\"' '$out/lambert.ktx2'"
check "grep -aq 'splitsum.lut' '$out/dfg.ktx2'"
check "grep -aq 'splitsum.lookup' '$out/lookup.ktx2' && grep -aq '\"t_charlie\"' '$out/lookup.ktx2'"
check "grep -aq '\"taps\": 2' '$out/lookup2.ktx2' && grep -aq '\"w_charlie\"' '$out/lookup2.ktx2'"
check "grep -aq '\"taps\": 4' '$out/lookup4.ktx2' && grep -aq '\"w3\"' '$out/lookup4.ktx2'"
# the C header compiles and holds the table: 32 x 32 x 4 floats
if command -v cc > /dev/null; then
    printf '#include "%s"\nint main(void) { return sizeof splitsum_lookup == 32 * 32 * 4 * sizeof(float) && sizeof splitsum_lookup_2tap == 3 * sizeof splitsum_lookup && sizeof splitsum_lookup_4tap == 3 * sizeof splitsum_lookup && sizeof splitsum_lookup_lb == sizeof splitsum_lookup && sizeof splitsum_lookup_lb_2tap == sizeof splitsum_lookup_2tap && sizeof splitsum_lookup_lb_4tap == sizeof splitsum_lookup_4tap && splitsum_lookup_SIZE == 32 ? 0 : 1; }\n' \
        "$out/lookup.h" > "$out.lk.c"
    check "cc -std=c11 -Wall -Werror -o '$out.lk' '$out.lk.c' && '$out.lk'"
fi
check "[ \"\$(head -c 4 '$out/dfg.exr' | od -An -tx1 | tr -d ' ')\" = 762f3101 ]"
check "head -c 8 '$out/preview_ggx.png' | od -An -c | grep -q 'P   N   G'"
check "grep -q '\"face_order\": \"+X,-X,+Y,-Y,+Z,-Z\"' '$out/manifest.json'"
check "grep -q '\"orientation\": \"rd\"' '$out/manifest.json'"
# again into the existing folder, quietly: no output at all
"$SPLITSUM" bake -o "$out" --size 16 --lut-size 16 --quiet > "$out.q" 2>&1
check "[ $? -eq 0 ] && [ ! -s '$out.q' ]"
# several probes in one call: DIR/<name>/ each, the same files as a bake of each alone
"$SPLITSUM" convert builtin:sky --size 32 -o "$out.pa.ktx2" --quiet && "$SPLITSUM" convert builtin:sky --size 64 -o "$out.pb.dds" --quiet
check "[ $? -eq 0 ]"
"$SPLITSUM" bake "$out.pa.ktx2" "$out.pb.dds" -o "$out.multi" --size 16 --lut-size 16 --quiet
check "[ $? -eq 0 ]"
for p in pa pb; do
    ext=ktx2; [ $p = pb ] && ext=dds
    "$SPLITSUM" bake "$out.$p.$ext" -o "$out.solo_$p" --size 16 --lut-size 16 --quiet
    for f in ggx.ktx2 charlie.ktx2 lambert.ktx2 sh.json; do
        check "cmp -s '$out.multi/test_bake.$p/$f' '$out.solo_$p/$f'"
    done
done
# two inputs of one name: refused before anything is written; a bad second input fails the
# call and leaves the first probe complete
"$SPLITSUM" bake "$out.pa.ktx2" "$out.pa.ktx2" -o "$out.dup" --size 16 --quiet > /dev/null 2>&1
check "[ $? -eq 2 ] && [ ! -e '$out.dup' ]"
printf 'not an image' > "$out.bad.hdr"
"$SPLITSUM" bake "$out.pa.ktx2" "$out.bad.hdr" -o "$out.part" --size 16 --lut-size 16 --quiet > /dev/null 2> "$out.part.err"
check "[ $? -eq 1 ] && [ -s '$out.part/test_bake.pa/manifest.json' ] && [ ! -e '$out.part/test_bake.bad' ]"
check "grep -q 'bad.hdr' '$out.part.err'"
# usage errors
"$SPLITSUM" bake --size 16 > /dev/null 2>&1
check "[ $? -eq 2 ]"
"$SPLITSUM" bake -o "$out" --size 16 --charlie-size 32 > /dev/null 2>&1
check "[ $? -eq 2 ]"
[ $fail -eq 0 ] && echo "test_bake: ok"
exit $fail
