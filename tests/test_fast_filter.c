/* The fast filter (fastfilter.h): the reference's properties (constant, single texel,
 * band-limited environment, rotation, determinism) with tolerances set by measurement,
 * accuracy against ss_reference on the built-in sky and a real map, bit-identical output for
 * any thread count and any slicing of the jobs, caller memory, an engine executor, argument
 * errors. */
#include "prefilter_checks.h"

#include "splitsum/splitsum.h"

static void serial_executor(void *user, int count, ss_job_fn job, void *ctx)
{
    int *calls = user;
    ++*calls;
    for (int i = count - 1; i >= 0; i--) /* any order must give the same result */
        job(ctx, i);
}

static int same(const ss_cubemap *a, const ss_cubemap *b)
{
    return memcmp(a->data, b->data, ss_cubemap_bytes(a->size, a->levels)) == 0;
}

/* Charlie and Lambert on the fast method: accuracy against ss_reference on the built-in sky
 * (the bar of docs/fast.md, loosened for these small sizes), the same bits for 1 and 2 threads,
 * and contexts told apart by lobe and weight. */
static void check_other_lobes(int small)
{
    /* Charlie, Lambert, and GGX with the hdrp weight (D V n.l) */
    static const ss_lobe lobes[] = {SS_LOBE_CHARLIE, SS_LOBE_LAMBERT, SS_LOBE_GGX};
    static const ss_weight weights[] = {SS_WEIGHT_KARIS, SS_WEIGHT_KARIS, SS_WEIGHT_HDRP};
    (void)small;
    const int size = 16; /* Charlie's fast tables need 16 or more (prefilter.c): below, refused */
    ss_error err;
    ss_cubemap src;
    CHECK(ss_builtin_sky(size, &src, &err) == SS_OK);
    for (int i = 0; i < 3; i++) {
        ss_prefilter_options opt;
        ss_prefilter_options_default(&opt);
        opt.lobe = lobes[i];
        opt.weight = weights[i];
        opt.size = lobes[i] == SS_LOBE_LAMBERT ? size / 2 : size;
        opt.threads = 2;
        ss_cubemap ref, out, one;
        CHECK(ss_reference(&src, &opt, &ref, &err) == SS_OK);
        opt.method = SS_METHOD_FAST;
        CHECK(ss_prefilter(&src, &opt, &out, &err) == SS_OK);
        opt.threads = 1;
        CHECK(ss_prefilter(&src, &opt, &one, &err) == SS_OK);
        CHECK_MSG(out.levels == ref.levels && same(&out, &one), "lobe %s: 1 and 2 threads differ",
                  ss_lobe_name(lobes[i]));
        for (int k = 0; k < out.levels && out.levels == ref.levels; k++) {
            ss_level_metrics m;
            CHECK(ss_compare_level(&out, &ref, k, &m, &err) == SS_OK);
            CHECK_MSG(m.rel_l1 < 0.01, "lobe %s level %d rel_l1 %g", ss_lobe_name(lobes[i]), k, m.rel_l1);
            CHECK_MSG(fabs(m.energy / m.energy_ref - 1) < 0.005, "lobe %s level %d energy %g vs %g",
                      ss_lobe_name(lobes[i]), k, m.energy, m.energy_ref);
        }
        ss_cubemap_free(&ref);
        ss_cubemap_free(&out);
        ss_cubemap_free(&one);
    }
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, size);
    ss_fast_filter *f = NULL;
    CHECK(ss_fast_filter_create(&d, &f, &err) == SS_OK);
    if (f) {
        d.lobe = SS_LOBE_CHARLIE;
        CHECK(!ss_fast_filter_matches(f, &d));
        d.lobe = SS_LOBE_GGX;
        CHECK(ss_fast_filter_matches(f, &d));
        ss_fast_filter_destroy(f);
    }
    d.lobe = SS_LOBE_CHARLIE;
    d.weight = SS_WEIGHT_HDRP; /* Charlie's kernel has no V: the same kernel, its own context */
    CHECK(ss_fast_filter_create(&d, &f, &err) == SS_OK);
    if (f) {
        d.weight = SS_WEIGHT_KARIS;
        CHECK(!ss_fast_filter_matches(f, &d));
        ss_fast_filter_destroy(f);
    }
    ss_cubemap_free(&src);
}

/* A small bright light over a dark background: for the texels whose horizon passes through the
 * light, the pyramid nodes that hold it straddle the horizon. Such a node is kept even when a
 * constant source gives it no weight, and it is weighted with the horizon ramp (fast_table.h):
 * measured here, the worst texel of levels 1-3 (karis / hdrp weight) was 28 / 39 % off the
 * reference with such nodes dropped, 10 / 25 % without the ramp, 5.6 / 13 % with both (convolve,
 * which refines bright nodes, 0.08 / 0.4 %; what is left is mostly the reference's own: a texel
 * across the horizon counts whole or not at all, by its centre). */
static void check_horizon_light(void)
{
    const int size = 64;
    ss_error err;
    ss_cubemap src;
    CHECK(ss_cubemap_alloc(&src, size, 1, &err) == SS_OK);
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < size; y++)
            for (int x = 0; x < size; x++) {
                float *t = ss_cubemap_texel(&src, 0, f, x, y);
                int light = f == SS_FACE_PZ && x >= 37 && x < 40 && y >= 20 && y < 22;
                t[0] = t[1] = t[2] = light ? 5000.0f : 0.02f;
                t[3] = 1.0f;
            }
    for (int wgt = 0; wgt < 2; wgt++) {
        ss_prefilter_options opt;
        ss_prefilter_options_default(&opt);
        opt.weight = wgt ? SS_WEIGHT_HDRP : SS_WEIGHT_KARIS;
        opt.mapping = SS_MAPPING_LINEAR;
        opt.threads = 2;
        ss_cubemap ref, out;
        CHECK(ss_reference(&src, &opt, &ref, &err) == SS_OK);
        opt.method = SS_METHOD_FAST;
        CHECK(ss_prefilter(&src, &opt, &out, &err) == SS_OK);
        double worst = 0;
        for (int k = 1; k <= 3; k++) {
            ss_level_metrics m;
            CHECK(ss_compare_level(&out, &ref, k, &m, &err) == SS_OK);
            printf("light at the horizon, %s weight, level %d: max_rel %.4f, rel_l1 %.5f\n", wgt ? "hdrp" : "karis", k,
                   m.max_rel, m.rel_l1);
            worst = m.max_rel > worst ? m.max_rel : worst;
        }
        CHECK_MSG(worst < (wgt ? 0.16 : 0.08), "%s weight: worst texel %.3f off the reference", wgt ? "hdrp" : "karis",
                  worst);
        ss_cubemap_free(&ref);
        ss_cubemap_free(&out);
    }
    ss_cubemap_free(&src);
}

int main(void)
{
    check_horizon_light();
    int small = pc_small();
    int psrc = small ? 32 : 64, pout = small ? 8 : 16;
    pc_check_constant(ss_prefilter, SS_METHOD_FAST, SS_LOBE_GGX, psrc, pout, 1e-5);
    pc_check_constant(ss_prefilter, SS_METHOD_FAST, SS_LOBE_CHARLIE, 32, 16, 1e-5); /* Charlie: 16 or more */
    pc_check_constant(ss_prefilter, SS_METHOD_FAST, SS_LOBE_LAMBERT, psrc / 2, pout, 1e-5);
    pc_check_sh(ss_prefilter, SS_METHOD_FAST, SS_LOBE_LAMBERT, psrc / 2, pout, 3e-3);
    /* One lit texel inside a coarse node is weighted at its centroid with its second moment
     * instead of its exact integral: measured worst 4.8e-3 relative, at 2-4 alpha from it. */
    pc_check_single_texel(ss_prefilter, SS_METHOD_FAST, psrc, pout, 1e-2);
    pc_check_sh(ss_prefilter, SS_METHOD_FAST, SS_LOBE_GGX, psrc, pout, 3e-3);
    pc_check_rotation(ss_prefilter, SS_METHOD_FAST, psrc, pout, 2e-2, 2e-3);
    pc_check_determinism(ss_prefilter, SS_METHOD_FAST, psrc, pout);
    pc_check_cancel(ss_prefilter, SS_METHOD_FAST, psrc, pout);
    /* pmndrs_studio (small bright lights), 64 from 64: seam measured 4.07 with rel_l1 1.3e-3 (the
     * score is a ratio of error steps, blind to their size; the seed's bug scores 15-30). */
    pc_check_real_map(ss_prefilter, SS_METHOD_FAST, "env/rgbe/pmndrs_studio_512.hdr", small ? 32 : 64, small ? 16 : 64,
                      5.0);

    ss_error err;
    ss_cubemap src, ref, out;
    const int size = getenv("SS_SANITIZED") || getenv("SS_VALGRIND") ? 16 : 32;
    CHECK(ss_builtin_sky(size, &src, &err) == SS_OK);

    ss_prefilter_options opt;
    ss_prefilter_options_default(&opt);
    opt.size = size;
    opt.threads = 2;
    CHECK(ss_reference(&src, &opt, &ref, &err) == SS_OK);
    opt.method = SS_METHOD_FAST;
    CHECK(ss_prefilter(&src, &opt, &out, &err) == SS_OK);
    CHECK(out.levels == ref.levels);
    /* The accuracy the method is built for (docs/fast.md): rel_l1 and energy per level. */
    for (int k = 0; k < out.levels; k++) {
        ss_level_metrics m;
        CHECK(ss_compare_level(&out, &ref, k, &m, &err) == SS_OK);
        CHECK_MSG(m.rel_l1 < 0.01, "level %d rel_l1 %g", k, m.rel_l1);
        CHECK_MSG(fabs(m.energy / m.energy_ref - 1) < 0.005, "level %d energy %g vs %g", k, m.energy, m.energy_ref);
    }

    /* A reusable context into caller memory: threads 1, 2, an engine executor in reverse
     * order, and one job at a time (as an engine spreads a probe over frames) all agree. */
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, size);
    ss_fast_filter *f = NULL;
    CHECK(ss_fast_filter_create(&d, &f, &err) == SS_OK);
    if (f) {
        ss_cubemap a, b;
        CHECK(ss_cubemap_alloc(&a, size, 0, &err) == SS_OK);
        size_t bytes = ss_cubemap_bytes(size, a.levels);
        float *mem = malloc(bytes);
        b = a;
        b.data = NULL;
        for (int k = 0, off = 0; k < a.levels; k++) {
            int w = ss_level_size(size, k);
            b.level[k] = mem + off;
            off += 6 * w * w * 4;
        }
        CHECK(ss_fast_filter_run(f, &src, &a, 1, NULL, &err) == SS_OK);
        CHECK(same(&a, &out)); /* the one-shot ss_prefilter path gives the same bits */
        CHECK(ss_fast_filter_run(f, &src, &b, 2, NULL, &err) == SS_OK);
        CHECK(memcmp(a.data, mem, bytes) == 0);
        /* The context keeps its threads between calls and restarts them for another count. */
        static const int counts[] = {2, 3, 4, 2, 1, 2};
        for (size_t c = 0; c < sizeof counts / sizeof counts[0]; c++) {
            memset(mem, 0, bytes);
            CHECK(ss_fast_filter_run(f, &src, &b, counts[c], NULL, &err) == SS_OK);
            CHECK_MSG(memcmp(a.data, mem, bytes) == 0, "%d threads, call %zu", counts[c], c);
        }
        memset(mem, 0, bytes);
        int calls = 0;
        ss_executor ex = {serial_executor, &calls};
        CHECK(ss_fast_filter_run(f, &src, &b, 0, &ex, &err) == SS_OK);
        CHECK(calls == 2);
        CHECK(memcmp(a.data, mem, bytes) == 0);
        memset(mem, 0, bytes);
        for (int j = 0; j < ss_fast_filter_jobs(f, 0); j++)
            ss_fast_filter_run_job(f, &src, &b, 0, j);
        int n = ss_fast_filter_jobs(f, 1), covered = 0;
        for (int j = n - 1; j >= 0; j--) {
            int level, y0, y1;
            ss_fast_filter_job_info(f, j, &level, &y0, &y1);
            covered += 6 * (y1 - y0) * ss_level_size(size, level);
            ss_fast_filter_run_job(f, &src, &b, 1, j);
        }
        CHECK(memcmp(a.data, mem, bytes) == 0);
        int texels = 0;
        for (int k = 0; k < a.levels; k++)
            texels += ss_level_size(size, k) * ss_level_size(size, k);
        CHECK(covered == 6 * texels);
        /* The portable gather sums the same terms as the SIMD one the CPU picked (if any): they
         * differ by float rounding only (fast_gather.h). */
        ss_fast_filter_desc dp = d;
        dp.portable = 1;
        ss_fast_filter *fp = NULL;
        CHECK(ss_fast_filter_create(&dp, &fp, &err) == SS_OK);
        if (fp) {
            CHECK(ss_fast_filter_run(fp, &src, &b, 1, NULL, &err) == SS_OK);
            double worst = 0;
            for (size_t i = 0; i < bytes / sizeof(float); i++) {
                double r = fabs(mem[i] - a.data[i]) / (fabs(a.data[i]) + 1e-6);
                worst = r > worst ? r : worst;
            }
            printf("portable vs picked gather: worst relative difference %.3g\n", worst);
            CHECK_MSG(worst < 1e-4, "portable and SIMD gathers differ by %g", worst);
            ss_fast_filter_destroy(fp);
        }
        CHECK(ss_fast_filter_weights(f) > 0 && ss_fast_filter_bytes(f) > ss_fast_filter_weights(f));
        CHECK_NEAR(ss_fast_filter_roughness(f, a.levels - 1), 1.0, 1e-12);

        /* Wrong shapes are refused with a message, never touched. */
        ss_cubemap half;
        CHECK(ss_cubemap_alloc(&half, size / 2, 0, &err) == SS_OK);
        CHECK(ss_fast_filter_run(f, &half, &a, 1, NULL, &err) == SS_ERR_INVALID_ARG);
        CHECK(strstr(err.message, "source") != NULL);
        CHECK(ss_fast_filter_run(f, &src, &half, 1, NULL, &err) == SS_ERR_INVALID_ARG);
        ss_cubemap_free(&half);
        free(mem);
        ss_cubemap_free(&a);
        ss_fast_filter_destroy(f);
    }

    /* A source twice the output size: level 0 is its exact area average. */
    d.source_size = size;
    d.size = size / 2;
    CHECK(ss_fast_filter_create(&d, &f, &err) == SS_OK);
    ss_fast_filter_destroy(f);
    /* A source that is not the output times a power of two: tables for it as it is (its
     * halvings reach a small top), close to the reference like the others; one whose halvings
     * stop wide (100: 50, 25) is refused by the context, and ss_prefilter resamples it. */
    {
        ss_prefilter_options o3 = opt;
        ss_cubemap r3, f3;
        o3.size = size * 3 / 4;
        o3.method = SS_METHOD_DEFAULT;
        CHECK(ss_reference(&src, &o3, &r3, &err) == SS_OK);
        CHECK(ss_prefilter(&src, &o3, &f3, &err) == SS_OK);
        for (int k = 1; k < r3.levels && k < f3.levels; k++) {
            ss_level_metrics m;
            CHECK(ss_compare_level(&f3, &r3, k, &m, &err) == SS_OK);
            CHECK_MSG(m.rel_l1 < 0.01, "%d from %d: level %d rel_l1 %g", o3.size, size, k, m.rel_l1);
        }
        ss_cubemap_free(&r3);
        ss_cubemap_free(&f3);
        ss_fast_filter_desc d3 = d;
        d3.source_size = 100;
        d3.size = 30;
        CHECK(ss_fast_filter_create(&d3, &f, &err) == SS_ERR_INVALID_ARG);
        CHECK(f == NULL && strstr(err.message, "halves down to 25") != NULL);
    }
    d.size = size;
    d.levels = 99;
    CHECK(ss_fast_filter_create(&d, &f, &err) == SS_ERR_INVALID_ARG);
    ss_cubemap_free(&out);
    check_other_lobes(small);

    ss_cubemap_free(&ref);
    ss_cubemap_free(&src);
    return test_finish("test_fast_filter");
}
