/* The built-in sky: a small, very bright sun at about 30 degrees elevation whose energy does not
 * depend on the face size, a horizon brighter than the zenith, bluish sky, a darker ground,
 * deterministic output. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "splitsum/cubemap.h"
#include "splitsum/io.h"
#include "testutil.h"

static double lum(const float *p)
{
    return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

/* Luminance energy (sum of Y * solid angle) within `deg` degrees of dir. */
static double cone_energy(const ss_cubemap *cm, const float dir[3], double deg)
{
    double c0 = cos(deg * M_PI / 180.0), e = 0;
    int w = cm->size;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                float d[3];
                ss_texel_dir(f, x, y, w, d);
                if (d[0] * dir[0] + d[1] * dir[1] + d[2] * dir[2] >= c0)
                    e += lum(ss_cubemap_texel(cm, 0, f, x, y)) * ss_texel_solid_angle(x, y, w);
            }
    return e;
}

static void brightest(const ss_cubemap *cm, float dir[3], double *ymax)
{
    int w = cm->size;
    *ymax = -1;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                double l = lum(ss_cubemap_texel(cm, 0, f, x, y));
                if (l > *ymax) {
                    *ymax = l;
                    ss_texel_dir(f, x, y, w, dir);
                }
            }
}

int main(void)
{
    const char *san = getenv("SS_SANITIZED");
    int sanitized = san && *san && strcmp(san, "0") != 0;
    int sizes[4] = {16, 32, 128, 256};
    int count = sanitized ? 3 : 4;
    double cone[4], mean[4];
    float sun_ref[3] = {0, 0, 0};
    for (int i = 0; i < count; i++) {
        ss_cubemap cm;
        ss_error err;
        CHECK(ss_builtin_sky(sizes[i], &cm, &err) == SS_OK);
        if (!cm.data)
            return test_finish("test_sky");
        CHECK(cm.levels == ss_full_chain_levels(sizes[i]));
        float sd[3];
        double ymax;
        brightest(&cm, sd, &ymax);
        double el = asin(sd[1]) * 180.0 / M_PI;
        double texel_deg = 90.0 / sizes[i] * 1.5;
        CHECK_MSG(fabs(el - 30.0) <= texel_deg, "sun elevation %g at size %d", el, sizes[i]);
        if (i == 0)
            memcpy(sun_ref, sd, sizeof sd);
        /* The peak is far above everything else (HDR): the sun's radiance is in the tens of
         * thousands, diluted over the texel at small sizes. */
        double full = 5.0e4 * 2 * M_PI * (1 - cos(0.2665 * M_PI / 180.0)) / ss_texel_solid_angle(sizes[i] / 2, sizes[i] / 2, sizes[i]);
        CHECK_MSG(ymax > 0.3 * fmin(full, 5.0e4), "peak %g at size %d", ymax, sizes[i]);
        cone[i] = cone_energy(&cm, sun_ref, 8.0);
        double m[3];
        ss_cubemap_mean(&cm, 0, m);
        mean[i] = 0.2126 * m[0] + 0.7152 * m[1] + 0.0722 * m[2];
        /* The chain is rebuilt from level 0 and keeps its mean exactly (power-of-two sizes). */
        double top[3];
        ss_cubemap_mean(&cm, cm.levels - 1, top);
        CHECK_NEAR(0.2126 * top[0] + 0.7152 * top[1] + 0.0722 * top[2], mean[i], 1e-5 * mean[i]);
        printf("sky %3d: sun at elevation %.2f deg, peak Y %.4g, energy within 8 deg %.6g, mean Y %.6g\n", sizes[i],
               el, ymax, cone[i], mean[i]);

        /* Sky gradient: horizon brighter than zenith, bluish zenith, ground darker, looking
         * away from the sun (-X side, the sun is towards +X +Z). */
        float zen[4], hor[4], gnd[4];
        float dz[3] = {0, 1, 0}, dh[3] = {-0.7071f, 0.02f, -0.7071f}, dg[3] = {-0.5f, -0.7f, -0.5f};
        ss_cubemap_sample_bilinear(&cm, 0, dz, zen);
        ss_cubemap_sample_bilinear(&cm, 0, dh, hor);
        ss_cubemap_sample_bilinear(&cm, 0, dg, gnd);
        CHECK(lum(hor) > lum(zen));
        CHECK(zen[2] > zen[0] && zen[2] > zen[1]);
        CHECK(lum(gnd) < 0.5 * lum(zen));
        CHECK(gnd[0] > 0 && gnd[1] > 0 && gnd[2] > 0);

        /* Deterministic: a second run is bit-identical. */
        ss_cubemap again;
        CHECK(ss_builtin_sky(sizes[i], &again, &err) == SS_OK);
        if (again.data) {
            CHECK(memcmp(cm.data, again.data, ss_cubemap_bytes(cm.size, cm.levels)) == 0);
            ss_cubemap_free(&again);
        }
        ss_cubemap_free(&cm);
    }
    /* The sun (plus its glow) integrates to the same energy at every face size. */
    for (int i = 1; i < count; i++) {
        CHECK_MSG(fabs(cone[i] / cone[count - 1] - 1) < 0.01, "cone energy %g at %d vs %g", cone[i], sizes[i],
                  cone[count - 1]);
        CHECK_MSG(fabs(mean[i] / mean[count - 1] - 1) < 0.005, "mean %g at %d vs %g", mean[i], sizes[i],
                  mean[count - 1]);
    }
    /* The sun disk's own energy, L * Omega (Y of the sun colour 0.9468 * 5e4), is most of it. */
    double sun_y = (0.2126 * 1.0 + 0.7152 * 0.94 + 0.0722 * 0.86) * 5.0e4 * 2 * M_PI * (1 - cos(0.2665 * M_PI / 180.0));
    CHECK_MSG(cone[count - 1] > sun_y && cone[count - 1] < 1.5 * sun_y, "cone %g vs sun %g", cone[count - 1], sun_y);
    ss_cubemap bad;
    ss_error err;
    CHECK(ss_builtin_sky(0, &bad, &err) == SS_ERR_INVALID_ARG);
    return test_finish("test_sky");
}
