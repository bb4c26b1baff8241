/* The low-band correction (splitsum/lookup.h): its moment table is exact where it can be checked
 * in closed form and the same for any thread count; on an environment of SH bands 0..2 only it
 * takes every lookup to the truth's own noise and to the same sphere means, where the lookups
 * alone are far off; and a constant environment is left as it is (white furnace). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "splitsum/splitsum.h"
#include "testutil.h"

enum { MW = SS_LOOKUP_MOMENT_COLS, MH = SS_LOOKUP_MOMENT_ROWS, MOMENTS = 4 * MW * MH * 4 };

static void check_table(void)
{
    float *a = malloc(MOMENTS * sizeof *a), *b = malloc(MOMENTS * sizeof *b);
    ss_error err = {0};
    CHECK(ss_lookup_moments_compute(SS_CHARLIE_V_ASHIKHMIN, 1, NULL, a, &err) == SS_OK);
    CHECK(ss_lookup_moments_compute(SS_CHARLIE_V_ASHIKHMIN, 2, NULL, b, &err) == SS_OK);
    CHECK(memcmp(a, b, MOMENTS * sizeof *a) == 0);
    /* row r = 0 of GGX is the mirror: m = R, at angle theta from n towards R */
    for (int i = 0; i < MW; i += 7) {
        double th = 0.5 * M_PI * i / (MW - 1);
        if (cos(th) < 0.01)
            th = acos(0.01);
        const float *p = a + (size_t)i * 4;
        CHECK_NEAR(p[0], cos(th), 2e-3);
        CHECK_NEAR(p[1], sin(th), 2e-3);
        CHECK_NEAR(p[2], cos(th) * cos(th), 2e-3);
    }
    /* every second moment is a distribution's: 0 <= s_nn + s_tt <= 1 */
    for (int blk = 0; blk < 3; blk++)
        for (int k = 0; k < MW * MH; k++) {
            const float *p = a + ((size_t)blk * MW * MH + k) * 4;
            CHECK(p[2] >= 0.0f && p[3] >= 0.0f && p[2] + p[3] <= 1.0f + 1e-5f);
        }
    free(a);
    free(b);
    float m[2];
    ss_lookup_level_moments(SS_LOOKUP_GGX, 0, 0.0, m); /* the mirror level */
    CHECK(m[0] == 1.0f && m[1] == 1.0f);
    ss_lookup_level_moments(SS_LOOKUP_GGX, 0, 1.0, m); /* alpha = 1: W = c / pi, E[c] = 2/3, E[c^2] = 1/2 */
    CHECK_NEAR(m[0], 2.0 / 3.0, 1e-4);
    CHECK_NEAR(m[1], 0.5, 1e-4);
}

/* A 64 cube of L(d) = 1 + 0.8 y + 0.5 x + 0.4 (y^2 - 1/3) + 0.3 x z (bands 0..2, positive), or 1. */
static void make_env(ss_cubemap *cm, int constant)
{
    ss_error err = {0};
    const int w = 64;
    CHECK(ss_cubemap_alloc(cm, w, 0, &err) == SS_OK);
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                double d[3];
                ss_face_st_to_dir(f, 2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / w - 1.0, d);
                double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                for (int c = 0; c < 3; c++)
                    d[c] /= l;
                double v = constant ? 1.0 : 1.0 + 0.8 * d[1] + 0.5 * d[0] + 0.4 * (d[1] * d[1] - 1.0 / 3.0) + 0.3 * d[0] * d[2];
                float *p = ss_cubemap_texel(cm, 0, f, x, y);
                p[0] = (float)v;
                p[1] = (float)(0.8 * v);
                p[2] = (float)(0.6 * v);
            }
    ss_cubemap_build_mips(cm, 0);
}

static void render(const ss_render_set *set, int low_band, int taps, ss_render_result *res)
{
    ss_render_options o;
    ss_render_options_default(&o);
    o.size = 96;
    o.samples = 256;
    o.materials = SS_RENDER_METAL | SS_RENDER_SHEEN;
    o.lookups = SS_LOOKUP_COUNT;
    for (int k = 0; k < SS_LOOKUP_COUNT; k++)
        o.lookup[k] = (ss_lookup)k;
    o.taps = taps;
    o.low_band = low_band;
    o.threads = 2;
    ss_error err = {0};
    CHECK_MSG(ss_render(set, &o, res, &err) == SS_OK, "%s", err.message);
}

static void check_l2_environment(void)
{
    ss_cubemap env = {0};
    make_env(&env, 0);
    ss_render_set set;
    ss_error err = {0};
    CHECK(ss_render_set_from_environment(&env, 64, 64, 2, NULL, &set, &err) == SS_OK);
    ss_render_result plain, corrected;
    render(&set, 0, 1, &plain);
    render(&set, 1, 1, &corrected);
    /* r = 0.4 and 0.6 (columns 2 and 3), metal (row 0) and sheen (row 1) */
    for (int k = 0; k < SS_LOOKUP_COUNT; k++)
        for (int row = 0; row < 2; row++)
            for (int col = 2; col <= 3; col++) {
                const ss_render_sphere *p = &plain.sphere[k][row * plain.cols + col], *c = &corrected.sphere[k][row * plain.cols + col];
                /* the truth's own noise is ~0.01-0.03 here; the lookups alone 0.02-0.14 */
                CHECK_MSG(c->rel_l1 <= 1.6 * c->truth_noise + 0.004, "%s %s r=%.1f: %.4f with the correction, noise %.4f",
                          ss_lookup_name(plain.lookup[k]), ss_render_material_name(p->material), p->roughness, c->rel_l1,
                          c->truth_noise);
                /* exact in bands 0..2 whatever the taps: every lookup gives the same sphere mean */
                const ss_render_sphere *ck = &corrected.sphere[0][row * plain.cols + col];
                CHECK_MSG(fabs(c->rel_mean - ck->rel_mean) <= 0.002, "%s %s r=%.1f: mean %+.4f, karis %+.4f",
                          ss_lookup_name(plain.lookup[k]), ss_render_material_name(p->material), p->roughness, c->rel_mean,
                          ck->rel_mean);
                if (k == SS_LOOKUP_KARIS)
                    CHECK_MSG(p->rel_l1 >= 1.5 * c->rel_l1, "karis %s r=%.1f: %.4f alone, %.4f corrected",
                              ss_render_material_name(p->material), p->roughness, p->rel_l1, c->rel_l1);
            }
    ss_render_result_free(&plain);
    ss_render_result_free(&corrected);
    ss_render_set_free(&set);
    ss_cubemap_free(&env);
}

static void check_furnace(void)
{
    ss_cubemap env = {0};
    make_env(&env, 1);
    ss_render_set set;
    ss_error err = {0};
    CHECK(ss_render_set_from_environment(&env, 16, 64, 2, NULL, &set, &err) == SS_OK);
    /* the correction leaves a constant environment as it is (the lookups' own furnace is
     * test_lookup's and test_render's) */
    for (int taps = 1; taps <= 4; taps *= 2) {
        ss_render_result res, plain;
        render(&set, 1, taps, &res);
        render(&set, 0, taps, &plain);
        for (int k = 0; k < res.lookups; k++)
            for (int s = 0; s < res.spheres; s++)
                CHECK_MSG(fabs(res.sphere[k][s].rel_mean - plain.sphere[k][s].rel_mean) <= 2e-4, "%s, %d taps, %s r=%.1f: %+.5f, %+.5f alone",
                          ss_lookup_name(res.lookup[k]), taps, ss_render_material_name(res.sphere[k][s].material),
                          res.sphere[k][s].roughness, res.sphere[k][s].rel_mean, plain.sphere[k][s].rel_mean);
        ss_render_result_free(&res);
        ss_render_result_free(&plain);
    }
    ss_render_set_free(&set);
    ss_cubemap_free(&env);
}

int main(void)
{
    check_table();
    check_l2_environment();
    check_furnace();
    return test_finish("test_low_band");
}
