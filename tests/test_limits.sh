#!/usr/bin/env bash
# --max-face-size and --memory-budget reach the loaders of every command: an input over a limit
# is refused before allocation with a message naming it, exit 1, and no output file.
set -u
: "${SPLITSUM:?}" "${SS_TEST_TMP:?}"
work="$SS_TEST_TMP/limits"; rm -rf "$work"; mkdir -p "$work"
fail=0; pass=0
check() { # description, expected exit, command...
  local what=$1 want=$2; shift 2
  "$@" >"$work/out.txt" 2>"$work/err.txt"; local rc=$?
  if [ "$rc" -ne "$want" ]; then echo "FAIL: $what: exit $rc, wanted $want"; cat "$work/err.txt"; fail=$((fail+1)); else pass=$((pass+1)); fi
}
check "make a 64 cube" 0 "$SPLITSUM" convert builtin:sky --size 64 -o "$work/sky64.ktx2"
for cmd in info sh; do
  check "$cmd over --max-face-size" 1 "$SPLITSUM" $cmd "$work/sky64.ktx2" --max-face-size 32
  grep -q "sky64.ktx2" "$work/err.txt" || { echo "FAIL: $cmd: message does not name the file"; fail=$((fail+1)); }
  check "$cmd over --memory-budget" 1 "$SPLITSUM" $cmd "$work/sky64.ktx2" --memory-budget 64K
done
for cmd in convert prefilter reference preview; do
  ext=ktx2; [ $cmd = preview ] && ext=png
  check "$cmd over --memory-budget" 1 "$SPLITSUM" $cmd "$work/sky64.ktx2" --memory-budget 64K -o "$work/o_$cmd.$ext"
  [ -e "$work/o_$cmd.$ext" ] && { echo "FAIL: $cmd left an output"; fail=$((fail+1)); }
done
check "bake over --max-face-size" 1 "$SPLITSUM" bake "$work/sky64.ktx2" --max-face-size 16 --quiet -o "$work/bake"
[ -e "$work/bake" ] && { echo "FAIL: bake left its folder"; fail=$((fail+1)); }
check "within the limits" 0 "$SPLITSUM" info "$work/sky64.ktx2" --max-face-size 64 --memory-budget 64M
check "bad budget" 2 "$SPLITSUM" info "$work/sky64.ktx2" --memory-budget 12Q
check "bad face limit" 2 "$SPLITSUM" info "$work/sky64.ktx2" --max-face-size 0
echo "test_limits: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
