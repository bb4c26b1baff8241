/* Environment importance sampling for the ground truth: a texel is drawn with probability
 * proportional to (luminance + floor) x exact solid angle, then a point uniform in the texel's
 * face rectangle. On the face plane dw = ds dt / (1 + s^2 + t^2)^(3/2), so the solid-angle
 * density is P_texel / (2 / W)^2 * (1 + s^2 + t^2)^(3/2). The ground truth reads the radiance
 * bilinearly, which inside a texel mixes it with its 8 neighbours, so a texel's luminance here is
 * the largest of its 3 x 3 neighbourhood: the density then never falls far below the integrand
 * next to a sun (no fireflies from BRDF samples that land beside it). The floor (1e-3 of the
 * mean) keeps every direction reachable. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "render/render_internal.h"

ss_status rd_env_build(const ss_cubemap *cm, rd_env *e, ss_error *err)
{
    e->cdf = NULL;
    int w = cm->size;
    size_t n = (size_t)6 * (size_t)w * (size_t)w;
    if (n > SIZE_MAX / sizeof(double) - 1)
        return ss_error_set(err, SS_ERR_LIMIT, "render: environment of face size %d too large to sample", w);
    double *cdf = malloc((n + 1) * sizeof(double));
    double *omega = malloc((size_t)w * (size_t)w * sizeof(double));
    if (!cdf || !omega) {
        free(cdf);
        free(omega);
        return ss_error_set(err, SS_ERR_NOMEM, "render: out of memory for the environment sampler");
    }
    for (int y = 0; y < w; y++)
        for (int x = 0; x < w; x++)
            omega[(size_t)y * w + x] = ss_texel_solid_angle(x, y, w);
    double mean = 0.0;
    const float *px = cm->level[0];
    for (size_t i = 0; i < n; i++)
        mean += ss_luma(px + 4 * i) * omega[i % ((size_t)w * w)];
    mean /= 4.0 * M_PI;
    double floor_y = mean > 0.0 ? 1e-3 * mean : 1.0;
    cdf[0] = 0.0;
    for (size_t i = 0; i < n; i++) {
        int face = (int)(i / ((size_t)w * w)), y = (int)(i % ((size_t)w * w) / (size_t)w), x = (int)(i % (size_t)w);
        double ymax = 0.0;
        for (int dy = -1; dy <= 1; dy++)
            for (int dx = -1; dx <= 1; dx++) {
                float p[4];
                ss_cubemap_fetch(cm, 0, face, x + dx, y + dy, p);
                double l = ss_luma(p);
                ymax = l > ymax ? l : ymax;
            }
        cdf[i + 1] = cdf[i] + (ymax + floor_y) * omega[i % ((size_t)w * w)];
    }
    double total = cdf[n];
    for (size_t i = 1; i <= n; i++)
        cdf[i] /= total;
    cdf[n] = 1.0;
    free(omega);
    e->w = w;
    e->n = n;
    e->cdf = cdf;
    return SS_OK;
}

void rd_env_free(rd_env *e)
{
    free(e->cdf);
    e->cdf = NULL;
}

static double texel_density(const rd_env *e, size_t i, double s, double t)
{
    double p = e->cdf[i + 1] - e->cdf[i], cell = 2.0 / e->w, q = 1.0 + s * s + t * t;
    return p / (cell * cell) * q * sqrt(q);
}

void rd_env_sample(const rd_env *e, double u1, double u2, double u3, double dir[3], double *pdf)
{
    /* the first i with cdf[i + 1] > u1 */
    size_t lo = 0, hi = e->n - 1;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (e->cdf[mid + 1] > u1)
            hi = mid;
        else
            lo = mid + 1;
    }
    size_t ww = (size_t)e->w * (size_t)e->w;
    int face = (int)(lo / ww), y = (int)(lo % ww / (size_t)e->w), x = (int)(lo % (size_t)e->w);
    double s = 2.0 * (x + u2) / e->w - 1.0, t = 2.0 * (y + u3) / e->w - 1.0;
    ss_face_st_to_dir(face, s, t, dir);
    double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    for (int c = 0; c < 3; c++)
        dir[c] /= len;
    *pdf = texel_density(e, lo, s, t);
}

double rd_env_pdf(const rd_env *e, const double dir[3])
{
    double s, t;
    int face = ss_dir_to_face_st(dir, &s, &t);
    int x = (int)floor((s + 1.0) * 0.5 * e->w), y = (int)floor((t + 1.0) * 0.5 * e->w);
    x = x < 0 ? 0 : x >= e->w ? e->w - 1 : x;
    y = y < 0 ? 0 : y >= e->w ? e->w - 1 : y;
    size_t i = ((size_t)face * (size_t)e->w + (size_t)y) * (size_t)e->w + (size_t)x;
    return texel_density(e, i, s, t);
}
