#!/usr/bin/env bash
# The engine targets checked by the engines themselves (docs/engines.md): headless Chromium
# (Debian's chromium, WebGL through SwiftShader) renders spheres lit by `splitsum bake --target`
# output in Babylon.js (our .env, and our EXT_lights_image_based glTF through its glTF loader),
# Filament and the Khronos glTF Sample Viewer, reads the pixels back and compares them with
# `splitsum render`'s split-sum panel; each deliberate mistake
# (tests/js/engines/make_variants.py: face order, flipped axis, roughness schedule, SH or diffuse
# scale, the glTF's faces left in our own frame) must break the tolerance the real output keeps.
# Skips (77) where Chromium cannot start, and under the sanitizers / valgrind (system tools).
set -u
: "${SS_SOURCE_DIR:?}" "${SS_TEST_TMP:?}" "${SPLITSUM:?}" "${SS_BUILD_DIR:?}"
js=$SS_SOURCE_DIR/tests/js
py=/usr/bin/python3
if [ -n "${SS_SANITIZED:-}" ] || [ -n "${SS_VALGRIND:-}" ]; then
  echo "test_engines: skipped under the sanitizers / valgrind (chromium and python are system tools)"; exit 77
fi
if ! command -v node >/dev/null 2>&1; then echo "test_engines: skipped: node not found"; exit 77; fi
for m in puppeteer-core; do
  [ -d "$js/node_modules/$m" ] || { echo "test_engines: skipped: $js/node_modules/$m missing (run 'npm ci' in tests/js)"; exit 77; }
done
if ! "$py" -c "import numpy" 2>/dev/null; then
  echo "test_engines: skipped: $py with numpy is needed for the deliberate mistakes"; exit 77
fi
export PUPPETEER_SKIP_DOWNLOAD=1
work=$SS_TEST_TMP/engines
rm -rf "$work" && mkdir -p "$work/out"
size=64 W=256 cols=4 ev=-2
# the Charlie cube and the tables small: no sphere here shows sheen, and the viewer's DFG table at
# 64 instead of 128 moves no sphere's error by 0.01
"$SPLITSUM" bake --quiet -o "$work/bake" --target babylon,filament,khronos --size $size --charlie-size 16 \
  --lut-size 64 || exit 1
# the reference: the generic split-sum set shaded by splitsum itself (linear, clamp tonemap)
"$SPLITSUM" render builtin:sky -o "$work/ref.png" --size $W --cols $cols --materials metal,dielectric \
  --tonemap clamp --exposure $ev --samples 4 --env-size $size --threads 2 >/dev/null || exit 1
cp "$work/ref.png" "$work/out/reference.png"
rc=0 skipped=0
# engine, what bake wrote for it, the variants' suffix (-: a folder: the sample viewer's set, the
# glTF with its faces), its npm package, its deliberate mistakes (make_variants.py)
for spec in "babylon babylon/environment.env .env babylonjs faces,axis,schedule,sh" \
  "babylon_gltf khronos/ext_lights_image_based - babylonjs-loaders faces,axis,schedule,sh,unflipped" \
  "filament filament/filament_ibl.ktx .ktx filament faces,axis,schedule,sh" \
  "khronos khronos - @khronosgroup/gltf-viewer faces,axis,schedule,diffuse"; do
  set -- $spec
  ext=$3
  [ "$ext" = - ] && ext=
  [ -d "$js/node_modules/$4" ] || { echo "test_engines: $1: skipped: $js/node_modules/$4 missing"; exit 1; }
  SPLITSUM_LIBRARY="$SS_BUILD_DIR/libsplitsum.so" PYTHONPATH="$SS_SOURCE_DIR/python" PYTHONDONTWRITEBYTECODE=1 \
    "$py" "$js/engines/make_variants.py" "$1" $size "$work/var_$1" "$work/bake/$2" || exit 1
  cases=()
  for m in ${5//,/ }; do cases+=("$m=$work/var_$1/$m$ext"); done
  node "$js/engines/run_engine.mjs" "$1" "$work/ref.png" $W $cols $ev "$work/out" ok="$work/bake/$2" "${cases[@]}"
  r=$?
  case $r in
    0) echo "test_engines: $1: our file within tolerance, every deliberate mistake breaks it" ;;
    77) skipped=1 ;;
    *) rc=1 ;;
  esac
done
[ $rc -eq 0 ] && [ $skipped -eq 1 ] && exit 77
exit $rc
