/* The default method, convolve (issue 3): the same properties as the reference (constant,
 * single texel, band-limited environment, rotation, determinism, cancel) with tolerances set by
 * measurement, and agreement with ss_reference on a real map (rel_l1 <= 1 % per level, energy
 * within 0.5 %, seam <= 3.5). */
#include "prefilter_checks.h"

#include "splitsum/io.h"
#include "splitsum/metrics.h"

static ss_status run_convolve(const ss_cubemap *src, const ss_prefilter_options *opt, ss_cubemap *out, ss_error *err)
{
    ss_prefilter_options o = *opt;
    o.method = SS_METHOD_CONVOLVE;
    return ss_prefilter(src, &o, out, err);
}

static void check_real_map(int small)
{
    char buf[4096];
    const char *path = test_data_path("env/rgbe/pmndrs_studio_512.hdr", buf, sizeof buf);
    if (!path)
        return;
    ss_load_options lo;
    ss_load_options_default(&lo);
    lo.face_size = small ? 32 : 64;
    ss_cubemap src, ref, out;
    ss_error err;
    if (ss_load_environment(path, &lo, &src, NULL, &err) != SS_OK) {
        CHECK_MSG(0, "%s", err.message);
        return;
    }
    ss_prefilter_options o;
    pc_options(&o, small ? 16 : 32, 0, SS_METHOD_CONVOLVE);
    CHECK(ss_reference(&src, &o, &ref, &err) == SS_OK);
    CHECK(ss_prefilter(&src, &o, &out, &err) == SS_OK);
    for (int k = 1; k < out.levels; k++) {
        ss_level_metrics m;
        CHECK(ss_compare_level(&out, &ref, k, &m, &err) == SS_OK);
        printf("real map level %d: rel_l1 %.5f energy %.5f (ref %.5f) seam %.2f\n", k, m.rel_l1, m.energy, m.energy_ref,
               m.seam.score);
        CHECK_MSG(m.rel_l1 <= 0.01, "level %d rel_l1 %.4f", k, m.rel_l1);
        CHECK_MSG(fabs(m.energy / m.energy_ref - 1) <= 0.005, "level %d energy %.5f vs %.5f", k, m.energy,
                  m.energy_ref);
        if (m.width >= SS_SEAM_MIN_WIDTH)
            CHECK_MSG(m.seam.score <= 3.5, "level %d seam %.2f", k, m.seam.score);
    }
    ss_cubemap_free(&src);
    ss_cubemap_free(&ref);
    ss_cubemap_free(&out);
}

int main(void)
{
    int small = pc_small();
    int src = small ? 32 : 64, out = small ? 8 : 16;
    pc_check_constant(run_convolve, SS_METHOD_CONVOLVE, SS_LOBE_GGX, src, out, 1e-5);
    pc_check_constant(run_convolve, SS_METHOD_CONVOLVE, SS_LOBE_CHARLIE, src / 2, out, 1e-5);
    pc_check_constant(run_convolve, SS_METHOD_CONVOLVE, SS_LOBE_LAMBERT, src / 2, out, 1e-5);
    pc_check_single_texel(run_convolve, SS_METHOD_CONVOLVE, src, out, 1e-3);
    pc_check_sh(run_convolve, SS_METHOD_CONVOLVE, SS_LOBE_GGX, src, out, 3e-3);
    pc_check_sh(run_convolve, SS_METHOD_CONVOLVE, SS_LOBE_LAMBERT, src / 2, out, 3e-3);
    /* Adaptive cuts flip on rounding-level differences, so the tolerance is the method's own
     * accuracy (measured worst 0.7 %, L1 4e-4 at 16 from 64), not the reference's. */
    pc_check_rotation(run_convolve, SS_METHOD_CONVOLVE, src, out, 2e-2, 2e-3);
    pc_check_determinism(run_convolve, SS_METHOD_CONVOLVE, src, out);
    pc_check_cancel(run_convolve, SS_METHOD_CONVOLVE, src, out);
    check_real_map(small);
    return test_finish("test_convolve");
}
