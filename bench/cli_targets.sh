#!/usr/bin/env bash
# bench/cli_targets.sh - the command line as a new user meets it: whole-process wall time of
# `splitsum prefilter` for the cases of issue 15, with and without the fast method's table cache,
# and Filament's cmgen on the same input in the same run.
#
#   (a) 128 from a 128 KTX2 cube (made once from MAP by `splitsum convert`);
#   (b) 256 from the equirect MAP itself, and cmgen --size=256 of the same file (its own
#       resampling and a 5-level chain down to 16, cmgen's default: less work than our 9 levels);
#   (c) Charlie 128 from MAP (timed once, killed after SLOW_S);
#   (d) the fast method's set-up per size: time and bytes (bench_fast_filter --reps 1);
#   (e) with BIG=1: 512 from a 2k and 1024 from a 4k equirect (MAP upsampled 2x and 4x by
#       bench/upsample_equirect.py, no more detail than MAP), --method fast, cold and warm, with
#       the peak resident memory; 1024 should take at most 2 x (4 x the 512 time). Several
#       minutes and ~7 GB at 1024 cold.
# "cold": --no-cache (the tables are built in the process); "warm": read from a cache folder
# filled by one untimed run. Each time is the best of REPS runs (whole process: `date` around it).
#
# Environment (all optional):
#   MAP=$DATA/env/rgbe/blender_sunrise_1k.hdr   a 1k equirect
#   REPS=5  THREADS=2  SLOW_S=300  BUILD=build  WORK=$(mktemp -d)  DATA=/work/shared/data
#   SETUP_SIZES="64 128 256 512"  BIG=0
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
DATA=${DATA:-${SS_SHARED_DATA:-$here/../shared/data}}
MAP=${MAP:-$DATA/env/rgbe/blender_sunrise_1k.hdr}
REPS=${REPS:-5}
THREADS=${THREADS:-2}
SLOW_S=${SLOW_S:-300}
BUILD=${BUILD:-$here/build}
WORK=${WORK:-$(mktemp -d)}
SETUP_SIZES=${SETUP_SIZES:-64 128 256 512}
S="$BUILD/splitsum"
[ -x "$S" ] || { echo "cli_targets: $S missing (build first)" >&2; exit 1; }
[ -f "$MAP" ] || { echo "cli_targets: $MAP missing (set MAP to a 1k equirect)" >&2; exit 1; }
CMGEN=$(command -v cmgen || true)
mkdir -p "$WORK"
export SPLITSUM_CACHE_DIR="$WORK/cache"

# The time in microseconds from bash's own clock (bash 5's EPOCHREALTIME): no fork. `$(date ...)`
# in a subshell had cost ~8 ms per reading on this VM, 16 ms per timed run.
now_us() { REPLY=${EPOCHREALTIME/[.,]/}; }
now_ms() { now_us; echo $((REPLY / 1000)); }
# best_ms CMD...: best wall time of REPS runs, in ms
best_ms() {
    local best= t0 d i
    for ((i = 0; i < REPS; i++)); do
        now_us; t0=$REPLY
        "$@" >/dev/null 2>&1 || { echo "fail"; return; }
        now_us; d=$(((REPLY - t0 + 500) / 1000))
        [ -z "$best" ] || [ "$d" -lt "$best" ] && best=$d
    done
    echo "$best"
}

echo "# splitsum CLI targets: $(date -u +%Y-%m-%d), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "map: $MAP; threads $THREADS; best of $REPS; cmgen: ${CMGEN:-absent}; /bin/true takes $(best_ms /bin/true) ms"
"$S" convert "$MAP" --size 128 -o "$WORK/src128.ktx2" --quiet || exit 1

"$S" prefilter "$WORK/src128.ktx2" -o "$WORK/a.ktx2" --threads "$THREADS" --quiet # fills the cache
a_cold=$(best_ms "$S" prefilter "$WORK/src128.ktx2" -o "$WORK/a.ktx2" --threads "$THREADS" --quiet --no-cache)
a_warm=$(best_ms "$S" prefilter "$WORK/src128.ktx2" -o "$WORK/a.ktx2" --threads "$THREADS" --quiet)

"$S" prefilter "$MAP" --size 256 -o "$WORK/b.ktx2" --threads "$THREADS" --quiet
b_cold=$(best_ms "$S" prefilter "$MAP" --size 256 -o "$WORK/b.ktx2" --threads "$THREADS" --quiet --no-cache)
b_warm=$(best_ms "$S" prefilter "$MAP" --size 256 -o "$WORK/b.ktx2" --threads "$THREADS" --quiet)
b_load=$(best_ms "$S" info "$MAP")
cm=n/a
if [ -n "$CMGEN" ]; then
    cm=$(best_ms "$CMGEN" --size=256 --ibl-ld="$WORK/cmgen" --no-mirror -f exr "$MAP")
fi

t0=$(now_ms)
if timeout "$SLOW_S" "$S" prefilter "$MAP" --size 128 --lobe charlie -o "$WORK/c.ktx2" --threads "$THREADS" --quiet; then
    c_ms=$(( $(now_ms) - t0 ))
else
    c_ms=">$((SLOW_S * 1000))"
fi

ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a + 0 > 0 && b + 0 > 0) printf "%.1fx", b / a; else print "n/a" }'; }
echo
echo "| what | target | cold (no cache) ms | warm (cache) ms |"
echo "|---|---|---|---|"
echo "| 128 from a 128 KTX2 | <= 30 ms | $a_cold | $a_warm |"
echo "| 256 from a 1k equirect | <= 250 ms, >= 20x cmgen | $b_cold | $b_warm |"
echo "| (its load alone: \`splitsum info\`) | | $b_load | |"
echo "| cmgen --size=256 of the same file | | $cm | |"
echo "| cmgen / splitsum at 256 | | $(ratio "$b_cold" "$cm") | $(ratio "$b_warm" "$cm") |"
echo "| Charlie 128 from the 1k map | <= 100 ms | $c_ms | |"

if [ -x "$BUILD/bench_fast_filter" ]; then
    echo
    echo "fast method set-up (in process, $THREADS threads):"
    sizes=$(echo $SETUP_SIZES | tr ' ' ',')
    "$BUILD/bench_fast_filter" --map "$MAP" --sizes "$sizes" --threads "$THREADS" --method fast --mapping linear --levels full --reps 1 --budget 60 |
        grep -E '^\|'
fi
if [ "${BIG:-0}" = 1 ]; then
    echo
    echo "| output | source (upsampled MAP) | cold s | cold peak MB | warm s | warm peak MB |"
    echo "|---|---|---|---|---|---|"
    for k in 2 4; do
        big="$WORK/map_${k}x.hdr" n=$((256 * k))
        /usr/bin/python3 "$here/bench/upsample_equirect.py" "$MAP" $k "$big" || exit 1
        row="| $n | ${k}x ($(head -c 200 "$big" | grep -a -m1 -o '+X [0-9]*' | cut -c4-) wide) |"
        # cold: an empty cache folder (the run builds and writes the tables); warm: read back
        for pass in cold warm; do
            t=$( { SPLITSUM_CACHE_DIR="$WORK/cache_$n" /usr/bin/time -f "%e %M" "$S" prefilter "$big" --size $n \
                   --method fast -o "$WORK/big.ktx2" --threads "$THREADS" --quiet > /dev/null; } 2>&1 | tail -1)
            row="$row $(echo "$t" | awk '{printf "%.1f | %.0f |", $1, $2 / 1024}')"
        done
        rm -rf "$WORK/cache_$n"
        echo "$row"
    done
fi
echo
echo "cache folder: $(du -sh "$WORK/cache" | cut -f1) in $(ls "$WORK/cache" | wc -l) files"
