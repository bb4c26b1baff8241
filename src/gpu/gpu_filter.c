/* The fast filter as Vulkan compute (gpu.h): buffers, pipelines, recording, mode (a)'s runs. */
#include <stdlib.h>
#include <string.h>

#include "gpu_layout.h"
#include "splitsum/gpu.h"
#include "vk.h"

/* The SPIR-V of src/gpu/shaders, generated at build time (cmake/embed_spirv.cmake). */
extern const uint32_t ss_spv_pyramid[], ss_spv_gather[];
extern const size_t ss_spv_pyramid_words, ss_spv_gather_words;

#define GROUP 64       /* local_size_x of both shaders */
#define MAX_SETS 16    /* distinct (source, output) buffer pairs per context (mode b) */
#define PUSH_BYTES 64
#define CHUNKS 4       /* bindings per split buffer (src/gpu/shaders/split.glsl) */
#define SLOTS (SS_GPU_BINDINGS + 4 * (CHUNKS - 1)) /* every binding of the shaders */

/* The buffers that may be split over CHUNKS bindings, and their order in split.glsl. */
static const int split_of[SS_GPU_BINDINGS] = {-1, -1, 0, -1, -1, 1, -1, 2, 3};

/* Binding of chunk k of buffer b (k = 0: its own binding). */
static uint32_t slot(int b, int k)
{
    return k == 0 ? (uint32_t)b : (uint32_t)(SS_GPU_BINDINGS + split_of[b] * (CHUNKS - 1) + (k - 1));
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

static const char *const buffer_names[SS_GPU_BINDINGS] = {"source", "output", "geometry", "pyramid sums",
                                                          "gather records", "face permutations",
                                                          "table offsets", "table indices", "table weights"};

void ss_gpu_desc_default(ss_gpu_desc *g)
{
    memset(g, 0, sizeof *g);
    g->device_index = -1;
}

static int uploaded_binding(int b)
{
    return b == SS_GPU_GEOM || b == SS_GPU_PERM || b == SS_GPU_TAB || b == SS_GPU_IDX || b == SS_GPU_S;
}

static ss_status vkfail(ss_error *err, const char *what, VkResult r)
{
    return ss_error_set(err, r == VK_ERROR_OUT_OF_HOST_MEMORY || r == VK_ERROR_OUT_OF_DEVICE_MEMORY ? SS_ERR_NOMEM
                                                                                                    : SS_ERR_UNSUPPORTED,
                        "vulkan: %s failed (%d)", what, (int)r);
}

static ss_status create_pipelines(ss_gpu_filter *f, ss_error *err)
{
    ss_vk *vk = &f->vk;
    VkDescriptorSetLayoutBinding b[SLOTS];
    for (uint32_t i = 0; i < SLOTS; i++)
        b[i] = (VkDescriptorSetLayoutBinding){.binding = i, .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                              .descriptorCount = 1, .stageFlags = VK_SHADER_STAGE_COMPUTE_BIT};
    VkDescriptorSetLayoutCreateInfo dci = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                           .bindingCount = SLOTS, .pBindings = b};
    VkResult r = vk->d.vkCreateDescriptorSetLayout(vk->device, &dci, NULL, &f->dsl);
    if (r != VK_SUCCESS)
        return vkfail(err, "vkCreateDescriptorSetLayout", r);
    VkPushConstantRange pcr = {.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT, .size = PUSH_BYTES};
    VkPipelineLayoutCreateInfo pci = {.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, .setLayoutCount = 1,
                                      .pSetLayouts = &f->dsl, .pushConstantRangeCount = 1, .pPushConstantRanges = &pcr};
    if ((r = vk->d.vkCreatePipelineLayout(vk->device, &pci, NULL, &f->layout)) != VK_SUCCESS)
        return vkfail(err, "vkCreatePipelineLayout", r);
    const uint32_t *code[PIPES] = {ss_spv_pyramid, ss_spv_gather};
    uint32_t spec[2] = {f->shift, f->split ? VK_TRUE : VK_FALSE};
    VkSpecializationMapEntry se[2] = {{0, 0, 4}, {1, 4, 4}};
    VkSpecializationInfo si = {2, se, sizeof spec, spec};
    size_t words[PIPES] = {ss_spv_pyramid_words, ss_spv_gather_words};
    for (int p = 0; p < PIPES; p++) {
        VkShaderModuleCreateInfo mci = {.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO,
                                        .codeSize = words[p] * 4, .pCode = code[p]};
        if ((r = vk->d.vkCreateShaderModule(vk->device, &mci, NULL, &f->mod[p])) != VK_SUCCESS)
            return vkfail(err, "vkCreateShaderModule", r);
        VkComputePipelineCreateInfo cpi = {
            .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
            .stage = {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                      .stage = VK_SHADER_STAGE_COMPUTE_BIT, .module = f->mod[p], .pName = "main",
                      .pSpecializationInfo = &si},
            .layout = f->layout};
        if ((r = vk->d.vkCreateComputePipelines(vk->device, VK_NULL_HANDLE, 1, &cpi, NULL, &f->pipe[p])) != VK_SUCCESS)
            return vkfail(err, "vkCreateComputePipelines", r);
    }
    VkDescriptorPoolSize ps = {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, MAX_SETS * SLOTS};
    VkDescriptorPoolCreateInfo dpi = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, .maxSets = MAX_SETS,
                                      .poolSizeCount = 1, .pPoolSizes = &ps};
    if ((r = vk->d.vkCreateDescriptorPool(vk->device, &dpi, NULL, &f->pool)) != VK_SUCCESS)
        return vkfail(err, "vkCreateDescriptorPool", r);
    return SS_OK;
}

/* Device buffers for the tables and the working sums, and the staging copy of the tables. */
static ss_status create_buffers(ss_gpu_filter *f, VkDeviceSize max_binding, ss_error *err)
{
    ss_vk *vk = &f->vk;
    const ss_gpu_layout *L = &f->L;
    VkDeviceSize range = vk->props.limits.maxStorageBufferRange, staged = 0;
    if (vk->props.limits.maxPerStageDescriptorStorageBuffers < SLOTS ||
        vk->props.limits.maxDescriptorSetStorageBuffers < SLOTS)
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: the device binds %u storage buffers per stage, the "
                                                     "filter needs %d",
                            vk->props.limits.maxPerStageDescriptorStorageBuffers, SLOTS);
    /* A split buffer's chunks: a power of two of bytes (so the shaders split an index with a
     * shift), within the range and max_binding_bytes, a multiple of the offset alignment. */
    VkDeviceSize limit = max_binding && max_binding < range ? max_binding : range;
    f->chunk = 256;
    while (f->chunk * 2 <= limit)
        f->chunk *= 2;
    if (f->chunk > limit || f->chunk % vk->props.limits.minStorageBufferOffsetAlignment)
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: storage-buffer range %llu too small",
                            (unsigned long long)limit);
    for (int b = 0; b < SS_GPU_BINDINGS; b++) {
        size_t n = ss_gpu_layout_bytes(L, b);
        VkDeviceSize most = split_of[b] >= 0 ? CHUNKS * f->chunk : range;
        if (n > most)
            return ss_error_set(err, SS_ERR_LIMIT,
                                "vulkan: the %s (%zu bytes) exceed %s (%llu bytes) at source %d, output %d",
                                buffer_names[b], n, split_of[b] >= 0 ? "four storage-buffer bindings" :
                                "the device's maxStorageBufferRange", (unsigned long long)most, L->w0, L->size);
        if (split_of[b] >= 0 && n > f->chunk)
            f->split = 1;
    }
    f->shift = 31;
    if (f->split)
        for (f->shift = 0; ((VkDeviceSize)4 << f->shift) < f->chunk; f->shift++)
            ;
    ss_status st;
    for (int b = 0; b < SS_GPU_BINDINGS; b++) {
        int io = b == SS_GPU_SRC || b == SS_GPU_OUT;
        if (io && !vk->own)
            continue; /* the engine's */
        if ((st = ss_vk_buffer_create(vk, ss_gpu_layout_bytes(L, b), io, &f->buf[b], err)) != SS_OK)
            return st;
        if (uploaded_binding(b))
            staged += ss_gpu_layout_bytes(L, b), f->table_bytes += ss_gpu_layout_bytes(L, b);
        else if (!io)
            f->work_bytes += ss_gpu_layout_bytes(L, b);
    }
    if ((st = ss_vk_buffer_create(vk, staged, 1, &f->staging, err)) != SS_OK)
        return st;
    void *mem[SS_GPU_BINDINGS] = {0};
    char *at = f->staging.map;
    for (int b = 0; b < SS_GPU_BINDINGS; b++)
        if (uploaded_binding(b))
            mem[b] = at, at += ss_gpu_layout_bytes(L, b);
    ss_gpu_layout_fill(L, f->cpu, mem);
    return SS_OK;
}

static ss_status create_mode_a(ss_gpu_filter *f, int timestamps, ss_error *err)
{
    ss_vk *vk = &f->vk;
    VkCommandPoolCreateInfo cpi = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
                                   .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT,
                                   .queueFamilyIndex = vk->family};
    VkResult r = vk->d.vkCreateCommandPool(vk->device, &cpi, NULL, &f->cmd_pool);
    if (r != VK_SUCCESS)
        return vkfail(err, "vkCreateCommandPool", r);
    VkCommandBufferAllocateInfo cai = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
                                       .commandPool = f->cmd_pool, .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
                                       .commandBufferCount = 1};
    if ((r = vk->d.vkAllocateCommandBuffers(vk->device, &cai, &f->cmd)) != VK_SUCCESS)
        return vkfail(err, "vkAllocateCommandBuffers", r);
    VkFenceCreateInfo fci = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    if ((r = vk->d.vkCreateFence(vk->device, &fci, NULL, &f->fence)) != VK_SUCCESS)
        return vkfail(err, "vkCreateFence", r);
    if (timestamps && vk->props.limits.timestampComputeAndGraphics) {
        f->nqueries = f->L.plevels + f->L.levels; /* a start, then one per dispatch */
        VkQueryPoolCreateInfo qci = {.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                                     .queryType = VK_QUERY_TYPE_TIMESTAMP, .queryCount = (uint32_t)f->nqueries};
        if ((r = vk->d.vkCreateQueryPool(vk->device, &qci, NULL, &f->queries)) != VK_SUCCESS)
            return vkfail(err, "vkCreateQueryPool", r);
    }
    return SS_OK;
}

ss_status ss_gpu_filter_create(const ss_gpu_desc *g, const ss_fast_filter_desc *d, ss_gpu_filter **out,
                               ss_error *err)
{
    *out = NULL;
    ss_gpu_desc def;
    if (!g) {
        ss_gpu_desc_default(&def);
        g = &def;
    }
    ss_gpu_filter *f = calloc(1, sizeof *f);
    if (!f)
        return ss_error_set(err, SS_ERR_NOMEM, "gpu filter: cannot allocate the context");
    ss_status st = g->device ? ss_vk_adopt(&f->vk, g->instance, g->physical_device, g->device, g->queue_family,
                                           g->get_instance_proc_addr, err)
                             : ss_vk_create(&f->vk, g->device_index, err);
    if (st != SS_OK)
        goto fail;
    ss_fast_filter_desc cd = *d;
    cd.portable = 1; /* the gather the shaders repeat */
    if ((st = ss_fast_filter_create(&cd, &f->cpu, err)) != SS_OK)
        goto fail;
    ss_gpu_layout_init(&f->L, f->cpu);
    if ((st = create_buffers(f, g->max_binding_bytes, err)) != SS_OK || (st = create_pipelines(f, err)) != SS_OK)
        goto fail;
    if (f->vk.own && (st = create_mode_a(f, g->timestamps, err)) != SS_OK)
        goto fail;
    *out = f;
    return SS_OK;
fail:
    ss_gpu_filter_destroy(f);
    return st;
}

void ss_gpu_filter_destroy(ss_gpu_filter *f)
{
    if (!f)
        return;
    ss_vk *vk = &f->vk;
    if (vk->device) {
        const struct VolkDeviceTable *t = &vk->d;
        if (vk->own && t->vkDeviceWaitIdle)
            t->vkDeviceWaitIdle(vk->device);
        if (f->queries)
            t->vkDestroyQueryPool(vk->device, f->queries, NULL);
        if (f->fence)
            t->vkDestroyFence(vk->device, f->fence, NULL);
        if (f->cmd_pool)
            t->vkDestroyCommandPool(vk->device, f->cmd_pool, NULL);
        if (f->pool)
            t->vkDestroyDescriptorPool(vk->device, f->pool, NULL);
        for (int p = 0; p < PIPES; p++) {
            if (f->pipe[p])
                t->vkDestroyPipeline(vk->device, f->pipe[p], NULL);
            if (f->mod[p])
                t->vkDestroyShaderModule(vk->device, f->mod[p], NULL);
        }
        if (f->layout)
            t->vkDestroyPipelineLayout(vk->device, f->layout, NULL);
        if (f->dsl)
            t->vkDestroyDescriptorSetLayout(vk->device, f->dsl, NULL);
        for (int b = 0; b < SS_GPU_BINDINGS; b++)
            ss_vk_buffer_destroy(vk, &f->buf[b]);
        ss_vk_buffer_destroy(vk, &f->staging);
    }
    ss_vk_destroy(vk);
    ss_fast_filter_destroy(f->cpu);
    free(f);
}

const char *ss_gpu_filter_device_name(const ss_gpu_filter *f) { return f->vk.props.deviceName; }
int ss_gpu_filter_levels(const ss_gpu_filter *f) { return f->L.levels; }
size_t ss_gpu_filter_source_bytes(const ss_gpu_filter *f) { return f->L.words[SS_GPU_SRC] * 4; }
size_t ss_gpu_filter_output_bytes(const ss_gpu_filter *f) { return f->L.words[SS_GPU_OUT] * 4; }
size_t ss_gpu_filter_table_bytes(const ss_gpu_filter *f) { return f->table_bytes; }
size_t ss_gpu_filter_work_bytes(const ss_gpu_filter *f) { return f->work_bytes; }

/* The descriptor set for this (source, output) pair: sets are never updated once recorded (an
 * engine's earlier command buffer may still be pending), so each pair gets its own. */
static ss_status get_set(ss_gpu_filter *f, VkBuffer src, VkDeviceSize so, VkBuffer out, VkDeviceSize oo,
                         VkDescriptorSet *set, ss_error *err)
{
    for (int i = 0; i < f->nsets; i++)
        if (f->sets[i].src == src && f->sets[i].out == out && f->sets[i].src_off == so && f->sets[i].out_off == oo) {
            *set = f->sets[i].set;
            return SS_OK;
        }
    if (f->nsets == MAX_SETS)
        return ss_error_set(err, SS_ERR_LIMIT, "gpu filter: more than %d distinct source/output buffers", MAX_SETS);
    ss_vk *vk = &f->vk;
    VkDescriptorSetAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                      .descriptorPool = f->pool, .descriptorSetCount = 1, .pSetLayouts = &f->dsl};
    VkResult r = vk->d.vkAllocateDescriptorSets(vk->device, &ai, set);
    if (r != VK_SUCCESS)
        return vkfail(err, "vkAllocateDescriptorSets", r);
    VkDescriptorBufferInfo bi[SLOTS];
    VkWriteDescriptorSet w[SLOTS];
    int n = 0;
    for (int b = 0; b < SS_GPU_BINDINGS; b++)
        for (int k = 0; k < (split_of[b] >= 0 ? CHUNKS : 1); k++, n++) {
            VkDeviceSize bytes = f->buf[b].bytes, at = (VkDeviceSize)k * f->chunk;
            if (split_of[b] < 0)
                bi[n] = (VkDescriptorBufferInfo){f->buf[b].buf, 0, VK_WHOLE_SIZE};
            else if (at < bytes) /* chunk k, the last one shorter */
                bi[n] = (VkDescriptorBufferInfo){f->buf[b].buf, at, bytes - at < f->chunk ? bytes - at : f->chunk};
            else /* unused: a valid range that is never read */
                bi[n] = (VkDescriptorBufferInfo){f->buf[b].buf, 0, bytes < f->chunk ? bytes : f->chunk};
            w[n] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = *set,
                                          .dstBinding = slot(b, k), .descriptorCount = 1,
                                          .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, .pBufferInfo = &bi[n]};
        }
    bi[SS_GPU_SRC] = (VkDescriptorBufferInfo){src, so, ss_gpu_filter_source_bytes(f)};
    bi[SS_GPU_OUT] = (VkDescriptorBufferInfo){out, oo, ss_gpu_filter_output_bytes(f)};
    vk->d.vkUpdateDescriptorSets(vk->device, (uint32_t)n, w, 0, NULL);
    f->sets[f->nsets++] = (set_key){src, out, so, oo, *set};
    return SS_OK;
}

static void barrier(const ss_gpu_filter *f, VkCommandBuffer cb, VkPipelineStageFlags from, VkAccessFlags wrote,
                    VkPipelineStageFlags to, VkAccessFlags reads)
{
    VkMemoryBarrier mb = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = wrote, .dstAccessMask = reads};
    f->vk.d.vkCmdPipelineBarrier(cb, from, to, 0, 1, &mb, 0, NULL, 0, NULL);
}

/* One dispatch over n invocations: rows of at most 32768 groups (maxComputeWorkGroupCount[0] is
 * at least 65535), the shaders fold y back into the index. */
static void dispatch(const ss_gpu_filter *f, VkCommandBuffer cb, size_t n)
{
    uint32_t groups = (uint32_t)((n + GROUP - 1) / GROUP), gx = groups < 32768 ? groups : 32768;
    f->vk.d.vkCmdDispatch(cb, gx, (groups + gx - 1) / gx, 1);
}

static void stamp(const ss_gpu_filter *f, VkCommandBuffer cb, int *q)
{
    if (f->timed)
        f->vk.d.vkCmdWriteTimestamp(cb, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, f->queries, (uint32_t)(*q)++);
}

static void record(ss_gpu_filter *f, VkCommandBuffer cb, VkDescriptorSet set)
{
    const struct VolkDeviceTable *t = &f->vk.d;
    const ss_gpu_layout *L = &f->L;
    const VkPipelineStageFlags CS = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    if (!f->uploaded) {
        VkDeviceSize at = 0;
        for (int b = 0; b < SS_GPU_BINDINGS; b++)
            if (uploaded_binding(b)) {
                VkBufferCopy c = {at, 0, ss_gpu_layout_bytes(L, b)};
                t->vkCmdCopyBuffer(cb, f->staging.buf, f->buf[b].buf, 1, &c);
                at += c.size;
            }
        barrier(f, cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, CS, VK_ACCESS_SHADER_READ_BIT);
        f->uploaded = 1;
    }
    int q = 0;
    if (f->timed)
        t->vkCmdResetQueryPool(cb, f->queries, 0, (uint32_t)f->nqueries);
    stamp(f, cb, &q);
    t->vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, f->layout, 0, 1, &set, 0, NULL);
    /* Stage 0: level p from level p - 1 (p = 1: from the probe), a barrier between levels. */
    t->vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, f->pipe[PIPE_PYRAMID]);
    for (int p = 1; p < L->plevels; p++) {
        uint32_t w = (uint32_t)ss_level_size(L->w0, p);
        uint32_t pc[9] = {(uint32_t)p, w, (uint32_t)L->w0, (uint32_t)L->nu, (uint32_t)L->node[p],
                          (uint32_t)L->node[p - 1], (uint32_t)L->lev0, (uint32_t)L->geo, (uint32_t)L->om[0]};
        t->vkCmdPushConstants(cb, f->layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof pc, pc);
        dispatch(f, cb, (size_t)6 * w * w);
        barrier(f, cb, CS, VK_ACCESS_SHADER_WRITE_BIT, CS, VK_ACCESS_SHADER_READ_BIT);
        stamp(f, cb, &q);
    }
    /* Stage 1: the levels are independent (barriers only when timing each). */
    t->vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, f->pipe[PIPE_GATHER]);
    for (int l = 0; l < L->levels; l++) {
        const ss_fast_level *lv = ss_fast_filter_level(f->cpu, l);
        int p = l + L->shift;
        uint32_t w = (uint32_t)ss_level_size(L->size, l), mode = lv->start ? 2u : p == 0 ? 0u : 1u;
        float k1 = lv->k1;
        uint32_t pc[12] = {mode, w, (uint32_t)L->out[l], (uint32_t)L->dir[l], (uint32_t)L->tab[l],
                           (uint32_t)L->ent[l], (uint32_t)L->inv[l], 0, (uint32_t)L->node[p < L->plevels ? p : 0],
                           (uint32_t)L->om[p < L->plevels ? p : 0], (uint32_t)L->nu, (uint32_t)L->perm1};
        memcpy(&pc[7], &k1, sizeof k1);
        t->vkCmdPushConstants(cb, f->layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof pc, pc);
        dispatch(f, cb, (size_t)6 * w * w);
        if (f->timed)
            barrier(f, cb, CS, VK_ACCESS_SHADER_WRITE_BIT, CS, VK_ACCESS_SHADER_WRITE_BIT);
        stamp(f, cb, &q);
    }
}

ss_status ss_gpu_filter_record(ss_gpu_filter *f, void *command_buffer, uint64_t src_buffer, uint64_t src_offset,
                               uint64_t out_buffer, uint64_t out_offset, ss_error *err)
{
    if (!command_buffer || !src_buffer || !out_buffer)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "gpu filter: a command buffer and two buffers are needed");
    VkDescriptorSet set;
    ss_status st = get_set(f, (VkBuffer)src_buffer, src_offset, (VkBuffer)out_buffer, out_offset, &set, err);
    if (st != SS_OK)
        return st;
    record(f, (VkCommandBuffer)command_buffer, set);
    return SS_OK;
}

ss_status ss_gpu_filter_run(ss_gpu_filter *f, const ss_cubemap *src, ss_cubemap *out, ss_error *err)
{
    if (!f->vk.own)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "gpu filter: an engine's device records (ss_gpu_filter_record)");
    ss_status st = ss_fast_filter_check(f->cpu, src, out, err);
    if (st != SS_OK)
        return st;
    ss_vk *vk = &f->vk;
    const ss_gpu_layout *L = &f->L;
    memcpy(f->buf[SS_GPU_SRC].map, src->level[0], ss_gpu_filter_source_bytes(f));
    VkDescriptorSet set;
    if ((st = get_set(f, f->buf[SS_GPU_SRC].buf, 0, f->buf[SS_GPU_OUT].buf, 0, &set, err)) != SS_OK)
        return st;
    int first = !f->uploaded;
    f->timed = f->queries != VK_NULL_HANDLE;
    VkCommandBufferBeginInfo bi = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                   .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
    VkResult r = vk->d.vkBeginCommandBuffer(f->cmd, &bi);
    if (r != VK_SUCCESS)
        return vkfail(err, "vkBeginCommandBuffer", r);
    record(f, f->cmd, set);
    barrier(f, f->cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
            VK_ACCESS_HOST_READ_BIT);
    if ((r = vk->d.vkEndCommandBuffer(f->cmd)) != VK_SUCCESS)
        return vkfail(err, "vkEndCommandBuffer", r);
    VkSubmitInfo si = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &f->cmd};
    if ((r = vk->d.vkQueueSubmit(vk->queue, 1, &si, f->fence)) != VK_SUCCESS)
        return vkfail(err, "vkQueueSubmit", r);
    r = vk->d.vkWaitForFences(vk->device, 1, &f->fence, VK_TRUE, UINT64_MAX);
    vk->d.vkResetFences(vk->device, 1, &f->fence);
    if (r != VK_SUCCESS)
        return vkfail(err, "vkWaitForFences", r);
    if (first)
        ss_vk_buffer_destroy(vk, &f->staging); /* the tables are on the device now */
    const float *res = f->buf[SS_GPU_OUT].map;
    for (int l = 0; l < L->levels; l++) {
        size_t w = (size_t)ss_level_size(L->size, l);
        memcpy(out->level[l], res + L->out[l], 24 * w * w * sizeof(float));
    }
    if (f->timed) {
        uint64_t ts[3 + 2 * SS_MAX_LEVELS];
        if (vk->d.vkGetQueryPoolResults(vk->device, f->queries, 0, (uint32_t)f->nqueries, sizeof ts, ts,
                                        sizeof ts[0], VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT) == VK_SUCCESS) {
            double ns = vk->props.limits.timestampPeriod * 1e-6; /* ticks -> ms */
            int np = L->plevels - 1, s0 = np; /* ts[0] start, ts[1..np] stage 0 levels, then stage 1 */
            f->ms[0] = (double)(ts[s0] - ts[0]) * ns;
            f->ms[1] = (double)(ts[s0 + L->levels] - ts[s0]) * ns;
            for (int i = 0; i < np + L->levels; i++)
                f->ms[2 + i] = (double)(ts[i + 1] - ts[i]) * ns;
        }
    }
    return SS_OK;
}

int ss_gpu_filter_timing_count(const ss_gpu_filter *f)
{
    return f->queries ? 2 + (f->L.plevels - 1) + f->L.levels : 0;
}

int ss_gpu_filter_timings(const ss_gpu_filter *f, double *ms, int n)
{
    int c = ss_gpu_filter_timing_count(f);
    c = c < n ? c : n;
    memcpy(ms, f->ms, (size_t)c * sizeof *ms);
    return c;
}
