/* The side-by-side PNG: split-sum | ground truth | difference, through the preview transform. */
#include <math.h>
#include <stdlib.h>

#include "io/formats.h"
#include "render/render_internal.h"

#define RD_GAP 4
#define RD_DIFF_FULL_SCALE 0.25

static unsigned char srgb8(double v)
{
    double s = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
    int q = (int)(s * 255.0 + 0.5);
    return (unsigned char)(q < 0 ? 0 : q > 255 ? 255 : q);
}

static double luminance(const float *p)
{
    return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

static void diff_pixel(const float *s, const float *t, unsigned char *o)
{
    o[3] = 255;
    if (s[3] == 0.0f) {
        o[0] = o[1] = o[2] = 24;
        return;
    }
    double ys = luminance(s), yt = luminance(t);
    double e = yt > 0.0 ? (ys - yt) / yt : (ys > 0.0 ? 1.0 : 0.0);
    double a = fabs(e) / RD_DIFF_FULL_SCALE;
    a = a > 1.0 ? 1.0 : a;
    unsigned char hi = srgb8(a), lo = 0;
    o[0] = e > 0.0 ? hi : lo;
    o[1] = lo;
    o[2] = e < 0.0 ? hi : lo;
}

ss_status ss_render_save_png(const char *path, const ss_render_result *res, float exposure, ss_tonemap tonemap,
                             ss_error *err)
{
    if (!path || !path[0])
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: empty output file name");
    if (!res || !res->split.data || !res->truth.data)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: nothing rendered", path);
    if (!isfinite(exposure) || fabsf(exposure) > 64.0f)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: exposure %g outside -64..64 stops", path, (double)exposure);
    if (tonemap != SS_TONEMAP_ACES && tonemap != SS_TONEMAP_REINHARD && tonemap != SS_TONEMAP_CLAMP)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: unknown tonemap operator %d", path, (int)tonemap);
    int w = res->split.width, h = res->split.height;
    size_t width = (size_t)3 * (size_t)w + 2 * RD_GAP;
    unsigned char *img = calloc(width * (size_t)h, 4);
    if (!img)
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory for a %zux%d image", path, width, h);
    float scale = exp2f(exposure);
    for (int y = 0; y < h; y++) {
        unsigned char *row = img + (size_t)y * width * 4;
        for (size_t x = 0; x < width; x++)
            row[4 * x + 3] = 255;
        for (int x = 0; x < w; x++) {
            const float *s = res->split.data + ((size_t)y * w + x) * 4, *t = res->truth.data + ((size_t)y * w + x) * 4;
            ss_preview_shade_rgba8(s, scale, tonemap, row + 4 * (size_t)x);
            ss_preview_shade_rgba8(t, scale, tonemap, row + 4 * ((size_t)w + RD_GAP + (size_t)x));
            diff_pixel(s, t, row + 4 * (2 * ((size_t)w + RD_GAP) + (size_t)x));
        }
    }
    ss_status st = ss_write_png8(path, img, (int)width, h, err);
    free(img);
    return st;
}
