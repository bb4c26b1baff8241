#!/bin/bash
# test_gpu under the Khronos validation layer with synchronization validation: the library's
# Vulkan use (both modes, the split bindings) must raise no error and no hazard (a removed barrier
# between pyramid levels raised 214 SYNC- reports when this was written). Skips (77) without the
# layer (Debian vulkan-validationlayers), under the sanitizers and valgrind, and where test_gpu
# itself skips (no device).
set -u
: "${SS_BUILD_DIR:?}" "${SS_TEST_TMP:?}"
[ -n "${SS_VALGRIND:-}${SS_SANITIZED:-}" ] && { echo "test_gpu_validation: skipped under the sanitizers / valgrind"; exit 77; }
found=
for d in /usr/share/vulkan/explicit_layer.d /usr/local/share/vulkan/explicit_layer.d /etc/vulkan/explicit_layer.d; do
    [ -f "$d/VkLayer_khronos_validation.json" ] && found=1
done
[ -n "$found" ] || { echo "test_gpu_validation: skipped: no Vulkan validation layer (Debian vulkan-validationlayers)"; exit 77; }
log="$SS_TEST_TMP/gpu_validation.log"
VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation \
VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT \
    "$SS_BUILD_DIR/test_gpu" > "$log" 2>&1
rc=$?
[ $rc -eq 77 ] && { echo "test_gpu_validation: skipped: $(tail -1 "$log")"; exit 77; }
n=$(grep -c "Validation Error\|VUID-\|SYNC-" "$log")
tail -1 "$log"
if [ $rc -ne 0 ] || [ "$n" -ne 0 ]; then
    grep -m 5 "Validation Error\|VUID-\|SYNC-" "$log" | cut -c1-400
    echo "FAIL: test_gpu under the validation layer: exit $rc, $n reports (full log: $log)"
    exit 1
fi
echo "test_gpu_validation: no validation or synchronization reports"
