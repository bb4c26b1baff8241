#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for FUZZ_SECONDS (default 30)
# from a seed corpus of small valid files (made by ss_fuzz_seedgen with the library's own
# writers) plus tests/regress/<format>/. A crash leaves its input in
# $FUZZ_BUILD/crashes/<target>/; copy it to tests/regress/<format>/ so test_regress replays it
# (see docs/robustness.md). Prints one line per target: seconds, executions, exec/s, result.
# Environment: FUZZ_SECONDS, FUZZ_BUILD (default build-fuzz), FUZZ_TARGETS (space-separated
# subset), FUZZ_JOBS (build parallelism, default 2), FUZZ_SEED (libFuzzer -seed; default 1 so a
# CI run repeats the previous one's search; 0 = random, for longer exploratory runs).
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${FUZZ_SECONDS:-30}
build=${FUZZ_BUILD:-build-fuzz}
# Absolute: fuzz_cli_args works inside its sandbox directory, so relative corpus paths would break.
case "$build" in /*) ;; *) build="$PWD/$build" ;; esac
targets=${FUZZ_TARGETS:-"fuzz_read_hdr fuzz_read_exr fuzz_read_png fuzz_read_ktx2 fuzz_read_dds fuzz_load fuzz_cli_args"}
CC=clang cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPLITSUM_FUZZ=ON -DSPLITSUM_TESTS=OFF -DSPLITSUM_WERROR=OFF \
  -DSPLITSUM_BENCH=OFF >/dev/null
# Warnings are the gcc build's business (-Werror there); here only errors matter.
cmake --build "$build" -j "${FUZZ_JOBS:-2}" >/dev/null 2>"$build/build.log" || { cat "$build/build.log"; exit 1; }

seeds="$build/seeds"
rm -rf "$seeds"
# The seed generator is itself built with ASan; its allocations are not the subject here.
ASAN_OPTIONS=detect_leaks=0 "$build/ss_fuzz_seedgen" "$seeds"
for d in hdr exr png ktx2 dds load; do
  [ -d "tests/regress/$d" ] && cp tests/regress/"$d"/* "$seeds/$d/" 2>/dev/null || true
done
for d in hdr exr png ktx2 dds; do cp "$seeds/$d"/* "$seeds/load/"; done
# The CLI target's inputs are argument vectors (first byte: the command); a few start it off.
cliseed() { local name=$1 sel=$2; shift 2; { printf "\\x$sel"; printf '%s\0' "$@"; } >"$seeds/cli/$name"; }
cliseed convert 00 sky.ktx2 -o out.ktx2 --size 4
cliseed info 01 sky.ktx2
cliseed preview 02 sky.ktx2 -o p.png --level 1
cliseed prefilter 03 sky.ktx2 -o p.ktx2 --size 4 --lobe charlie
cliseed reference 04 sky.ktx2 -o r.ktx2 --size=2 --quiet
cliseed compare 05 sky.ktx2 sky.ktx2
cliseed lut 06 -o lut.ktx2 --size 8
cliseed sh 07 eq.hdr -o sh.json
cliseed bake 08 sky.ktx2 -o bake --size 4 --quiet
cliseed render 09 --help

rm -rf "$build/sandbox"
status=0
for target in $targets; do
  fmt=${target#fuzz_read_}; [ "$target" = fuzz_load ] && fmt=load; [ "$target" = fuzz_cli_args ] && fmt=cli
  corpus="$build/corpus/$target"; crashes="$build/crashes/$target"
  mkdir -p "$corpus" "$crashes"
  extra=()
  # The CLI prints usage and errors for nearly every input; keep the log readable.
  [ "$target" = fuzz_cli_args ] && extra=(-close_fd_mask=3)
  start=$(date +%s)
  if FUZZ_CLI_SEEDS="$seeds/cli" FUZZ_CLI_SANDBOX="$build/sandbox" "$build/$target" -max_total_time="$secs" -rss_limit_mb=2048 -timeout=20 -seed="${FUZZ_SEED:-1}" \
      -print_final_stats=1 "${extra[@]}" -artifact_prefix="$crashes/" "$corpus" "$seeds/$fmt" \
      >"$build/$target.log" 2>&1; then
    result=ok
  else
    result=FAILED; status=1
  fi
  end=$(date +%s)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/$target.log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$build/$target.log" | tail -1)
  echo "fuzz: $target $((end - start))s execs=${execs:-?} exec/s=${rate:-?} corpus=$(ls "$corpus" | wc -l) $result"
  if [ "$result" = FAILED ]; then
    echo "fuzz: $target: see $build/$target.log, inputs in $crashes"; grep -E 'ERROR|SUMMARY|#[0-9]+ 0x' "$build/$target.log" | head -30
  fi
done
exit $status
