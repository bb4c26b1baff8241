/* The engine writers (splitsum/engines.h) without an engine, so that the sanitizer and valgrind
 * runs cover them (the browser and Python checks skip there): schedules, the SH conversions
 * reconstruct E(n) / pi (Babylon's with its band factors, in its frame), RGBD round trip, the
 * files' structure, EXT_lights_image_based's frame, the Khronos viewer's tables (lut_sheen_E.png's channel, axes and BRDF), and
 * refusals that leave no file. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/formats.h"
#include "io/pixel.h"
#include "splitsum/engines.h"
#include "splitsum/io.h"
#include "splitsum/lut.h"
#include "splitsum/prefilter.h"
#include "testutil.h"

static void check_schedules(void)
{
    CHECK(ss_engine_levels(SS_ENGINE_FILAMENT, 256) == 5 && ss_engine_levels(SS_ENGINE_FILAMENT, 64) == 3);
    CHECK(ss_engine_levels(SS_ENGINE_BABYLON, 64) == 7 && ss_engine_levels(SS_ENGINE_KHRONOS, 64) == 5);
    CHECK(ss_gltf_ibl_levels(256) == 5);
    CHECK_NEAR(ss_engine_roughness(SS_ENGINE_FILAMENT, 1, 3, 64), 1.0 - sqrt(0.5), 1e-12);
    CHECK_NEAR(ss_engine_roughness(SS_ENGINE_BABYLON, 2, 7, 64), sqrt(pow(2.0, 2.5) / 64.0), 1e-12);
    CHECK(ss_engine_roughness(SS_ENGINE_BABYLON, 0, 7, 64) == 0.0 && ss_engine_roughness(SS_ENGINE_BABYLON, 6, 7, 64) == 1.0);
    CHECK_NEAR(ss_engine_roughness(SS_ENGINE_KHRONOS, 1, 5, 64), 0.25, 1e-12);
    CHECK(ss_parse_engine("babylon") == SS_ENGINE_BABYLON && ss_parse_engine("unity") == -1);
    CHECK(strcmp(ss_engine_name(SS_ENGINE_KHRONOS), "khronos") == 0);
}

/* The conversions against ss_sh_eval at a few directions. */
static void check_sh(const ss_sh *e)
{
    double f[9][3], p[9][3], cs[9][3];
    ss_sh_filament(e, f);
    ss_sh_babylon_polynomial(e, p);
    ss_sh_condon_shortley(e, cs);
    ss_sh damped = *e; /* Babylon's bands 1-2 carry A_l / pi once more */
    for (int i = 1; i < 9; i++)
        for (int c = 0; c < 3; c++)
            damped.c[i][c] *= ss_sh_cosine_factor(i < 4 ? 1 : 2) / M_PI;
    const double dirs[4][3] = {{0, 1, 0}, {0.6, 0, 0.8}, {-0.48, 0.6, -0.64}, {0, 0, -1}};
    for (int d = 0; d < 4; d++) {
        double x = dirs[d][0], y = dirs[d][1], z = dirs[d][2], ref[3], dref[3];
        ss_sh_eval(e, dirs[d], ref);
        ss_sh_eval(&damped, dirs[d], dref);
        const double poly[9] = {1, y, z, x, x * y, y * z, 3 * z * z - 1, x * z, x * x - y * y};
        /* Babylon evaluates at its left-handed (x, y, -z) */
        const double bz = -z, bab[9] = {x, y, bz, x * x, y * y, bz * bz, y * bz, bz * x, x * y};
        for (int c = 0; c < 3; c++) {
            double vf = 0, vb = 0;
            for (int i = 0; i < 9; i++) {
                vf += f[i][c] * poly[i];
                vb += p[i][c] * bab[i];
            }
            CHECK_NEAR(vf, ref[c] / M_PI, 1e-9 * (1 + fabs(ref[c])));
            CHECK_NEAR(vb, dref[c] / M_PI, 1e-9 * (1 + fabs(ref[c])));
        }
    }
    CHECK(cs[1][0] == -e->c[1][0] && cs[2][0] == e->c[2][0] && cs[7][1] == -e->c[7][1]);
}

static void check_rgbd(void)
{
    const float in[4][4] = {{0.5f, 0.25f, 0.1f, 1}, {10, 3, 1, 1}, {300, 1, 0, 1}, {0, 0, 0, 1}};
    unsigned char out[16];
    ss_rgbd_encode(&in[0][0], 4, out);
    for (int t = 0; t < 2; t++) /* within range: decodes back to 8-bit precision */
        for (int c = 0; c < 3; c++) {
            double d = out[4 * t + 3] / 255.0, v = pow(out[4 * t + c] / 255.0, 2.2) / d;
            CHECK_NEAR(v, in[t][c], 0.02 * in[t][0] + 1e-3);
        }
    CHECK(out[2 * 4 + 3] == 1 && out[2 * 4] == 255); /* 300 saturates at the range, 255 */
    CHECK(out[3 * 4] == 0 && out[3 * 4 + 3] == 255);
}

/* ss_read_png decodes colour as sRGB; the tables hold plain values */
static double png_value(const ss_image *img, int x, int y, int c)
{
    double v = img->data[((size_t)y * img->width + x) * 4 + c];
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

/* The sample viewer's tables: lut_sheen_E.png is grey (the viewer reads .r), column i at
 * n.v = (i + 0.5) / N, row j at roughness (j + 0.5) / N from the top, and holds the sheen BRDF's
 * albedo under the Charlie visibility, not the Ashikhmin one of lut_charlie.png (the IBL term). */
static void check_khronos_luts(const char *dir)
{
    enum { N = 16 };
    CHECK(ss_save_khronos_luts(dir, N, 1, NULL) == SS_OK);
    ss_lut_options lo;
    ss_lut_options_default(&lo);
    lo.size = N;
    char path[1200];
    ss_image sheen = {0}, charlie = {0}, ggx = {0};
    snprintf(path, sizeof path, "%s/lut_sheen_E.png", dir);
    CHECK(ss_read_png(path, NULL, &sheen, NULL) == SS_OK && sheen.width == N && sheen.height == N);
    snprintf(path, sizeof path, "%s/lut_charlie.png", dir);
    CHECK(ss_read_png(path, NULL, &charlie, NULL) == SS_OK && charlie.width == N);
    snprintf(path, sizeof path, "%s/lut_ggx.png", dir);
    CHECK(ss_read_png(path, NULL, &ggx, NULL) == SS_OK && ggx.width == N);
    if (sheen.width != N || charlie.width != N || ggx.width != N)
        goto done;
    double worst = 0.0, vis_gap = 0.0;
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++) {
            double mu = ss_lut_texel_nov(&lo, i), r = ss_lut_texel_roughness(&lo, j);
            double e = ss_fgd_charlie(mu, r, SS_CHARLIE_V_CHARLIE);
            e = e < 1.0 ? e : 1.0; /* above 1 at grazing, low roughness: the PNG saturates */
            double got = png_value(&sheen, i, j, 0);
            worst = fmax(worst, fabs(got - e));
            CHECK(png_value(&sheen, i, j, 1) == got && png_value(&sheen, i, j, 2) == got);
            vis_gap = fmax(vis_gap, fabs(png_value(&charlie, i, j, 2) - got));
        }
    CHECK(worst < 1e-4);
    CHECK(vis_gap > 0.05);
    /* row 0 is the smoothest: at n.v = 0.53 the sheen albedo grows with roughness */
    CHECK(png_value(&sheen, 8, 0, 0) < 0.01 && png_value(&sheen, 8, 0, 0) < png_value(&sheen, 8, N - 1, 0));
    double a, b;
    ss_fgd_ggx(ss_lut_texel_nov(&lo, 5), ss_lut_texel_roughness(&lo, 9), &a, &b);
    CHECK_NEAR(png_value(&ggx, 5, 9, 0), a, 1e-4);
    CHECK_NEAR(png_value(&ggx, 5, 9, 1), b, 1e-4);
done:
    ss_image_free(&sheen);
    ss_image_free(&charlie);
    ss_image_free(&ggx);
}

/* EXT_lights_image_based in Babylon's frame (write_gltf_ibl.c): the file's +X face is our -X
 * face turned 180 degrees (RGBD, 8-bit), and the SH has the Condon-Shortley phase with the terms
 * odd in x negated once more, so l = 1 reads (-E_1-1, E_10, E_11). */
static void check_gltf_frame(const char *dir, const ss_cubemap *cm, const ss_sh *e, const unsigned char *json)
{
    char path[1200];
    ss_image px = {0};
    snprintf(path, sizeof path, "%s/engine_writers_L0_px.png", dir);
    CHECK(ss_read_png(path, NULL, &px, NULL) == SS_OK && px.width == cm->size);
    const float *nx = ss_cubemap_face(cm, 0, SS_FACE_NX);
    int w = cm->size;
    for (int t = 0; px.width == w && t < 3; t++) {
        int x = t * 5 % w, y = t * 7 % w;
        double d = px.data[((size_t)y * w + x) * 4 + 3];
        const float *want = nx + 4 * ((size_t)(w - 1 - y) * w + (w - 1 - x));
        for (int c = 0; c < 3; c++) {
            double v = pow(png_value(&px, x, y, c), 2.2) / d;
            CHECK_NEAR(v, want[c], 0.03 * want[c] + 2e-3);
        }
    }
    ss_image_free(&px);
    const char *p = json ? strstr((const char *)json, "\"irradianceCoefficients\": [") : NULL;
    double c[12];
    for (int i = 0; p && i < 12; i++) {
        while (*p && !(*p == '-' || (*p >= '0' && *p <= '9')))
            p++;
        char *end;
        c[i] = strtod(p, &end);
        p = end;
    }
    CHECK(p != NULL);
    if (p) {
        CHECK_NEAR(c[0], e->c[0][0], 1e-6 * (1 + fabs(e->c[0][0])));
        CHECK_NEAR(c[3], -e->c[1][0], 1e-6 * (1 + fabs(e->c[1][0])));
        CHECK_NEAR(c[6], e->c[2][0], 1e-6 * (1 + fabs(e->c[2][0])));
        CHECK_NEAR(c[9], e->c[3][0], 1e-6 * (1 + fabs(e->c[3][0])));
    }
}

static void check_files(const ss_cubemap *cm, const ss_sh *e)
{
    char path[1200], dir[1024];
    size_t n = 0;
    test_tmp_path("engine_writers.ktx", path, sizeof path);
    CHECK(ss_save_filament_ktx(path, cm, e, NULL) == SS_OK);
    unsigned char *b = test_read_file(path, &n);
    CHECK(b && n > 64 && memcmp(b, "\xabKTX 11\xbb\r\n\x1a\n", 12) == 0);
    if (b && n > 64) {
        CHECK(ss_get_u32(b + 16) == 0x8C3A && ss_get_u32(b + 24) == 0x1907 && ss_get_u32(b + 36) == 16);
        CHECK(ss_get_u32(b + 52) == 6 && ss_get_u32(b + 56) == (uint32_t)cm->levels);
        uint32_t kv = ss_get_u32(b + 60);
        CHECK(memcmp(b + 68, "sh", 3) == 0);
        size_t expect = 64 + kv;
        for (int k = 0; k < cm->levels; k++)
            expect += 4 + 6 * (size_t)ss_level_size(cm->size, k) * ss_level_size(cm->size, k) * 4;
        CHECK(n == expect);
    }
    free(b);
    test_tmp_path("engine_writers.env", path, sizeof path);
    CHECK(ss_save_babylon_env(path, cm, e, NULL) == SS_OK);
    b = test_read_file(path, &n);
    CHECK(b && n > 8 && memcmp(b, "\x86\x16\x87\x96\xf6\xd6\x96\x36", 8) == 0);
    CHECK(b && memchr(b + 8, 0, n - 8) && strstr((const char *)b + 8, "\"lodGenerationScale\":0.8"));
    free(b);
    test_tmp_path("engine_writers.sh.txt", path, sizeof path);
    CHECK(ss_save_filament_sh_text(path, e, NULL) == SS_OK);
    test_tmp_path("", dir, sizeof dir);
    CHECK(ss_save_gltf_ibl(dir, "engine_writers", cm, e, NULL) == SS_OK);
    snprintf(path, sizeof path, "%s/engine_writers.gltf", dir);
    b = test_read_file(path, &n);
    CHECK(b && strstr((const char *)b, "\"EXT_lights_image_based\"") && strstr((const char *)b, "\"specularImageSize\": 16"));
    CHECK(b && !strstr((const char *)b, "\"nodes\"")); /* a scene's node list must not be empty */
    check_gltf_frame(dir, cm, e, b);
    free(b);
    check_khronos_luts(dir);

    /* refusals: a chain Babylon cannot load, a name that would break the JSON; no file left */
    ss_error err;
    ss_cubemap part = *cm;
    part.levels = 2;
    test_tmp_path("engine_writers_bad.env", path, sizeof path);
    remove(path);
    CHECK(ss_save_babylon_env(path, &part, e, &err) == SS_ERR_INVALID_ARG && strstr(err.message, path));
    CHECK(access(path, F_OK) != 0);
    CHECK(ss_save_gltf_ibl(dir, "a\"b", cm, e, &err) == SS_ERR_INVALID_ARG);
    CHECK(ss_save_filament_ktx("/nonexistent-dir/x.ktx", cm, e, &err) == SS_ERR_IO && strstr(err.message, "/nonexistent-dir"));
}

int main(void)
{
    check_schedules();
    check_rgbd();
    ss_cubemap sky, cm;
    ss_sh e;
    CHECK(ss_builtin_sky(16, &sky, NULL) == SS_OK);
    CHECK(ss_sh_project(&sky, 0, 3, 1, NULL, &e, NULL) == SS_OK);
    ss_sh_to_irradiance(&e);
    check_sh(&e);
    ss_prefilter_options po;
    ss_prefilter_options_default(&po);
    double rough[5];
    for (int k = 0; k < 5; k++)
        rough[k] = ss_engine_roughness(SS_ENGINE_BABYLON, k, 5, 16);
    po.levels = 5;
    po.roughness = rough;
    po.threads = 1;
    CHECK(ss_prefilter(&sky, &po, &cm, NULL) == SS_OK && cm.levels == 5);
    check_files(&cm, &e);
    /* explicit roughness is refused out of [0, 1] and without a level count */
    ss_error err;
    rough[2] = 1.5;
    ss_cubemap bad;
    CHECK(ss_prefilter(&sky, &po, &bad, &err) == SS_ERR_INVALID_ARG);
    po.levels = 0;
    CHECK(ss_prefilter(&sky, &po, &bad, &err) == SS_ERR_INVALID_ARG);
    ss_cubemap_free(&cm);
    ss_cubemap_free(&sky);
    return test_finish("test_engine_writers");
}
