/* gpu.h in a build without the Vulkan backend (SPLITSUM_GPU off): creating a context fails with
 * a message; nothing else can be reached without one. */
#include <string.h>

#include "splitsum/gpu.h"

void ss_gpu_desc_default(ss_gpu_desc *g)
{
    memset(g, 0, sizeof *g);
    g->device_index = -1;
}

ss_status ss_gpu_filter_create(const ss_gpu_desc *g, const ss_fast_filter_desc *d, ss_gpu_filter **out, ss_error *err)
{
    (void)g, (void)d;
    *out = NULL;
    return ss_error_set(err, SS_ERR_UNSUPPORTED,
                        "vulkan: this splitsum was built without the Vulkan backend (needs volk: Debian "
                        "libvulkan-volk-dev, and glslang-tools)");
}

void ss_gpu_filter_destroy(ss_gpu_filter *f) { (void)f; }
const char *ss_gpu_filter_device_name(const ss_gpu_filter *f) { return (void)f, ""; }
int ss_gpu_filter_levels(const ss_gpu_filter *f) { return (void)f, 0; }
size_t ss_gpu_filter_source_bytes(const ss_gpu_filter *f) { return (void)f, 0; }
size_t ss_gpu_filter_output_bytes(const ss_gpu_filter *f) { return (void)f, 0; }
size_t ss_gpu_filter_table_bytes(const ss_gpu_filter *f) { return (void)f, 0; }
size_t ss_gpu_filter_work_bytes(const ss_gpu_filter *f) { return (void)f, 0; }

ss_status ss_gpu_filter_run(ss_gpu_filter *f, const ss_cubemap *src, ss_cubemap *out, ss_error *err)
{
    (void)f, (void)src, (void)out;
    return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: built without the Vulkan backend");
}

ss_status ss_gpu_filter_record(ss_gpu_filter *f, void *command_buffer, uint64_t src_buffer, uint64_t src_offset,
                               uint64_t out_buffer, uint64_t out_offset, ss_error *err)
{
    (void)f, (void)command_buffer, (void)src_buffer, (void)src_offset, (void)out_buffer, (void)out_offset;
    return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: built without the Vulkan backend");
}

int ss_gpu_filter_timing_count(const ss_gpu_filter *f) { return (void)f, 0; }
int ss_gpu_filter_timings(const ss_gpu_filter *f, double *ms, int n) { return (void)f, (void)ms, (void)n, 0; }
