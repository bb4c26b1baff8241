/* Cube geometry: texel <-> direction inverse, solid angles sum to 4 pi, seamless sampling
 * continuous across the 12 edges and 8 corners, pyramid preserves the mean. */
#include <math.h>
#include <stdlib.h>

#include "splitsum/cubemap.h"
#include "testutil.h"

static void fill_smooth(ss_cubemap *cm)
{
    int w = cm->size;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                float d[3];
                ss_texel_dir(f, x, y, w, d);
                float *p = ss_cubemap_texel(cm, 0, f, x, y);
                p[0] = 1.0f + d[0];
                p[1] = 1.0f + 0.5f * d[1] * d[2];
                p[2] = 2.0f + d[2] - d[1];
            }
}

int main(void)
{
    /* texel -> direction -> texel */
    int sizes[] = {1, 2, 7, 32, 128};
    for (int si = 0; si < 5; si++) {
        int w = sizes[si];
        double maxerr = 0, sum = 0;
        for (int f = 0; f < 6; f++)
            for (int y = 0; y < w; y++)
                for (int x = 0; x < w; x++) {
                    float d[3];
                    double u, v;
                    ss_texel_dir(f, x, y, w, d);
                    CHECK_NEAR(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], 1.0, 1e-6);
                    int g = ss_dir_to_texel(d, w, &u, &v);
                    CHECK(g == f);
                    double e = fmax(fabs(u - (x + 0.5)), fabs(v - (y + 0.5))) / w;
                    if (e > maxerr)
                        maxerr = e;
                    sum += ss_texel_solid_angle(x, y, w);
                }
        CHECK_MSG(maxerr < 1e-6, "w=%d inverse error %g", w, maxerr);
        CHECK_NEAR(sum, 4.0 * M_PI, 1e-6);
    }

    /* Face orientation spot checks against the conventions table. */
    {
        float d[3];
        ss_texel_dir(SS_FACE_PX, 0, 0, 2, d); /* s,t = -1/2: (1, 1/2, 1/2) */
        CHECK(d[0] > 0 && d[1] > 0 && d[2] > 0);
        ss_texel_dir(SS_FACE_PY, 1, 1, 2, d); /* (1/2, 1, 1/2) */
        CHECK(d[0] > 0 && d[1] > 0 && d[2] > 0);
        ss_texel_dir(SS_FACE_NZ, 1, 0, 2, d); /* (-1/2, 1/2, -1) */
        CHECK(d[0] < 0 && d[1] > 0 && d[2] < 0);
    }

    /* Seamless bilinear sampling: walk great circles crossing every edge and through every
     * corner; the sampled function must change by no more than a smooth function allows. */
    ss_cubemap cm;
    ss_error err;
    CHECK(ss_cubemap_alloc(&cm, 16, 0, &err) == SS_OK);
    fill_smooth(&cm);
    ss_cubemap_build_mips(&cm, 0);
    double worst = 0;
    int nsteps = 20000;
    for (int path = 0; path < 40; path++) {
        /* random-ish great circles plus circles through the 8 corners */
        double a[3], b[3];
        if (path < 8) {
            a[0] = (path & 1) ? 1 : -1; a[1] = (path & 2) ? 1 : -1; a[2] = (path & 4) ? 1 : -1;
            b[0] = -a[1]; b[1] = a[0]; b[2] = 0.3;
        } else {
            a[0] = sin(path * 1.7); a[1] = cos(path * 2.3); a[2] = sin(path * 0.7 + 1);
            b[0] = cos(path * 0.9); b[1] = sin(path * 3.1); b[2] = cos(path * 1.3);
        }
        double prev[4] = {0}, na = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        for (int i = 0; i < 3; i++) a[i] /= na;
        double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        for (int i = 0; i < 3; i++) b[i] -= ab * a[i];
        double nb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        for (int i = 0; i < 3; i++) b[i] /= nb;
        for (int k = 0; k <= nsteps; k++) {
            double th = 2 * M_PI * k / nsteps;
            float d[3];
            for (int i = 0; i < 3; i++) d[i] = (float)(cos(th) * a[i] + sin(th) * b[i]);
            float s[4];
            ss_cubemap_sample_bilinear(&cm, 0, d, s);
            if (k > 0)
                for (int c = 0; c < 3; c++) {
                    double step = fabs(s[c] - prev[c]);
                    if (step > worst) worst = step;
                }
            for (int c = 0; c < 4; c++) prev[c] = s[c];
        }
    }
    /* The function's gradient is at most ~2 per radian; a step of 2 pi / 20000 rad may change a
     * bilinear interpolant by about grad * texel / step ratio; a seam would jump by ~0.1. */
    CHECK_MSG(worst < 0.01, "largest step along the paths: %g", worst);

    /* Pyramid preserves the solid-angle-weighted mean exactly. */
    double m0[3], mk[3];
    ss_cubemap_mean(&cm, 0, m0);
    for (int k = 1; k < cm.levels; k++) {
        ss_cubemap_mean(&cm, k, mk);
        for (int c = 0; c < 3; c++) CHECK_NEAR(mk[c], m0[c], 1e-5 * m0[c]);
    }
    /* Odd widths (25 -> 12 -> 6 -> 3 -> 1) keep the mean too, with either filter. */
    for (int box = 0; box < 2; box++) {
        ss_cubemap odd;
        CHECK(ss_cubemap_alloc(&odd, 25, 0, &err) == SS_OK);
        fill_smooth(&odd);
        if (box)
            ss_cubemap_build_mips_box(&odd, 0);
        else
            ss_cubemap_build_mips(&odd, 0);
        ss_cubemap_mean(&odd, 0, m0);
        for (int k = 1; k < odd.levels; k++) {
            ss_cubemap_mean(&odd, k, mk);
            /* the box filter ignores the cube's texel distortion: close, not exact */
            for (int c = 0; c < 3; c++) CHECK_NEAR(mk[c], m0[c], (box ? 2e-2 : 1e-5) * m0[c]);
        }
        ss_cubemap_free(&odd);
    }
    /* A halving is the solid-angle-weighted mean of four children, each weight
     * ss_texel_solid_angle: the pyramid's shared corner rows must give those very bits. */
    {
        ss_cubemap p;
        CHECK(ss_cubemap_alloc(&p, 64, 0, &err) == SS_OK);
        fill_smooth(&p);
        ss_cubemap_build_mips(&p, 0);
        int bad = 0;
        for (int k = 1; k < p.levels; k++) {
            int w = ss_level_size(64, k), pw = 2 * w;
            for (int f = 0; f < 6; f++)
                for (int y = 0; y < w; y++)
                    for (int x = 0; x < w; x++) {
                        double om[4];
                        const float *c[4];
                        for (int q = 0; q < 4; q++) {
                            om[q] = ss_texel_solid_angle(2 * x + (q & 1), 2 * y + (q >> 1), pw);
                            c[q] = ss_cubemap_texel(&p, k - 1, f, 2 * x + (q & 1), 2 * y + (q >> 1));
                        }
                        double inv = 1.0 / (om[0] + om[1] + om[2] + om[3]);
                        const float *o = ss_cubemap_texel(&p, k, f, x, y);
                        for (int i = 0; i < 3; i++)
                            bad += o[i] != (float)((om[0] * c[0][i] + om[1] * c[1][i] + om[2] * c[2][i] +
                                                    om[3] * c[3][i]) * inv);
                    }
        }
        CHECK_MSG(bad == 0, "%d pyramid texels differ from the per-texel solid-angle mean", bad);
        ss_cubemap_free(&p);
    }
    /* Trilinear at an integer lod equals bilinear of that level. */
    float d[3] = {0.3f, -0.5f, 0.8f}, t[4], bl[4];
    ss_cubemap_sample_trilinear(&cm, 2.0f, d, t);
    ss_cubemap_sample_bilinear(&cm, 2, d, bl);
    for (int c = 0; c < 4; c++) CHECK(t[c] == bl[c]);
    ss_cubemap_free(&cm);
    return test_finish("test_cube_geometry");
}
