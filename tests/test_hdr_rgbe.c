/* Radiance RGBE decoding: the reader returns the centre of the interval each RGBE value stands
 * for, (m + 0.5) * 2^(e - 136) (Ward, "Real Pixels", Graphics Gems II; Radiance's colr_color),
 * so that values written by a truncating encoder come back unbiased. Also the scanline forms
 * the decoder tells apart (flat, RLE, both in one file) and a truncated flat file. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/formats.h"
#include "splitsum/io.h"
#include "testutil.h"

enum { W = 64, H = 64 };

static uint32_t lcg(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

static double unit(uint32_t *s)
{
    return (lcg(s) + 0.5) / 16777216.0;
}

/* The truncating encoder every writer uses (Radiance's setcolr): the largest channel's frexp
 * gives the shared exponent, each mantissa is truncated to 8 bits. */
static void encode_rgbe(const double rgb[3], unsigned char out[4])
{
    double mx = fmax(rgb[0], fmax(rgb[1], rgb[2]));
    if (mx < 1e-32) {
        memset(out, 0, 4);
        return;
    }
    int e;
    double scale = frexp(mx, &e) * 256.0 / mx;
    for (int c = 0; c < 3; c++)
        out[c] = (unsigned char)(rgb[c] * scale);
    out[3] = (unsigned char)(e + 128);
}

/* The two decodes compared: the interval's centre (half = 1) or its bottom (half = 0, what
 * stb_image returns). */
static double decode_rgbe(const unsigned char rgbe[4], int c, int half)
{
    return rgbe[3] == 0 ? 0.0 : ldexp(rgbe[c] + (half ? 0.5 : 0.0), rgbe[3] - 136);
}

/* Random colours over 40 binades; the other channels within a factor 2 of the largest, so
 * that every mantissa has at least 7 bits and the relative bias is well defined. Pixel 0 is
 * black. */
static void make_values(double *v)
{
    uint32_t s = 2024;
    for (int i = 0; i < W * H; i++) {
        double big = ldexp(1.0, -20) * pow(2.0, 40.0 * unit(&s));
        int k = (int)(lcg(&s) % 3);
        for (int c = 0; c < 3; c++)
            v[i * 3 + c] = i == 0 ? 0.0 : (c == k ? big : big * (0.5 + 0.5 * unit(&s)));
    }
}

static int write_file(const char *path, int w, int h, const unsigned char *data, size_t n)
{
    FILE *fp = fopen(path, "wb");
    if (!fp)
        return 1;
    fprintf(fp, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n", h, w);
    int bad = fwrite(data, 1, n, fp) != n;
    return fclose(fp) != 0 || bad;
}

/* Mean of (decoded - true) / true over the non-black channels. */
static double mean_rel_bias(const float *rgba, const double *v)
{
    double sum = 0.0;
    int n = 0;
    for (int i = 0; i < W * H; i++)
        for (int c = 0; c < 3; c++)
            if (v[i * 3 + c] > 0.0) {
                sum += (rgba[i * 4 + c] - v[i * 3 + c]) / v[i * 3 + c];
                n++;
            }
    return sum / n;
}

/* Flat file (no RLE: a normalised pixel never starts 2, 2, < 128) from the truncating encoder:
 * each texel is the half-step decode exactly, within half a step of the true value, and the
 * mean relative bias is ~0 where the plain decode's is about -0.4 %. */
static void test_flat_exact_and_unbiased(const double *v)
{
    static unsigned char bytes[W * H * 4];
    static float plain[W * H * 4];
    char p[1024];
    for (int i = 0; i < W * H; i++)
        encode_rgbe(v + i * 3, bytes + i * 4);
    test_tmp_path("rgbe_flat.hdr", p, sizeof p);
    CHECK(write_file(p, W, H, bytes, sizeof bytes) == 0);
    ss_image img;
    ss_error err;
    if (ss_read_hdr(p, NULL, &img, &err) != SS_OK) {
        CHECK_MSG(0, "%s", err.message);
        return;
    }
    int inexact = 0, far = 0;
    for (int i = 0; i < W * H; i++)
        for (int c = 0; c < 3; c++) {
            const unsigned char *q = bytes + i * 4;
            double d = img.data[i * 4 + c];
            inexact += d != decode_rgbe(q, c, 1);
            far += q[3] && fabs(d - v[i * 3 + c]) > ldexp(0.5, q[3] - 136);
            plain[i * 4 + c] = (float)decode_rgbe(q, c, 0);
        }
    CHECK_MSG(inexact == 0, "%d channels differ from (m + 0.5) * 2^(e - 136)", inexact);
    CHECK_MSG(far == 0, "%d channels more than half a step from the value written", far);
    CHECK(img.data[0] == 0.0f && img.data[1] == 0.0f && img.data[2] == 0.0f && img.data[3] == 1.0f);
    double bias = mean_rel_bias(img.data, v), bias_plain = mean_rel_bias(plain, v);
    printf("mean relative bias over %d colours: half-step decode %+.4f %%, plain m * 2^(e-136) %+.4f %%\n",
           W * H - 1, 100.0 * bias, 100.0 * bias_plain);
    CHECK_MSG(fabs(bias) < 5e-4, "half-step decode bias %g", bias);
    CHECK_MSG(bias_plain < -2e-3, "plain decode bias %g: the test values do not show the truncation", bias_plain);
    ss_image_free(&img);
    /* One byte short: a flat file must fail as truncated, not read past its end. */
    CHECK(write_file(p, W, H, bytes, sizeof bytes - 1) == 0);
    CHECK(ss_read_hdr(p, NULL, &img, &err) == SS_ERR_FORMAT && strstr(err.message, "truncated"));
}

/* The same values through the library's RLE writer (stb_image_write, also truncating). */
static void test_rle_unbiased(const double *v)
{
    char p[1024];
    ss_image src, img;
    ss_error err;
    CHECK(ss_image_alloc(&src, W, H, 3, &err) == SS_OK);
    for (int i = 0; i < W * H * 3; i++)
        src.data[i] = (float)v[i];
    test_tmp_path("rgbe_rle.hdr", p, sizeof p);
    CHECK_MSG(ss_write_hdr(p, &src, &err) == SS_OK, "%s", err.message);
    ss_image_free(&src);
    if (ss_read_hdr(p, NULL, &img, &err) != SS_OK) {
        CHECK_MSG(0, "%s", err.message);
        return;
    }
    double bias = mean_rel_bias(img.data, v);
    printf("RLE file from ss_write_hdr: mean relative bias %+.4f %%\n", 100.0 * bias);
    CHECK_MSG(fabs(bias) < 5e-4, "bias %g", bias);
    CHECK(img.data[0] == 0.0f && img.data[1] == 0.0f && img.data[2] == 0.0f);
    ss_image_free(&img);
}

/* Width 8, two scanlines: the first run-length encoded (a run, then literals, per component),
 * the second flat. Each scanline is decoded in its own form. */
static void test_mixed_scanlines(void)
{
    unsigned char b[256];
    size_t n = 0;
    b[n++] = 2, b[n++] = 2, b[n++] = 0, b[n++] = 8;
    for (int k = 0; k < 4; k++) {
        b[n++] = 128 + 4, b[n++] = (unsigned char)(k == 3 ? 129 : 200); /* pixels 0-3: one run */
        b[n++] = 4;                                                      /* pixels 4-7: literals */
        for (int i = 4; i < 8; i++)
            b[n++] = (unsigned char)(k == 3 ? 130 : 128 + 16 * i + k);
    }
    for (int i = 0; i < 8; i++)
        b[n++] = 255, b[n++] = 128, b[n++] = (unsigned char)i, b[n++] = (unsigned char)(i ? 127 : 0);
    char p[1024];
    test_tmp_path("rgbe_mixed.hdr", p, sizeof p);
    CHECK(write_file(p, 8, 2, b, n) == 0);
    ss_image img;
    ss_error err;
    if (ss_read_hdr(p, NULL, &img, &err) != SS_OK) {
        CHECK_MSG(0, "%s", err.message);
        return;
    }
    int bad = 0;
    for (int i = 0; i < 8; i++)
        for (int c = 0; c < 3; c++) {
            unsigned char rle[4] = {(unsigned char)(i < 4 ? 200 : 128 + 16 * i + c), 0, 0,
                                    (unsigned char)(i < 4 ? 129 : 130)};
            unsigned char flat[4] = {b[n - 32 + i * 4 + c], 0, 0, b[n - 32 + i * 4 + 3]};
            bad += img.data[i * 4 + c] != (float)decode_rgbe(rle, 0, 1);
            bad += img.data[(8 + i) * 4 + c] != (float)decode_rgbe(flat, 0, 1);
        }
    CHECK_MSG(bad == 0, "%d channels of the mixed RLE / flat file misread", bad);
    CHECK(img.data[8 * 4] == 0.0f); /* e = 0: zero whatever the mantissa */
    ss_image_free(&img);
}

int main(void)
{
    static double v[W * H * 3];
    make_values(v);
    test_flat_exact_and_unbiased(v);
    test_rle_unbiased(v);
    test_mixed_scanlines();
    return test_finish("test_hdr_rgbe");
}
