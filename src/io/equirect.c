/* Anti-aliased equirect -> cube resampling.
 *
 * Each cube texel is the solid-angle-weighted mean of the (bilinearly reconstructed) equirect
 * over the texel's footprint, estimated with an n x n grid of sub-samples per texel. A sub-sample
 * at face coordinates (s, t) stands for the solid angle ds dt / (1 + s^2 + t^2)^(3/2) (the
 * Jacobian of the cube face projection), so the weights follow the true footprint. n is chosen
 * so that the sub-sample spacing at the face centre (where a texel spans the largest angle,
 * 2 / W radians) is no wider than an equirect pixel: every pixel under the texel is hit, and a
 * sun a few pixels wide keeps its energy.
 *
 * Mapping (io.h): azimuth phi = 2 pi (u - 1/2), polar angle theta = pi v,
 *     dir = (-sin(phi) sin(theta), cos(theta), cos(phi) sin(theta)),
 * so u = 0.5 -> +Z, u = 0.25 -> +X, u = 0.75 -> -X, v = 0 -> +Y.
 */
#include <math.h>
#include <string.h>

#include "splitsum/io.h"
#include "splitsum/parallel.h"

#define SS_EQ_MAX_SUB 64 /* caps the cost of tiny cubes from huge maps (then ~1/64 texel spacing) */

typedef struct eq_job {
    const ss_image *eq;
    ss_cubemap *out;
    int n;
    double cr, sr; /* cos / sin of the rotation */
} eq_job;

/* Bilinear read of the equirect at continuous (u, v) in [0, 1]: wraps in u, clamps in v. */
static void eq_bilinear(const ss_image *eq, double u, double v, double rgb[3])
{
    int w = eq->width, h = eq->height, ch = eq->channels;
    double fx = u * w - 0.5, fy = v * h - 0.5;
    double x0f = floor(fx), y0f = floor(fy);
    double ax = fx - x0f, ay = fy - y0f;
    long x0 = (long)x0f % w;
    if (x0 < 0)
        x0 += w;
    long x1 = (x0 + 1) % w;
    long y0 = (long)y0f, y1 = y0 + 1;
    if (y0 < 0)
        y0 = 0;
    if (y1 < 0)
        y1 = 0;
    if (y0 > h - 1)
        y0 = h - 1;
    if (y1 > h - 1)
        y1 = h - 1;
    const float *p00 = eq->data + ((size_t)y0 * (size_t)w + (size_t)x0) * (size_t)ch;
    const float *p10 = eq->data + ((size_t)y0 * (size_t)w + (size_t)x1) * (size_t)ch;
    const float *p01 = eq->data + ((size_t)y1 * (size_t)w + (size_t)x0) * (size_t)ch;
    const float *p11 = eq->data + ((size_t)y1 * (size_t)w + (size_t)x1) * (size_t)ch;
    double w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
    for (int c = 0; c < 3; c++) {
        int k = ch >= 3 ? c : 0;
        rgb[c] = w00 * p00[k] + w10 * p10[k] + w01 * p01[k] + w11 * p11[k];
    }
}

static void eq_row(void *ctx, int index)
{
    const eq_job *j = ctx;
    int fs = j->out->size, n = j->n;
    int face = index / fs, y = index % fs;
    for (int x = 0; x < fs; x++) {
        double acc[3] = {0, 0, 0}, wsum = 0;
        for (int sy = 0; sy < n; sy++) {
            double t = 2.0 * (y + (sy + 0.5) / n) / fs - 1.0;
            for (int sx = 0; sx < n; sx++) {
                double s = 2.0 * (x + (sx + 0.5) / n) / fs - 1.0;
                double r2 = 1.0 + s * s + t * t;
                double wt = 1.0 / (r2 * sqrt(r2));
                double d[3];
                ss_face_st_to_dir(face, s, t, d);
                double inv = 1.0 / sqrt(r2);
                /* Environment turned by +angle (from +Z towards +X): look up the inverse. */
                double dx = d[0] * inv, dy = d[1] * inv, dz = d[2] * inv;
                double ex = dx * j->cr - dz * j->sr, ez = dx * j->sr + dz * j->cr;
                if (dy > 1.0)
                    dy = 1.0;
                if (dy < -1.0)
                    dy = -1.0;
                double u = 0.5 + atan2(-ex, ez) / (2.0 * M_PI);
                double v = acos(dy) / M_PI;
                double rgb[3];
                eq_bilinear(j->eq, u, v, rgb);
                acc[0] += wt * rgb[0];
                acc[1] += wt * rgb[1];
                acc[2] += wt * rgb[2];
                wsum += wt;
            }
        }
        float *o = ss_cubemap_texel(j->out, 0, face, x, y);
        o[0] = (float)(acc[0] / wsum);
        o[1] = (float)(acc[1] / wsum);
        o[2] = (float)(acc[2] / wsum);
        o[3] = 1.0f;
    }
}

ss_status ss_equirect_to_cube(const ss_image *eq, int face_size, double rotate_deg, ss_cubemap *out,
                              ss_error *err)
{
    memset(out, 0, sizeof *out);
    if (!eq || !eq->data || eq->width < 1 || eq->height < 1 || eq->channels < 1 || eq->channels > 4)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "equirect: invalid source image");
    if (face_size < 1)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "equirect: invalid face size %d", face_size);
    if (!isfinite(rotate_deg))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "equirect: rotation is not a finite number");
    ss_status st = ss_cubemap_alloc(out, face_size, 0, err);
    if (st != SS_OK)
        return st;
    double pixel = fmin(2.0 * M_PI / eq->width, M_PI / eq->height);
    double texel = 2.0 / face_size;
    double nn = ceil(texel / pixel);
    int n = nn < 2 ? 2 : nn > SS_EQ_MAX_SUB ? SS_EQ_MAX_SUB : (int)nn;
    double a = fmod(rotate_deg, 360.0) * M_PI / 180.0;
    eq_job j = {eq, out, n, cos(a), sin(a)};
    ss_parallel_for(NULL, 0, 6 * face_size, eq_row, &j);
    ss_cubemap_build_mips(out, 0);
    return SS_OK;
}
