/* The side-by-side PNG: split-sum | ground truth | difference, through the preview transform, one
 * strip per lookup. */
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

static void diff_pixel(const float *s, const float *t, unsigned char *o)
{
    o[3] = 255;
    if (s[3] == 0.0f) {
        o[0] = o[1] = o[2] = 24;
        return;
    }
    double ys = ss_luma(s), yt = ss_luma(t);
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
    if (!res || res->lookups < 1 || !res->truth.data)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: nothing rendered", path);
    for (int k = 0; k < res->lookups; k++)
        if (!res->split[k].data)
            return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: nothing rendered", path);
    if (!isfinite(exposure) || fabsf(exposure) > 64.0f)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: exposure %g outside -64..64 stops", path, (double)exposure);
    if (tonemap != SS_TONEMAP_ACES && tonemap != SS_TONEMAP_REINHARD && tonemap != SS_TONEMAP_CLAMP)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: unknown tonemap operator %d", path, (int)tonemap);
    int w = res->truth.width, h = res->truth.height, strips = res->lookups;
    size_t width = (size_t)3 * (size_t)w + 2 * RD_GAP, height = (size_t)strips * h + (size_t)(strips - 1) * RD_GAP;
    unsigned char *img = calloc(width * height, 4);
    if (!img)
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory for a %zux%zu image", path, width, height);
    for (size_t p = 0; p < width * height; p++)
        img[4 * p + 3] = 255;
    float scale = exp2f(exposure);
    for (int k = 0; k < strips; k++)
        for (int y = 0; y < h; y++) {
            unsigned char *row = img + ((size_t)k * (h + RD_GAP) + y) * width * 4;
            for (int x = 0; x < w; x++) {
                const float *s = res->split[k].data + ((size_t)y * w + x) * 4, *t = res->truth.data + ((size_t)y * w + x) * 4;
                ss_preview_shade_rgba8(s, scale, tonemap, row + 4 * (size_t)x);
                ss_preview_shade_rgba8(t, scale, tonemap, row + 4 * ((size_t)w + RD_GAP + (size_t)x));
                diff_pixel(s, t, row + 4 * (2 * ((size_t)w + RD_GAP) + (size_t)x));
            }
        }
    ss_status st = ss_write_png8(path, img, (int)width, (int)height, err);
    free(img);
    return st;
}
