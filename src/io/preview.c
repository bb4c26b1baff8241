/* Tonemapped 8-bit sRGB previews of cubemaps.
 *
 * Horizontal cross, 4 x 3 cells of one face each (the arrangement h1a's cross reader and
 * docs/conventions.md use; no face is rotated):
 *
 *            +----+
 *            | +Y |
 *       +----+----+----+----+
 *       | -X | +Z | +X | -Z |
 *       +----+----+----+----+
 *            | -Y |
 *            +----+
 *
 * With the face conventions of cubemap.h every shared edge of this layout joins texels of
 * the same direction (e.g. +Z's right column continues into +X's left column). Empty cells
 * are opaque black.
 *
 * Per texel: c = linear * 2^exposure, then the operator per channel, then the sRGB OETF:
 *   ACES (default): Narkowicz 2015, "ACES Filmic Tone Mapping Curve" fit
 *                   f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), clamped to [0, 1];
 *   Reinhard:       f(x) = x / (1 + x);
 *   clamp:          f(x) = min(x, 1). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "io/formats.h"

void ss_preview_options_default(ss_preview_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->exposure = 0.0f;
    opt->tonemap = SS_TONEMAP_ACES;
    opt->level = 0;
    opt->face = -1;
    opt->zoom = 1;
}

static float tonemap(float x, ss_tonemap op)
{
    if (!(x > 0.0f))
        return 0.0f; /* negatives and NaN */
    float y;
    switch (op) {
    case SS_TONEMAP_REINHARD: y = isinf(x) ? 1.0f : x / (1.0f + x); break;
    case SS_TONEMAP_CLAMP: y = x; break;
    case SS_TONEMAP_ACES:
    default:
        if (x > 1e4f) /* the fit tends to 2.51 / 2.43 > 1: saturated long before */
            return 1.0f;
        y = x * (2.51f * x + 0.03f) / (x * (2.43f * x + 0.59f) + 0.14f);
        break;
    }
    return y < 1.0f ? y : 1.0f;
}

static unsigned char srgb8(float v)
{
    float s = v <= 0.0031308f ? 12.92f * v : 1.055f * powf(v, 1.0f / 2.4f) - 0.055f;
    int q = (int)(s * 255.0f + 0.5f);
    return (unsigned char)(q < 0 ? 0 : (q > 255 ? 255 : q));
}

static void shade(const float *rgba, float scale, ss_tonemap op, unsigned char *o)
{
    for (int c = 0; c < 3; c++)
        o[c] = srgb8(tonemap(rgba[c] * scale, op));
    o[3] = 255;
}

/* Cell (column, row) of each face in the 4 x 3 cross. */
static const int cross_col[6] = {2, 0, 1, 1, 1, 3};
static const int cross_row[6] = {1, 1, 0, 2, 1, 1};

/* Draws level `k` as a cross whose cells are `cell` pixels wide at pixel offset x0 of an image
 * `stride` pixels wide (nearest-neighbour scaling from the level's face width). */
static void draw_cross(const ss_cubemap *cm, int k, int cell, unsigned char *img, size_t stride, size_t x0,
                       float scale, ss_tonemap op)
{
    int w = ss_level_size(cm->size, k);
    for (int f = 0; f < 6; f++) {
        const float *face = ss_cubemap_face(cm, k, f);
        size_t cx = x0 + (size_t)cross_col[f] * (size_t)cell, cy = (size_t)cross_row[f] * (size_t)cell;
        for (int y = 0; y < cell; y++) {
            size_t sy = (size_t)y * (size_t)w / (size_t)cell;
            for (int x = 0; x < cell; x++) {
                size_t sx = (size_t)x * (size_t)w / (size_t)cell;
                shade(face + (sy * (size_t)w + sx) * 4, scale, op, img + ((cy + (size_t)y) * stride + cx + (size_t)x) * 4);
            }
        }
    }
}

ss_status ss_save_preview(const char *path, const ss_cubemap *cm, const ss_preview_options *opt, ss_error *err)
{
    if (!path || !path[0])
        return ss_error_set(err, SS_ERR_INVALID_ARG, "output: empty file name");
    if (!cm || !cm->data || cm->size < 1 || cm->levels < 1 || cm->levels > SS_MAX_LEVELS)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid cubemap to preview", path);
    ss_preview_options d;
    ss_preview_options_default(&d);
    const ss_preview_options *o = opt ? opt : &d;
    if (o->level < -1 || o->level >= cm->levels)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: preview level %d outside 0..%d", path, o->level, cm->levels - 1);
    if (o->face > 5 || (o->face >= 0 && (o->zoom < 1 || o->zoom > 64)))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid preview face %d or zoom %d", path, o->face, o->zoom);
    if (!isfinite(o->exposure) || fabsf(o->exposure) > 64.0f)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: exposure %g outside -64..64 stops", path, (double)o->exposure);
    if (o->tonemap != SS_TONEMAP_ACES && o->tonemap != SS_TONEMAP_REINHARD && o->tonemap != SS_TONEMAP_CLAMP)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: unknown tonemap operator %d", path, (int)o->tonemap);
    float scale = exp2f(o->exposure);

    size_t width, height;
    int level = o->level < 0 ? 0 : o->level;
    if (o->face >= 0) {
        size_t w = (size_t)ss_level_size(cm->size, level);
        width = height = w * (size_t)o->zoom;
    } else {
        size_t cell = (size_t)ss_level_size(cm->size, o->level < 0 ? 0 : level);
        width = 4 * cell * (o->level < 0 ? (size_t)cm->levels : 1);
        height = 3 * cell;
    }
    /* 2^28 pixels (1 GiB of RGBA8): an all-levels strip of a 2048 cube would be 0.6 G pixels. */
    if (width > (1u << 24) || height > (1u << 24) || width * height > ((size_t)1 << 28))
        return ss_error_set(err, SS_ERR_LIMIT, "%s: a preview of %zux%zu pixels is too large; preview one level",
                            path, width, height);
    unsigned char *img = calloc(width * height, 4);
    if (!img)
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory for a %zux%zu preview", path, width, height);
    for (size_t i = 0; i < width * height; i++)
        img[4 * i + 3] = 255;

    if (o->face >= 0) {
        int w = ss_level_size(cm->size, level);
        const float *face = ss_cubemap_face(cm, level, o->face);
        for (size_t y = 0; y < height; y++)
            for (size_t x = 0; x < width; x++) {
                size_t sx = x / (size_t)o->zoom, sy = y / (size_t)o->zoom;
                shade(face + (sy * (size_t)w + sx) * 4, scale, o->tonemap, img + (y * width + x) * 4);
            }
    } else if (o->level >= 0) {
        draw_cross(cm, level, ss_level_size(cm->size, level), img, width, 0, scale, o->tonemap);
    } else {
        for (int k = 0; k < cm->levels; k++)
            draw_cross(cm, k, cm->size, img, width, (size_t)k * 4 * (size_t)cm->size, scale, o->tonemap);
    }
    ss_status st = ss_write_png8(path, img, (int)width, (int)height, err);
    free(img);
    return st;
}

/* The per-texel preview transform (exposure scale, operator, sRGB) for other 8-bit previews
 * (src/render), so every PNG splitsum writes is tonemapped the same way. */
void ss_preview_shade_rgba8(const float *rgba, float scale, ss_tonemap op, unsigned char out[4])
{
    shade(rgba, scale, op, out);
}
