#!/bin/bash
# splitsum prefilter: outputs, metadata, presets and option order, usage and input errors with
# no partial output, thread-count independence of the file. Input: the built-in sky, plus a
# real map for the output checks when the shared data is there.
set -u
: "${SPLITSUM:?}" "${SS_TEST_TMP:?}"
map=builtin:sky
real="${SS_SHARED_DATA:-}/env/rgbe/pmndrs_studio_512.hdr"
[ -f "$real" ] || { echo "note: $real absent: built-in sky only"; real=; }
dir="$SS_TEST_TMP/prefilter_cli"
rm -rf "$dir"; mkdir -p "$dir"
fail=0
check() { if ! eval "$1"; then echo "FAIL: $2"; fail=1; fi; }

# summary, metadata, and the same file for 1 and 2 threads
outputs() { # $1 = input
    local out info rc
    out=$("$SPLITSUM" prefilter "$1" -o "$dir/a.ktx2" --size 32 --method brdf --samples 32 --threads 1); rc=$?
    check "[ $rc -eq 0 ]" "$1: brdf prefilter exits 0 (got $rc)"
    check "[ -s '$dir/a.ktx2' ]" "$1: output written"
    check "printf '%s' \"\$out\" | grep -q '6 levels of 32'" "$1: summary names 6 levels of 32: $out"
    info=$("$SPLITSUM" info "$dir/a.ktx2" 2>&1)
    check "printf '%s' \"\$info\" | grep -q '\"mapping\": \"linear\"'" "$1: splitsum.levels metadata (linear) present"
    "$SPLITSUM" prefilter "$1" -o "$dir/b.ktx2" --size 32 --method brdf --samples 32 --threads 2 --quiet
    check "cmp -s '$dir/a.ktx2' '$dir/b.ktx2'" "$1: threads 1 and 2 write identical files"
}
outputs "$map"
[ -n "$real" ] && outputs "$real"

# the preset applies first, whatever its position; later options refine it
q=$("$SPLITSUM" prefilter "$map" -o "$dir/h.ktx2" --size 64 --samples 16 --preset hdrp --quiet); rc=$?
check "[ $rc -eq 0 ]" "hdrp preset exits 0 (got $rc)"
check "[ -z \"\$q\" ]" "--quiet prints nothing"
info=$("$SPLITSUM" info "$dir/h.ktx2" 2>&1)
check "printf '%s' \"\$info\" | grep -q '\"mapping\": \"hdrp\"'" "hdrp mapping in metadata"
check "printf '%s' \"\$info\" | grep -Eq 'levels: +7'" "hdrp preset writes 7 levels"

for opt in "--lobe charlie --method mis --samples 16" "--lobe lambert --method env --samples 16" \
           "--sequence fibonacci --decorrelation rotation --frame pixar-signed --method brdf --samples 8" \
           "--frame none --method brdf --samples 8 --lod-bias 1" "--mapping filament --levels 3"; do
    "$SPLITSUM" prefilter "$map" -o "$dir/o.ktx2" --size 16 --quiet $opt; rc=$?
    check "[ $rc -eq 0 ]" "prefilter $opt exits 0 (got $rc)"
done

# the fast method's table cache: written once, read after, a damaged one rebuilt with a warning;
# the output is the same file every time, and --no-cache writes none
cdir="$dir/cache"
SPLITSUM_CACHE_DIR="$cdir" "$SPLITSUM" prefilter "$map" -o "$dir/c1.ktx2" --size 32 --quiet
n=$(ls "$cdir" 2>/dev/null | grep -c '\.sstables$')
check "[ $n -eq 1 ]" "the first fast run writes one table cache (found $n)"
SPLITSUM_CACHE_DIR="$cdir" "$SPLITSUM" prefilter "$map" -o "$dir/c2.ktx2" --size 32 --quiet 2>"$dir/c2.err"
check "cmp -s '$dir/c1.ktx2' '$dir/c2.ktx2' && [ ! -s '$dir/c2.err' ]" "a cached run writes the same file, silently"
for f in "$cdir"/*.sstables; do printf 'X' | dd of="$f" bs=1 seek=4000 conv=notrunc 2>/dev/null; done
SPLITSUM_CACHE_DIR="$cdir" "$SPLITSUM" prefilter "$map" -o "$dir/c3.ktx2" --size 32 --quiet 2>"$dir/c3.err"; rc=$?
check "[ $rc -eq 0 ] && grep -q 'warning:.*damaged table cache.*rebuilt' '$dir/c3.err'" "a damaged cache is rebuilt with a warning: $(cat "$dir/c3.err")"
check "cmp -s '$dir/c1.ktx2' '$dir/c3.ktx2'" "the rebuilt cache gives the same file"
SPLITSUM_CACHE_DIR="$dir/nocache" "$SPLITSUM" prefilter "$map" -o "$dir/c4.ktx2" --size 32 --quiet --no-cache
check "[ ! -e '$dir/nocache' ] && cmp -s '$dir/c1.ktx2' '$dir/c4.ktx2'" "--no-cache writes no cache, same file"

# several inputs into a folder: one file each, as a run of each alone writes it
"$SPLITSUM" prefilter "$map" "$dir/c1.ktx2" -o "$dir/many/" --size 32 --quiet; rc=$?
check "[ $rc -eq 0 ] && cmp -s '$dir/c1.ktx2' '$dir/many/sky.ktx2'" "two inputs: DIR/sky.ktx2 as the single run"
check "[ -s '$dir/many/c1.ktx2' ]" "two inputs: DIR/c1.ktx2 written"
"$SPLITSUM" prefilter "$map" "$map" -o "$dir/c1.ktx2" --quiet 2>/dev/null; rc=$?
check "[ $rc -eq 1 ]" "two inputs and a file as output fail with 1 (got $rc)"

# errors: usage 2, input/runtime 1, never a partial or replaced output
echo keep > "$dir/keep.ktx2"
"$SPLITSUM" prefilter "$map" -o "$dir/keep.ktx2" --frame bogus 2>/dev/null; rc=$?
check "[ $rc -eq 2 ]" "bad --frame is a usage error (got $rc)"
"$SPLITSUM" prefilter "$map" -o "$dir/keep.ktx2" --bogus 2>/dev/null; rc=$?
check "[ $rc -eq 2 ]" "unknown option is a usage error (got $rc)"
"$SPLITSUM" prefilter "$map" -o "$dir/keep.ktx2" --samples 0 2>/dev/null; rc=$?
check "[ $rc -eq 2 ]" "--samples 0 is a usage error (got $rc)"
"$SPLITSUM" prefilter "$map" -o "$dir/keep.ktx2" --size 4096 2>/dev/null; rc=$?
check "[ $rc -ne 0 ]" "an output larger than the source fails (got $rc)"
"$SPLITSUM" prefilter "$dir/missing.hdr" -o "$dir/keep.ktx2" 2>/dev/null; rc=$?
check "[ $rc -eq 1 ]" "a missing input fails with 1 (got $rc)"
"$SPLITSUM" prefilter "$map" 2>/dev/null; rc=$?
check "[ $rc -eq 2 ]" "no output is a usage error (got $rc)"
check "[ \"\$(cat '$dir/keep.ktx2')\" = keep ]" "failed runs leave an existing output untouched"
check "[ -z \"\$(ls '$dir' | grep tmp)\" ]" "no temporary files left behind"

[ $fail -eq 0 ] && echo "test_prefilter_cli: ok"
exit $fail
