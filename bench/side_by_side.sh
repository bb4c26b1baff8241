#!/usr/bin/env bash
# bench/side_by_side.sh - splitsum against Filament's cmgen on the same input, size and levels.
#
# For each map and each size N:
#   (a) the exact reference: `splitsum reference` of the map's N cube, --mapping filament, with
#       cmgen's level count (cached: it takes minutes at 256);
#   (b) cmgen --size=N --ibl-ld=DIR --no-mirror -f exr on the same N cube, written as a
#       horizontal-cross float EXR by cube_to_cross (CMGEN_INPUT=cross, the default), or on the
#       equirect file itself (CMGEN_INPUT=equirect); wall clock, best of $REPS;
#   (c) cmgen's m<k>_<face>.exr files assembled into one KTX2 by cmgen_to_ktx2 and compared
#       with the reference;
#   (d) `splitsum prefilter` of the N cube with the same mapping and level count, CLI wall time
#       (best of $REPS) and in-process library time (bench_fast_filter), compared likewise;
#   (e) per size: both times, the ratio, and the per-level rel_l1 of both.
#
# cmgen facts (Debian libfilament-tools 1.9.25; tools/cmgen/src/cmgen.cpp of Filament):
#   - it resamples its input to an N cube itself (--size; a cross of face N is copied as is),
#     then box-filters a pyramid from it;
#   - levels: N down to 16 (--ibl-min-lod-size, default 16): L = log2(N/16) + 1;
#   - level k has perceptual roughness 1 - sqrt(1 - k/(L-1)) = splitsum's "filament" mapping
#     (cmgen prints it: "Level 1, roughness (perceptual) = 0.293" for L = 3);
#   - output: DIR/<input name>/m<k>_<px|nx|py|ny|pz|nz>.exr, RGB float, one file per level/face;
#   - orientation, with --no-mirror: from a cross its faces are splitsum's faces (level 0 against
#     our r = 0 level: rel_l1 1e-4, only its edge blending differs); from an equirect its cube is
#     the mirror image (x -> -x) of splitsum's equirect convention: rel_l1 about 1.4 as written,
#     0.13-0.2 after swapping +X/-X and flipping every face left to right (the rest is its
#     resampling), and no rotation of the equirect does better. So CMGEN_INPUT=equirect imports
#     with cmgen_to_ktx2 --mirror-x. Without --no-mirror cmgen mirrors a second time.
#
# Environment (all optional):
#   SIZES="64 128 256"   output sizes (the source cube has the same size: "N from an N source")
#   MAPS="rgbe/blender_sunrise_1k.hdr"  maps under $DATA/env (the RGBE copies: no negatives, and
#                        cmgen and splitsum both read them)
#   METHODS="default"    splitsum --method values (e.g. "default fast")
#   CMGEN_INPUT=cross    cross (the same N cube as splitsum) | equirect (the map file itself)
#   THREADS=2  REPS=3    threads for splitsum; timed repetitions (best is kept)
#   SLOW_MS=10000        a run longer than this is timed once
#   BUILD=build          build folder holding splitsum, cmgen_to_ktx2 and bench_fast_filter
#   CACHE=$BUILD/bench-cache  references and source cubes (keyed by map, size, mapping, levels)
#   WORK=$(mktemp -d)    scratch folder for this run's outputs
#   DATA=/work/shared/data (or $SS_SHARED_DATA)
set -u

here=$(cd "$(dirname "$0")/.." && pwd)
SIZES=${SIZES:-64 128 256}
MAPS=${MAPS:-rgbe/blender_sunrise_1k.hdr}
METHODS=${METHODS:-default}
CMGEN_INPUT=${CMGEN_INPUT:-cross}
THREADS=${THREADS:-2}
REPS=${REPS:-3}
BUILD=${BUILD:-$here/build}
CACHE=${CACHE:-$BUILD/bench-cache}
DATA=${DATA:-${SS_SHARED_DATA:-/work/shared/data}}
WORK=${WORK:-$(mktemp -d /tmp/side_by_side.XXXXXX)}
LOCK=/tmp/splitsum-heavy.lock
SPLITSUM=$BUILD/splitsum

die() { echo "side_by_side: $*" >&2; exit 1; }

# ---- cmgen from Debian ----
if ! command -v cmgen >/dev/null 2>&1; then
    install="apt-get update && apt-get install -y libfilament-tools"
    if [ "$(id -u)" = 0 ]; then
        echo "side_by_side: installing cmgen: $install" >&2
        sh -c "$install" >/dev/null || die "could not install libfilament-tools"
    else
        die "cmgen is missing; as root run: $install"
    fi
fi
case "$CMGEN_INPUT" in cross | equirect) ;; *) die "CMGEN_INPUT must be cross or equirect" ;; esac
for tool in "$SPLITSUM" "$BUILD/cmgen_to_ktx2" "$BUILD/cube_to_cross" "$BUILD/bench_fast_filter"; do
    [ -x "$tool" ] || die "$tool is missing: build first (cmake -S . -B $BUILD -DCMAKE_BUILD_TYPE=Release && cmake --build $BUILD)"
done
mkdir -p "$CACHE" "$WORK" || die "cannot create $CACHE or $WORK"

# Heavy and timed steps hold the shared lock (fd 9) so parallel jobs on this machine neither
# wait on each other's cores nor skew the timings.
exec 9>>"$LOCK" || die "cannot open $LOCK"
lock() { flock 9; }
unlock() { flock -u 9; }

now_ns() { date +%s%N; }

# Best wall time in ms of REPS runs of a command (its output discarded); a run over
# SLOW_MS (default 10 s) is not repeated.
best_ms() {
    local reps=$1 best="" t0 t1 us
    shift
    for _ in $(seq "$reps"); do
        t0=$(now_ns)
        "$@" >/dev/null 2>&1 || { echo "FAIL"; return 1; }
        t1=$(now_ns)
        us=$(( (t1 - t0) / 1000 ))
        if [ -z "$best" ] || [ "$us" -lt "$best" ]; then best=$us; fi
        [ "$us" -gt $(( ${SLOW_MS:-10000} * 1000 )) ] && break
    done
    awk -v us="$best" 'BEGIN { printf "%.1f", us / 1000 }'
}

# cmgen's level count: N down to 16 (all levels when N <= 16).
cmgen_levels() {
    local n=$1 e=0
    while [ $((1 << (e + 1))) -le "$n" ]; do e=$((e + 1)); done
    if [ "$e" -gt 4 ]; then echo $((e - 4 + 1)); else echo $((e + 1)); fi
}

# "level width r rel_l1 energy energy_ref" rows of `splitsum compare TEST REF`.
compare_rows() {
    "$SPLITSUM" compare "$1" "$2" | awk '$1 ~ /^[0-9]+$/ { print $1, $2, $3, $4, $7, $8 }'
}

echo "# splitsum vs cmgen side by side"
echo
echo "$(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) CPUs ($(lscpu | sed -n 's/^Model name: *//p' | head -1)),"
echo "cmgen $(dpkg-query -W -f '${Version}' libfilament-tools 2>/dev/null) (input: $CMGEN_INPUT), splitsum threads $THREADS, best of $REPS runs"
echo "(runs over ${SLOW_MS:-10000} ms are not repeated); load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo

for map in $MAPS; do
    input=$DATA/env/$map
    [ -r "$input" ] || die "$input not readable"
    label=$(basename "$map"); label=${label%.*}
    for n in $SIZES; do
        levels=$(cmgen_levels "$n")
        src=$CACHE/${label}_src${n}.ktx2
        ref=$CACHE/${label}_src${n}_out${n}_ggx_filament_karis_L${levels}.ktx2
        echo "## $label, $n cube from a $n source, $levels levels (filament mapping)"
        echo

        # (a) the source cube and the exact reference, cached
        if [ ! -s "$src" ]; then
            "$SPLITSUM" convert "$input" --size "$n" --pixel rgba32f -o "$src.tmp.ktx2" >/dev/null ||
                die "convert $input failed"
            mv "$src.tmp.ktx2" "$src"
        fi
        if [ ! -s "$ref" ]; then
            lock
            t0=$(now_ns)
            nice -n 5 "$SPLITSUM" reference "$src" -o "$ref.tmp.ktx2" --mapping filament \
                --levels "$levels" --threads "$THREADS" --quiet || die "reference failed"
            t1=$(now_ns)
            unlock
            mv "$ref.tmp.ktx2" "$ref"
            echo "reference computed in $(( (t1 - t0) / 1000000 )) ms (cached as $ref)"
            echo
        fi

        # (b) cmgen, timed; (c) its output as one KTX2
        if [ "$CMGEN_INPUT" = cross ]; then
            cm_in=$CACHE/${label}_cross${n}.exr
            [ -s "$cm_in" ] || "$BUILD/cube_to_cross" "$src" "$cm_in" || die "cube_to_cross $src failed"
            mirror=""
        else
            cm_in=$input
            mirror=--mirror-x
        fi
        cm_name=$(basename "$cm_in"); cm_name=${cm_name%.*}
        cmdir=$WORK/cmgen$n
        run_cmgen() { rm -rf "$cmdir" && cmgen -q --size="$n" --ibl-ld="$cmdir" --no-mirror -f exr "$cm_in"; }
        lock
        cm_ms=$(best_ms "$REPS" run_cmgen)
        unlock
        [ "$cm_ms" = FAIL ] && die "cmgen failed on $cm_in"
        cm_ktx=$WORK/cmgen_${label}_$n.ktx2
        # shellcheck disable=SC2086
        "$BUILD/cmgen_to_ktx2" "$cmdir/$cm_name" "$levels" -o "$cm_ktx" $mirror || die "cmgen output not readable"
        compare_rows "$cm_ktx" "$ref" >"$WORK/cm_rows"
        # Level 0 is r = 0, the source itself: a large error there means the orientation is off.
        awk -v mode="$CMGEN_INPUT" '$1 == 0 && $4 > (mode == "cross" ? 0.01 : 0.5) {
            printf "WARNING: cmgen level 0 differs from the source (rel_l1 %s): orientation?\n\n", $4 }' \
            "$WORK/cm_rows"

        # (d) splitsum, per method: CLI wall time, library time, accuracy
        echo "| tool | method | CLI wall ms | library ms | cmgen / tool (CLI) | cmgen / tool (library) |"
        echo "|---|---|---|---|---|---|"
        echo "| cmgen | 1024 samples, doubled from level 2 | $cm_ms | | 1 | |"
        ok_methods=""
        for m in $METHODS; do
            out=$WORK/splitsum_${label}_${n}_$m.ktx2
            lock
            ss_ms=$(best_ms "$REPS" "$SPLITSUM" prefilter "$src" -o "$out" --mapping filament \
                --levels "$levels" --method "$m" --threads "$THREADS" --pixel rgba32f --quiet)
            # the library time alone: best of $REPS in-process calls (no load, no save)
            lib_ms=$("$BUILD/bench_fast_filter" --map "$src" --sizes "$n" --threads "$THREADS" \
                --method "$m" --mapping filament --levels "$levels" --reps "$REPS" \
                --budget $(( ${SLOW_MS:-10000} / 1000 )) |
                awk -F'|' '$2 ~ /[0-9]/ { gsub(/ /, "", $6); sub(/\(1run\)/, "", $6); print $6 }')
            unlock
            case "$ss_ms" in FAIL*) echo "| splitsum | $m | failed | | | |"; continue ;; esac
            ok_methods="$ok_methods $m"
            ratio=$(awk -v a="$cm_ms" -v b="$ss_ms" 'BEGIN { printf "%.1f", a / b }')
            lratio=$(awk -v a="$cm_ms" -v b="$lib_ms" 'BEGIN { if (b + 0 > 0) printf "%.1f", a / b }')
            echo "| splitsum | $m | $ss_ms | $lib_ms | $ratio | $lratio |"
            compare_rows "$out" "$ref" >"$WORK/ss_rows_$m"
        done
        echo

        # (e) per-level accuracy of both against the same reference
        printf "| level | width | r |"
        for m in $ok_methods; do printf " splitsum %s rel_l1 |" "$m"; done
        printf " cmgen rel_l1 |"
        for m in $ok_methods; do printf " splitsum %s energy |" "$m"; done
        printf " cmgen energy | reference energy |\n|---|---|---|"
        for m in $ok_methods; do printf -- "---|---|"; done
        printf -- "---|---|---|\n"
        files=""
        for m in $ok_methods; do files="$files $WORK/ss_rows_$m"; done
        # one row per level: method rel_l1 columns, cmgen's, then the energies
        # shellcheck disable=SC2086
        awk '
            FNR == 1 { f++ }
            { k = $1; w[k] = $2; r[k] = $3; rel[f, k] = $4; en[f, k] = $5; eref[k] = $6; if (k > maxk) maxk = k }
            END {
                for (k = 0; k <= maxk; k++) {
                    line = sprintf("| %d | %d | %.3f |", k, w[k], r[k])
                    for (i = 1; i <= f; i++) line = line sprintf(" %s |", rel[i, k])
                    for (i = 1; i <= f; i++) line = line sprintf(" %s |", en[i, k])
                    print line sprintf(" %s |", eref[k])
                }
            }' $files "$WORK/cm_rows"
        echo
    done
done
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg); outputs in $WORK"
