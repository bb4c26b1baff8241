/* Charlie and Lambert LD: the Charlie kernel stays finite and positive at any alpha; Charlie
 * through the default method matches ss_reference (rel_l1 <= 1 % per level) and keeps the mean
 * (within 0.5 %) on a real map; Lambert LD equals the SH irradiance / pi - exactly (to float
 * rounding) on a constant environment, to the quadrature error on a band-limited one, and to
 * the L2 truncation error on a smooth one. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "filter/lobe.h"
#include "splitsum/io.h"
#include "splitsum/metrics.h"
#include "splitsum/prefilter.h"
#include "splitsum/sh.h"
#include "testutil.h"

static double luma(const float *p)
{
    return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

/* solid-angle-weighted mean luminance of a level, and rel_l1 against a reference */
static double level_mean(const ss_cubemap *cm, int k)
{
    int w = ss_level_size(cm->size, k);
    double s = 0, o = 0;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                double om = ss_texel_solid_angle(x, y, w);
                s += om * luma(ss_cubemap_texel(cm, k, f, x, y));
                o += om;
            }
    return s / o;
}

static double level_rel_l1(const ss_cubemap *a, const ss_cubemap *ref, int k)
{
    int w = ss_level_size(a->size, k);
    double num = 0, den = 0;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                double om = ss_texel_solid_angle(x, y, w);
                double ya = luma(ss_cubemap_texel(a, k, f, x, y)), yr = luma(ss_cubemap_texel(ref, k, f, x, y));
                num += om * fabs(ya - yr);
                den += om * fabs(yr);
            }
    return num / den;
}

static void fill(ss_cubemap *cm, double (*f)(const double d[3]))
{
    int w = cm->size;
    for (int face = 0; face < 6; face++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                float d[3];
                ss_texel_dir(face, x, y, w, d);
                double dd[3] = {d[0], d[1], d[2]};
                float *p = ss_cubemap_texel(cm, 0, face, x, y);
                p[0] = p[1] = p[2] = (float)f(dd);
            }
    ss_cubemap_build_mips(cm, 0);
}

static double f_const(const double d[3])
{
    (void)d;
    return 1.75;
}

static double f_band2(const double d[3])
{
    return 1.0 + 0.5 * d[1] + 0.25 * d[0] + 0.3 * d[2] * d[2];
}

static double f_smooth(const double d[3])
{
    return exp(1.5 * d[1]) + 0.2 * d[0] * d[0] * d[0];
}

/* max over texels of |LD - E / pi| with E from sh (irradiance coefficients), relative to the mean */
static double lambert_vs_sh(const ss_cubemap *ld, const ss_sh *e)
{
    int w = ld->size;
    double worst = 0, mean = level_mean(ld, 0);
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                float d[3];
                ss_texel_dir(f, x, y, w, d);
                double dd[3] = {d[0], d[1], d[2]}, rgb[3];
                ss_sh_eval(e, dd, rgb);
                worst = fmax(worst, fabs(ss_cubemap_texel(ld, 0, f, x, y)[1] - rgb[1] / M_PI) / mean);
            }
    return worst;
}

int main(void)
{
    /* the Charlie kernel: positive and finite for every alpha, including alpha -> 0 */
    const double alphas[] = {0.0, 1e-9, 1e-5, 2e-3, 0.05, 0.25, 1.0};
    for (int i = 0; i < 7; i++)
        for (double c = 1e-6; c < 1.0; c *= 1.7) {
            double w = ss_lobe_weight(SS_LOBE_CHARLIE, SS_WEIGHT_KARIS, alphas[i], c);
            CHECK_MSG(isfinite(w) && w > 0.0, "Charlie W(alpha %g, c %g) = %g", alphas[i], c, w);
        }
    /* ... and proportional to D_c (n.l) where pow does not underflow */
    {
        double a = 0.25, c1 = 0.3, c2 = 0.8;
        double d1 = pow(0.5 * (1 - c1), 0.5 / a) * c1, d2 = pow(0.5 * (1 - c2), 0.5 / a) * c2;
        double w1 = ss_lobe_weight(SS_LOBE_CHARLIE, SS_WEIGHT_KARIS, a, c1);
        double w2 = ss_lobe_weight(SS_LOBE_CHARLIE, SS_WEIGHT_KARIS, a, c2);
        CHECK_NEAR(w1 / w2, d1 / d2, 1e-12 * d1 / d2);
    }
    CHECK(ss_lobe_weight(SS_LOBE_CHARLIE, SS_WEIGHT_KARIS, 0.1, 0.0) == 0.0);
    CHECK(ss_lobe_weight(SS_LOBE_CHARLIE, SS_WEIGHT_KARIS, 0.1, 1.0) == 0.0 ||
          ss_lobe_weight(SS_LOBE_CHARLIE, SS_WEIGHT_KARIS, 0.1, 1.0) < 1e-30);
    CHECK(ss_lobe_alpha_for(SS_LOBE_CHARLIE, 0.0) == SS_LOBE_CHARLIE_MIN_ALPHA);
    CHECK(ss_lobe_alpha_for(SS_LOBE_GGX, 0.0) == 0.0);

    ss_prefilter_options o;
    ss_prefilter_options_default(&o);
    ss_error err;

    /* Lambert: one level by default, metadata says lambert */
    o.lobe = SS_LOBE_LAMBERT;
    CHECK(ss_prefilter_level_count(&o, 32) == 1);
    char json[512];
    CHECK(ss_levels_json(&o, 1, json, sizeof json) > 0 && strstr(json, "\"lambert\""));

    ss_cubemap src, ld;
    CHECK(ss_cubemap_alloc(&src, 32, 0, NULL) == SS_OK);
    const char *names[3] = {"constant", "band-limited", "smooth"};
    double (*fns[3])(const double d[3]) = {f_const, f_band2, f_smooth};
    for (int t = 0; t < 3; t++) {
        fill(&src, fns[t]);
        ss_status st = ss_prefilter(&src, &o, &ld, &err);
        CHECK_MSG(st == SS_OK, "lambert prefilter: %s", err.message);
        if (st != SS_OK)
            continue;
        CHECK(ld.levels == 1 && ld.size == 32);
        ss_sh e2, e8;
        CHECK(ss_sh_project(&src, 0, 3, 0, NULL, &e2, NULL) == SS_OK);
        CHECK(ss_sh_project(&src, 0, 8, 0, NULL, &e8, NULL) == SS_OK);
        ss_sh_to_irradiance(&e2);
        ss_sh_to_irradiance(&e8);
        double d2 = lambert_vs_sh(&ld, &e2), d8 = lambert_vs_sh(&ld, &e8);
        printf("lambert, %s environment: max |LD - E_L2/pi| / mean %.2e, against 8 bands %.2e\n", names[t], d2, d8);
        if (t == 0) {
            CHECK(d2 < 1e-5); /* exact up to float rounding */
        } else if (t == 1) {
            CHECK(d2 < 2e-3); /* no truncation: the cube quadrature only */
        } else {
            /* L2 truncation: LD is within what the higher bands add, and they explain it */
            CHECK(d8 < 2e-3);
            CHECK(d2 > d8 && d2 < 0.05);
        }
        ss_cubemap_free(&ld);
    }
    ss_cubemap_free(&src);

    /* Charlie through the default method vs the exact reference on a real map */
    char path[1024];
    if (!test_data_path("env/rgbe/pmndrs_studio_512.hdr", path, sizeof path)) {
        printf("test_lobes: the Charlie-vs-reference part needs the shared data; skipped\n");
        return test_finish("test_lobes");
    }
    const char *san = getenv("SS_SANITIZED");
    int small = san && san[0] == '1';
    ss_load_options lo;
    ss_load_options_default(&lo);
    lo.face_size = small ? 16 : 64;
    ss_status st = ss_load_environment(path, &lo, &src, NULL, &err);
    CHECK_MSG(st == SS_OK, "%s", err.message);
    if (st != SS_OK)
        return test_finish("test_lobes");
    ss_prefilter_options_default(&o);
    o.lobe = SS_LOBE_CHARLIE;
    o.size = small ? 8 : 32;
    ss_cubemap def, ref;
    st = ss_prefilter(&src, &o, &def, &err);
    CHECK_MSG(st == SS_OK, "charlie prefilter: %s", err.message);
    ss_status st2 = ss_reference(&src, &o, &ref, &err);
    CHECK_MSG(st2 == SS_OK, "charlie reference: %s", err.message);
    if (st == SS_OK && st2 == SS_OK) {
        double m0 = level_mean(&src, 0);
        for (int k = 0; k < def.levels; k++) {
            double r = level_rel_l1(&def, &ref, k);
            double e_def = level_mean(&def, k) / m0, e_ref = level_mean(&ref, k) / m0;
            printf("charlie level %d (r %.3f, %dx%d): rel_l1 %.4f, energy default %.4f reference %.4f\n", k,
                   ss_level_roughness(o.mapping, k, def.levels), ss_level_size(def.size, k), ss_level_size(def.size, k),
                   r, e_def, e_ref);
            CHECK_MSG(r <= 0.01, "level %d rel_l1 %.4f", k, r);
            CHECK_MSG(fabs(e_def / e_ref - 1.0) <= 0.005, "level %d energy %.4f vs %.4f", k, e_def, e_ref);
            int finite = 1;
            for (size_t i = 0; i < (size_t)6 * ss_level_size(def.size, k) * ss_level_size(def.size, k) * 4; i++)
                finite &= isfinite(def.level[k][i]) && def.level[k][i] >= 0.0f;
            CHECK(finite);
        }
    }
    if (st == SS_OK)
        ss_cubemap_free(&def);
    if (st2 == SS_OK)
        ss_cubemap_free(&ref);
    ss_cubemap_free(&src);

    /* No seam in Charlie level 1 (32 wide, r = 1/6, a cut per texel): the convolve cut of every
     * face's last row and column was centred half a texel off (measured before the fix: seam
     * 6.2 at the last row of -Z; after: 2.7; GGX's default scores <= 3.4). A 64 source keeps
     * this to a few seconds; skipped under the sanitizers. */
    if (!small && test_data_path("env/rgbe/blender_sunrise_1k.hdr", path, sizeof path)) {
        lo.face_size = 64;
        st = ss_load_environment(path, &lo, &src, NULL, &err);
        CHECK_MSG(st == SS_OK, "%s", err.message);
        if (st != SS_OK)
            return test_finish("test_lobes");
        ss_prefilter_options_default(&o);
        o.lobe = SS_LOBE_CHARLIE;
        o.size = 64;
        st = ss_prefilter(&src, &o, &def, &err);
        CHECK_MSG(st == SS_OK, "charlie prefilter: %s", err.message);
        st2 = ss_reference(&src, &o, &ref, &err);
        CHECK_MSG(st2 == SS_OK, "charlie reference: %s", err.message);
        if (st == SS_OK && st2 == SS_OK) {
            for (int k = 1; k < def.levels; k++) {
                ss_level_metrics m;
                CHECK(ss_compare_level(&def, &ref, k, &m, &err) == SS_OK);
                CHECK_MSG(m.rel_l1 <= 1e-3, "charlie 64 level %d rel_l1 %.2e", k, m.rel_l1);
                CHECK_MSG(fabs(m.energy / m.energy_ref - 1.0) <= 0.005, "charlie 64 level %d energy %.4f vs %.4f", k,
                          m.energy, m.energy_ref);
                if (k == 1) {
                    printf("charlie 64 from 64, level 1: rel_l1 %.2e, seam %.2f (%s %s %d)\n", m.rel_l1, m.seam.score,
                           ss_face_name(m.seam.face), m.seam.axis == SS_SEAM_COLUMNS ? "col" : "row", m.seam.index);
                    CHECK_MSG(m.seam.score <= 3.0, "charlie level 1 seam %.2f", m.seam.score);
                }
            }
        }
        if (st == SS_OK)
            ss_cubemap_free(&def);
        if (st2 == SS_OK)
            ss_cubemap_free(&ref);
        ss_cubemap_free(&src);
    }
    return test_finish("test_lobes");
}
