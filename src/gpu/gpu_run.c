/* The GPU filter on its own device (gpu.h, mode a): upload a probe, submit, wait, read back;
 * the timestamps. */
#include <string.h>

#include "gpu_context.h"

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
    if ((st = ss_gpu_set(f, f->buf[SS_GPU_SRC].buf, 0, f->buf[SS_GPU_OUT].buf, 0, &set, err)) != SS_OK)
        return st;
    int first = !f->uploaded;
    f->timed = f->queries != VK_NULL_HANDLE;
    VkCommandBufferBeginInfo bi = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                   .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
    VkResult r = vk->d.vkBeginCommandBuffer(f->cmd, &bi);
    if (r != VK_SUCCESS)
        return ss_gpu_vkfail(err, "vkBeginCommandBuffer", r);
    ss_gpu_record(f, f->cmd, set);
    ss_gpu_barrier(f, f->cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
            VK_ACCESS_HOST_READ_BIT);
    if ((r = vk->d.vkEndCommandBuffer(f->cmd)) != VK_SUCCESS)
        return ss_gpu_vkfail(err, "vkEndCommandBuffer", r);
    VkSubmitInfo si = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &f->cmd};
    if ((r = vk->d.vkQueueSubmit(vk->queue, 1, &si, f->fence)) != VK_SUCCESS)
        return ss_gpu_vkfail(err, "vkQueueSubmit", r);
    r = vk->d.vkWaitForFences(vk->device, 1, &f->fence, VK_TRUE, UINT64_MAX);
    vk->d.vkResetFences(vk->device, 1, &f->fence);
    if (r != VK_SUCCESS)
        return ss_gpu_vkfail(err, "vkWaitForFences", r);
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
