/* Seamless texel fetch and bilinear / trilinear sampling of a cubemap. */
#include "splitsum/cubemap.h"

#include <math.h>

/* The texel of a neighbouring face that lies across an edge from virtual texel (x, y) of
 * `face`, where exactly one of x, y is outside [0, w). The virtual texel centre is extended
 * on the face plane and projected onto the cube; it lands inside the neighbour's edge texel. */
static const float *across_edge(const ss_cubemap *cm, int level, int w, int face, int x, int y)
{
    double d[3], s, t;
    ss_face_st_to_dir(face, 2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / w - 1.0, d);
    int f = ss_dir_to_face_st(d, &s, &t);
    int nx = (int)floor((s + 1.0) * 0.5 * w), ny = (int)floor((t + 1.0) * 0.5 * w);
    nx = nx < 0 ? 0 : nx >= w ? w - 1 : nx;
    ny = ny < 0 ? 0 : ny >= w ? w - 1 : ny;
    return ss_cubemap_texel(cm, level, f, nx, ny);
}

void ss_cubemap_fetch(const ss_cubemap *cm, int level, int face, int x, int y, float rgba[4])
{
    int w = ss_level_size(cm->size, level);
    int xin = x >= 0 && x < w, yin = y >= 0 && y < w;
    const float *p;
    if (xin && yin) {
        p = ss_cubemap_texel(cm, level, face, x, y);
    } else if (xin || yin) {
        p = across_edge(cm, level, w, face, x, y);
    } else {
        /* A virtual corner: the mean of the three texels meeting at that cube corner, so that
         * all three faces agree on the value at the corner point. */
        int cx = x < 0 ? 0 : w - 1, cy = y < 0 ? 0 : w - 1;
        const float *a = ss_cubemap_texel(cm, level, face, cx, cy);
        const float *b = across_edge(cm, level, w, face, x, cy);
        const float *c = across_edge(cm, level, w, face, cx, y);
        for (int i = 0; i < 4; i++)
            rgba[i] = (a[i] + b[i] + c[i]) * (1.0f / 3.0f);
        return;
    }
    for (int i = 0; i < 4; i++)
        rgba[i] = p[i];
}

void ss_cubemap_sample_bilinear(const ss_cubemap *cm, int level, const float dir[3], float rgba[4])
{
    int w = ss_level_size(cm->size, level);
    double u, v;
    int face = ss_dir_to_texel(dir, w, &u, &v);
    double fu = u - 0.5, fv = v - 0.5;
    int x0 = (int)floor(fu), y0 = (int)floor(fv);
    float ax = (float)(fu - x0), ay = (float)(fv - y0);
    if (x0 >= 0 && y0 >= 0 && x0 + 1 < w && y0 + 1 < w) {
        const float *p00 = ss_cubemap_texel(cm, level, face, x0, y0);
        const float *p10 = p00 + 4, *p01 = p00 + (size_t)w * 4, *p11 = p01 + 4;
        for (int i = 0; i < 4; i++) {
            float top = p00[i] + (p10[i] - p00[i]) * ax;
            float bot = p01[i] + (p11[i] - p01[i]) * ax;
            rgba[i] = top + (bot - top) * ay;
        }
        return;
    }
    float q00[4], q10[4], q01[4], q11[4];
    ss_cubemap_fetch(cm, level, face, x0, y0, q00);
    ss_cubemap_fetch(cm, level, face, x0 + 1, y0, q10);
    ss_cubemap_fetch(cm, level, face, x0, y0 + 1, q01);
    ss_cubemap_fetch(cm, level, face, x0 + 1, y0 + 1, q11);
    for (int i = 0; i < 4; i++) {
        float top = q00[i] + (q10[i] - q00[i]) * ax;
        float bot = q01[i] + (q11[i] - q01[i]) * ax;
        rgba[i] = top + (bot - top) * ay;
    }
}

void ss_cubemap_sample_trilinear(const ss_cubemap *cm, float lod, const float dir[3], float rgba[4])
{
    float maxl = (float)(cm->levels - 1);
    if (!(lod > 0.0f))
        lod = 0.0f;
    if (lod > maxl)
        lod = maxl;
    int l0 = (int)lod;
    float f = lod - (float)l0;
    ss_cubemap_sample_bilinear(cm, l0, dir, rgba);
    if (f > 0.0f && l0 + 1 < cm->levels) {
        float b[4];
        ss_cubemap_sample_bilinear(cm, l0 + 1, dir, b);
        for (int i = 0; i < 4; i++)
            rgba[i] += (b[i] - rgba[i]) * f;
    }
}
