#!/bin/bash
# splitsum prefilter / bake --device vulkan: the device is named in the output, the file matches
# the CPU's fast method (rel_l1 < 1e-5 per level: the CPU picks its AVX2 gather, ~1e-7 from the
# portable one the shaders repeat), a bad device name is a usage error, and without a driver the
# error names what is missing. Skips (77) where there is no Vulkan device, and under valgrind.
set -u
: "${SPLITSUM:?}" "${SS_TEST_TMP:?}"
[ -n "${SS_VALGRIND:-}" ] && { echo "test_gpu_cli: skipped under valgrind (it would check the Vulkan driver, not splitsum)"; exit 77; }
dir="$SS_TEST_TMP/gpu_cli"
rm -rf "$dir"; mkdir -p "$dir"
fail=0
check() { if ! eval "$1"; then echo "FAIL: $2"; fail=1; fi; }

# The built-in sky at 64 (the CLI makes it at 256): a smaller pyramid, a faster test.
"$SPLITSUM" convert builtin:sky --size 64 -o "$dir/sky.ktx2" --pixel rgba32f > /dev/null || { echo "FAIL: convert"; exit 1; }
sky="$dir/sky.ktx2"
out=$("$SPLITSUM" prefilter "$sky" --size 32 --pixel rgba32f -o "$dir/gpu.ktx2" --device vulkan 2>&1); rc=$?
if [ $rc -ne 0 ]; then
    if printf '%s' "$out" | grep -q "vulkan:"; then echo "test_gpu_cli: skipped: $out"; exit 77; fi
    echo "FAIL: prefilter --device vulkan: $out"; exit 1
fi
echo "$out"
check "printf '%s' \"\$out\" | grep -q '(vulkan: '" "the summary names the vulkan device: $out"
"$SPLITSUM" prefilter "$sky" --size 32 --pixel rgba32f -o "$dir/cpu.ktx2" --method fast --device cpu --quiet
check "[ \$? -eq 0 ]" "prefilter --device cpu"
json=$("$SPLITSUM" compare "$dir/gpu.ktx2" "$dir/cpu.ktx2" --json)
worst=$(printf '%s' "$json" | grep -o '"rel_l1": [0-9.e+-]*' | awk '{ if ($2 > m) m = $2 } END { printf "%g", m + 0 }')
echo "GPU vs CPU fast: worst rel_l1 per level $worst"
check "awk 'BEGIN { exit !($worst < 1e-5) }'" "GPU and CPU files agree (worst rel_l1 $worst)"

"$SPLITSUM" prefilter "$sky" --size 32 -o "$dir/x.ktx2" --device metal > /dev/null 2>&1; rc=$?
check "[ $rc -eq 2 ]" "an unknown device is a usage error (got $rc)"
"$SPLITSUM" prefilter "$sky" --size 32 -o "$dir/y.ktx2" --device vulkan --lobe charlie > /dev/null 2>&1; rc=$?
check "[ $rc -ne 0 ] && [ ! -e '$dir/y.ktx2' ]" "vulkan refuses the Charlie lobe, writes nothing (got $rc)"
# No driver: the loader finds no ICD; the message says what to install.
msg=$(VK_ICD_FILENAMES="$dir/none.json" VK_DRIVER_FILES="$dir/none.json" "$SPLITSUM" prefilter "$sky" --size 32 \
      -o "$dir/z.ktx2" --device vulkan 2>&1); rc=$?
check "[ $rc -eq 1 ] && printf '%s' \"\$msg\" | grep -q 'mesa-vulkan-drivers'" "no driver: a clean error naming the package ($rc: $msg)"

err=$("$SPLITSUM" bake -o "$dir/bake" --size 32 --lut-size 16 --device vulkan 2>&1); rc=$?
check "[ $rc -eq 0 ] && [ -s '$dir/bake/ggx.ktx2' ]" "bake --device vulkan writes the GGX cube ($rc)"
check "printf '%s' \"\$err\" | grep -q 'ggx filtered on vulkan: '" "bake names the device: $err"
exit $fail
