/* Energy conservation of the loaders: the solid-angle-weighted mean radiance of the cube equals
 * the source's (equirect: sin-theta-weighted; faces: texel solid angles) to 0.5 %, through the
 * equirect resampler and through face-size changes, on a synthetic equirect and six synthetic
 * faces written by the test and on every real map of the shared data when it is there; a
 * 0.5-3 degree sun keeps its integrated energy. */
#include <math.h>
#include <stdint.h>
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

/* The equirect at `path`, loaded, to cube faces 256 and 100 (64 under the sanitizers): the cube's
 * mean equals the equirect's, and the rebuilt chain keeps it. */
static void check_equirect(const char *label, const char *path, int sanitized)
{
    ss_image eq;
    ss_error err;
    if (ss_load_image(path, NULL, &eq, NULL, &err) != SS_OK) {
        CHECK_MSG(0, "%s", err.message);
        return;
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
        printf("%-40s face %3d: equirect mean Y %.6g, cube %.6g, worst channel rel %.3g %%\n", label, fs, lum(ref),
               lum(got), 100 * r);
        CHECK_MSG(r <= 0.005, "%s at %d: %g", label, fs, r);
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

static void test_real_equirects(int sanitized)
{
    static const char *maps[] = {"env/rgbe/blender_forest_1k.hdr",     "env/rgbe/blender_studio_1k.hdr",
                                 "env/rgbe/blender_sunrise_1k.hdr",    "env/rgbe/pmndrs_studio_512.hdr",
                                 "env/piz_half/blender_forest_1k.exr", "env/piz_half/blender_studio_1k.exr",
                                 "env/piz_half/blender_sunrise_1k.exr", "env/piz_half/pmndrs_studio_512.exr"};
    for (size_t i = 0; i < sizeof maps / sizeof maps[0]; i++) {
        char p[1024];
        if (test_data_path(maps[i], p, sizeof p))
            check_equirect(maps[i], p, sanitized);
    }
}

/* Six face files (order +X -X +Y -Y +Z -Z) of side `side`, loaded at their own size (exactly
 * their solid-angle-weighted mean), at a quarter of it (the pyramid) and at `odd` (supersampled). */
static void check_faces(const char *label, const char *const p[6], int side, int odd, int sanitized)
{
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
    int sizes[3] = {0, side / 4, odd}; /* keep, power-of-two pyramid, supersampled */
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
        CHECK(rep.layout == SS_LAYOUT_FACES && rep.source_width == side);
        CHECK(cm.size == (sizes[s] ? sizes[s] : side));
        double got[3];
        ss_cubemap_mean(&cm, 0, got);
        double r = worst_rel(got, ref);
        printf("%s -> face %3d: mean Y %.6g vs %.6g, worst channel rel %.3g %%\n", label, cm.size, lum(got),
               lum(ref), 100 * r);
        CHECK_MSG(r <= (s == 0 ? 1e-6 : 0.005), "%s: face size %d: %g", label, cm.size, r);
        ss_cubemap_free(&cm);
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
    check_faces("skyfantasy faces", p, 512, 200, sanitized);
}

/* ---- synthetic inputs, written by the test: the same checks without the shared data ---- */

static uint32_t hash32(uint32_t x)
{
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    return x ^ (x >> 16);
}

/* Radiance with structure at every scale: a sky gradient over a dark ground, three hot spots
 * (2-6 degrees, up to 1e3) and texel-level noise (x 0.5 .. 1.5 per texel, from `seed`). */
static void synthetic_radiance(const double d[3], uint32_t seed, float out[3])
{
    static const double spot[3][4] = {{0.3, 0.5, 0.81, 2.0}, {-0.8, 0.1, -0.59, 4.0}, {0.0, -0.6, 0.8, 6.0}};
    static const double amp[3] = {1000.0, 80.0, 20.0};
    double up = d[1] > 0 ? d[1] : 0;
    double base[3] = {0.9 - 0.6 * up, 1.0 - 0.4 * up, 1.2}, glow = 0.0;
    if (d[1] < 0)
        base[0] = base[1] = base[2] = 0.08;
    for (int k = 0; k < 3; k++) {
        double c = (d[0] * spot[k][0] + d[1] * spot[k][1] + d[2] * spot[k][2]) /
                   sqrt(spot[k][0] * spot[k][0] + spot[k][1] * spot[k][1] + spot[k][2] * spot[k][2]);
        double a = acos(c > 1 ? 1 : c) * 180.0 / M_PI / spot[k][3];
        glow += amp[k] * exp(-0.5 * a * a);
    }
    double noise = 0.5 + (hash32(seed) >> 8) / 16777216.0;
    for (int c = 0; c < 3; c++)
        out[c] = (float)((base[c] + glow) * noise);
}

/* A 512 x 256 equirect in the io.h mapping, written as RGBE to `path`. */
static int write_synthetic_equirect(const char *path)
{
    int w = 512, h = 256;
    ss_image eq;
    ss_error err;
    if (ss_image_alloc(&eq, w, h, 4, &err) != SS_OK)
        return 0;
    for (int y = 0; y < h; y++) {
        double th = M_PI * (y + 0.5) / h;
        for (int x = 0; x < w; x++) {
            double ph = 2.0 * M_PI * ((x + 0.5) / w - 0.5);
            double d[3] = {-sin(ph) * sin(th), cos(th), cos(ph) * sin(th)};
            float *q = eq.data + ((size_t)y * w + x) * 4;
            synthetic_radiance(d, (uint32_t)(y * w + x), q);
            q[3] = 1.0f;
        }
    }
    ss_save_options so;
    ss_save_options_default(&so);
    int ok = ss_save_image(path, &eq, &so, &err) == SS_OK;
    if (!ok)
        fprintf(stderr, "%s\n", err.message);
    ss_image_free(&eq);
    return ok;
}

/* Six side x side faces (float EXR) of the same radiance, sampled at the texel directions. */
static int write_synthetic_faces(char paths[6][1024], int side)
{
    static const char *names[6] = {"px", "nx", "py", "ny", "pz", "nz"};
    ss_save_options so;
    ss_save_options_default(&so);
    so.pixel = SS_PIXEL_RGBA32F;
    for (int f = 0; f < 6; f++) {
        ss_image img;
        ss_error err;
        if (ss_image_alloc(&img, side, side, 4, &err) != SS_OK)
            return 0;
        for (int y = 0; y < side; y++)
            for (int x = 0; x < side; x++) {
                float d[3];
                ss_texel_dir(f, x, y, side, d);
                double dd[3] = {d[0], d[1], d[2]};
                float *q = img.data + ((size_t)y * side + x) * 4;
                synthetic_radiance(dd, (uint32_t)((f * side + y) * side + x), q);
                q[3] = 1.0f;
            }
        char name[64];
        snprintf(name, sizeof name, "energy_face_%s.exr", names[f]);
        test_tmp_path(name, paths[f], sizeof paths[f]);
        int ok = ss_save_image(paths[f], &img, &so, &err) == SS_OK;
        ss_image_free(&img);
        if (!ok) {
            fprintf(stderr, "%s\n", err.message);
            return 0;
        }
    }
    return 1;
}

static void test_synthetic(int sanitized)
{
    char eq[1024], faces[6][1024];
    test_tmp_path("energy_equirect.hdr", eq, sizeof eq);
    CHECK(write_synthetic_equirect(eq));
    check_equirect("synthetic equirect (RGBE)", eq, sanitized);
    CHECK(write_synthetic_faces(faces, 64));
    const char *p[6] = {faces[0], faces[1], faces[2], faces[3], faces[4], faces[5]};
    check_faces("synthetic faces (EXR)", p, 64, 25, sanitized);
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
    test_synthetic(sanitized);
    test_real_equirects(sanitized);
    test_skyfantasy_faces(sanitized);
    return test_finish("test_io_energy");
}
