#!/usr/bin/env bash
# python/splitsum's pytest suite over the built libsplitsum.so, with Debian's /usr/bin/python3
# (python3-numpy, python3-pytest; a pyenv python3 on PATH may lack numpy). Skips (77) where
# those are missing, and under the sanitizers / valgrind: an ASan library cannot be loaded by
# an uninstrumented interpreter, and memcheck would trace python itself.
set -uo pipefail
: "${SS_BUILD_DIR:?}" "${SS_SOURCE_DIR:?}" "${SS_TEST_TMP:?}" "${SPLITSUM:?}"
py=/usr/bin/python3
if [ -n "${SS_SANITIZED:-}" ] || [ -n "${SS_VALGRIND:-}" ]; then
  echo "test_python: skipped under the sanitizers / valgrind (python is a system tool)"; exit 77
fi
if ! [ -x "$py" ] || ! "$py" -c "import numpy, pytest" 2>/dev/null; then
  echo "test_python: skipped: $py with numpy and pytest is needed (apt-get install python3-numpy python3-pytest)"
  exit 77
fi
lib="$SS_BUILD_DIR/libsplitsum.so"
[ -e "$lib" ] || { echo "test_python: $lib missing (the splitsum_shared target)" >&2; exit 1; }
work="$SS_TEST_TMP/python"
rm -rf "$work" && mkdir -p "$work"
SPLITSUM_LIBRARY="$lib" SPLITSUM="$SPLITSUM" SS_SHARED_DATA="${SS_SHARED_DATA:-}" PYTHONDONTWRITEBYTECODE=1 \
  "$py" -m pytest -q -p no:cacheprovider --basetemp="$work" "$SS_SOURCE_DIR/python/tests"
rc=$?
# pytest exits 5 when it collected no test: that is a broken suite, not a pass
if [ $rc -eq 5 ]; then echo "test_python: pytest collected no tests" >&2; exit 1; fi
exit $rc
