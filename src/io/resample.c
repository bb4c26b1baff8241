/* Cube -> cube face-size change for loaders (face_size option). Downsizing by a power of two
 * takes the matching level of the solid-angle-exact pyramid (the mean radiance is preserved
 * exactly); any other ratio averages an n x n grid of sub-samples per output texel, weighted by
 * their solid angle, each read trilinearly from the source level whose texels match the
 * sub-sample spacing (so no source texel is skipped). */
#include <math.h>
#include <string.h>

#include "io/layouts.h"
#include "splitsum/parallel.h"

typedef struct rs_job {
    const ss_cubemap *src;
    ss_cubemap *out;
    int n;
    float lod;
} rs_job;

static void rs_row(void *ctx, int index)
{
    const rs_job *j = ctx;
    int w = j->out->size, n = j->n;
    int face = index / w, y = index % w;
    for (int x = 0; x < w; x++) {
        double acc[3] = {0, 0, 0}, wsum = 0;
        for (int sy = 0; sy < n; sy++) {
            double t = 2.0 * (y + (sy + 0.5) / n) / w - 1.0;
            for (int sx = 0; sx < n; sx++) {
                double s = 2.0 * (x + (sx + 0.5) / n) / w - 1.0;
                double r2 = 1.0 + s * s + t * t, wt = 1.0 / (r2 * sqrt(r2)), d[3];
                ss_face_st_to_dir(face, s, t, d);
                float df[3] = {(float)d[0], (float)d[1], (float)d[2]}, rgba[4];
                ss_cubemap_sample_trilinear(j->src, j->lod, df, rgba);
                for (int c = 0; c < 3; c++)
                    acc[c] += wt * rgba[c];
                wsum += wt;
            }
        }
        float *o = ss_cubemap_texel(j->out, 0, face, x, y);
        for (int c = 0; c < 3; c++)
            o[c] = (float)(acc[c] / wsum);
        o[3] = 1.0f;
    }
}

ss_status ss_cube_resample(const ss_cubemap *src, int size, ss_cubemap *out, ss_error *err)
{
    memset(out, 0, sizeof *out);
    if (size < 1)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "resample: invalid face size %d", size);
    ss_status st = ss_cubemap_alloc(out, size, 0, err);
    if (st != SS_OK)
        return st;
    if (size < src->size && src->size % size == 0) {
        int ratio = src->size / size, k = 0;
        while ((1 << k) < ratio)
            k++;
        if ((1 << k) == ratio && k < src->levels) {
            memcpy(out->level[0], src->level[k], (size_t)size * size * 6 * 4 * sizeof(float));
            ss_cubemap_build_mips(out, 0);
            return SS_OK;
        }
    }
    int n = (int)ceil((double)src->size / size);
    if (n < 2)
        n = 2;
    if (n > 64)
        n = 64;
    double lod = log2((double)src->size / ((double)size * n));
    rs_job j = {src, out, n, (float)(lod > 0 ? lod : 0)};
    ss_parallel_for(NULL, 0, 6 * size, rs_row, &j);
    ss_cubemap_build_mips(out, 0);
    return SS_OK;
}
