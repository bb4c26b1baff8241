/* The default method, convolve (issue 3): the same properties as the reference (constant,
 * single texel, band-limited environment, rotation, determinism, cancel) with tolerances set by
 * measurement, and agreement with ss_reference on a real map (rel_l1 <= 1 % per level, energy
 * within 0.5 %, seam <= 3.5). */
#include "prefilter_checks.h"

int main(void)
{
    int small = pc_small();
    int src = small ? 32 : 64, out = small ? 8 : 16;
    pc_check_constant(ss_prefilter, SS_METHOD_CONVOLVE, SS_LOBE_GGX, src, out, 1e-5);
    pc_check_constant(ss_prefilter, SS_METHOD_CONVOLVE, SS_LOBE_CHARLIE, src / 2, out, 1e-5);
    pc_check_constant(ss_prefilter, SS_METHOD_CONVOLVE, SS_LOBE_LAMBERT, src / 2, out, 1e-5);
    pc_check_single_texel(ss_prefilter, SS_METHOD_CONVOLVE, src, out, 1e-3);
    pc_check_sh(ss_prefilter, SS_METHOD_CONVOLVE, SS_LOBE_GGX, src, out, 3e-3);
    pc_check_sh(ss_prefilter, SS_METHOD_CONVOLVE, SS_LOBE_LAMBERT, src / 2, out, 3e-3);
    /* Adaptive cuts flip on rounding-level differences, so the tolerance is the method's own
     * accuracy (measured worst 0.7 %, L1 4e-4 at 16 from 64), not the reference's. */
    pc_check_rotation(ss_prefilter, SS_METHOD_CONVOLVE, src, out, 2e-2, 2e-3);
    pc_check_determinism(ss_prefilter, SS_METHOD_CONVOLVE, src, out);
    pc_check_cancel(ss_prefilter, SS_METHOD_CONVOLVE, src, out);
    pc_check_real_map(ss_prefilter, SS_METHOD_CONVOLVE, "env/rgbe/pmndrs_studio_512.hdr", small ? 32 : 64, small ? 16 : 32,
                      3.5);
    return test_finish("test_convolve");
}
