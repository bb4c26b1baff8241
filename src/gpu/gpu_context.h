/* The GPU filter's context (gpu.h), shared by its files: gpu_filter.c (create, destroy: buffers,
 * pipelines), gpu_record.c (descriptor sets, the recorded commands), gpu_run.c (mode a's runs and
 * timings). Internal header. */
#ifndef SS_GPU_CONTEXT_H
#define SS_GPU_CONTEXT_H

#include "gpu_layout.h"
#include "splitsum/gpu.h"
#include "vk.h"

#define GROUP 64       /* local_size_x of both shaders */
#define MAX_SETS 16    /* distinct (source, output) buffer pairs per context (mode b) */
#define PUSH_BYTES 64
#define CHUNKS 4       /* bindings per split buffer (src/gpu/shaders/split.glsl) */
#define SLOTS (SS_GPU_BINDINGS + 4 * (CHUNKS - 1)) /* every binding of the shaders */

/* The buffers that may be split over CHUNKS bindings: their order in split.glsl, or -1. */
static inline int ss_gpu_split_of(int b)
{
    return b == SS_GPU_GEOM ? 0 : b == SS_GPU_PERM ? 1 : b == SS_GPU_IDX ? 2 : b == SS_GPU_S ? 3 : -1;
}

/* Binding of chunk k of buffer b (k = 0: its own binding). */
static inline uint32_t ss_gpu_slot(int b, int k)
{
    return k == 0 ? (uint32_t)b : (uint32_t)(SS_GPU_BINDINGS + ss_gpu_split_of(b) * (CHUNKS - 1) + (k - 1));
}

/* The buffers uploaded once (the rest are per run). */
static inline int ss_gpu_uploaded(int b)
{
    return b == SS_GPU_GEOM || b == SS_GPU_PERM || b == SS_GPU_TAB || b == SS_GPU_IDX || b == SS_GPU_S;
}

enum { PIPE_PYRAMID, PIPE_GATHER, PIPES };

typedef struct set_key {
    VkBuffer src, out;
    VkDeviceSize src_off, out_off;
    VkDescriptorSet set;
} set_key;

struct ss_gpu_filter {
    ss_vk vk;
    ss_fast_filter *cpu;
    ss_gpu_layout L;
    ss_vk_buffer buf[SS_GPU_BINDINGS]; /* src / out: mode (a)'s host-visible ones */
    ss_vk_buffer staging;
    int uploaded;
    VkShaderModule mod[PIPES];
    VkDescriptorSetLayout dsl;
    VkPipelineLayout layout;
    VkPipeline pipe[PIPES];
    VkDescriptorPool pool;
    set_key sets[MAX_SETS];
    int nsets;
    /* mode (a) */
    VkCommandPool cmd_pool;
    VkCommandBuffer cmd;
    VkFence fence;
    VkQueryPool queries;
    int nqueries, timed;
    double ms[2 + 2 * SS_MAX_LEVELS];
    size_t table_bytes, work_bytes;
    VkDeviceSize chunk; /* bytes per binding of a split buffer */
    int split;          /* 1: some buffer spans several bindings (split.glsl's SPLIT) */
    uint32_t shift;     /* log2 of the words per chunk (CHUNK_SHIFT), 31 when not split */
};

/* An SS_ERR_* for a failed Vulkan call. */
ss_status ss_gpu_vkfail(ss_error *err, const char *what, VkResult r);
/* The descriptor set of a (source, output) pair (gpu_record.c). */
ss_status ss_gpu_set(ss_gpu_filter *f, VkBuffer src, VkDeviceSize so, VkBuffer out, VkDeviceSize oo,
                     VkDescriptorSet *set, ss_error *err);
/* A global memory barrier. */
void ss_gpu_barrier(const ss_gpu_filter *f, VkCommandBuffer cb, VkPipelineStageFlags from, VkAccessFlags wrote,
                    VkPipelineStageFlags to, VkAccessFlags reads);
/* The upload (first time), stage 0 and stage 1 into cb. */
void ss_gpu_record(ss_gpu_filter *f, VkCommandBuffer cb, VkDescriptorSet set);

#endif
