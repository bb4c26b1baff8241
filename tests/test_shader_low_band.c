/* low_band.glsl (src/lookup/shaders) run on a Vulkan device against the library's
 * ss_lookup_low_band: the shader's splitsumLowBandLobe, compiled by glslangValidator inside a
 * compute shader that reads the moment table from a buffer through the same bilinear,
 * clamp-to-edge fetch a sampler makes, on random normals, views, roughness, both lobes and
 * random Schlick weights, against a random L2 environment. Skips (77) without the Vulkan
 * backend, a device (lavapipe on CI), glslangValidator, or under valgrind (memcheck would check
 * Mesa's JIT code, not ours). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "splitsum/splitsum.h"
#include "testutil.h"

#ifndef SS_TEST_HAVE_VK
int main(void)
{
    printf("test_shader_low_band: built without the Vulkan backend; skipped\n");
    return 77;
}
#else
#include "core/rng.h"
#include "gpu/vk.h"

enum { MW = SS_LOOKUP_MOMENT_COLS, MH = 4 * SS_LOOKUP_MOMENT_ROWS, LW = SS_LOOKUP_TABLE_SIZE, CASES = 256 };

/* The wrapper: the table in a buffer, the uniforms as globals set from a buffer, one case per
 * invocation. */
static int write_shader(const char *path)
{
    char src[4096];
    snprintf(src, sizeof src, "%s/src/lookup/shaders/low_band.glsl", SS_SOURCE_DIR);
    size_t n = 0;
    char *glsl = (char *)test_read_file(src, &n);
    FILE *fp = fopen(path, "w");
    if (!glsl || !n || !fp) {
        free(glsl);
        if (fp)
            fclose(fp);
        return 0;
    }
    fprintf(fp, "#version 450\nlayout(local_size_x = 1) in;\n"
                "layout(std430, binding = 0) readonly buffer M { vec4 mom[]; };\n"
                "layout(std430, binding = 1) readonly buffer P { vec4 par[]; };\n"
                "layout(std430, binding = 2) readonly buffer C { vec4 cases[]; };\n"
                "layout(std430, binding = 3) writeonly buffer O { vec4 o[]; };\n"
                "vec3 splitsumL2A; vec3 splitsumL2B[3]; vec3 splitsumL2C[6];\n"
                "const int splitsumMoments = 0, splitsumLambertWeights = 1;\n"
                "vec4 fetchTexture(int tex, vec2 uv) {\n" /* bilinear, clamp to edge: the moment table, then the blend weights */
                "  int w = tex == 0 ? %d : %d, h = tex == 0 ? %d : %d, base = tex == 0 ? 0 : %d;\n"
                "  float x = clamp(uv.x * float(w) - 0.5, 0.0, float(w - 1)), y = clamp(uv.y * float(h) - 0.5, 0.0, float(h - 1));\n"
                "  int i0 = int(x), j0 = int(y), i1 = min(i0 + 1, w - 1), j1 = min(j0 + 1, h - 1);\n"
                "  float fx = x - float(i0), fy = y - float(j0);\n"
                "  vec4 a = mix(mom[base + j0 * w + i0], mom[base + j0 * w + i1], fx);\n"
                "  vec4 b = mix(mom[base + j1 * w + i0], mom[base + j1 * w + i1], fx);\n"
                "  return mix(a, b, fy);\n}\n"
                "#define textureLod(s, uv, l) fetchTexture(s, uv)\n",
            MW, LW, MH, LW, MW * MH);
    fwrite(glsl, 1, n, fp);
    fprintf(fp, "\nvoid main() {\n  uint k = gl_GlobalInvocationID.x;\n  splitsumL2A = par[0].xyz;\n"
                "  for (int i = 0; i < 3; i++) splitsumL2B[i] = par[1 + i].xyz;\n"
                "  for (int i = 0; i < 6; i++) splitsumL2C[i] = par[4 + i].xyz;\n"
                "  vec4 a = cases[3 * k], b = cases[3 * k + 1], c = cases[3 * k + 2];\n"
                "  o[k] = vec4(splitsumLowBandLobe(a.xyz, b.xyz, a.w, int(b.w), c.xyz),\n"
                "              splitsumLambertBeta(clamp(dot(a.xyz, b.xyz), 0.0, 1.0), a.w, int(k %% 4u)));\n}\n");
    free(glsl);
    return fclose(fp) == 0;
}

static void unit(ss_rng *g, float d[3])
{
    double z = 2.0 * ss_rng_uniform(g) - 1.0, p = 2.0 * M_PI * ss_rng_uniform(g), s = sqrt(1.0 - z * z);
    d[0] = (float)(s * cos(p));
    d[1] = (float)(s * sin(p));
    d[2] = (float)z;
}

/* Runs the shader; 0 (and a skip note) when there is no device. */
static int run_gpu(const uint32_t *code, size_t bytes, const float *bufs[3], const size_t sizes[3], float *out)
{
    ss_vk vk;
    ss_error err;
    ss_error_clear(&err);
    if (ss_vk_create(&vk, -1, &err) != SS_OK) {
        printf("test_shader_low_band: no Vulkan device (%s); skipped\n", err.message);
        return 0;
    }
    ss_vk_buffer b[4] = {{0}};
    size_t sz[4] = {sizes[0], sizes[1], sizes[2], (size_t)CASES * 4 * sizeof(float)};
    int ok = 1;
    for (int i = 0; i < 4 && ok; i++) {
        ok = ss_vk_buffer_create(&vk, sz[i], 1, &b[i], &err) == SS_OK;
        if (ok && i < 3)
            memcpy(b[i].map, bufs[i], sz[i]);
    }
    VkDescriptorSetLayout dsl = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkShaderModule mod = VK_NULL_HANDLE;
    VkPipeline pipe = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkCommandPool cpool = VK_NULL_HANDLE;
    VkDescriptorSetLayoutBinding lb[4];
    for (uint32_t i = 0; i < 4; i++)
        lb[i] = (VkDescriptorSetLayoutBinding){.binding = i, .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                               .descriptorCount = 1, .stageFlags = VK_SHADER_STAGE_COMPUTE_BIT};
    VkDescriptorSetLayoutCreateInfo dci = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                           .bindingCount = 4, .pBindings = lb};
    ok = ok && vk.d.vkCreateDescriptorSetLayout(vk.device, &dci, NULL, &dsl) == VK_SUCCESS;
    VkPipelineLayoutCreateInfo pci = {.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, .setLayoutCount = 1,
                                      .pSetLayouts = &dsl};
    ok = ok && vk.d.vkCreatePipelineLayout(vk.device, &pci, NULL, &layout) == VK_SUCCESS;
    VkShaderModuleCreateInfo mci = {.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO, .codeSize = bytes, .pCode = code};
    ok = ok && vk.d.vkCreateShaderModule(vk.device, &mci, NULL, &mod) == VK_SUCCESS;
    VkComputePipelineCreateInfo cpi = {.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
                                       .stage = {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                                                 .stage = VK_SHADER_STAGE_COMPUTE_BIT, .module = mod, .pName = "main"},
                                       .layout = layout};
    ok = ok && vk.d.vkCreateComputePipelines(vk.device, VK_NULL_HANDLE, 1, &cpi, NULL, &pipe) == VK_SUCCESS;
    VkDescriptorPoolSize ps = {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 4};
    VkDescriptorPoolCreateInfo dpi = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, .maxSets = 1,
                                      .poolSizeCount = 1, .pPoolSizes = &ps};
    ok = ok && vk.d.vkCreateDescriptorPool(vk.device, &dpi, NULL, &pool) == VK_SUCCESS;
    VkDescriptorSet set = VK_NULL_HANDLE;
    VkDescriptorSetAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO, .descriptorPool = pool,
                                      .descriptorSetCount = 1, .pSetLayouts = &dsl};
    ok = ok && vk.d.vkAllocateDescriptorSets(vk.device, &ai, &set) == VK_SUCCESS;
    if (ok) {
        VkDescriptorBufferInfo bi[4];
        VkWriteDescriptorSet w[4];
        for (int i = 0; i < 4; i++) {
            bi[i] = (VkDescriptorBufferInfo){b[i].buf, 0, VK_WHOLE_SIZE};
            w[i] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = set, .dstBinding = (uint32_t)i,
                                          .descriptorCount = 1, .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                          .pBufferInfo = &bi[i]};
        }
        vk.d.vkUpdateDescriptorSets(vk.device, 4, w, 0, NULL);
    }
    VkCommandPoolCreateInfo cpci = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, .queueFamilyIndex = vk.family};
    ok = ok && vk.d.vkCreateCommandPool(vk.device, &cpci, NULL, &cpool) == VK_SUCCESS;
    VkCommandBuffer cb = VK_NULL_HANDLE;
    VkCommandBufferAllocateInfo cai = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, .commandPool = cpool,
                                       .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY, .commandBufferCount = 1};
    ok = ok && vk.d.vkAllocateCommandBuffers(vk.device, &cai, &cb) == VK_SUCCESS;
    if (ok) {
        VkCommandBufferBeginInfo bbi = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                        .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
        vk.d.vkBeginCommandBuffer(cb, &bbi);
        vk.d.vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, pipe);
        vk.d.vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &set, 0, NULL);
        vk.d.vkCmdDispatch(cb, CASES, 1, 1);
        VkMemoryBarrier mb = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT,
                              .dstAccessMask = VK_ACCESS_HOST_READ_BIT};
        vk.d.vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, NULL, 0,
                                  NULL);
        ok = vk.d.vkEndCommandBuffer(cb) == VK_SUCCESS;
        VkSubmitInfo si = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &cb};
        ok = ok && vk.d.vkQueueSubmit(vk.queue, 1, &si, VK_NULL_HANDLE) == VK_SUCCESS &&
             vk.d.vkQueueWaitIdle(vk.queue) == VK_SUCCESS;
        if (ok)
            memcpy(out, b[3].map, sz[3]);
    }
    CHECK_MSG(ok, "the Vulkan dispatch failed (%s)", err.message);
    if (cpool)
        vk.d.vkDestroyCommandPool(vk.device, cpool, NULL);
    if (pool)
        vk.d.vkDestroyDescriptorPool(vk.device, pool, NULL);
    if (pipe)
        vk.d.vkDestroyPipeline(vk.device, pipe, NULL);
    if (mod)
        vk.d.vkDestroyShaderModule(vk.device, mod, NULL);
    if (layout)
        vk.d.vkDestroyPipelineLayout(vk.device, layout, NULL);
    if (dsl)
        vk.d.vkDestroyDescriptorSetLayout(vk.device, dsl, NULL);
    for (int i = 0; i < 4; i++)
        ss_vk_buffer_destroy(&vk, &b[i]);
    ss_vk_destroy(&vk);
    return ok ? 1 : -1;
}

int main(void)
{
    if (getenv("SS_VALGRIND")) {
        printf("test_shader_low_band: skipped under valgrind\n");
        return 77;
    }
    char comp[1024], spv[1024], cmd[4200];
    snprintf(comp, sizeof comp, "%s/test_shader_low_band.comp", SS_TEST_TMP);
    snprintf(spv, sizeof spv, "%s/test_shader_low_band.spv", SS_TEST_TMP);
    CHECK(write_shader(comp));
    snprintf(cmd, sizeof cmd, "glslangValidator -V --quiet -o '%s' '%s' > /dev/null 2>&1", spv, comp);
    if (system(cmd) != 0) {
        if (system("command -v glslangValidator > /dev/null 2>&1") != 0) {
            printf("test_shader_low_band: glslangValidator not found; skipped\n");
            return 77;
        }
        CHECK_MSG(0, "%s does not compile", comp);
        return test_finish("test_shader_low_band");
    }
    size_t nspv = 0;
    unsigned char *code = test_read_file(spv, &nspv);
    CHECK(code && nspv > 0 && nspv % 4 == 0);

    /* the moment table, then the Lambert blend weights, in one buffer */
    float *mom = malloc(((size_t)MW * MH + (size_t)LW * LW) * 4 * sizeof *mom);
    ss_error err;
    ss_error_clear(&err);
    CHECK(ss_lookup_moments_compute(SS_CHARLIE_V_ASHIKHMIN, 2, NULL, mom, &err) == SS_OK);
    memcpy(mom + (size_t)MW * MH * 4, ss_lookup_lambert_weight_table(), (size_t)LW * LW * 4 * sizeof *mom);
    ss_rng g;
    ss_rng_seed(&g, 7, 1, 2);
    ss_sh sh = {.bands = 3};
    for (int i = 0; i < 9; i++)
        for (int c = 0; c < 3; c++)
            sh.c[i][c] = i == 0 ? 3.0 : 2.0 * ss_rng_uniform(&g) - 1.0;
    ss_low_band lb;
    ss_low_band_from_sh(&sh, &lb);
    float par[10 * 4] = {0}, cases[CASES * 12] = {0}, out[CASES * 4] = {0};
    for (int c = 0; c < 3; c++) {
        par[c] = lb.a[c];
        for (int k = 0; k < 3; k++)
            par[(1 + k) * 4 + c] = lb.b[k][c];
        for (int k = 0; k < 6; k++)
            par[(4 + k) * 4 + c] = lb.cm[k][c];
    }
    for (int k = 0; k < CASES; k++) {
        float *a = cases + 12 * k, n[3], v[3];
        unit(&g, n);
        do
            unit(&g, v);
        while (n[0] * v[0] + n[1] * v[1] + n[2] * v[2] < 0.02f);
        if (k == 0)
            memcpy(v, n, sizeof v); /* n = v: the tangent is 0 */
        memcpy(a, n, sizeof n);
        a[3] = (float)ss_rng_uniform(&g);
        memcpy(a + 4, v, sizeof v);
        a[7] = (float)(k & 1);
        for (int c = 0; c < 3; c++)
            a[8 + c] = (float)ss_rng_uniform(&g);
    }
    const float *bufs[3] = {mom, par, cases};
    const size_t sizes[3] = {((size_t)MW * MH + (size_t)LW * LW) * 4 * sizeof(float), sizeof par, sizeof cases};
    int ran = code ? run_gpu((const uint32_t *)(const void *)code, nspv, bufs, sizes, out) : -1;
    if (ran == 1) {
        /* The term is a sum of products of the lobe's moments with b and C, which cancel to small
         * values: compare against the size of the environment's bands 1 and 2 (the shader's acos
         * and the GPU's float rounding move it by ~1e-4 of that). */
        double scale = 0.0;
        for (int c = 0; c < 3; c++) {
            double q = 0.0;
            for (int k = 0; k < 3; k++)
                q += (double)lb.b[k][c] * lb.b[k][c];
            for (int k = 0; k < 6; k++)
                q += (double)lb.cm[k][c] * lb.cm[k][c];
            scale = fmax(scale, sqrt(q));
        }
        double worst = 0.0;
        for (int k = 0; k < CASES; k++) {
            const float *a = cases + 12 * k;
            float want[3];
            ss_lookup_low_band(mom, &lb, (ss_lookup_lobe)(int)a[7], a, a + 4, a[3], a + 8, want);
            for (int c = 0; c < 3; c++) {
                double d = fabs(out[4 * k + c] - want[c]) / scale;
                worst = fmax(worst, d);
                CHECK_MSG(d < 1e-3, "case %d (lobe %d, r %.3f) channel %d: shader %.7g, library %.7g", k, (int)a[7], a[3], c,
                          out[4 * k + c], want[c]);
            }
        }
        /* and splitsumLambertBeta against ss_lookup_lambert_weight, channel k mod 4 */
        double worst_beta = 0.0;
        int blended = 0;
        for (int k = 0; k < CASES; k++) {
            const float *a = cases + 12 * k;
            float nv = a[0] * a[4] + a[1] * a[5] + a[2] * a[6];
            int ch = k % 4;
            float want = ss_lookup_lambert_weight(ch == 3 ? SS_LOOKUP_CHARLIE : SS_LOOKUP_GGX, 1 << (ch % 3), nv, a[3]);
            double d = fabs(out[4 * k + 3] - want);
            worst_beta = fmax(worst_beta, d);
            blended += want > 0.0f;
            CHECK_MSG(d < 1e-4, "case %d: beta channel %d at n.v %.3f, r %.3f: shader %.7g, library %.7g", k, ch, nv, a[3],
                      out[4 * k + 3], want);
        }
        CHECK(blended > CASES / 8); /* the weights are read where they are not 0 */
        printf("test_shader_low_band: %d cases, worst difference %.2e of the L2 bands' size; the blend weight within %.2e "
               "(%d cases with beta > 0)\n",
               CASES, worst, worst_beta, blended);
    }
    free(code);
    free(mom);
    if (ran == 0)
        return 77;
    return test_finish("test_shader_low_band");
}
#endif
