/* Mip pyramid by solid-angle-weighted averaging (box: plain averaging, as HDRP). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/resample_area.h"
#include "splitsum/cubemap.h"

/* Face data dst (width dw) from src (width sw), any ratio: every source texel overlapping a
 * destination texel contributes its overlap's solid angle (or, for the box filter, its overlap's
 * face area), so the result is the exact mean of the piecewise-constant source over each
 * destination texel. RGBA, 6 faces, A = 1. */
static void area_resample(const float *src, int sw, float *dst, int dw, int box, int face, int y0, int y1)
{
    double ratio = (double)sw / dw;
    int f0 = face < 0 ? 0 : face, f1 = face < 0 ? 6 : face + 1;
    for (int y = y0; y < y1; y++)
        for (int x = 0; x < dw; x++) {
            double ua = x * ratio, ub = (x + 1) * ratio, va = y * ratio, vb = (y + 1) * ratio;
            int j0 = (int)floor(ua), j1 = (int)ceil(ub), i0 = (int)floor(va), i1 = (int)ceil(vb);
            for (int f = f0; f < f1; f++) {
                double acc[3] = {0, 0, 0}, wsum = 0;
                for (int cy = i0; cy < i1 && cy < sw; cy++)
                    for (int cx = j0; cx < j1 && cx < sw; cx++) {
                        double u0 = fmax(cx, ua), u1 = fmin(cx + 1, ub), v0 = fmax(cy, va), v1 = fmin(cy + 1, vb);
                        if (u1 <= u0 || v1 <= v0)
                            continue;
                        double om = box ? (u1 - u0) * (v1 - v0)
                                        : ss_face_rect_solid_angle(2 * u0 / sw - 1, 2 * v0 / sw - 1, 2 * u1 / sw - 1,
                                                                   2 * v1 / sw - 1);
                        const float *c = src + (((size_t)f * sw + cy) * sw + cx) * 4;
                        for (int i = 0; i < 3; i++)
                            acc[i] += om * c[i];
                        wsum += om;
                    }
                float *o = dst + (((size_t)f * dw + y) * dw + x) * 4;
                for (int i = 0; i < 3; i++)
                    o[i] = (float)(acc[i] / wsum);
                o[3] = 1.0f;
            }
        }
}

/* Parent row y of level k from level k-1; corner: the corner terms of the children's rows 2y,
 * 2y + 1, 2y + 2 (or NULL: per texel, or box weights). */
static void halve_row(ss_cubemap *cm, int k, int y, int box, const double *corner)
{
    int w = ss_level_size(cm->size, k), pw = 2 * w;
    const double *c0 = corner, *c1 = corner ? corner + (pw + 1) : NULL, *c2 = corner ? corner + 2 * (pw + 1) : NULL;
    for (int x = 0; x < w; x++) {
        double om[4] = {1, 1, 1, 1};
        if (corner) {
            int a = 2 * x, b = 2 * x + 1, c = 2 * x + 2;
            om[0] = c0[a] - c1[a] - c0[b] + c1[b];
            om[1] = c0[b] - c1[b] - c0[c] + c1[c];
            om[2] = c1[a] - c2[a] - c1[b] + c2[b];
            om[3] = c1[b] - c2[b] - c1[c] + c2[c];
        } else if (!box) {
            om[0] = ss_texel_solid_angle(2 * x, 2 * y, pw);
            om[1] = ss_texel_solid_angle(2 * x + 1, 2 * y, pw);
            om[2] = ss_texel_solid_angle(2 * x, 2 * y + 1, pw);
            om[3] = ss_texel_solid_angle(2 * x + 1, 2 * y + 1, pw);
        }
        double inv = 1.0 / (om[0] + om[1] + om[2] + om[3]);
        for (int f = 0; f < 6; f++) {
            const float *p = cm->level[k - 1] + (((size_t)f * pw + 2 * (size_t)y) * pw + 2 * (size_t)x) * 4;
            const float *c[4] = {p, p + 4, p + 4 * (size_t)pw, p + 4 * (size_t)pw + 4};
            float *o = cm->level[k] + (((size_t)f * w + (size_t)y) * w + (size_t)x) * 4;
            for (int i = 0; i < 3; i++)
                o[i] = (float)((om[0] * c[0][i] + om[1] * c[1][i] + om[2] * c[2][i] + om[3] * c[3][i]) * inv);
            o[3] = 1.0f;
        }
    }
}

/* A parent of width w over children of odd width pw. */
static void downsample_general(ss_cubemap *cm, int k, int box)
{
    int w = ss_level_size(cm->size, k);
    area_resample(cm->level[k - 1], ss_level_size(cm->size, k - 1), cm->level[k], w, box, -1, 0, w);
}

ss_status ss_cubemap_area_resample(const ss_cubemap *src, int size, ss_cubemap *out, ss_error *err)
{
    ss_status st = ss_cubemap_alloc(out, size, 1, err);
    if (st == SS_OK)
        area_resample(src->level[0], src->size, out->level[0], size, 0, -1, 0, size);
    return st;
}

void ss_area_resample_rows(const float *src, int sw, float *dst, int dw, int face, int y0, int y1)
{
    area_resample(src, sw, dst, dw, 0, face, y0, y1);
}

/* Level k (width w) from level k-1 (width 2w): each parent the solid-angle-weighted mean of its
 * four children. The children's solid angles come from rows of corner terms (pw + 1 per row,
 * three rows per parent row), a quarter of the atan2 calls of a per-texel evaluation, summed in
 * ss_face_rect_solid_angle's order, so the bits are the same. */
static void corner_row(double *row, int pw, int r)
{
    double inv = 2.0 / pw;
    for (int j = 0; j <= pw; j++)
        row[j] = ss_face_area_element(j * inv - 1.0, r * inv - 1.0);
}

static void halve(ss_cubemap *cm, int k, int box)
{
    int w = ss_level_size(cm->size, k), pw = 2 * w;
    size_t n = (size_t)pw + 1;
    /* box weights need no corners; without memory for three rows, the per-texel form */
    double *corner = box ? NULL : malloc(sizeof(double) * 3 * n);
    if (corner)
        corner_row(corner, pw, 0);
    for (int y = 0; y < w; y++) {
        if (corner) {
            corner_row(corner + n, pw, 2 * y + 1);
            corner_row(corner + 2 * n, pw, 2 * y + 2);
        }
        halve_row(cm, k, y, box, corner);
        if (corner) /* the last corner row is the next parent row's first */
            memcpy(corner, corner + 2 * n, sizeof(double) * n);
    }
    free(corner);
}

static void build(ss_cubemap *cm, int first, int box)
{
    for (int k = first + 1; k < cm->levels; k++) {
        int w = ss_level_size(cm->size, k), pw = ss_level_size(cm->size, k - 1);
        if (pw == 1) { /* nothing left to halve: copy */
            for (int f = 0; f < 6; f++)
                for (int i = 0; i < 4; i++)
                    ss_cubemap_face(cm, k, f)[i] = ss_cubemap_face(cm, k - 1, f)[i];
            continue;
        }
        if (pw != 2 * w) {
            downsample_general(cm, k, box);
            continue;
        }
        halve(cm, k, box);
    }
}

void ss_cubemap_build_mips(ss_cubemap *cm, int first)
{
    build(cm, first, 0);
}

void ss_cubemap_build_mips_box(ss_cubemap *cm, int first)
{
    build(cm, first, 1);
}
