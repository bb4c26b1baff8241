/* The GPU filter's commands (gpu.h): descriptor sets per buffer pair, the upload, stage 0 and
 * stage 1, and mode (b)'s entry. */
#include <string.h>

#include "gpu_context.h"

/* The descriptor set for this (source, output) pair: sets are never updated once recorded (an
 * engine's earlier command buffer may still be pending), so each pair gets its own. */
ss_status ss_gpu_set(ss_gpu_filter *f, VkBuffer src, VkDeviceSize so, VkBuffer out, VkDeviceSize oo,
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
        return ss_gpu_vkfail(err, "vkAllocateDescriptorSets", r);
    VkDescriptorBufferInfo bi[SLOTS];
    VkWriteDescriptorSet w[SLOTS];
    int n = 0;
    for (int b = 0; b < SS_GPU_BINDINGS; b++)
        for (int k = 0; k < (ss_gpu_split_of(b) >= 0 ? CHUNKS : 1); k++, n++) {
            VkDeviceSize bytes = f->buf[b].bytes, at = (VkDeviceSize)k * f->chunk;
            if (ss_gpu_split_of(b) < 0)
                bi[n] = (VkDescriptorBufferInfo){f->buf[b].buf, 0, VK_WHOLE_SIZE};
            else if (at < bytes) /* chunk k, the last one shorter */
                bi[n] = (VkDescriptorBufferInfo){f->buf[b].buf, at, bytes - at < f->chunk ? bytes - at : f->chunk};
            else /* unused: a valid range that is never read */
                bi[n] = (VkDescriptorBufferInfo){f->buf[b].buf, 0, bytes < f->chunk ? bytes : f->chunk};
            w[n] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = *set,
                                          .dstBinding = ss_gpu_slot(b, k), .descriptorCount = 1,
                                          .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, .pBufferInfo = &bi[n]};
        }
    bi[SS_GPU_SRC] = (VkDescriptorBufferInfo){src, so, ss_gpu_filter_source_bytes(f)};
    bi[SS_GPU_OUT] = (VkDescriptorBufferInfo){out, oo, ss_gpu_filter_output_bytes(f)};
    vk->d.vkUpdateDescriptorSets(vk->device, (uint32_t)n, w, 0, NULL);
    f->sets[f->nsets++] = (set_key){src, out, so, oo, *set};
    return SS_OK;
}

void ss_gpu_barrier(const ss_gpu_filter *f, VkCommandBuffer cb, VkPipelineStageFlags from, VkAccessFlags wrote,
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

void ss_gpu_record(ss_gpu_filter *f, VkCommandBuffer cb, VkDescriptorSet set)
{
    const struct VolkDeviceTable *t = &f->vk.d;
    const ss_gpu_layout *L = &f->L;
    const VkPipelineStageFlags CS = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    if (!f->uploaded) {
        VkDeviceSize at = 0;
        for (int b = 0; b < SS_GPU_BINDINGS; b++)
            if (ss_gpu_uploaded(b)) {
                VkBufferCopy c = {at, 0, ss_gpu_layout_bytes(L, b)};
                t->vkCmdCopyBuffer(cb, f->staging.buf, f->buf[b].buf, 1, &c);
                at += c.size;
            }
        ss_gpu_barrier(f, cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, CS, VK_ACCESS_SHADER_READ_BIT);
        f->uploaded = 1;
    }
    int q = 0;
    if (f->timed)
        t->vkCmdResetQueryPool(cb, f->queries, 0, (uint32_t)f->nqueries);
    stamp(f, cb, &q);
    t->vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, f->layout, 0, 1, &set, 0, NULL);
    /* The previous run's stage 1 (an earlier command buffer of the engine, which may still be
     * executing) reads the sums and records this stage 0 rewrites: write-after-read, so an
     * execution dependency is enough. */
    ss_gpu_barrier(f, cb, CS, 0, CS, 0);
    /* Stage 0: level p from level p - 1 (p = 1: from the probe), a barrier between levels. */
    t->vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, f->pipe[PIPE_PYRAMID]);
    for (int p = 1; p < L->plevels; p++) {
        uint32_t w = (uint32_t)ss_level_size(L->w0, p);
        uint32_t pc[9] = {(uint32_t)p, w, (uint32_t)L->w0, (uint32_t)L->nu, (uint32_t)L->node[p],
                          (uint32_t)L->node[p - 1], (uint32_t)L->lev0, (uint32_t)L->geo, (uint32_t)L->om[0]};
        t->vkCmdPushConstants(cb, f->layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof pc, pc);
        dispatch(f, cb, (size_t)6 * w * w);
        ss_gpu_barrier(f, cb, CS, VK_ACCESS_SHADER_WRITE_BIT, CS, VK_ACCESS_SHADER_READ_BIT);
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
            ss_gpu_barrier(f, cb, CS, VK_ACCESS_SHADER_WRITE_BIT, CS, VK_ACCESS_SHADER_WRITE_BIT);
        stamp(f, cb, &q);
    }
}

ss_status ss_gpu_filter_record(ss_gpu_filter *f, void *command_buffer, uint64_t src_buffer, uint64_t src_offset,
                               uint64_t out_buffer, uint64_t out_offset, ss_error *err)
{
    if (!command_buffer || !src_buffer || !out_buffer)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "gpu filter: a command buffer and two buffers are needed");
    VkDescriptorSet set;
    ss_status st = ss_gpu_set(f, (VkBuffer)src_buffer, src_offset, (VkBuffer)out_buffer, out_offset, &set, err);
    if (st != SS_OK)
        return st;
    ss_gpu_record(f, (VkCommandBuffer)command_buffer, set);
    return SS_OK;
}
