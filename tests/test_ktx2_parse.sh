#!/usr/bin/env bash
# KTX2 output checked by an independent parser (npm ktx-parse, tests/js): header, level index,
# DFD, key/value data, splitsum.levels; plus the CLI's convert to KTX2 and its refusal of a
# garbage input (non-zero exit, the file named on stderr, no output left behind).
set -u
src=${SS_SOURCE_DIR:?}
tmp=${SS_TEST_TMP:?}/ktx2_parse
cli=${SPLITSUM:?}
js=$src/tests/js
if ! command -v node >/dev/null 2>&1; then echo "test_ktx2_parse: skipped: node not found"; exit 77; fi
if [ ! -d "$js/node_modules/ktx-parse" ]; then
  echo "test_ktx2_parse: skipped: $js/node_modules missing (run 'npm ci' in tests/js)"; exit 77
fi
rm -rf "$tmp" && mkdir -p "$tmp"
fail=0
check() { node "$js/check_ktx2.mjs" "$@" || fail=1; }

# 1. Files from the library writers (the round-trip test's emitter sits beside the CLI).
emitter=$(dirname "$cli")/test_io_roundtrip
if [ ! -x "$emitter" ]; then echo "test_ktx2_parse: $emitter not built"; exit 1; fi
"$emitter" --emit "$tmp" || { echo "emitter failed"; exit 1; }
check "$tmp/cube_rgba16f.ktx2" 97 32 32 6 6 1
check "$tmp/cube_rgba32f.ktx2" 109 32 32 6 6 1
check "$tmp/cube_b10g11r11.ktx2" 122 32 32 6 6 1
check "$tmp/cube_e5b9g9r9.ktx2" 123 32 32 6 6 1
check "$tmp/lut_rg16f.ktx2" 83 24 12 1 1 0

# 2. The CLI: KTX2 -> KTX2 in each pixel format, resized, full chain.
for p in rgba16f:97 rgba32f:109 b10g11r11:122 e5b9g9r9:123; do
  out="$tmp/cli_${p%%:*}.ktx2"
  if "$cli" convert "$tmp/cube_rgba32f.ktx2" -o "$out" --pixel "${p%%:*}" --size 16 >/dev/null; then
    check "$out" "${p##*:}" 16 16 6 5 0
  else
    echo "convert to ${p%%:*} failed"; fail=1
  fi
done

# A stored chain (random levels, not a box pyramid) and its splitsum.levels survive a container
# round trip KTX2 -> DDS -> KTX2 unchanged; a resize rebuilds the chain and drops the metadata.
"$cli" convert "$tmp/cube_rgba16f.ktx2" -o "$tmp/keep.dds" >/dev/null &&
  "$cli" convert "$tmp/keep.dds" -o "$tmp/keep.ktx2" >/dev/null || { echo "container round trip failed"; fail=1; }
check "$tmp/keep.ktx2" 97 32 32 6 6 0 "$tmp/cube_rgba16f.ktx2"
"$cli" convert "$tmp/cube_rgba16f.ktx2" -o "$tmp/keep2.ktx2" >/dev/null || { echo "ktx2 -> ktx2 failed"; fail=1; }
check "$tmp/keep2.ktx2" 97 32 32 6 6 1 "$tmp/cube_rgba16f.ktx2"

# 3. A real map through the CLI, when the shared data is there.
map=${SS_SHARED_DATA:-}/env/rgbe/pmndrs_studio_512.hdr
if [ -f "$map" ]; then
  if "$cli" convert "$map" -o "$tmp/studio.ktx2" >/dev/null; then
    check "$tmp/studio.ktx2" 97 128 128 6 8 0
  else
    echo "convert of $map failed"; fail=1
  fi
fi

# 4. Garbage in: exit code non-zero, the input named on stderr, no output (not even a temp).
head -c 4096 /dev/urandom > "$tmp/garbage.ktx2"
printf '\xabKTX 20\xbb\r\n\x1a\nthis header is cut short' > "$tmp/short.ktx2"
for bad in garbage.ktx2 short.ktx2; do
  "$cli" convert "$tmp/$bad" -o "$tmp/out_$bad" 2>"$tmp/err.txt" >/dev/null
  rc=$?
  if [ $rc -eq 0 ]; then echo "convert of $bad succeeded"; fail=1; fi
  if ! grep -q "$bad" "$tmp/err.txt"; then echo "stderr does not name $bad: $(cat "$tmp/err.txt")"; fail=1; fi
  if ls "$tmp" | grep -q "^out_$bad"; then echo "convert of $bad left $(ls "$tmp" | grep "^out_$bad")"; fail=1; fi
done

# 5. A failing write (missing folder) keeps nothing.
if "$cli" convert "$tmp/cube_rgba16f.ktx2" -o "$tmp/no/such/dir/x.ktx2" 2>"$tmp/err.txt" >/dev/null; then
  echo "convert into a missing folder succeeded"; fail=1
fi
grep -q "no/such/dir/x.ktx2" "$tmp/err.txt" || { echo "stderr does not name the output: $(cat "$tmp/err.txt")"; fail=1; }

if [ $fail -ne 0 ]; then echo "test_ktx2_parse: FAILED"; exit 1; fi
echo "test_ktx2_parse: ok"
