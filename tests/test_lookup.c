/* The lookups (splitsum/lookup.h): the peers' formulas at their known limits, the white furnace
 * for every lookup, the fitted tables regenerated bit for bit from the fitter, and the fitted
 * lookup measured against karis and filament (and 2 taps against 1, 4 against 2) on an environment outside
 * its training set. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lookup/fit.h"
#include "splitsum/io.h"
#include "splitsum/lookup.h"
#include "splitsum/render.h"
#include "testutil.h"

static double dot3(const float a[3], const float b[3])
{
    return (double)a[0] * b[0] + (double)a[1] * b[1] + (double)a[2] * b[2];
}

static void test_formulas(void)
{
    const float v[3] = {0.0f, 0.0f, 1.0f};
    const float n[3] = {0.6f, 0.0f, 0.8f}; /* n.v = 0.8 */
    const float refl[3] = {2.0f * 0.8f * 0.6f, 0.0f, 2.0f * 0.8f * 0.8f - 1.0f};
    CHECK(ss_parse_lookup("fitted") == SS_LOOKUP_FITTED && ss_parse_lookup("nope") == -1);
    for (int k = 0; k < SS_LOOKUP_COUNT; k++) {
        CHECK(ss_parse_lookup(ss_lookup_name((ss_lookup)k)) == k);
        for (int lobe = 0; lobe < 2; lobe++)
            for (int ri = 0; ri <= 4; ri++) {
                ss_lookup_tap t;
                float r = 0.25f * (float)ri;
                CHECK(ss_lookup_eval((ss_lookup)k, (ss_lookup_lobe)lobe, 1, n, v, r, &t) == 1);
                CHECK_NEAR(dot3(t.dir, t.dir), 1.0, 1e-5);
                CHECK(t.weight == 1.0f && t.r_lod >= 0.0f && t.r_lod <= 1.0f);
                /* every lookup fetches between the view side and R, in the plane of incidence */
                CHECK_NEAR(t.dir[1], 0.0, 1e-6);
                if (r == 0.0f) /* a mirror reads R at level 0 whatever the lookup */
                    CHECK_MSG(dot3(t.dir, refl) > 0.9999 && t.r_lod == 0.0f, "%s lobe %d", ss_lookup_name((ss_lookup)k), lobe);
            }
    }
    ss_lookup_tap t;
    ss_lookup_eval(SS_LOOKUP_KARIS, SS_LOOKUP_GGX, 1, n, v, 0.7f, &t);
    CHECK(dot3(t.dir, refl) > 0.99999 && t.r_lod == 0.7f);
    /* at alpha = 1 the dominant-direction family reads n */
    for (int k = SS_LOOKUP_FILAMENT; k <= SS_LOOKUP_HDRP; k++) {
        ss_lookup_eval((ss_lookup)k, SS_LOOKUP_GGX, 1, n, v, 1.0f, &t);
        CHECK_MSG(dot3(t.dir, n) > 0.99999, "%s", ss_lookup_name((ss_lookup)k));
    }
    /* at r = 0.5 (alpha 0.25): Filament mix(R, n, 1/16); Frostbite t = 0.75 (sqrt(0.75) + 0.25) */
    float d[3], len = 0.0f;
    for (int c = 0; c < 3; c++) {
        d[c] = refl[c] + (n[c] - refl[c]) / 16.0f;
        len += d[c] * d[c];
    }
    ss_lookup_eval(SS_LOOKUP_FILAMENT, SS_LOOKUP_GGX, 1, n, v, 0.5f, &t);
    CHECK_NEAR(dot3(t.dir, d) / sqrt(len), 1.0, 1e-6);
    double tf = 0.75 * (sqrt(0.75) + 0.25);
    len = 0.0f;
    for (int c = 0; c < 3; c++) {
        d[c] = (float)(n[c] + tf * (refl[c] - n[c]));
        len += d[c] * d[c];
    }
    ss_lookup_eval(SS_LOOKUP_FROSTBITE, SS_LOOKUP_GGX, 1, n, v, 0.5f, &t);
    CHECK_NEAR(dot3(t.dir, d) / sqrt(len), 1.0, 1e-6);
    /* the peers' sheen is the Khronos viewer's: R */
    ss_lookup_eval(SS_LOOKUP_HDRP, SS_LOOKUP_CHARLIE, 1, n, v, 0.6f, &t);
    CHECK(dot3(t.dir, refl) > 0.99999);
    /* the fitted table is finite, its directions lean from R towards n for rough GGX, and it is
     * karis at r = 0 */
    const float *tab = ss_lookup_fitted_table();
    const int N = SS_LOOKUP_TABLE_SIZE;
    for (int i = 0; i < N * N * 4; i++)
        CHECK(isfinite(tab[i]));
    for (int i = 0; i < N; i++)
        CHECK(tab[i * 4] == 1.0f && tab[i * 4 + 1] == 0.0f);
    float s[4];
    ss_lookup_fitted_sample(0.2f, 0.8f, s);
    CHECK_MSG(s[0] > 0.0f && s[0] < 0.8f, "t_ggx(0.2, 0.8) = %g", (double)s[0]);
}

static void fill_constant(ss_cubemap *cm, float value)
{
    for (size_t i = 0; i < (size_t)6 * cm->size * cm->size; i++)
        cm->level[0][4 * i] = cm->level[0][4 * i + 1] = cm->level[0][4 * i + 2] = value;
}

/* Renders `materials` on env with the given lookups (all five when count is 0) and taps, and the
 * 1-tap floor over `oracle_bins` n.v bins (0: none). */
static int render_lookups(const ss_cubemap *env, int size, int samples, unsigned materials, int count,
                          ss_lookup only, int taps, int oracle_bins, ss_render_result *res)
{
    ss_error err;
    ss_error_clear(&err);
    ss_render_set set;
    if (ss_render_set_from_environment(env, env->size, 32, 0, NULL, &set, &err) != SS_OK) {
        fprintf(stderr, "render set: %s\n", err.message);
        return 0;
    }
    ss_render_options ro;
    ss_render_options_default(&ro);
    ro.size = size;
    ro.samples = samples;
    ro.materials = materials;
    ro.taps = taps;
    ro.oracle_bins = oracle_bins;
    ro.lookups = count ? count : SS_LOOKUP_COUNT;
    for (int k = 0; k < ro.lookups; k++)
        ro.lookup[k] = count ? only : (ss_lookup)k;
    ss_status st = ss_render(&set, &ro, res, &err);
    if (st != SS_OK)
        fprintf(stderr, "render: %s\n", err.message);
    ss_render_set_free(&set);
    return st == SS_OK;
}

static int render_all(const ss_cubemap *env, int size, int samples, unsigned materials, ss_render_result *res)
{
    return render_lookups(env, size, samples, materials, 0, SS_LOOKUP_KARIS, 1, 32, res);
}

static int render_fitted(const ss_cubemap *env, int size, int samples, int taps, ss_render_result *res)
{
    return render_lookups(env, size, samples, SS_RENDER_METAL | SS_RENDER_SHEEN, 1, SS_LOOKUP_FITTED, taps, 0, res);
}

/* Sum of rel_l1 over the spheres of `material` with r >= r_min of a one-lookup result. */
static double sum_l1(const ss_render_result *res, int material, double r_min)
{
    double sum = 0.0;
    for (int s = 0; s < res->spheres; s++)
        if (res->sphere[0][s].material == material && res->sphere[0][s].roughness >= r_min)
            sum += res->sphere[0][s].rel_l1;
    return sum;
}

static void test_furnace(int small)
{
    ss_cubemap env;
    ss_error err;
    if (ss_cubemap_alloc(&env, 8, 1, &err) != SS_OK) {
        CHECK(0);
        return;
    }
    fill_constant(&env, 1.0f);
    ss_render_result res;
    if (!render_all(&env, small ? 48 : 96, small ? 64 : 256, SS_RENDER_METAL | SS_RENDER_DIELECTRIC | SS_RENDER_SHEEN, &res)) {
        CHECK(0);
        ss_cubemap_free(&env);
        return;
    }
    /* LD of a constant is that constant wherever it is read: every lookup shades the same */
    for (int k = 1; k < res.lookups; k++)
        for (int s = 0; s < res.spheres; s++)
            CHECK_MSG(fabs(res.sphere[k][s].rel_mean - res.sphere[0][s].rel_mean) < 1e-6, "%s sphere %d",
                      ss_lookup_name(res.lookup[k]), s);
    for (int s = 0; s < res.spheres; s++) /* the 1-tap floor: any fetch of a constant is the constant */
        CHECK_MSG(fabs(res.oracle.sphere[s].rel_mean - res.sphere[0][s].rel_mean) < 1e-6, "oracle sphere %d", s);
    for (int s = 0; s < res.spheres; s++) {
        const ss_render_sphere *sp = &res.sphere[SS_LOOKUP_FITTED][s];
        if (sp->material == SS_RENDER_SHEEN && sp->roughness == 0.0)
            continue;
        CHECK_MSG(fabs(sp->rel_mean) < 0.01 + sp->truth_noise, "furnace %s r=%.2f rel_mean %.4f noise %.4f",
                  ss_render_material_name(sp->material), sp->roughness, sp->rel_mean, sp->truth_noise);
    }
    ss_render_result_free(&res);
    /* 2 and 4 taps: their weights sum to 1 and every kernel is normalised (the sheen's GGX tap
     * too), so they shade the furnace as the 1-tap lookup does (the same spheres and seeds) */
    ss_render_result one;
    if (!render_fitted(&env, small ? 48 : 96, small ? 64 : 256, 1, &one)) {
        CHECK(0);
        ss_cubemap_free(&env);
        return;
    }
    for (int taps = 2; taps <= 4; taps += 2) {
        ss_render_result rt;
        if (!render_fitted(&env, small ? 48 : 96, small ? 64 : 256, taps, &rt)) {
            CHECK(0);
            continue;
        }
        for (int s = 0; s < rt.spheres; s++)
            CHECK_MSG(rt.sphere[0][s].material == one.sphere[0][s].material &&
                          fabs(rt.sphere[0][s].rel_mean - one.sphere[0][s].rel_mean) < 1e-5,
                      "furnace, %d taps, %s r=%.2f: rel_mean %.6f, 1 tap %.6f", taps,
                      ss_render_material_name(rt.sphere[0][s].material), rt.sphere[0][s].roughness, rt.sphere[0][s].rel_mean,
                      one.sphere[0][s].rel_mean);
        ss_render_result_free(&rt);
    }
    ss_render_result_free(&one);
    ss_cubemap_free(&env);
}

/* An environment outside the training set: the built-in sky (a real-size sun over a sky
 * gradient and a dark ground). */
static void test_beats_peers(int small)
{
    ss_cubemap sky;
    ss_error err;
    ss_error_clear(&err);
    if (ss_builtin_sky(small ? 16 : 32, &sky, &err) != SS_OK) {
        CHECK_MSG(0, "%s", err.message);
        return;
    }
    ss_render_result res;
    if (!render_all(&sky, small ? 96 : 144, small ? 96 : 384, SS_RENDER_METAL | SS_RENDER_SHEEN, &res)) {
        CHECK(0);
        ss_cubemap_free(&sky);
        return;
    }
    double l1[SS_LOOKUP_COUNT][2] = {{0}};
    for (int k = 0; k < res.lookups; k++)
        for (int s = 0; s < res.spheres; s++) {
            const ss_render_sphere *sp = &res.sphere[k][s];
            int row = sp->material == SS_RENDER_SHEEN;
            if (sp->roughness >= (row ? 0.35 : 0.55))
                l1[res.lookup[k]][row] += sp->rel_l1;
        }
    /* the 1-tap floor is below every lookup whose fetch it contains, on every sphere: karis
     * exactly (its fetch is one of the searched starts); the others vary within a bin, so within
     * a margin */
    for (int s = 0; s < res.spheres; s++) {
        const ss_render_sphere *o = &res.oracle.sphere[s];
        CHECK_MSG(o->rel_l1 <= res.sphere[SS_LOOKUP_KARIS][s].rel_l1 + 1e-5, "oracle %s r=%.2f: %.5f, karis %.5f",
                  ss_render_material_name(o->material), o->roughness, o->rel_l1, res.sphere[SS_LOOKUP_KARIS][s].rel_l1);
        for (int k = 1; k < res.lookups; k++)
            CHECK_MSG(o->rel_l1 <= 1.05 * res.sphere[k][s].rel_l1 + 1e-3, "oracle %s r=%.2f: %.5f, %s %.5f",
                      ss_render_material_name(o->material), o->roughness, o->rel_l1, ss_lookup_name(res.lookup[k]),
                      res.sphere[k][s].rel_l1);
    }
    printf("sum of rel_l1 (metal r >= 0.6 | sheen r >= 0.4):");
    for (int k = 0; k < SS_LOOKUP_COUNT; k++)
        printf(" %s %.3f | %.3f", ss_lookup_name((ss_lookup)k), l1[k][0], l1[k][1]);
    printf("\n");
    CHECK(l1[SS_LOOKUP_FITTED][0] < l1[SS_LOOKUP_KARIS][0] && l1[SS_LOOKUP_FITTED][0] < l1[SS_LOOKUP_FILAMENT][0]);
    CHECK(l1[SS_LOOKUP_FITTED][1] < 0.8 * l1[SS_LOOKUP_KARIS][1]);
    ss_render_result_free(&res);
    /* the 2-tap GGX lookup improves on the 1-tap one, and 4 taps on 2; the sheen's two kernels
     * on its one */
    double two = 0.0, four = 0.0;
    if (render_fitted(&sky, small ? 96 : 144, small ? 96 : 384, 2, &res)) {
        two = sum_l1(&res, SS_RENDER_METAL, 0.55);
        double sheen2 = sum_l1(&res, SS_RENDER_SHEEN, 0.35);
        printf("sum of rel_l1 (metal r >= 0.6 | sheen r >= 0.4), fitted 2 taps: %.3f | %.3f\n", two, sheen2);
        CHECK(two < l1[SS_LOOKUP_FITTED][0]);
        CHECK(sheen2 < 0.8 * l1[SS_LOOKUP_FITTED][1]);
        ss_render_result_free(&res);
    } else {
        CHECK(0);
    }
    if (render_fitted(&sky, small ? 96 : 144, small ? 96 : 384, 4, &res)) {
        four = sum_l1(&res, SS_RENDER_METAL, 0.55);
        printf("sum of rel_l1 (metal r >= 0.6), fitted 4 taps: %.3f\n", four);
        CHECK(four < two);
        ss_render_result_free(&res);
    } else {
        CHECK(0);
    }
    ss_cubemap_free(&sky);
}

/* Rows of the committed tables, refitted: the same bits (1 and 2 taps: a GGX and a Charlie row
 * each; 4 taps: GGX row 13, r = 0.42, which continues from the committed row 12 as the fitter's
 * chain of rows does: lk_fit_row reads the previous row from the floats the table stores; of
 * the tables fitted for the low-band correction, a GGX 1-tap and a Charlie 2-tap row). Under the sanitizers (small) a reduced training set only runs the fitter through
 * every path, as the full one would take minutes there. */
static void test_regenerate(int small, int low_band)
{
    lk_fit_options o;
    lk_fit_options_default(&o);
    o.low_band = low_band;
    o.lambert = low_band; /* the Lambert blend weights of the low-band tables */
    const float *t1 = low_band ? ss_lookup_fitted_table_low_band(1) : ss_lookup_fitted_table();
    const float *t2 = low_band ? ss_lookup_fitted_table_low_band(2) : ss_lookup_fitted_table2();
    const float *t4 = low_band ? ss_lookup_fitted_table_low_band(4) : ss_lookup_fitted_table4();
    if (small) {
        o.envs = 4;
        o.rotations = 3;
        o.ggx_size = 32;
        o.charlie_size = 8;
        o.points = 6;
    }
    lk_training tr;
    ss_error err;
    ss_error_clear(&err);
    if (lk_training_build(&o, &tr, &err) != SS_OK) {
        CHECK_MSG(0, "%s", err.message);
        return;
    }
    const int n = SS_LOOKUP_TABLE_SIZE;
    /* the tables fitted for the low-band correction: a GGX 1-tap and a sheen 2-tap row */
    typedef struct refit_row {
        int lobe, taps, row;
    } refit_row;
    static const refit_row all[5] = {{0, 1, 24}, {1, 1, 13}, {0, 2, 19}, {1, 2, 19}, {0, 4, 13}}, lb[2] = {{0, 1, 24}, {1, 2, 19}};
    const refit_row *rows = low_band ? lb : all;
    const int nrows = low_band ? 2 : 5;
    for (int q = 0; q < nrows; q++) {
        lk_cell c[SS_LOOKUP_TABLE_SIZE], prev[SS_LOOKUP_TABLE_SIZE];
        int lobe = rows[q].lobe, taps = rows[q].taps, row = rows[q].row, same = 1;
        CHECK(lk_row_continues((ss_lookup_lobe)lobe, taps, row) == (taps == 4));
        lk_table_row(t1, t2, t4, taps, row - 1, prev);
        lk_fit_row(&tr, (ss_lookup_lobe)lobe, taps, row, prev, c);
        for (int i = 0; i < n; i++) {
            /* got: (t_k, r_lod_k) for every tap, then the weights (2 taps: w0; 4 taps: all four) */
            float want[12], got[12];
            int m = taps == 1 ? 2 : taps == 2 ? 5 : 12;
            for (int k = 0; k < taps; k++) {
                got[2 * k] = c[i].t[k];
                got[2 * k + 1] = c[i].r_lod[k];
            }
            for (int k = 0; k < (taps == 4 ? 4 : 1); k++)
                got[2 * taps + k] = c[i].w[k];
            size_t cell = (size_t)row * n + i;
            if (taps == 1) {
                want[0] = t1[cell * 4 + 2 * lobe];
                want[1] = t1[cell * 4 + 2 * lobe + 1];
            } else if (taps == 2) {
                for (int k = 0; k < 4; k++)
                    want[k] = t2[((size_t)lobe * n * n + cell) * 4 + k];
                want[4] = t2[((size_t)2 * n * n + cell) * 4 + lobe];
            } else {
                for (int b = 0; b < 3; b++)
                    for (int k = 0; k < 4; k++)
                        want[4 * b + k] = t4[((size_t)b * n * n + cell) * 4 + k];
            }
            if (!small && memcmp(want, got, (size_t)m * sizeof(float)) != 0) {
                fprintf(stderr, "lobe %d taps %d row %d col %d: table %a %a, refit %a %a\n", lobe, taps, row, i,
                        (double)want[0], (double)want[1], (double)got[0], (double)got[1]);
                same = 0;
            }
            /* and the fit improves on karis on its training set (a continuation need not on a tiny one) */
            CHECK(small || c[i].err <= c[i].err_karis + 1e-12);
            float wsum = 0.0f;
            for (int k = 0; k < taps; k++) {
                CHECK(isfinite(c[i].t[k]) && c[i].w[k] >= 0.0f && c[i].w[k] <= 1.0f);
                wsum += c[i].w[k];
            }
            CHECK_MSG(fabsf(wsum - 1.0f) < 1e-5f, "%d taps row %d col %d: weights sum to %.7f", taps, row, i, (double)wsum);
        }
        CHECK_MSG(same, "%s %d-tap row %d%s does not regenerate bit for bit", lobe ? "charlie" : "ggx", taps, row,
                  low_band ? " (low band)" : "");
    }
    /* the Lambert blend weights of the low-band tables: a GGX 1-tap and a Charlie row (r = 0.9),
     * refitted; the blend never does worse than the taps alone on the training set */
    for (int q = 0; low_band && q < 2; q++) {
        int variant = q ? 3 : 0, row = 28, same = 1;
        float beta[SS_LOOKUP_TABLE_SIZE];
        double e[2 * SS_LOOKUP_TABLE_SIZE];
        lk_fit_lambert_row(&tr, variant, row, t1, t2, t4, beta, e);
        const float *want = ss_lookup_lambert_weight_table();
        for (int i = 0; i < n; i++) {
            CHECK(beta[i] >= 0.0f && beta[i] <= 1.0f && e[2 * i] <= e[2 * i + 1] + 1e-12);
            if (!small && memcmp(&want[((size_t)row * n + i) * 4 + variant], &beta[i], sizeof(float)) != 0)
                same = 0;
        }
        CHECK_MSG(same, "Lambert blend weights, variant %d row %d: do not regenerate bit for bit", variant, row);
    }
    if (small)
        printf("test_lookup: the bit-for-bit refit is left out under the sanitizers (SS_SANITIZED): the fitter ran "
               "on a reduced training set\n");
    lk_training_free(&tr);
}

int main(void)
{
    int small = getenv("SS_SANITIZED") != NULL;
    test_formulas();
    test_furnace(small);
    test_beats_peers(small);
    test_regenerate(small, 0);
    test_regenerate(small, 1);
    return test_finish("test_lookup");
}
