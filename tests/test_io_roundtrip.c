/* Writers round trip: KTX2 (every pixel format), DDS, EXR / HDR / 16-bit PNG 2D images, the
 * half conversion over all 65536 patterns, the B10G11R11 / E5B9G9R9 precision bounds, damaged
 * KTX2 / DDS files rejected, and atomic writes (a failed write leaves nothing behind and keeps
 * an existing file unchanged). */
#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/formats.h"
#include "splitsum/io.h"
#include "splitsum/prefilter.h"
#include "testutil.h"

static uint32_t rng_state = 12345u;
static float frand(void)
{
    rng_state = rng_state * 1664525u + 1013904223u;
    return (float)(rng_state >> 8) / 16777216.0f;
}

/* A value spread over many binades, like HDR radiance (1e-4 .. 3e4). */
static float hdr_value(void)
{
    return powf(10.0f, -4.0f + 8.5f * frand());
}

static void fill_cube(ss_cubemap *cm)
{
    for (int k = 0; k < cm->levels; k++) {
        int w = ss_level_size(cm->size, k);
        for (size_t i = 0; i < (size_t)6 * w * w; i++) {
            float *p = cm->level[k] + 4 * i;
            p[0] = hdr_value();
            p[1] = hdr_value();
            p[2] = hdr_value();
            p[3] = 1.0f;
        }
    }
}

static int file_exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

/* Counts "<name>.tmp-" leftovers in the scratch folder. */
static int temp_leftovers(const char *name)
{
    char dir[1024];
    test_tmp_path("", dir, sizeof dir);
    DIR *d = opendir(dir);
    int n = 0;
    if (!d)
        return -1;
    struct dirent *e;
    size_t nl = strlen(name);
    while ((e = readdir(d)) != NULL)
        if (strncmp(e->d_name, name, nl) == 0 && strstr(e->d_name + nl, ".tmp-") == e->d_name + nl)
            n++;
    closedir(d);
    return n;
}

static void test_half(void)
{
    int mismatches = 0, nan_ok = 1;
    for (uint32_t h = 0; h < 65536; h++) {
        float f = ss_half_to_float((uint16_t)h);
        uint16_t back = ss_float_to_half(f);
        int is_nan = ((h >> 10) & 0x1f) == 0x1f && (h & 0x3ff);
        if (is_nan) {
            if (!isnan(f) || ((back >> 10) & 0x1f) != 0x1f || !(back & 0x3ff))
                nan_ok = 0;
        } else if (back != h) {
            mismatches++;
        }
    }
    CHECK_MSG(mismatches == 0, "%d half patterns do not survive half->float->half", mismatches);
    CHECK(nan_ok);
    /* Rounding: ties to even, overflow to Inf, denormals. */
    CHECK(ss_float_to_half(1.0f) == 0x3c00);
    CHECK(ss_float_to_half(65504.0f) == 0x7bff);
    CHECK(ss_float_to_half(65519.0f) == 0x7bff);
    CHECK(ss_float_to_half(65520.0f) == 0x7c00);
    CHECK(ss_float_to_half(-INFINITY) == 0xfc00);
    CHECK(ss_float_to_half(1.0f + 1.0f / 2048.0f) == 0x3c00);                   /* tie -> even */
    CHECK(ss_float_to_half(1.0f + 3.0f / 2048.0f) == 0x3c02);                   /* tie -> even (up) */
    CHECK(ss_float_to_half(ldexpf(1.0f, -24)) == 0x0001);                        /* smallest denormal */
    CHECK(ss_float_to_half(ldexpf(1.0f, -25)) == 0x0000);                        /* tie -> even 0 */
    CHECK(ss_float_to_half(ldexpf(1.5f, -25)) == 0x0001);
    CHECK(ss_float_to_half(ldexpf(1.0f, -14) * (1.0f - 1.0f / 4096.0f)) == 0x0400); /* rounds up to normal */
    CHECK(ss_float_to_half(-0.0f) == 0x8000);
    CHECK(isnan(ss_half_to_float(ss_float_to_half(NAN))));
    /* Exhaustive float->half check against the nearest half computed in double. */
    int bad = 0;
    for (int i = 0; i < 200000; i++) {
        float f = ldexpf(frand() * 2.0f - 1.0f, (int)(frand() * 44.0f) - 28);
        uint16_t h = ss_float_to_half(f);
        double got = ss_half_to_float(h);
        /* No other finite half is strictly closer. */
        double e = fabs(got - f);
        double lo = ss_half_to_float((uint16_t)(h - 1)), hi = ss_half_to_float((uint16_t)(h + 1));
        if ((h & 0x7fff) != 0 && !isnan(lo) && fabs(lo - f) < e)
            bad++;
        if ((h & 0x7fff) < 0x7bff && fabs(hi - f) < e)
            bad++;
    }
    CHECK_MSG(bad == 0, "%d floats not rounded to the nearest half", bad);
}

typedef struct fmt_case {
    ss_pixel_format pixel;
    const char *name;
    double rel; /* allowed |err| / |value| (per channel, or of the largest channel for RGB9E5) */
} fmt_case;

static void compare_cube(const ss_cubemap *a, const ss_cubemap *b, int levels, const fmt_case *fc)
{
    double worst = 0.0;
    long bad = 0;
    for (int k = 0; k < levels; k++) {
        int w = ss_level_size(a->size, k);
        for (size_t i = 0; i < (size_t)6 * w * w; i++) {
            const float *p = a->level[k] + 4 * i, *q = b->level[k] + 4 * i;
            float mx = fmaxf(p[0], fmaxf(p[1], p[2]));
            for (int c = 0; c < 4; c++) {
                double ref = fc->pixel == SS_PIXEL_E5B9G9R9 ? mx : fabsf(p[c]);
                double e = fabs((double)p[c] - q[c]);
                /* Below a format's normal range the absolute step stays fixed. */
                double floor_abs = fc->pixel == SS_PIXEL_RGBA16F ? ldexp(1.0, -25) : ldexp(1.0, -20);
                double r = e / fmax(ref, 1e-30);
                if (fc->pixel == SS_PIXEL_RGBA32F ? e != 0.0 : (e > fc->rel * ref + floor_abs))
                    bad++;
                if (ref > 1e-3 && r > worst)
                    worst = r;
            }
        }
    }
    printf("  %-9s worst relative error %.3g (bound %.3g)\n", fc->name, worst, fc->rel);
    CHECK_MSG(bad == 0, "%s: %ld channels outside the precision bound", fc->name, bad);
}

static void test_ktx2_cube(void)
{
    ss_cubemap cm;
    ss_error err;
    CHECK(ss_cubemap_alloc(&cm, 16, 0, &err) == SS_OK);
    fill_cube(&cm);
    const fmt_case cases[] = {
        {SS_PIXEL_RGBA32F, "rgba32f", 0.0},
        {SS_PIXEL_RGBA16F, "rgba16f", 1.0 / 2048.0},
        {SS_PIXEL_B10G11R11, "b10g11r11", 1.0 / 64.0}, /* 5-bit B mantissa: half ulp 2^-6 */
        {SS_PIXEL_E5B9G9R9, "e5b9g9r9", 1.0 / 512.0},  /* shared exponent: half a step of the max */
    };
    const char *json = "[{\"level\":0,\"roughness\":0},{\"level\":1,\"roughness\":0.25}]";
    ss_kv kv[2] = {{"splitsum.levels", json}, {"splitsum.lobe", "ggx"}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        char path[1024], name[64];
        snprintf(name, sizeof name, "rt_cube_%s.ktx2", cases[c].name);
        test_tmp_path(name, path, sizeof path);
        ss_save_options so;
        ss_save_options_default(&so);
        so.pixel = cases[c].pixel;
        so.kv = kv;
        so.kv_count = 2;
        ss_status st = ss_save_cubemap(path, &cm, &so, &err);
        CHECK_MSG(st == SS_OK, "%s", err.message);
        ss_cubemap back;
        char lj[2048];
        st = ss_read_ktx2(path, NULL, 1, &back, lj, sizeof lj, &err);
        CHECK_MSG(st == SS_OK, "%s", err.message);
        if (st != SS_OK)
            continue;
        CHECK(back.size == 16 && back.levels == cm.levels);
        CHECK_MSG(strcmp(lj, json) == 0, "levels json '%s'", lj);
        compare_cube(&cm, &back, cm.levels, &cases[c]);
        ss_cubemap_free(&back);
        /* Level 0 only: the chain is rebuilt to its full length. */
        st = ss_read_ktx2(path, NULL, 0, &back, NULL, 0, &err);
        CHECK_MSG(st == SS_OK, "%s", err.message);
        if (st == SS_OK) {
            CHECK(back.levels == ss_full_chain_levels(16));
            compare_cube(&cm, &back, 1, &cases[c]);
            ss_cubemap_free(&back);
        }
    }
    /* Bright values saturate to the largest finite value instead of becoming Inf. */
    cm.level[0][0] = 1e6f;
    char path[1024];
    test_tmp_path("rt_sat.ktx2", path, sizeof path);
    ss_save_options so;
    ss_save_options_default(&so);
    CHECK(ss_save_cubemap(path, &cm, &so, &err) == SS_OK);
    ss_cubemap back;
    if (ss_read_ktx2(path, NULL, 1, &back, NULL, 0, &err) == SS_OK) {
        CHECK_NEAR(back.level[0][0], 65504.0, 0.0);
        ss_cubemap_free(&back);
    }
    ss_cubemap_free(&cm);
}

static void test_dds(void)
{
    ss_cubemap cm;
    ss_error err;
    CHECK(ss_cubemap_alloc(&cm, 8, 0, &err) == SS_OK);
    fill_cube(&cm);
    const fmt_case cases[] = {{SS_PIXEL_RGBA32F, "rgba32f", 0.0}, {SS_PIXEL_RGBA16F, "rgba16f", 1.0 / 2048.0}};
    for (int c = 0; c < 2; c++) {
        char path[1024], name[64];
        snprintf(name, sizeof name, "rt_cube_%s.dds", cases[c].name);
        test_tmp_path(name, path, sizeof path);
        ss_save_options so;
        ss_save_options_default(&so);
        so.pixel = cases[c].pixel;
        CHECK_MSG(ss_save_cubemap(path, &cm, &so, &err) == SS_OK, "%s", err.message);
        /* 148-byte header, then 6 faces x (64 + 16 + 4 + 1) texels */
        CHECK(test_file_size(path) == 148 + 6 * 85 * (long)(c == 0 ? 16 : 8));
        ss_cubemap back;
        ss_status st = ss_read_dds(path, NULL, 1, &back, &err);
        CHECK_MSG(st == SS_OK, "%s", err.message);
        if (st == SS_OK) {
            CHECK(back.size == 8 && back.levels == 4);
            compare_cube(&cm, &back, 4, &cases[c]);
            ss_cubemap_free(&back);
        }
        /* Truncated copies are rejected, never crash. */
        FILE *fp = fopen(path, "rb");
        long n = test_file_size(path);
        unsigned char *bytes = malloc((size_t)n);
        CHECK(fp && fread(bytes, 1, (size_t)n, fp) == (size_t)n);
        if (fp)
            fclose(fp);
        char cut[1024];
        test_tmp_path("rt_cut.dds", cut, sizeof cut);
        long lens[] = {0, 3, 100, 147, 148, n / 2, n - 1};
        for (int i = 0; i < 7; i++) {
            fp = fopen(cut, "wb");
            fwrite(bytes, 1, (size_t)lens[i], fp);
            fclose(fp);
            st = ss_read_dds(cut, NULL, 1, &back, &err);
            CHECK_MSG(st != SS_OK && strstr(err.message, cut), "cut at %ld: %s", lens[i], err.message);
        }
        free(bytes);
    }
    ss_cubemap_free(&cm);
}

static unsigned char *slurp(const char *path, long *n)
{
    *n = test_file_size(path);
    FILE *fp = fopen(path, "rb");
    if (!fp || *n < 0)
        return NULL;
    unsigned char *b = malloc((size_t)*n + 1);
    if (b && fread(b, 1, (size_t)*n, fp) != (size_t)*n) {
        free(b);
        b = NULL;
    }
    fclose(fp);
    return b;
}

static void spit(const char *path, const unsigned char *b, long n)
{
    FILE *fp = fopen(path, "wb");
    if (fp) {
        fwrite(b, 1, (size_t)n, fp);
        fclose(fp);
    }
}

static void put32(unsigned char *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (unsigned char)(v >> (8 * i));
}

static void test_ktx2_damaged(void)
{
    char path[1024], bad[1024];
    test_tmp_path("rt_cube_rgba16f.ktx2", path, sizeof path);
    test_tmp_path("rt_bad.ktx2", bad, sizeof bad);
    long n;
    unsigned char *orig = slurp(path, &n);
    CHECK(orig != NULL);
    if (!orig)
        return;
    unsigned char *b = malloc((size_t)n);
    ss_cubemap cm;
    ss_error err;
    /* Truncation at every interesting length. */
    long lens[] = {0, 11, 12, 50, 80, 100, 200, n / 3, n - 8, n - 1};
    for (int i = 0; i < 10; i++) {
        spit(bad, orig, lens[i]);
        ss_status st = ss_read_ktx2(bad, NULL, 1, &cm, NULL, 0, &err);
        CHECK_MSG(st != SS_OK && strstr(err.message, bad), "cut at %ld: %s", lens[i], err.message);
    }
    /* Lying header fields. */
    struct { size_t off; uint32_t v; ss_status want; } lies[] = {
        {0, 0x1234, SS_ERR_FORMAT},          /* identifier */
        {12, 37, SS_ERR_UNSUPPORTED},        /* vkFormat R8G8B8A8_UNORM */
        {16, 4, SS_ERR_FORMAT},              /* typeSize */
        {24, 8, SS_ERR_FORMAT},              /* height != width */
        {36, 1, SS_ERR_UNSUPPORTED},         /* faceCount */
        {40, 9, SS_ERR_FORMAT},              /* levelCount beyond the chain of 16 */
        {44, 2, SS_ERR_UNSUPPORTED},         /* zstd */
        {52, 4096, SS_ERR_FORMAT},           /* dfdByteLength */
        {60, 0x7fffffff, SS_ERR_FORMAT},     /* kvdByteLength */
        {80, 0xfffffff0u, SS_ERR_FORMAT},    /* level 0 byteOffset outside the file */
        {88, 12, SS_ERR_FORMAT},             /* level 0 byteLength */
    };
    for (size_t i = 0; i < sizeof lies / sizeof lies[0]; i++) {
        memcpy(b, orig, (size_t)n);
        put32(b + lies[i].off, lies[i].v);
        spit(bad, b, n);
        ss_status st = ss_read_ktx2(bad, NULL, 1, &cm, NULL, 0, &err);
        CHECK_MSG(st == lies[i].want && strstr(err.message, bad), "field at %zu: status %d: %s", lies[i].off, (int)st,
                  err.message);
        if (st == SS_OK)
            ss_cubemap_free(&cm);
    }
    /* A face size over the limit is refused before allocation. */
    ss_limits lim = {8, 0, 0};
    CHECK(ss_read_ktx2(path, &lim, 1, &cm, NULL, 0, &err) == SS_ERR_LIMIT);
    free(b);
    free(orig);
}

static void test_2d(void)
{
    ss_image img;
    ss_error err;
    CHECK(ss_image_alloc(&img, 37, 19, 3, &err) == SS_OK);
    for (size_t i = 0; i < (size_t)37 * 19 * 3; i++)
        img.data[i] = frand();
    char path[1024];
    ss_save_options so;
    ss_save_options_default(&so);

    /* EXR float: exact. */
    so.pixel = SS_PIXEL_RGBA32F;
    test_tmp_path("rt_2d.exr", path, sizeof path);
    CHECK_MSG(ss_save_image(path, &img, &so, &err) == SS_OK, "%s", err.message);
    ss_image back;
    if (ss_read_exr(path, NULL, &back, &err) == SS_OK) {
        CHECK(back.width == 37 && back.height == 19);
        int bad = 0;
        for (size_t i = 0; i < (size_t)37 * 19; i++)
            for (int c = 0; c < 3; c++)
                bad += back.data[i * back.channels + c] != img.data[i * 3 + c];
        CHECK_MSG(bad == 0, "EXR float: %d channels differ", bad);
        ss_image_free(&back);
    } else {
        CHECK_MSG(0, "EXR read back: %s", err.message);
    }
    /* EXR half: within half precision. The noise in the last 3-line chunk does not compress:
     * that chunk hit OpenEXRCore's equal-size ZIP bug (openexr issue #2306) before the fix
     * in write_exr.c. */
    so.pixel = SS_PIXEL_RGBA16F;
    CHECK_MSG(ss_save_image(path, &img, &so, &err) == SS_OK, "%s", err.message);
    if (ss_read_exr(path, NULL, &back, &err) == SS_OK) {
        int bad = 0;
        for (size_t i = 0; i < (size_t)37 * 19; i++)
            for (int c = 0; c < 3; c++) {
                float v = img.data[i * 3 + c];
                int off = fabsf(back.data[i * back.channels + c] - v) > v / 2048.0f + 3e-8f;
                if (off && bad < 5)
                    printf("  EXR half: pixel %zu channel %d: %.9g read back as %.9g\n", i, c, v,
                           back.data[i * back.channels + c]);
                bad += off;
            }
        CHECK_MSG(bad == 0, "EXR half: %d channels outside half precision", bad);
        ss_image_free(&back);
    } else {
        CHECK_MSG(0, "EXR read back: %s", err.message);
    }
    /* HDR: RGBE keeps 8 mantissa bits of the largest channel. */
    test_tmp_path("rt_2d.hdr", path, sizeof path);
    CHECK_MSG(ss_save_image(path, &img, &so, &err) == SS_OK, "%s", err.message);
    if (ss_read_hdr(path, NULL, &back, &err) == SS_OK) {
        int bad = 0;
        for (size_t i = 0; i < (size_t)37 * 19; i++) {
            const float *p = img.data + i * 3;
            float mx = fmaxf(p[0], fmaxf(p[1], p[2]));
            for (int c = 0; c < 3; c++)
                bad += fabsf(back.data[i * back.channels + c] - p[c]) > mx / 128.0f;
        }
        CHECK_MSG(bad == 0, "HDR: %d channels outside RGBE precision", bad);
        ss_image_free(&back);
    } else {
        CHECK_MSG(0, "HDR read back: %s", err.message);
    }
    /* PNG16: values stored linearly as round(v * 65535); the reader decodes sRGB, so encode
     * its result again before comparing. */
    test_tmp_path("rt_2d.png", path, sizeof path);
    CHECK_MSG(ss_save_image(path, &img, &so, &err) == SS_OK, "%s", err.message);
    if (ss_read_png(path, NULL, &back, &err) == SS_OK) {
        double worst = 0;
        for (size_t i = 0; i < (size_t)37 * 19; i++)
            for (int c = 0; c < 3; c++) {
                double l = back.data[i * back.channels + c];
                double s = l <= 0.0031308 ? 12.92 * l : 1.055 * pow(l, 1.0 / 2.4) - 0.055;
                double e = fabs(s - img.data[i * 3 + c]);
                worst = e > worst ? e : worst;
            }
        printf("  png16 worst error %.3g (one step is %.3g)\n", worst, 1.0 / 65535);
        CHECK(worst < 0.5 / 65535 + 2e-6);
        ss_image_free(&back);
    } else {
        CHECK_MSG(0, "PNG read back: %s", err.message);
    }
    ss_image_free(&img);
}

static void test_atomic(void)
{
    ss_cubemap cm;
    ss_error err;
    CHECK(ss_cubemap_alloc(&cm, 4, 0, &err) == SS_OK);
    fill_cube(&cm);
    ss_save_options so;
    ss_save_options_default(&so);
    char path[1024];

    /* Into a missing folder: an I/O error naming the file, nothing created. */
    test_tmp_path("rt_missing_dir/x.ktx2", path, sizeof path);
    CHECK(ss_save_cubemap(path, &cm, &so, &err) == SS_ERR_IO);
    CHECK(strstr(err.message, "rt_missing_dir/x.ktx2") != NULL);
    CHECK(!file_exists(path));

    /* An existing file survives a failed write unchanged; no temporary is left. */
    test_tmp_path("rt_keep.ktx2", path, sizeof path);
    CHECK(ss_save_cubemap(path, &cm, &so, &err) == SS_OK);
    long n0;
    unsigned char *before = slurp(path, &n0);
    ss_cubemap broken = cm;
    broken.levels = 9; /* more than the chain of a 4 cube */
    CHECK(ss_save_cubemap(path, &broken, &so, &err) == SS_ERR_INVALID_ARG);
    so.kv_count = 1; /* duplicate of a reserved key */
    ss_kv dup = {"KTXwriter", "someone else"};
    so.kv = &dup;
    CHECK(ss_save_cubemap(path, &cm, &so, &err) == SS_ERR_INVALID_ARG);
    so.kv_count = 0;
    so.pixel = SS_PIXEL_B10G11R11;
    test_tmp_path("rt_keep.dds", path, sizeof path);
    CHECK(ss_save_cubemap(path, &cm, &so, &err) == SS_ERR_UNSUPPORTED);
    CHECK(!file_exists(path));
    test_tmp_path("rt_keep.ktx2", path, sizeof path);
    long n1;
    unsigned char *after = slurp(path, &n1);
    CHECK(before && after && n0 == n1 && memcmp(before, after, (size_t)n0) == 0);
    CHECK(temp_leftovers("rt_keep.ktx2") == 0);
    free(before);
    free(after);

    /* A write error on the device (/dev/full) is reported; the target is untouched. */
    if (access("/dev/full", W_OK) == 0) {
        ss_atomic_file af;
        CHECK(ss_atomic_open(&af, path, &err) == SS_OK);
        fclose(af.fp);
        af.fp = fopen("/dev/full", "wb");
        if (af.fp) {
            fputs("data that cannot land", af.fp);
            CHECK(ss_atomic_commit(&af, &err) == SS_ERR_IO);
            CHECK(strstr(err.message, "rt_keep.ktx2") != NULL);
        } else {
            ss_atomic_abort(&af);
        }
        CHECK(temp_leftovers("rt_keep.ktx2") == 0);
        after = slurp(path, &n1);
        CHECK(after && n1 == n0);
        free(after);
    }

    /* Per-face EXR / HDR outputs: one file per level and face. */
    so.pixel = SS_PIXEL_RGBA16F;
    test_tmp_path("rt_faces.exr", path, sizeof path);
    CHECK_MSG(ss_save_cubemap(path, &cm, &so, &err) == SS_OK, "%s", err.message);
    test_tmp_path("rt_faces_L2_nz.exr", path, sizeof path);
    CHECK(file_exists(path));
    test_tmp_path("rt_faces.hdr", path, sizeof path);
    CHECK_MSG(ss_save_cubemap(path, &cm, &so, &err) == SS_OK, "%s", err.message);
    test_tmp_path("rt_faces_L0_px.hdr", path, sizeof path);
    CHECK(file_exists(path));
    /* A preview: a 4 x 3 cross of 4-texel faces. */
    test_tmp_path("rt_preview.png", path, sizeof path);
    CHECK_MSG(ss_save_cubemap(path, &cm, &so, &err) == SS_OK, "%s", err.message);
    ss_image png;
    if (ss_read_png(path, NULL, &png, &err) == SS_OK) {
        CHECK(png.width == 16 && png.height == 12);
        /* Empty cell (0, 0) is black, the +Z cell is not. */
        CHECK(png.data[0] == 0.0f && png.data[1] == 0.0f && png.data[2] == 0.0f);
        const float *pz = png.data + ((size_t)5 * 16 + 5) * 4;
        CHECK(pz[0] + pz[1] + pz[2] > 0.0f);
        ss_image_free(&png);
    }
    ss_cubemap_free(&cm);
}

static void test_packed_extremes(void)
{
    /* B10G11R11 and E5B9G9R9 at the edges of their range. */
    ss_cubemap cm;
    ss_error err;
    CHECK(ss_cubemap_alloc(&cm, 1, 1, &err) == SS_OK);
    float vals[6][3] = {{0, 0, 0}, {65000, 64000, 63000}, {1e9f, 1e9f, 1e9f}, {1e-7f, 2e-6f, 5e-5f}, {-1, NAN, INFINITY},
                        {1, 0.5f, 0.25f}};
    for (int f = 0; f < 6; f++)
        memcpy(ss_cubemap_face(&cm, 0, f), vals[f], sizeof vals[f]);
    ss_pixel_format px[2] = {SS_PIXEL_B10G11R11, SS_PIXEL_E5B9G9R9};
    for (int p = 0; p < 2; p++) {
        char path[1024];
        test_tmp_path("rt_extreme.ktx2", path, sizeof path);
        ss_save_options so;
        ss_save_options_default(&so);
        so.pixel = px[p];
        CHECK(ss_save_cubemap(path, &cm, &so, &err) == SS_OK);
        ss_cubemap back;
        if (ss_read_ktx2(path, NULL, 1, &back, NULL, 0, &err) != SS_OK) {
            CHECK_MSG(0, "%s", err.message);
            continue;
        }
        for (int f = 0; f < 6; f++) {
            const float *q = ss_cubemap_face(&back, 0, f);
            for (int c = 0; c < 3; c++)
                CHECK_MSG(isfinite(q[c]) && q[c] >= 0.0f, "format %d face %d channel %d: %g", p, f, c, q[c]);
        }
        const float *one = ss_cubemap_face(&back, 0, 5);
        CHECK(one[0] == 1.0f && one[1] == 0.5f && one[2] == 0.25f);
        const float *big = ss_cubemap_face(&back, 0, 2);
        CHECK(big[0] >= 65000.0f); /* saturated, not Inf, not wrapped */
        ss_cubemap_free(&back);
    }
    ss_cubemap_free(&cm);
}

/* Random byte corruption of valid KTX2 / DDS files: every outcome is either a clean error
 * naming the file or a cube of the declared size (run under ASan / UBSan this is a small fuzz). */
static void test_mutations(void)
{
    const char *names[2] = {"rt_cube_rgba16f.ktx2", "rt_cube_rgba16f.dds"};
    int runs = getenv("SS_SANITIZED") ? 150 : 400;
    for (int f = 0; f < 2; f++) {
        char path[1024], bad[1024];
        test_tmp_path(names[f], path, sizeof path);
        test_tmp_path(f == 0 ? "rt_mut.ktx2" : "rt_mut.dds", bad, sizeof bad);
        long n;
        unsigned char *orig = slurp(path, &n);
        CHECK(orig != NULL && n > 200);
        if (!orig || n <= 200) {
            free(orig);
            continue;
        }
        unsigned char *b = malloc((size_t)n);
        int ok = 0, failed = 0, unnamed = 0;
        for (int r = 0; r < runs; r++) {
            memcpy(b, orig, (size_t)n);
            int flips = 1 + (int)(frand() * 4.0f);
            for (int i = 0; i < flips; i++) {
                /* Mostly the header and index, where a lie can do harm. */
                long at = frand() < 0.8f ? (long)(frand() * 200.0f) : (long)(frand() * (float)n);
                b[at] = (unsigned char)(frand() * 256.0f);
            }
            spit(bad, b, n);
            ss_cubemap cm;
            ss_error err;
            ss_status st = f == 0 ? ss_read_ktx2(bad, NULL, r & 1, &cm, NULL, 0, &err)
                                  : ss_read_dds(bad, NULL, r & 1, &cm, &err);
            if (st == SS_OK) {
                ok++;
                CHECK(cm.size >= 1 && cm.levels >= 1 && cm.data != NULL);
                ss_cubemap_free(&cm);
            } else {
                failed++;
                unnamed += strstr(err.message, bad) == NULL;
            }
        }
        printf("  %s: %d corrupted copies read, %d rejected\n", names[f], ok, failed);
        CHECK_MSG(unnamed == 0, "%d errors do not name the file", unnamed);
        CHECK(failed > 0);
        free(b);
        free(orig);
    }
}

/* Previews: the cross puts each face in its documented cell; all-levels and face layouts have
 * the documented sizes; the clamp operator is the identity below 1 up to 8-bit sRGB steps. */
static void test_preview(void)
{
    ss_cubemap cm;
    ss_error err;
    CHECK(ss_cubemap_alloc(&cm, 8, 0, &err) == SS_OK);
    for (int k = 0; k < cm.levels; k++)
        for (int f = 0; f < 6; f++) {
            int w = ss_level_size(8, k);
            float *p = ss_cubemap_face(&cm, k, f);
            for (int i = 0; i < w * w; i++) {
                p[4 * i] = 0.1f * (float)(f + 1);
                p[4 * i + 1] = 1.0f - 0.1f * (float)(f + 1);
                p[4 * i + 2] = 0.05f * (float)(k + 1);
            }
        }
    ss_preview_options po;
    ss_preview_options_default(&po);
    po.tonemap = SS_TONEMAP_CLAMP;
    char path[1024];
    test_tmp_path("rt_cross.png", path, sizeof path);
    CHECK_MSG(ss_save_preview(path, &cm, &po, &err) == SS_OK, "%s", err.message);
    ss_image png;
    if (ss_read_png(path, NULL, &png, &err) == SS_OK) {
        CHECK(png.width == 32 && png.height == 24);
        /* face -> (column, row): row 1 = -X +Z +X -Z, +Y above +Z, -Y below +Z */
        const int col[6] = {2, 0, 1, 1, 1, 3}, row[6] = {1, 1, 0, 2, 1, 1};
        for (int f = 0; f < 6; f++) {
            const float *c = png.data + ((size_t)(row[f] * 8 + 4) * 32 + (size_t)(col[f] * 8 + 4)) * 4;
            CHECK_MSG(fabsf(c[0] - 0.1f * (float)(f + 1)) < 0.01f && fabsf(c[1] - (1.0f - 0.1f * (float)(f + 1))) < 0.01f,
                      "face %d cell holds %g %g", f, c[0], c[1]);
        }
        const int empty[6][2] = {{0, 0}, {2, 0}, {3, 0}, {0, 2}, {2, 2}, {3, 2}};
        for (int e = 0; e < 6; e++) {
            const float *c = png.data + ((size_t)(empty[e][1] * 8 + 4) * 32 + (size_t)(empty[e][0] * 8 + 4)) * 4;
            CHECK(c[0] == 0.0f && c[1] == 0.0f && c[2] == 0.0f && c[3] == 1.0f);
        }
        ss_image_free(&png);
    }
    po.level = -1;
    CHECK(ss_save_preview(path, &cm, &po, &err) == SS_OK);
    if (ss_read_png(path, NULL, &png, &err) == SS_OK) {
        CHECK(png.width == 32 * 4 && png.height == 24);
        /* Level 3 (1x1 faces) fills its whole +Z cell, scaled to the level-0 cell size. */
        const float *c = png.data + ((size_t)(8 + 1) * 128 + (size_t)(3 * 32 + 8 + 6)) * 4;
        CHECK_MSG(fabsf(c[2] - 0.2f) < 0.01f && fabsf(c[0] - 0.5f) < 0.01f, "level 3 +Z: %g %g", c[0], c[2]);
        ss_image_free(&png);
    }
    po.level = 1;
    po.face = SS_FACE_NY;
    po.zoom = 3;
    CHECK(ss_save_preview(path, &cm, &po, &err) == SS_OK);
    if (ss_read_png(path, NULL, &png, &err) == SS_OK) {
        CHECK(png.width == 12 && png.height == 12);
        CHECK(fabsf(png.data[0] - 0.4f) < 0.01f && fabsf(png.data[2] - 0.1f) < 0.01f);
        ss_image_free(&png);
    }
    /* Bad options are refused before anything is written. */
    test_tmp_path("rt_never.png", path, sizeof path);
    po.level = 9;
    CHECK(ss_save_preview(path, &cm, &po, &err) == SS_ERR_INVALID_ARG);
    CHECK(!file_exists(path));
    ss_cubemap_free(&cm);
}

/* --emit DIR: writes the KTX2 files tests/test_ktx2_parse.sh validates with ktx-parse (a
 * cube per pixel format, with splitsum.levels as the prefilter writes it, and a 2D RG16F
 * table), then exits. */
static int emit(const char *dir)
{
    ss_cubemap cm;
    ss_error err;
    if (ss_cubemap_alloc(&cm, 32, 0, &err) != SS_OK)
        return 1;
    fill_cube(&cm);
    ss_prefilter_options po;
    ss_prefilter_options_default(&po);
    char json[1024];
    if (ss_levels_json(&po, cm.levels, json, sizeof json) < 0)
        return 1;
    ss_kv kv[2] = {{"splitsum.levels", json}, {"splitsum.comment", "round trip test"}};
    const struct { ss_pixel_format p; const char *name; } f[] = {
        {SS_PIXEL_RGBA16F, "rgba16f"}, {SS_PIXEL_RGBA32F, "rgba32f"}, {SS_PIXEL_B10G11R11, "b10g11r11"},
        {SS_PIXEL_E5B9G9R9, "e5b9g9r9"}};
    int rc = 0;
    for (int i = 0; i < 4; i++) {
        char path[2048];
        snprintf(path, sizeof path, "%s/cube_%s.ktx2", dir, f[i].name);
        ss_save_options so;
        ss_save_options_default(&so);
        so.pixel = f[i].p;
        so.kv = kv;
        so.kv_count = 2;
        if (ss_save_cubemap(path, &cm, &so, &err) != SS_OK) {
            fprintf(stderr, "%s\n", err.message);
            rc = 1;
        }
    }
    ss_cubemap_free(&cm);
    ss_image lut;
    if (ss_image_alloc(&lut, 24, 12, 2, &err) != SS_OK)
        return 1;
    for (size_t i = 0; i < (size_t)24 * 12 * 2; i++)
        lut.data[i] = frand();
    char path[2048];
    snprintf(path, sizeof path, "%s/lut_rg16f.ktx2", dir);
    ss_save_options so;
    ss_save_options_default(&so);
    so.pixel = SS_PIXEL_RG16F;
    if (ss_save_image(path, &lut, &so, &err) != SS_OK) {
        fprintf(stderr, "%s\n", err.message);
        rc = 1;
    }
    ss_image_free(&lut);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--emit") == 0)
        return emit(argv[2]);
    test_half();
    test_ktx2_cube();
    test_dds();
    test_ktx2_damaged();
    test_2d();
    test_atomic();
    test_packed_extremes();
    test_preview();
    test_mutations();
    return test_finish("test_io_roundtrip");
}
