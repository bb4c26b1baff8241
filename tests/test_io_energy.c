/* Energy conservation of the loaders: the solid-angle-weighted mean radiance of the cube equals
 * the source's (equirect: sin-theta-weighted; faces: texel solid angles) to 0.5 % on every real
 * map, through the equirect resampler and through face-size changes; a 0.5-3 degree sun keeps
 * its integrated energy. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "splitsum/cubemap.h"
#include "splitsum/io.h"
#include "testutil.h"

/* Exact per-row solid angle of an equirect: 2 pi / W * (cos theta0 - cos theta1) per pixel. */
static void equirect_mean(const ss_image *eq, double rgb[3])
{
    double acc[3] = {0, 0, 0}, wsum = 0;
    for (int y = 0; y < eq->height; y++) {
        double wy = cos(M_PI * y / eq->height) - cos(M_PI * (y + 1) / eq->height);
        for (int x = 0; x < eq->width; x++) {
            const float *p = eq->data + ((size_t)y * eq->width + x) * (size_t)eq->channels;
            for (int c = 0; c < 3; c++)
                acc[c] += wy * p[eq->channels >= 3 ? c : 0];
            wsum += wy;
        }
    }
    for (int c = 0; c < 3; c++)
        rgb[c] = acc[c] / wsum;
}

static double lum(const double c[3])
{
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

static double worst_rel(const double a[3], const double b[3])
{
    double w = fabs(lum(a) - lum(b)) / lum(b);
    for (int c = 0; c < 3; c++)
        if (b[c] > 1e-6)
            w = fmax(w, fabs(a[c] - b[c]) / b[c]);
    return w;
}

static void test_real_equirects(int sanitized)
{
    static const char *maps[] = {"env/rgbe/blender_forest_1k.hdr",     "env/rgbe/blender_studio_1k.hdr",
                                 "env/rgbe/blender_sunrise_1k.hdr",    "env/rgbe/pmndrs_studio_512.hdr",
                                 "env/piz_half/blender_forest_1k.exr", "env/piz_half/blender_studio_1k.exr",
                                 "env/piz_half/blender_sunrise_1k.exr", "env/piz_half/pmndrs_studio_512.exr"};
    for (size_t i = 0; i < sizeof maps / sizeof maps[0]; i++) {
        char p[1024];
        if (!test_data_path(maps[i], p, sizeof p))
            continue;
        ss_image eq;
        ss_error err;
        if (ss_load_image(p, NULL, &eq, NULL, &err) != SS_OK) {
            CHECK_MSG(0, "%s", err.message);
            continue;
        }
        double ref[3], got[3];
        equirect_mean(&eq, ref);
        int sizes[2] = {256, 100}; /* a power of two and an odd size */
        for (int s = 0; s < (sanitized ? 1 : 2); s++) {
            ss_cubemap cm;
            int fs = sanitized ? 64 : sizes[s];
            if (ss_equirect_to_cube(&eq, fs, 37.0 * s, &cm, &err) != SS_OK) {
                CHECK_MSG(0, "%s", err.message);
                continue;
            }
            ss_cubemap_mean(&cm, 0, got);
            double r = worst_rel(got, ref);
            printf("%-40s face %3d: equirect mean Y %.6g, cube %.6g, worst channel rel %.3g %%\n", maps[i], fs,
                   lum(ref), lum(got), 100 * r);
            CHECK_MSG(r <= 0.005, "%s at %d: %g", maps[i], fs, r);
            /* The rebuilt chain keeps it: the pyramid is exact for power-of-two sizes (an odd
             * level drops its last row and column when halved). */
            if ((fs & (fs - 1)) == 0) {
                double top[3];
                ss_cubemap_mean(&cm, cm.levels - 1, top);
                CHECK(worst_rel(top, got) <= 1e-5);
            }
            ss_cubemap_free(&cm);
        }
        ss_image_free(&eq);
    }
}

static void test_skyfantasy_faces(int sanitized)
{
    static const char *names[6] = {"rt", "lf", "up", "dn", "ft", "bk"}; /* as +X -X +Y -Y +Z -Z */
    char paths[6][1024];
    const char *p[6];
    for (int f = 0; f < 6; f++) {
        char rel[128];
        snprintf(rel, sizeof rel, "env/cubemap/skyfantasy_%s_512.hdr", names[f]);
        if (!test_data_path(rel, paths[f], sizeof paths[f]))
            return;
        p[f] = paths[f];
    }
    /* Reference: the face images themselves, weighted by exact texel solid angles. */
    double ref[3] = {0, 0, 0}, wsum = 0;
    for (int f = 0; f < 6; f++) {
        ss_image img;
        ss_error err;
        if (ss_load_image(p[f], NULL, &img, NULL, &err) != SS_OK) {
            CHECK_MSG(0, "%s", err.message);
            return;
        }
        for (int y = 0; y < img.height; y++)
            for (int x = 0; x < img.width; x++) {
                double om = ss_texel_solid_angle(x, y, img.width);
                for (int c = 0; c < 3; c++)
                    ref[c] += om * img.data[((size_t)y * img.width + x) * 4 + c];
                wsum += om;
            }
        ss_image_free(&img);
    }
    for (int c = 0; c < 3; c++)
        ref[c] /= wsum;
    int sizes[3] = {0, 128, 200}; /* keep, power-of-two pyramid, supersampled */
    for (int s = 0; s < (sanitized ? 2 : 3); s++) {
        ss_load_options opt;
        ss_load_options_default(&opt);
        opt.face_size = sizes[s];
        ss_cubemap cm;
        ss_load_report rep;
        ss_error err;
        if (ss_load_faces(p, &opt, &cm, &rep, &err) != SS_OK) {
            CHECK_MSG(0, "%s", err.message);
            continue;
        }
        CHECK(rep.layout == SS_LAYOUT_FACES && rep.source_width == 512);
        CHECK(cm.size == (sizes[s] ? sizes[s] : 512));
        double got[3];
        ss_cubemap_mean(&cm, 0, got);
        double r = worst_rel(got, ref);
        printf("skyfantasy faces -> face %3d: mean Y %.6g vs %.6g, worst channel rel %.3g %%\n", cm.size, lum(got),
               lum(ref), 100 * r);
        CHECK_MSG(r <= (s == 0 ? 1e-6 : 0.005), "face size %d: %g", cm.size, r);
        ss_cubemap_free(&cm);
    }
}

/* A black equirect with one disk of the given angular diameter: its energy (sum of pixel
 * radiance times pixel solid angle) must survive the conversion at several face sizes. */
static void test_small_sun(int sanitized)
{
    int W = 2048, H = 1024;
    double diam[3] = {0.5, 1.0, 3.0};
    double el = 35.0 * M_PI / 180.0, az = 0.3;
    double sd[3] = {-sin(az) * cos(el), sin(el), cos(az) * cos(el)}; /* the io.h mapping */
    for (int k = 0; k < 3; k++) {
        ss_image eq;
        ss_error err;
        if (ss_image_alloc(&eq, W, H, 4, &err) != SS_OK)
            return;
        double r = diam[k] * 0.5 * M_PI / 180.0, energy = 0;
        for (int y = 0; y < H; y++) {
            double th = M_PI * (y + 0.5) / H;
            double wy = (cos(M_PI * y / H) - cos(M_PI * (y + 1) / H)) * 2.0 * M_PI / W;
            for (int x = 0; x < W; x++) {
                double ph = 2.0 * M_PI * ((x + 0.5) / W - 0.5);
                double d[3] = {-sin(ph) * sin(th), cos(th), cos(ph) * sin(th)};
                double c = d[0] * sd[0] + d[1] * sd[1] + d[2] * sd[2];
                if (c > cos(r)) {
                    float *q = eq.data + ((size_t)y * W + x) * 4;
                    q[0] = q[1] = q[2] = 5.0e4f;
                    energy += 5.0e4 * wy;
                }
            }
        }
        int sizes[3] = {16, 64, 256};
        for (int s = sanitized ? 1 : 0; s < (sanitized ? 2 : 3); s++) {
            ss_cubemap cm;
            if (ss_equirect_to_cube(&eq, sizes[s], 0.0, &cm, &err) != SS_OK)
                continue;
            double m[3];
            ss_cubemap_mean(&cm, 0, m);
            double e = m[1] * 4.0 * M_PI;
            printf("sun %.1f deg (%.0f px) at face %3d: energy %.6g vs %.6g (%.3f %%)\n", diam[k],
                   diam[k] / 180.0 * H, sizes[s], e, energy, 100 * (e / energy - 1));
            CHECK_MSG(fabs(e / energy - 1) <= 0.005, "sun %g deg face %d: %g vs %g", diam[k], sizes[s], e, energy);
            ss_cubemap_free(&cm);
        }
        ss_image_free(&eq);
    }
}

int main(void)
{
    const char *san = getenv("SS_SANITIZED");
    int sanitized = san && *san && strcmp(san, "0") != 0;
    test_small_sun(sanitized);
    if (!test_data_dir())
        return test_skip("test_io_energy", "shared data absent (small-sun checks passed)");
    test_real_equirects(sanitized);
    test_skyfantasy_faces(sanitized);
    return test_finish("test_io_energy");
}
