#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for FUZZ_SECONDS (default 30)
# from a seed corpus of small valid files made by the CLI. A crash leaves its input in
# build-fuzz/crashes/<target>/; copy it to tests/regress/<format>/ so test_regress replays it.
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${FUZZ_SECONDS:-30}
build=build-fuzz
cli=${SPLITSUM:-build/splitsum}
CC=clang cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPLITSUM_FUZZ=ON -DSPLITSUM_TESTS=OFF \
  -DSPLITSUM_BENCH=OFF >/dev/null
cmake --build "$build" -j 2 >/dev/null

seeds="$build/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"/{hdr,exr,png,ktx2,dds,load}
"$cli" convert builtin:sky --size 8 -o "$seeds/ktx2/sky.ktx2"
"$cli" convert builtin:sky --size 8 --pixel rgba32f -o "$seeds/ktx2/sky32.ktx2"
"$cli" convert builtin:sky --size 8 -o "$seeds/dds/sky.dds"
"$cli" convert builtin:sky --size 4 -o "$seeds/hdr/sky.hdr"
"$cli" convert builtin:sky --size 4 -o "$seeds/exr/sky.exr"
"$cli" preview builtin:sky --level 0 -o "$seeds/png/sky.png"
mv "$seeds"/hdr/sky_L0_px.hdr "$seeds"/hdr/seed.hdr && rm -f "$seeds"/hdr/sky_L*
mv "$seeds"/exr/sky_L0_px.exr "$seeds"/exr/seed.exr && rm -f "$seeds"/exr/sky_L*
for d in hdr exr png ktx2 dds; do
  cp "$seeds/$d"/* "$seeds/load/"
  [ -d "tests/regress/$d" ] && cp "tests/regress/$d"/* "$seeds/$d/" 2>/dev/null || true
done

status=0
for target in fuzz_read_hdr fuzz_read_exr fuzz_read_png fuzz_read_ktx2 fuzz_read_dds fuzz_load; do
  fmt=${target#fuzz_read_}; [ "$target" = fuzz_load ] && fmt=load
  corpus="$build/corpus/$target"; crashes="$build/crashes/$target"
  mkdir -p "$corpus" "$crashes"
  echo "fuzz: $target for ${secs}s"
  if ! "$build/$target" -max_total_time="$secs" -rss_limit_mb=2048 -timeout=10 -print_final_stats=0 \
      -artifact_prefix="$crashes/" "$corpus" "$seeds/$fmt" >"$build/$target.log" 2>&1; then
    echo "fuzz: $target FAILED (see $build/$target.log, inputs in $crashes)"; tail -30 "$build/$target.log"; status=1
  fi
done
exit $status
