/* Cubemap storage and geometry. Conventions: include/splitsum/cubemap.h. */
#include "splitsum/cubemap.h"

#include <math.h>

#include "core/memory.h"
#include "core/resample_area.h"
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int ss_level_size(int size, int level)
{
    int w = size >> level;
    return w > 0 ? w : 1;
}

int ss_full_chain_levels(int size)
{
    int n = 1;
    while ((size >> n) > 0 && n < SS_MAX_LEVELS)
        n++;
    return n;
}

size_t ss_cubemap_bytes(int size, int levels)
{
    if (size < 1 || levels < 1 || levels > SS_MAX_LEVELS)
        return 0;
    size_t total = 0;
    for (int k = 0; k < levels; k++) {
        size_t w = (size_t)ss_level_size(size, k);
        if (w > SIZE_MAX / w / 6 / 4 / sizeof(float))
            return 0;
        size_t b = w * w * 6 * 4 * sizeof(float);
        if (total > SIZE_MAX - b)
            return 0;
        total += b;
    }
    return total;
}

ss_status ss_cubemap_alloc(ss_cubemap *cm, int size, int levels, ss_error *err)
{
    memset(cm, 0, sizeof *cm);
    if (levels == 0)
        levels = ss_full_chain_levels(size);
    if (size < 1 || levels < 1 || levels > SS_MAX_LEVELS)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "cubemap: invalid size %d or level count %d", size,
                            levels);
    size_t bytes = ss_cubemap_bytes(size, levels);
    if (bytes == 0)
        return ss_error_set(err, SS_ERR_LIMIT, "cubemap: %d faces with %d levels overflow memory sizes",
                            size, levels);
    float *data = ss_alloc_large(bytes);
    if (!data)
        return ss_error_set(err, SS_ERR_NOMEM, "cubemap: cannot allocate %zu bytes", bytes);
    size_t n = bytes / sizeof(float);
    for (size_t i = 0; i < n; i += 4) {
        data[i] = data[i + 1] = data[i + 2] = 0.0f;
        data[i + 3] = 1.0f;
    }
    cm->size = size;
    cm->levels = levels;
    cm->data = data;
    size_t off = 0;
    for (int k = 0; k < levels; k++) {
        size_t w = (size_t)ss_level_size(size, k);
        cm->level[k] = data + off;
        off += w * w * 6 * 4;
    }
    return SS_OK;
}

void ss_cubemap_free(ss_cubemap *cm)
{
    if (!cm)
        return;
    free(cm->data);
    memset(cm, 0, sizeof *cm);
}

float *ss_cubemap_face(const ss_cubemap *cm, int level, int face)
{
    size_t w = (size_t)ss_level_size(cm->size, level);
    return cm->level[level] + (size_t)face * w * w * 4;
}

float *ss_cubemap_texel(const ss_cubemap *cm, int level, int face, int x, int y)
{
    size_t w = (size_t)ss_level_size(cm->size, level);
    return cm->level[level] + (((size_t)face * w + (size_t)y) * w + (size_t)x) * 4;
}

ss_status ss_cubemap_copy(ss_cubemap *dst, const ss_cubemap *src, ss_error *err)
{
    ss_status st = ss_cubemap_alloc(dst, src->size, src->levels, err);
    if (st != SS_OK)
        return st;
    memcpy(dst->data, src->data, ss_cubemap_bytes(src->size, src->levels));
    return SS_OK;
}

ss_status ss_cubemap_from_level(const ss_cubemap *src, int max_size, ss_cubemap *out, ss_error *err)
{
    int k = 0;
    while (k + 1 < src->levels && ss_level_size(src->size, k) > max_size)
        k++;
    int w = ss_level_size(src->size, k);
    ss_status st = ss_cubemap_alloc(out, w, 0, err);
    if (st != SS_OK)
        return st;
    memcpy(out->level[0], src->level[k], (size_t)6 * w * w * 4 * sizeof(float));
    ss_cubemap_build_mips(out, 0);
    return SS_OK;
}

void ss_face_st_to_dir(int face, double s, double t, double d[3])
{
    switch (face) {
    case SS_FACE_PX: d[0] = 1; d[1] = -t; d[2] = -s; break;
    case SS_FACE_NX: d[0] = -1; d[1] = -t; d[2] = s; break;
    case SS_FACE_PY: d[0] = s; d[1] = 1; d[2] = t; break;
    case SS_FACE_NY: d[0] = s; d[1] = -1; d[2] = -t; break;
    case SS_FACE_PZ: d[0] = s; d[1] = -t; d[2] = 1; break;
    default: d[0] = -s; d[1] = -t; d[2] = -1; break;
    }
}

int ss_dir_to_face_st(const double d[3], double *s, double *t)
{
    double ax = fabs(d[0]), ay = fabs(d[1]), az = fabs(d[2]);
    if (ax >= ay && ax >= az) {
        if (d[0] >= 0) { *s = -d[2] / ax; *t = -d[1] / ax; return SS_FACE_PX; }
        *s = d[2] / ax; *t = -d[1] / ax; return SS_FACE_NX;
    }
    if (ay >= az) {
        if (d[1] >= 0) { *s = d[0] / ay; *t = d[2] / ay; return SS_FACE_PY; }
        *s = d[0] / ay; *t = -d[2] / ay; return SS_FACE_NY;
    }
    if (d[2] >= 0) { *s = d[0] / az; *t = -d[1] / az; return SS_FACE_PZ; }
    *s = -d[0] / az; *t = -d[1] / az; return SS_FACE_NZ;
}

void ss_texel_dir(int face, int x, int y, int w, float dir[3])
{
    double d[3];
    ss_face_st_to_dir(face, 2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / w - 1.0, d);
    double inv = 1.0 / sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    dir[0] = (float)(d[0] * inv);
    dir[1] = (float)(d[1] * inv);
    dir[2] = (float)(d[2] * inv);
}

int ss_dir_to_texel(const float dir[3], int w, double *u, double *v)
{
    double d[3] = {dir[0], dir[1], dir[2]}, s, t;
    int face = ss_dir_to_face_st(d, &s, &t);
    *u = (s + 1.0) * 0.5 * w;
    *v = (t + 1.0) * 0.5 * w;
    return face;
}

/* Solid angle subtended by the rectangle [0,x]x[0,y] of the plane at distance 1:
 * AMD CubeMapGen, "AreaElement". */
double ss_face_area_element(double x, double y)
{
    return atan2(x * y, sqrt(x * x + y * y + 1.0));
}

#define area_element ss_face_area_element

double ss_face_rect_solid_angle(double s0, double t0, double s1, double t1)
{
    return area_element(s0, t0) - area_element(s0, t1) - area_element(s1, t0) + area_element(s1, t1);
}

double ss_texel_solid_angle(int x, int y, int w)
{
    double inv = 2.0 / w;
    return ss_face_rect_solid_angle(x * inv - 1.0, y * inv - 1.0, (x + 1) * inv - 1.0, (y + 1) * inv - 1.0);
}

void ss_cubemap_mean(const ss_cubemap *cm, int level, double rgb[3])
{
    int w = ss_level_size(cm->size, level);
    double acc[3] = {0, 0, 0}, wsum = 0;
    for (int y = 0; y < w; y++)
        for (int x = 0; x < w; x++) {
            double om = ss_texel_solid_angle(x, y, w);
            for (int f = 0; f < 6; f++) {
                const float *p = ss_cubemap_texel(cm, level, f, x, y);
                acc[0] += om * p[0];
                acc[1] += om * p[1];
                acc[2] += om * p[2];
            }
            wsum += 6 * om;
        }
    for (int c = 0; c < 3; c++)
        rgb[c] = acc[c] / wsum;
}
