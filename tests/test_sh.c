/* Spherical harmonics: known basis values and orthonormality, a constant environment (only the
 * DC term, irradiance pi L exactly), a linear + quadratic environment with a closed-form
 * irradiance, a single texel (c_lm = Y_lm(d) L Omega), cosine factors, windows, the auto window
 * on a sun map, and thread determinism. */
#include <math.h>
#include <string.h>

#include "splitsum/sh.h"
#include "testutil.h"

static void fill(ss_cubemap *cm, void (*f)(const double d[3], double rgb[3]))
{
    int w = cm->size;
    for (int face = 0; face < 6; face++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                double d[3], v[3];
                ss_face_st_to_dir(face, 2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / w - 1.0, d);
                double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                for (int k = 0; k < 3; k++)
                    d[k] /= l;
                f(d, v);
                float *p = ss_cubemap_texel(cm, 0, face, x, y);
                for (int k = 0; k < 3; k++)
                    p[k] = (float)v[k];
            }
}

static void f_const(const double d[3], double v[3])
{
    (void)d;
    v[0] = 2.0;
    v[1] = 0.5;
    v[2] = 1.25;
}

/* L = 1 + 0.5 y + 0.25 x + 0.3 z^2: bands 0..2 only, so E is known in closed form */
static void f_poly(const double d[3], double v[3])
{
    double L = 1.0 + 0.5 * d[1] + 0.25 * d[0] + 0.3 * d[2] * d[2];
    v[0] = v[1] = v[2] = L;
}

/* E(n) for f_poly: z^2 = 1/3 + (2/3) P2(z); A0 = pi, A1 = 2 pi / 3, A2 = pi / 4 scale the bands */
static double e_poly(const double n[3])
{
    double p2 = 0.5 * (3.0 * n[2] * n[2] - 1.0);
    return M_PI * (1.0 + 0.1) + 2.0 * M_PI / 3.0 * (0.5 * n[1] + 0.25 * n[0]) + M_PI / 4.0 * 0.3 * (2.0 / 3.0) * p2;
}

int main(void)
{
    double y[SS_SH_MAX_COEFFS];
    double dz[3] = {0, 0, 1}, dxy[3] = {1, 1, 0};
    ss_sh_basis(3, dz, y);
    CHECK_NEAR(y[0], 0.2820948, 1e-6);
    CHECK_NEAR(y[2], 0.4886025, 1e-6); /* Y10 = c z */
    CHECK_NEAR(y[1], 0.0, 1e-12);
    CHECK_NEAR(y[6], 0.3153916 * 2.0, 1e-6); /* Y20 at z = 1 */
    ss_sh_basis(3, dxy, y);
    CHECK_NEAR(y[4], 1.0925484 * 0.5, 1e-6); /* Y2-2 = c xy, x = y = 1/sqrt2 */
    CHECK_NEAR(y[8], 0.0, 1e-9);              /* x^2 - y^2 = 0 */
    CHECK_NEAR(y[3], 0.4886025 / sqrt(2.0), 1e-6);

    /* orthonormality of all 8 bands over an exact-solid-angle cube (quadrature error ~ 1/W^2) */
    {
        int w = 64, n = SS_SH_MAX_COEFFS;
        static double g[SS_SH_MAX_COEFFS][SS_SH_MAX_COEFFS];
        memset(g, 0, sizeof g);
        for (int f = 0; f < 6; f++)
            for (int ty = 0; ty < w; ty++)
                for (int tx = 0; tx < w; tx++) {
                    double d[3];
                    ss_face_st_to_dir(f, 2.0 * (tx + 0.5) / w - 1.0, 2.0 * (ty + 0.5) / w - 1.0, d);
                    ss_sh_basis(SS_SH_MAX_BANDS, d, y);
                    double om = ss_texel_solid_angle(tx, ty, w);
                    for (int i = 0; i < n; i++)
                        for (int j = 0; j <= i; j++)
                            g[i][j] += y[i] * y[j] * om;
                }
        double worst = 0;
        for (int i = 0; i < n; i++)
            for (int j = 0; j <= i; j++)
                worst = fmax(worst, fabs(g[i][j] - (i == j)));
        printf("orthonormality over a 64 cube, 8 bands: max |G - I| %.2e\n", worst);
        CHECK(worst < 5e-3);
    }

    /* cosine factors */
    CHECK_NEAR(ss_sh_cosine_factor(0), M_PI, 1e-15);
    CHECK_NEAR(ss_sh_cosine_factor(1), 2.0 * M_PI / 3.0, 1e-15);
    CHECK_NEAR(ss_sh_cosine_factor(2), M_PI / 4.0, 1e-15);
    CHECK_NEAR(ss_sh_cosine_factor(3), 0.0, 0.0);
    CHECK_NEAR(ss_sh_cosine_factor(4), -M_PI / 24.0, 1e-15);
    CHECK_NEAR(ss_sh_cosine_factor(6), M_PI / 64.0, 1e-15);

    ss_cubemap cm;
    CHECK(ss_cubemap_alloc(&cm, 32, 1, NULL) == SS_OK);

    /* constant: only the DC term, c00 = L 4 pi Y00 = 2 sqrt(pi) L, E = pi L */
    fill(&cm, f_const);
    ss_sh sh;
    CHECK(ss_sh_project(&cm, 0, 3, 1, NULL, &sh, NULL) == SS_OK);
    CHECK_NEAR(sh.c[0][0], 2.0 * 2.0 * sqrt(M_PI), 1e-5);
    double other = 0;
    for (int i = 1; i < 9; i++)
        for (int c = 0; c < 3; c++)
            other = fmax(other, fabs(sh.c[i][c]));
    CHECK(other < 1e-6);
    ss_sh_to_irradiance(&sh);
    double e[3], dd[3] = {0.3, -0.8, 0.2};
    ss_sh_eval(&sh, dd, e);
    CHECK_NEAR(e[0], M_PI * 2.0, 1e-5);
    CHECK_NEAR(e[1], M_PI * 0.5, 1e-5);
    CHECK_NEAR(e[2], M_PI * 1.25, 1e-5);

    /* polynomial environment: closed-form irradiance, to the cube quadrature error */
    fill(&cm, f_poly);
    CHECK(ss_sh_project(&cm, 0, 3, 2, NULL, &sh, NULL) == SS_OK);
    ss_sh_to_irradiance(&sh);
    double worst = 0;
    for (int i = 0; i < 200; i++) {
        double n[3] = {sin(i * 0.7) * cos(i * 1.3), sin(i * 0.7) * sin(i * 1.3), cos(i * 0.7)};
        ss_sh_eval(&sh, n, e);
        worst = fmax(worst, fabs(e[0] - e_poly(n)) / e_poly(n));
    }
    printf("polynomial environment: max relative irradiance error %.2e\n", worst);
    CHECK(worst < 2e-3);

    /* a single texel: c_lm = Y_lm(d) L Omega */
    memset(cm.level[0], 0, sizeof(float) * 6 * 32 * 32 * 4);
    ss_cubemap_texel(&cm, 0, SS_FACE_PY, 5, 20)[1] = 7.0f;
    CHECK(ss_sh_project(&cm, 0, 5, 1, NULL, &sh, NULL) == SS_OK);
    {
        double d[3];
        ss_face_st_to_dir(SS_FACE_PY, 2.0 * 5.5 / 32 - 1.0, 2.0 * 20.5 / 32 - 1.0, d);
        ss_sh_basis(5, d, y);
        double om = ss_texel_solid_angle(5, 20, 32), bad = 0;
        for (int i = 0; i < 25; i++)
            bad = fmax(bad, fabs(sh.c[i][1] - y[i] * 7.0 * om) + fabs(sh.c[i][0]) + fabs(sh.c[i][2]));
        CHECK(bad < 1e-12);
    }

    /* windows */
    CHECK_NEAR(ss_sh_window_factor(SS_SH_WINDOW_HANN, 0, 4.0), 1.0, 1e-15);
    CHECK_NEAR(ss_sh_window_factor(SS_SH_WINDOW_HANN, 2, 4.0), 0.5, 1e-15);
    CHECK_NEAR(ss_sh_window_factor(SS_SH_WINDOW_HANN, 4, 4.0), 0.0, 0.0);
    CHECK_NEAR(ss_sh_window_factor(SS_SH_WINDOW_LANCZOS, 2, 4.0), 2.0 / M_PI, 1e-15);
    CHECK_NEAR(ss_sh_window_factor(SS_SH_WINDOW_NONE, 2, 4.0), 1.0, 0.0);

    /* a sun map: L2 irradiance rings negative; auto windowing makes it non-negative */
    for (int f = 0; f < 6; f++)
        for (int ty = 0; ty < 32; ty++)
            for (int tx = 0; tx < 32; tx++) {
                float *p = ss_cubemap_texel(&cm, 0, f, tx, ty);
                p[0] = p[1] = p[2] = 0.02f;
            }
    for (int ty = 14; ty < 17; ty++)
        for (int tx = 14; tx < 17; tx++) {
            float *p = ss_cubemap_texel(&cm, 0, SS_FACE_PY, tx, ty);
            p[0] = 3e4f;
            p[1] = 2.5e4f;
            p[2] = 2e4f;
        }
    CHECK(ss_sh_project(&cm, 0, 3, 0, NULL, &sh, NULL) == SS_OK);
    ss_sh_to_irradiance(&sh);
    double raw_min = ss_sh_min_value(&sh);
    double dc = sh.c[0][0];
    double cut = ss_sh_auto_window(&sh);
    double win_min = ss_sh_min_value(&sh);
    printf("sun map: unwindowed min irradiance %.4g, auto Hann cutoff %.4f, windowed min %.4g\n", raw_min, cut,
           win_min);
    CHECK(raw_min < 0.0);
    CHECK(cut >= 1.0 && win_min >= 0.0);
    CHECK_NEAR(sh.c[0][0], dc, 0.0); /* the window keeps the mean (DC) */
    /* the cutoff is the largest: a slightly gentler window rings negative again */
    {
        ss_sh t;
        CHECK(ss_sh_project(&cm, 0, 3, 1, NULL, &t, NULL) == SS_OK);
        ss_sh_to_irradiance(&t);
        ss_sh_apply_window(&t, SS_SH_WINDOW_HANN, cut * 1.01);
        CHECK(ss_sh_min_value(&t) < 0.0);
    }

    /* threads: bit-identical */
    {
        ss_sh a1, a2;
        CHECK(ss_sh_project(&cm, 0, 8, 1, NULL, &a1, NULL) == SS_OK);
        CHECK(ss_sh_project(&cm, 0, 8, 4, NULL, &a2, NULL) == SS_OK);
        CHECK(memcmp(&a1, &a2, sizeof a1) == 0);
    }
    CHECK(ss_sh_project(&cm, 0, 9, 1, NULL, &sh, NULL) == SS_ERR_INVALID_ARG);
    CHECK(ss_sh_project(&cm, 3, 3, 1, NULL, &sh, NULL) == SS_ERR_INVALID_ARG);
    CHECK(ss_parse_sh_window("lanczos") == SS_SH_WINDOW_LANCZOS && ss_parse_sh_window("x") == -1);
    ss_cubemap_free(&cm);
    return test_finish("test_sh");
}
