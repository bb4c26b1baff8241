/* splitsum/gpu.h - the fast filter (fastfilter.h) as Vulkan compute.
 *
 * The same two stages as the CPU context, as compute dispatches: stage 0 builds the source
 * pyramid with its flux moments and gather records from the probe (one dispatch per pyramid
 * level), stage 1 gathers every output level through the CPU context's tables (one dispatch per
 * level). The output equals the CPU's portable gather (desc.portable = 1) to float rounding:
 * the shaders repeat its arithmetic in its order, without fma (docs/gpu.md).
 *
 * Vulkan is loaded at run time through volk: the library has no link-time dependency on the
 * loader; where there is no loader or no device with a compute queue, create fails with
 * SS_ERR_UNSUPPORTED and a message naming what is missing.
 *
 * Two modes:
 *   (a) the library's own device: desc->device == NULL. It creates an instance, picks a device
 *       (desc->device_index, -1: the first with a compute queue, discrete first) and a queue, and
 *       ss_gpu_filter_run uploads a probe, filters it, waits and reads the chain back.
 *   (b) the engine's device: instance, physical_device, device and queue_family set (the
 *       engine's handles, cast to void *). ss_gpu_filter_record only records commands into the
 *       engine's command buffer: the first call also records the one-time copy of the tables
 *       from a host-visible staging buffer (kept until destroy), so that command buffer must be
 *       submitted before, or with, any later one. Nothing is submitted and nothing waits; the
 *       engine submits and synchronises. The queue family must support compute. Its buffers:
 *         source  level 0 of the probe, RGBA32F, face-major (face, row, column; cubemap.h's
 *                 faces and orientation): 6 * source_size^2 * 16 bytes, usage STORAGE_BUFFER;
 *         output  every level of the chain, each RGBA32F face-major, level after level (the
 *                 layout of ss_cubemap.data): ss_gpu_filter_output_bytes, usage STORAGE_BUFFER.
 *       Storage buffers, not images: the gathers address texels by table index. Before the
 *       recorded commands the source must be visible to compute-shader reads; after them the
 *       output is written by compute shaders (the engine adds its barrier for its consumer). The
 *       offsets must be multiples of the device's minStorageBufferOffsetAlignment.
 *       The context may be destroyed only after the engine's submissions that use it completed.
 *
 * Tables and geometry are uploaded once per context; each run reads only the probe. A binding
 * addresses at most maxStorageBufferRange bytes (128 MiB on lavapipe): the geometry, the face
 * permutations and the table's indices and weights are split over up to four bindings each
 * where they are larger; the other buffers (the engine's included) must fit one. Otherwise create
 * fails with SS_ERR_LIMIT naming the buffer (docs/gpu.md lists the bytes per size).
 *
 * Thread safety: one context per thread at a time; contexts share no state but volk's loader
 * entry (loaded once per process, thread-safely). The output is deterministic: the same bits on
 * every run on a device. */
#ifndef SPLITSUM_GPU_H
#define SPLITSUM_GPU_H

#include <stddef.h>
#include <stdint.h>

#include "splitsum/cubemap.h"
#include "splitsum/error.h"
#include "splitsum/fastfilter.h"
#include "splitsum/prefilter.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ss_gpu_filter ss_gpu_filter;

typedef struct ss_gpu_desc {
    /* Mode (b): the engine's handles (VkInstance, VkPhysicalDevice, VkDevice), or NULL for (a). */
    void *instance, *physical_device, *device;
    uint32_t queue_family; /* (b): the family of the queues the engine submits the commands to */
    void *get_instance_proc_addr; /* (b) optional: the engine's PFN_vkGetInstanceProcAddr */
    int device_index;  /* (a): physical device to use, -1 = the first suitable (discrete first) */
    int timestamps;    /* (a): 1 = time each dispatch (ss_gpu_filter_timings) */
    size_t max_binding_bytes; /* 0 = the device's maxStorageBufferRange; smaller splits the
                                 tables over more bindings sooner (tests) */
} ss_gpu_desc;

void ss_gpu_desc_default(ss_gpu_desc *g);

/* Builds the CPU tables (ss_fast_filter_create with d; d->portable is implied) and uploads them.
 * (a) creates the device; (b) uses the engine's. */
ss_status ss_gpu_filter_create(const ss_gpu_desc *g, const ss_fast_filter_desc *d, ss_gpu_filter **out,
                               ss_error *err);
void ss_gpu_filter_destroy(ss_gpu_filter *f);

/* The device's name (VkPhysicalDeviceProperties::deviceName). */
const char *ss_gpu_filter_device_name(const ss_gpu_filter *f);
/* Output levels of the chain and the byte sizes of the engine's buffers (mode b). */
int ss_gpu_filter_levels(const ss_gpu_filter *f);
size_t ss_gpu_filter_source_bytes(const ss_gpu_filter *f);
size_t ss_gpu_filter_output_bytes(const ss_gpu_filter *f);
/* Device memory the context holds: tables + geometry (uploaded once), and the per-run working
 * buffers (pyramid sums and records). */
size_t ss_gpu_filter_table_bytes(const ss_gpu_filter *f);
size_t ss_gpu_filter_work_bytes(const ss_gpu_filter *f);

/* Mode (a): filters src (level 0 of face width source_size) into out (ss_fast_filter_check's
 * rules: face width size, at least the context's levels). Waits for the device. */
ss_status ss_gpu_filter_run(ss_gpu_filter *f, const ss_cubemap *src, ss_cubemap *out, ss_error *err);

/* Mode (b): records stage 0 and stage 1 (and, the first time, the tables' upload) into the
 * engine's command buffer (a VkCommandBuffer in the recording state, of queue_family), reading
 * src_buffer at src_offset and writing out_buffer at out_offset (VkBuffer handles). */
ss_status ss_gpu_filter_record(ss_gpu_filter *f, void *command_buffer, uint64_t src_buffer, uint64_t src_offset,
                               uint64_t out_buffer, uint64_t out_offset, ss_error *err);

/* Mode (a) with desc->timestamps: the last run's times in milliseconds: ms[0] stage 0, ms[1]
 * stage 1, then stage 0 per pyramid level >= 1 and stage 1 per output level (ss_gpu_filter_timing_count
 * values in all). Returns the count written (0 when not timed). */
int ss_gpu_filter_timing_count(const ss_gpu_filter *f);
int ss_gpu_filter_timings(const ss_gpu_filter *f, double *ms, int n);

/* ss_prefilter's fast method in one call on the library's own device (mode a): opt as for
 * ss_prefilter (GGX, karis weighting, method default or fast; size, levels, mapping,
 * tolerance; threads / executor / cancel for building the tables). device_index: -1 = the first
 * suitable device. device_name (may be NULL) receives the device's name. The same output as
 * ss_prefilter with method fast and the portable gather, to float rounding. */
ss_status ss_gpu_prefilter(const ss_cubemap *src, const ss_prefilter_options *opt, int device_index,
                           ss_cubemap *out, char *device_name, size_t name_size, ss_error *err);

#ifdef __cplusplus
}
#endif

#endif
