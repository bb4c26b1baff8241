/* The Vulkan fast filter (gpu.h): its output equals the CPU's portable fast filter to 1e-5
 * relative per texel (built-in sky, a real map, an output smaller than the source), the
 * reference's properties through the GPU path (constant, single bright texel, rotation,
 * determinism), bit-identical repeated runs, and the engine's command-buffer path (mode b) gives
 * the bits of the library's own queue (mode a). Skips (77) without a Vulkan loader or device,
 * and under valgrind (memcheck would check Mesa's driver and JIT code, not ours). */
#include "prefilter_checks.h"

#include "splitsum/splitsum.h"

#ifdef SS_TEST_HAVE_VK
#include "gpu/vk.h"
#endif

static ss_status gpu_create(const ss_cubemap *src, const ss_prefilter_options *opt, ss_gpu_filter **g,
                            ss_error *err)
{
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, opt->size ? opt->size : src->size);
    d.source_size = src->size;
    /* ss_prefilter's rule: a chain asked longer than the cube's is cut to it. */
    d.levels = opt->levels < ss_full_chain_levels(d.size) ? opt->levels : ss_full_chain_levels(d.size);
    d.mapping = opt->mapping;
    d.threads = opt->threads;
    return ss_gpu_filter_create(NULL, &d, g, err);
}

/* ss_prefilter's signature over the GPU path, for prefilter_checks.h's battery. */
static ss_status gpu_prefilter(const ss_cubemap *src, const ss_prefilter_options *opt, ss_cubemap *out,
                               ss_error *err)
{
    return ss_gpu_prefilter(src, opt, -1, out, NULL, 0, err);
}

/* The CPU's portable fast filter, same context description. */
static ss_status cpu_portable(const ss_cubemap *src, const ss_prefilter_options *opt, ss_cubemap *out, ss_error *err)
{
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, opt->size ? opt->size : src->size);
    d.source_size = src->size;
    d.levels = opt->levels;
    d.mapping = opt->mapping;
    d.portable = 1;
    ss_fast_filter *f = NULL;
    ss_status st = ss_fast_filter_create(&d, &f, err);
    if (st == SS_OK && (st = ss_cubemap_alloc(out, d.size, d.levels, err)) == SS_OK &&
        (st = ss_fast_filter_run(f, src, out, 1, NULL, err)) != SS_OK)
        ss_cubemap_free(out);
    ss_fast_filter_destroy(f);
    return st;
}

/* Worst |gpu - cpu| / (|cpu| + floor) over every texel and channel, floor = 1e-6 of the level's
 * largest value (texels near black have no relative precision to keep). */
static double worst_diff(const ss_cubemap *a, const ss_cubemap *b, int *bits_equal)
{
    double worst = 0;
    *bits_equal = 1;
    for (int k = 0; k < b->levels; k++) {
        size_t n = (size_t)6 * ss_level_size(b->size, k) * ss_level_size(b->size, k) * 4;
        double peak = 0;
        for (size_t i = 0; i < n; i++)
            peak = fmax(peak, fabs(b->level[k][i]));
        for (size_t i = 0; i < n; i++) {
            double x = a->level[k][i], y = b->level[k][i];
            worst = fmax(worst, fabs(x - y) / (fabs(y) + 1e-6 * peak));
            if (memcmp(&a->level[k][i], &b->level[k][i], sizeof(float)))
                *bits_equal = 0;
        }
    }
    return worst;
}

static void check_equal_cpu(const char *what, const ss_cubemap *src, int size)
{
    ss_prefilter_options o;
    pc_options(&o, size, 0, SS_METHOD_FAST);
    ss_cubemap g, c;
    ss_error err;
    ss_status st = gpu_prefilter(src, &o, &g, &err);
    CHECK_MSG(st == SS_OK, "%s: %s", what, err.message);
    if (st != SS_OK)
        return;
    CHECK(cpu_portable(src, &o, &c, &err) == SS_OK);
    int same;
    double w = worst_diff(&g, &c, &same);
    printf("%s (source %d, output %d): GPU vs CPU portable: worst relative %.3g%s\n", what, src->size, size, w,
           same ? " (bit-identical)" : "");
    CHECK_MSG(w <= 1e-5, "%s: GPU vs CPU worst relative %.3g", what, w);
    ss_cubemap_free(&g);
    ss_cubemap_free(&c);
}

#ifdef SS_TEST_HAVE_VK
/* Mode (b): an "engine" device (the library's own helper stands in for the engine's code), its
 * buffers and command buffer; the library only records. Same bits as mode (a). */
static void check_engine_path(const ss_cubemap *src, int size, const ss_cubemap *expect)
{
    ss_error err;
    ss_vk e;
    if (ss_vk_create(&e, -1, &err) != SS_OK) {
        CHECK_MSG(0, "%s", err.message);
        ss_vk_destroy(&e);
        return;
    }
    ss_gpu_desc gd;
    ss_gpu_desc_default(&gd);
    gd.instance = e.instance, gd.physical_device = e.phys, gd.device = e.device, gd.queue_family = e.family;
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, size);
    d.source_size = src->size;
    ss_gpu_filter *g = NULL;
    ss_vk_buffer sb = {0}, ob = {0};
    VkCommandPool pool = VK_NULL_HANDLE;
    CHECK(ss_gpu_filter_create(&gd, &d, &g, &err) == SS_OK);
    /* The engine's buffers hold the data at an offset on the third pass (a second descriptor set;
     * 256 is a multiple of any minStorageBufferOffsetAlignment). */
    const size_t at = 256;
    if (g && ss_vk_buffer_create(&e, ss_gpu_filter_source_bytes(g) + at, 1, &sb, &err) == SS_OK &&
        ss_vk_buffer_create(&e, ss_gpu_filter_output_bytes(g) + at, 1, &ob, &err) == SS_OK) {
        VkCommandPoolCreateInfo cpi = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
                                       .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT,
                                       .queueFamilyIndex = e.family};
        CHECK(e.d.vkCreateCommandPool(e.device, &cpi, NULL, &pool) == VK_SUCCESS);
        VkCommandBuffer cb;
        VkCommandBufferAllocateInfo cai = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
                                           .commandPool = pool, .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
                                           .commandBufferCount = 1};
        CHECK(e.d.vkAllocateCommandBuffers(e.device, &cai, &cb) == VK_SUCCESS);
        /* Three times: the first records the tables' upload too, the third reads and writes at
         * an offset. */
        for (int pass = 0; pass < 3; pass++) {
            size_t off = pass == 2 ? at : 0;
            VkCommandBufferBeginInfo bi = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
            memset(sb.map, 0, ss_gpu_filter_source_bytes(g) + at);
            memcpy((char *)sb.map + off, src->level[0], ss_gpu_filter_source_bytes(g));
            memset(ob.map, 0, ss_gpu_filter_output_bytes(g) + at);
            CHECK(e.d.vkBeginCommandBuffer(cb, &bi) == VK_SUCCESS);
            CHECK(ss_gpu_filter_record(g, cb, (uint64_t)sb.buf, off, (uint64_t)ob.buf, off, &err) == SS_OK);
            VkMemoryBarrier mb = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT,
                                  .dstAccessMask = VK_ACCESS_HOST_READ_BIT};
            e.d.vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb,
                                     0, NULL, 0, NULL);
            CHECK(e.d.vkEndCommandBuffer(cb) == VK_SUCCESS);
            VkSubmitInfo si = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &cb};
            CHECK(e.d.vkQueueSubmit(e.queue, 1, &si, VK_NULL_HANDLE) == VK_SUCCESS);
            CHECK(e.d.vkQueueWaitIdle(e.queue) == VK_SUCCESS);
            CHECK_MSG(memcmp((char *)ob.map + off, expect->data, ss_gpu_filter_output_bytes(g)) == 0,
                      "engine command buffer (pass %d) differs from the library's queue", pass);
        }
        printf("engine command-buffer path: same bits as the library's queue\n");
    }
    if (pool)
        e.d.vkDestroyCommandPool(e.device, pool, NULL);
    ss_vk_buffer_destroy(&e, &sb);
    ss_vk_buffer_destroy(&e, &ob);
    ss_gpu_filter_destroy(g);
    ss_vk_destroy(&e);
}
#endif

int main(void)
{
    if (getenv("SS_VALGRIND")) {
        printf("test_gpu: skipped under valgrind (it would check the Vulkan driver, not splitsum)\n");
        return 77;
    }
    ss_error err;
    ss_cubemap sky;
    CHECK(ss_builtin_sky(32, &sky, &err) == SS_OK);
    /* Is there a device at all? */
    ss_prefilter_options o;
    pc_options(&o, 32, 0, SS_METHOD_FAST);
    ss_gpu_filter *probe = NULL;
    ss_status st = gpu_create(&sky, &o, &probe, &err);
    if (st == SS_ERR_UNSUPPORTED) {
        printf("test_gpu: skipped: %s\n", err.message);
        ss_cubemap_free(&sky);
        return 77;
    }
    CHECK_MSG(st == SS_OK, "%s", err.message);
    if (probe)
        printf("device: %s\n", ss_gpu_filter_device_name(probe));
    ss_gpu_filter_destroy(probe);

    check_equal_cpu("built-in sky", &sky, 32);
    check_equal_cpu("built-in sky, output below the source", &sky, 16);
    ss_cubemap sky64;
    CHECK(ss_builtin_sky(64, &sky64, &err) == SS_OK);
    check_equal_cpu("built-in sky 64", &sky64, 64);

    char buf[4096];
    const char *path = test_data_path("env/rgbe/pmndrs_studio_512.hdr", buf, sizeof buf);
    if (path) {
        ss_load_options lo;
        ss_load_options_default(&lo);
        lo.face_size = 64;
        ss_cubemap real;
        if (ss_load_environment(path, &lo, &real, NULL, &err) == SS_OK) {
            check_equal_cpu("pmndrs_studio", &real, 64);
            check_equal_cpu("pmndrs_studio, output below the source", &real, 32);
            ss_cubemap_free(&real);
        } else
            CHECK_MSG(0, "%s", err.message);
    } else
        printf("test_gpu: real-map comparison skipped (no shared data)\n");

    /* The reference's properties through the GPU path, the fast method's tolerances
     * (test_fast_filter.c). */
    pc_check_constant(gpu_prefilter, SS_METHOD_FAST, SS_LOBE_GGX, 32, 16, 1e-5);
    pc_check_single_texel(gpu_prefilter, SS_METHOD_FAST, 32, 16, 1e-2);
    pc_check_rotation(gpu_prefilter, SS_METHOD_FAST, 32, 16, 2e-2, 2e-3);
    pc_check_sh(gpu_prefilter, SS_METHOD_FAST, SS_LOBE_GGX, 32, 16, 3e-3);
    pc_check_determinism(gpu_prefilter, SS_METHOD_FAST, 32, 16);
    (void)pc_check_cancel; /* the GPU path has no cancel flag: a run is milliseconds */
    (void)pc_small;

    /* One context, two runs: bit-identical; then the engine's command buffer. */
    ss_gpu_filter *g = NULL;
    ss_cubemap a, b;
    CHECK(gpu_create(&sky, &o, &g, &err) == SS_OK);
    if (g) {
        CHECK(ss_cubemap_alloc(&a, 32, 0, &err) == SS_OK);
        CHECK(ss_cubemap_alloc(&b, 32, 0, &err) == SS_OK);
        CHECK(ss_gpu_filter_run(g, &sky, &a, &err) == SS_OK);
        CHECK(ss_gpu_filter_run(g, &sky, &b, &err) == SS_OK);
        CHECK_MSG(memcmp(a.data, b.data, ss_cubemap_bytes(32, a.levels)) == 0, "two runs of one context differ");
        printf("tables %zu bytes, working buffers %zu bytes\n", ss_gpu_filter_table_bytes(g),
               ss_gpu_filter_work_bytes(g));
        /* Tables split over several bindings (as 1024 needs on lavapipe's 128 MiB), forced at 32 by
         * a 128 KiB binding limit: the same bits. */
        ss_gpu_desc gd;
        ss_gpu_desc_default(&gd);
        gd.max_binding_bytes = 128 << 10;
        ss_fast_filter_desc fd;
        ss_fast_filter_desc_default(&fd, 32);
        ss_gpu_filter *gs = NULL;
        CHECK(ss_gpu_filter_create(&gd, &fd, &gs, &err) == SS_OK);
        if (gs) {
            CHECK(ss_gpu_filter_run(gs, &sky, &b, &err) == SS_OK);
            CHECK_MSG(memcmp(a.data, b.data, ss_cubemap_bytes(32, a.levels)) == 0, "split tables change the output");
            ss_gpu_filter_destroy(gs);
            printf("tables split over 128 KiB bindings: same bits\n");
        }
        gd.max_binding_bytes = 32 << 10; /* the indices need 9 such bindings: a clean limit error */
        CHECK(ss_gpu_filter_create(&gd, &fd, &gs, &err) == SS_ERR_LIMIT && !gs);
        printf("with 32 KiB bindings: %s\n", err.message);
#ifdef SS_TEST_HAVE_VK
        check_engine_path(&sky, 32, &a);
#endif
        /* Argument errors. */
        ss_cubemap small;
        CHECK(ss_cubemap_alloc(&small, 16, 0, &err) == SS_OK);
        CHECK(ss_gpu_filter_run(g, &small, &a, &err) == SS_ERR_INVALID_ARG);
        ss_cubemap_free(&small);
        ss_cubemap_free(&a);
        ss_cubemap_free(&b);
        ss_gpu_filter_destroy(g);
    }
    ss_cubemap_free(&sky);
    ss_cubemap_free(&sky64);
    return test_finish("test_gpu");
}
