#!/bin/bash
# splitsum lut / sh from the command line: every output format is written and is what it
# claims (KTX2 identifier and metadata key, EXR / PNG magic, a .h that a C compiler accepts,
# JSON that parses), option errors exit 2.
set -u
: "${SPLITSUM:?}" "${SS_TEST_TMP:?}"
t="$SS_TEST_TMP/test_lut_sh_cli"
rm -rf "$t"; mkdir -p "$t"
fail=0
check() { if ! eval "$1"; then echo "FAIL: $1"; fail=1; fi; }

"$SPLITSUM" lut -o "$t/a.ktx2" --size 16 2> /dev/null;                       check "[ $? -eq 0 ]"
check "grep -aq 'splitsum.lut' '$t/a.ktx2' && grep -aq '\"multiscatter\"' '$t/a.ktx2'"
check "head -c 12 '$t/a.ktx2' | od -An -c | grep -q 'K   T   X'"
"$SPLITSUM" lut -o "$t/b.ktx2" --size 16 --layout hdrp --channels ggx,charlie --pixel rgba32f 2> /dev/null
check "[ $? -eq 0 ] && grep -aq 'sqrt(n.v)' '$t/b.ktx2' && grep -aq 'disney-0.5' '$t/b.ktx2'"
"$SPLITSUM" lut -o "$t/c.exr" --size 16 --layout karis 2> /dev/null;         check "[ $? -eq 0 ]"
check "[ \"\$(head -c 4 '$t/c.exr' | od -An -tx1 | tr -d ' ')\" = 762f3101 ]"
"$SPLITSUM" lut -o "$t/d.png" --size 16 2> /dev/null;                        check "[ $? -eq 0 ]"
check "head -c 8 '$t/d.png' | od -An -c | grep -q 'P   N   G'"
"$SPLITSUM" lut -o "$t/e.h" --size 8 --name my_dfg --channels ggx,disney,charlie --layout karis 2> /dev/null
check "[ $? -eq 0 ] && grep -q 'static const uint16_t my_dfg\[256\]' '$t/e.h'"
"$SPLITSUM" lut -o "$t/f.h" --size 8 --pixel rgba32f 2> /dev/null
check "[ $? -eq 0 ] && grep -q 'static const float splitsum_dfg\[128\]' '$t/f.h'"
CC=$(command -v cc || command -v gcc || command -v clang || true)
if [ -n "$CC" ]; then
    printf '#include "e.h"\n#include "f.h"\nint main(void) { return my_dfg[0] == 0 && splitsum_dfg[0] < 0; }\n' > "$t/use.c"
    check "'$CC' -std=c11 -Wall -Werror -fsyntax-only -I'$t' '$t/use.c'"
fi
"$SPLITSUM" lut -o "$t/x.ktx2" --layout bogus > /dev/null 2>&1;              check "[ $? -eq 2 ]"
"$SPLITSUM" lut -o "$t/x.ktx2" --channels ggx,disney,charlie --pixel rg16f > /dev/null 2>&1; check "[ $? -eq 2 ]"
"$SPLITSUM" lut --size 8 > /dev/null 2>&1;                                   check "[ $? -eq 2 ]"
check "[ ! -e '$t/x.ktx2' ]"

# sh on the built-in sky via bake's source is not reachable from the CLI; use a shared map
map="${SS_SHARED_DATA:-}/env/rgbe/pmndrs_studio_512.hdr"
if [ -f "$map" ]; then
    "$SPLITSUM" sh "$map" --window auto -o "$t/sh.json";                     check "[ $? -eq 0 ]"
    if command -v python3 > /dev/null; then
        check "python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d[\"bands\"]==3 and len(d[\"coefficients\"])==9' '$t/sh.json'"
    fi
    "$SPLITSUM" sh "$map" --bands 4 --format c --radiance > "$t/sh.h";       check "[ $? -eq 0 ]"
    check "grep -q 'splitsum_sh\[16\]\[3\]' '$t/sh.h'"
    [ -n "$CC" ] && check "printf '#include \"sh.h\"\nint main(void) { return splitsum_sh[0][0] < 0; }\n' > '$t/sh_use.c' && '$CC' -std=c11 -Wall -Werror -fsyntax-only -I'$t' '$t/sh_use.c'"
    "$SPLITSUM" sh "$map" --format txt | grep -c '^[0-9]' > "$t/n.txt";      check "[ \"\$(cat '$t/n.txt')\" = 9 ]"
    "$SPLITSUM" sh "$map" --bands 9 > /dev/null 2>&1;                        check "[ $? -eq 2 ]"
else
    echo "note: $map absent, sh checks skipped"
fi
"$SPLITSUM" sh /nonexistent.hdr > /dev/null 2>&1;                            check "[ $? -eq 1 ]"
[ $fail -eq 0 ] && echo "test_lut_sh_cli: ok"
exit $fail
