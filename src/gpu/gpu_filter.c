/* The GPU filter's context (gpu.h): device, buffers, pipelines; creation and destruction. */
#include <stdlib.h>
#include <string.h>

#include "gpu_context.h"

/* The SPIR-V of src/gpu/shaders, generated at build time (cmake/embed_spirv.cmake). */
extern const uint32_t ss_spv_pyramid[], ss_spv_gather[];
extern const size_t ss_spv_pyramid_words, ss_spv_gather_words;

static const char *const buffer_names[SS_GPU_BINDINGS] = {"source", "output", "geometry", "pyramid sums",
                                                          "gather records", "face permutations",
                                                          "table offsets", "table indices", "table weights"};

void ss_gpu_desc_default(ss_gpu_desc *g)
{
    memset(g, 0, sizeof *g);
    g->device_index = -1;
}

ss_status ss_gpu_vkfail(ss_error *err, const char *what, VkResult r)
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
        return ss_gpu_vkfail(err, "vkCreateDescriptorSetLayout", r);
    VkPushConstantRange pcr = {.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT, .size = PUSH_BYTES};
    VkPipelineLayoutCreateInfo pci = {.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, .setLayoutCount = 1,
                                      .pSetLayouts = &f->dsl, .pushConstantRangeCount = 1, .pPushConstantRanges = &pcr};
    if ((r = vk->d.vkCreatePipelineLayout(vk->device, &pci, NULL, &f->layout)) != VK_SUCCESS)
        return ss_gpu_vkfail(err, "vkCreatePipelineLayout", r);
    const uint32_t *code[PIPES] = {ss_spv_pyramid, ss_spv_gather};
    uint32_t spec[2] = {f->shift, f->split ? VK_TRUE : VK_FALSE};
    VkSpecializationMapEntry se[2] = {{0, 0, 4}, {1, 4, 4}};
    VkSpecializationInfo si = {2, se, sizeof spec, spec};
    size_t words[PIPES] = {ss_spv_pyramid_words, ss_spv_gather_words};
    for (int p = 0; p < PIPES; p++) {
        VkShaderModuleCreateInfo mci = {.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO,
                                        .codeSize = words[p] * 4, .pCode = code[p]};
        if ((r = vk->d.vkCreateShaderModule(vk->device, &mci, NULL, &f->mod[p])) != VK_SUCCESS)
            return ss_gpu_vkfail(err, "vkCreateShaderModule", r);
        VkComputePipelineCreateInfo cpi = {
            .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
            .stage = {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                      .stage = VK_SHADER_STAGE_COMPUTE_BIT, .module = f->mod[p], .pName = "main",
                      .pSpecializationInfo = &si},
            .layout = f->layout};
        if ((r = vk->d.vkCreateComputePipelines(vk->device, VK_NULL_HANDLE, 1, &cpi, NULL, &f->pipe[p])) != VK_SUCCESS)
            return ss_gpu_vkfail(err, "vkCreateComputePipelines", r);
    }
    VkDescriptorPoolSize ps = {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, MAX_SETS * SLOTS};
    VkDescriptorPoolCreateInfo dpi = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, .maxSets = MAX_SETS,
                                      .poolSizeCount = 1, .pPoolSizes = &ps};
    if ((r = vk->d.vkCreateDescriptorPool(vk->device, &dpi, NULL, &f->pool)) != VK_SUCCESS)
        return ss_gpu_vkfail(err, "vkCreateDescriptorPool", r);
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
        VkDeviceSize most = ss_gpu_split_of(b) >= 0 ? CHUNKS * f->chunk : range;
        if (n > most)
            return ss_error_set(err, SS_ERR_LIMIT,
                                "vulkan: the %s (%zu bytes) exceed %s (%llu bytes) at source %d, output %d",
                                buffer_names[b], n, ss_gpu_split_of(b) >= 0 ? "four storage-buffer bindings" :
                                "the device's maxStorageBufferRange", (unsigned long long)most, L->w0, L->size);
        if (ss_gpu_split_of(b) >= 0 && n > f->chunk)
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
        if (ss_gpu_uploaded(b))
            staged += ss_gpu_layout_bytes(L, b), f->table_bytes += ss_gpu_layout_bytes(L, b);
        else if (!io)
            f->work_bytes += ss_gpu_layout_bytes(L, b);
    }
    if ((st = ss_vk_buffer_create(vk, staged, 1, &f->staging, err)) != SS_OK)
        return st;
    void *mem[SS_GPU_BINDINGS] = {0};
    char *at = f->staging.map;
    for (int b = 0; b < SS_GPU_BINDINGS; b++)
        if (ss_gpu_uploaded(b))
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
        return ss_gpu_vkfail(err, "vkCreateCommandPool", r);
    VkCommandBufferAllocateInfo cai = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
                                       .commandPool = f->cmd_pool, .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
                                       .commandBufferCount = 1};
    if ((r = vk->d.vkAllocateCommandBuffers(vk->device, &cai, &f->cmd)) != VK_SUCCESS)
        return ss_gpu_vkfail(err, "vkAllocateCommandBuffers", r);
    VkFenceCreateInfo fci = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    if ((r = vk->d.vkCreateFence(vk->device, &fci, NULL, &f->fence)) != VK_SUCCESS)
        return ss_gpu_vkfail(err, "vkCreateFence", r);
    if (timestamps && vk->props.limits.timestampComputeAndGraphics) {
        f->nqueries = f->L.plevels + f->L.levels; /* a start, then one per dispatch */
        VkQueryPoolCreateInfo qci = {.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                                     .queryType = VK_QUERY_TYPE_TIMESTAMP, .queryCount = (uint32_t)f->nqueries};
        if ((r = vk->d.vkCreateQueryPool(vk->device, &qci, NULL, &f->queries)) != VK_SUCCESS)
            return ss_gpu_vkfail(err, "vkCreateQueryPool", r);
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
    if (d->lobe != SS_LOBE_GGX || d->weight != SS_WEIGHT_KARIS) {
        st = ss_error_set(err, SS_ERR_UNSUPPORTED, "gpu filter: the shaders gather GGX with karis weighting only");
        goto fail;
    }
    ss_fast_filter_desc cd = *d;
    cd.portable = 1; /* the gather the shaders repeat */
    if ((st = ss_fast_filter_create(&cd, &f->cpu, err)) != SS_OK)
        goto fail;
    if (ss_fast_filter_source_shift(f->cpu) < 0) {
        /* The CPU context's r = 0 levels of such a source are an area resample the shaders
         * do not have. */
        st = ss_error_set(err, SS_ERR_UNSUPPORTED, "gpu filter: the source face width %d is not the output %d times a "
                                                   "power of two", d->source_size, d->size);
        goto fail;
    }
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
