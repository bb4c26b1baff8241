/* ss_reference (issue 3): constant environments stay constant, one bright texel gives the
 * analytic lobe, a band-limited environment is scaled band by band (Funk-Hecke), a 90-degree
 * rotation of the input rotates the output, threads and runs are bit-identical, the cancel
 * flag stops a run, and the sub-texel quadrature has converged. */
#include "prefilter_checks.h"

#include "filter/texel_sum.h"

/* Doubling every subdivision s_j (q -> 2q over the same region) changes LD by < 1e-4 relative,
 * for lobes whose alpha is 1/2 and 3/2 of a source texel, on a source with 500x bright texels. */
static void check_subtexel_convergence(int src_size)
{
    ss_cubemap src;
    ss_error err;
    CHECK(ss_cubemap_alloc(&src, src_size, 0, &err) == SS_OK);
    pc_fill_varied(&src);
    ss_cubemap_build_mips(&src, 0);
    ss_tree t;
    CHECK(ss_tree_build(&t, &src, &err) == SS_OK);
    double worst = 0, moved = 0;
    double alphas[2] = {1.0 / src_size, 3.0 / src_size};
    for (int ai = 0; ai < 2; ai++) {
        ss_kernel k;
        ss_kernel_init(&k, SS_LOBE_GGX, SS_WEIGHT_KARIS, alphas[ai]);
        for (int i = 0; i < 24; i++) {
            uint32_t h = pc_hash(0x1234u + (uint32_t)i);
            double d[3] = {(h & 255) / 127.5 - 1, ((h >> 8) & 255) / 127.5 - 1, ((h >> 16) & 255) / 127.5 - 1};
            double nd = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (int a = 0; a < 3; a++)
                d[a] /= nd;
            float fd[3] = {(float)d[0], (float)d[1], (float)d[2]};
            double ld[3];
            double qs[3] = {1.0, SS_SUBTEXEL_Q, 2 * SS_SUBTEXEL_Q};
            for (int qi = 0; qi < 3; qi++) {
                double acc[4] = {0, 0, 0, 0};
                const ss_tree_level *L = &t.lv[0];
                ss_kernel_accumulate(&k, L->ox, L->oy, L->oz, L->om, L->mo, L->lr, L->lg, L->lb, L->n, fd, acc);
                /* Same region (the default q's), twice the subdivision everywhere in it. */
                if (qi > 0)
                    ss_subtexel_correct(&k, &t, qs[qi], ss_subtexel_radius(&k, &t, SS_SUBTEXEL_Q), d, acc);
                ld[qi] = acc[2] / acc[0];
            }
            worst = fmax(worst, fabs(ld[2] - ld[1]) / ld[2]);
            moved = fmax(moved, fabs(ld[1] - ld[0]) / ld[1]);
        }
    }
    printf("sub-texel: q %g -> %g changes LD by at most %.3g; no subdivision -> q %g: %.3g\n", SS_SUBTEXEL_Q,
           2 * SS_SUBTEXEL_Q, worst, SS_SUBTEXEL_Q, moved);
    CHECK_MSG(worst < 1e-4, "sub-texel quadrature not converged: %.3g", worst);
    /* The subdivision matters at all for such lobes (else the test shows nothing). */
    CHECK_MSG(moved > 10 * worst, "sub-texel quadrature changes nothing: %.3g vs %.3g", moved, worst);
    ss_tree_free(&t);
    ss_cubemap_free(&src);
}

int main(void)
{
    int small = pc_small();
    int src = small ? 32 : 64, out = small ? 8 : 16;
    pc_check_constant(ss_reference, SS_METHOD_REFERENCE, SS_LOBE_GGX, src, out, 1e-5);
    pc_check_constant(ss_reference, SS_METHOD_REFERENCE, SS_LOBE_CHARLIE, src / 2, out, 1e-5);
    pc_check_constant(ss_reference, SS_METHOD_REFERENCE, SS_LOBE_LAMBERT, src / 2, out, 1e-5);
    pc_check_single_texel(ss_reference, SS_METHOD_REFERENCE, src, out, 1e-3);
    pc_check_sh(ss_reference, SS_METHOD_REFERENCE, SS_LOBE_GGX, src, out, 2e-3);
    pc_check_sh(ss_reference, SS_METHOD_REFERENCE, SS_LOBE_LAMBERT, src / 2, out, 2e-3);
    pc_check_rotation(ss_reference, SS_METHOD_REFERENCE, src, out, 1e-4, 1e-5);
    pc_check_determinism(ss_reference, SS_METHOD_REFERENCE, src, out);
    pc_check_cancel(ss_reference, SS_METHOD_REFERENCE, src, out);
    check_subtexel_convergence(small ? 64 : 128);
    return test_finish("test_reference");
}
