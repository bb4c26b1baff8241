#!/usr/bin/env bash
# The engine targets checked by the engines themselves (docs/engines.md): headless Chromium
# (Debian's chromium, WebGL through SwiftShader) renders spheres lit by `splitsum bake --target`
# output in the engine, reads the pixels back and compares them with `splitsum render`'s
# split-sum panel; each deliberate mistake (tests/js/engines/make_variants.py: face order,
# flipped axis, roughness schedule, SH scale) must break the tolerance the real output keeps.
# Skips (77) where Chromium cannot start, and under the sanitizers / valgrind (system tools).
set -u
: "${SS_SOURCE_DIR:?}" "${SS_TEST_TMP:?}" "${SPLITSUM:?}" "${SS_BUILD_DIR:?}"
js=$SS_SOURCE_DIR/tests/js
py=/usr/bin/python3
if [ -n "${SS_SANITIZED:-}" ] || [ -n "${SS_VALGRIND:-}" ]; then
  echo "test_engines: skipped under the sanitizers / valgrind (chromium and python are system tools)"; exit 77
fi
if ! command -v node >/dev/null 2>&1; then echo "test_engines: skipped: node not found"; exit 77; fi
for m in puppeteer-core babylonjs; do
  [ -d "$js/node_modules/$m" ] || { echo "test_engines: skipped: $js/node_modules/$m missing (run 'npm ci' in tests/js)"; exit 77; }
done
if ! "$py" -c "import numpy" 2>/dev/null; then
  echo "test_engines: skipped: $py with numpy is needed for the deliberate mistakes"; exit 77
fi
export PUPPETEER_SKIP_DOWNLOAD=1
work=$SS_TEST_TMP/engines
rm -rf "$work" && mkdir -p "$work/out"
size=64 W=256 cols=4 ev=-2
"$SPLITSUM" bake --quiet -o "$work/bake" --target babylon --size $size || exit 1
# the reference: the generic split-sum set shaded by splitsum itself (linear, clamp tonemap)
"$SPLITSUM" render builtin:sky -o "$work/ref.png" --size $W --cols $cols --materials metal,dielectric \
  --tonemap clamp --exposure $ev --samples 4 --env-size $size --threads 2 >/dev/null || exit 1
SPLITSUM_LIBRARY="$SS_BUILD_DIR/libsplitsum.so" PYTHONPATH="$SS_SOURCE_DIR/python" PYTHONDONTWRITEBYTECODE=1 \
  "$py" "$js/engines/make_variants.py" babylon $size "$work/var" || exit 1
cp "$work/ref.png" "$work/out/reference.png"
node "$js/engines/run_babylon.mjs" "$work/ref.png" $W $cols $ev "$work/out" ok="$work/bake/babylon/environment.env" \
  faces="$work/var/faces.env" axis="$work/var/axis.env" schedule="$work/var/schedule.env" sh="$work/var/sh.env"
rc=$?
[ $rc -eq 0 ] && echo "test_engines: babylon: our .env within tolerance, every deliberate mistake breaks it"
exit $rc
