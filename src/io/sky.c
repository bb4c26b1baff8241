/* The built-in procedural HDR sky: a sun disk of the real sun's size (0.533 degrees) at 30
 * degrees elevation with radiance 5e4, a soft glow around it, a blue sky whose horizon is
 * brighter than its zenith, and a dark ground below the horizon.
 *
 * The smooth part (sky, glow, ground) is integrated per texel with an n x n grid of
 * solid-angle-weighted sub-samples, n chosen so that the sub-sample spacing resolves the glow.
 * The sun is far smaller than a texel at moderate sizes, so it is not point-sampled: an
 * equal-solid-angle grid of points over the disk, each carrying L_sun * Omega_sun / count, is
 * splatted into the texels it falls in (divided by their exact solid angle). The sun's energy is
 * therefore exactly L_sun * Omega_sun at every face size. Everything is deterministic. */
#include <math.h>
#include <string.h>

#include "splitsum/io.h"
#include "splitsum/parallel.h"

#define SKY_SUN_RADIANCE 5.0e4
#define SKY_SUN_RADIUS_DEG 0.2665
#define SKY_SUN_ELEVATION_DEG 30.0
#define SKY_SUN_AZIMUTH_DEG 30.0 /* from +Z towards +X */
#define SKY_GLOW_SIGMA_DEG 1.5

typedef struct sky_job {
    ss_cubemap *out;
    int n;
    double sun[3];
} sky_job;

static void sun_dir(double d[3])
{
    double el = SKY_SUN_ELEVATION_DEG * M_PI / 180.0, az = SKY_SUN_AZIMUTH_DEG * M_PI / 180.0;
    d[0] = sin(az) * cos(el);
    d[1] = sin(el);
    d[2] = cos(az) * cos(el);
}

static double smoothstep(double e0, double e1, double x)
{
    double t = (x - e0) / (e1 - e0);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return t * t * (3 - 2 * t);
}

/* Radiance of everything except the sun disk, for a unit direction d. */
static void sky_smooth(const double d[3], const double sun[3], double rgb[3])
{
    static const double zenith[3] = {0.18, 0.36, 0.90};
    static const double horizon[3] = {0.95, 1.05, 1.25};
    static const double ground[3] = {0.09, 0.08, 0.07};
    static const double glow_col[3] = {1.0, 0.85, 0.6};
    double y = d[1];
    double up = y > 0 ? y : 0;
    double k = pow(up, 0.45); /* 0 at the horizon, 1 at the zenith */
    double cg = d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2];
    cg = cg > 1 ? 1 : cg < -1 ? -1 : cg;
    double g = acos(cg), sg = SKY_GLOW_SIGMA_DEG * M_PI / 180.0;
    double glow = 120.0 * exp(-0.5 * (g / sg) * (g / sg)) + 1.5 * exp(-g / (12.0 * M_PI / 180.0));
    /* A short soft horizon keeps the function continuous (no aliasing step). */
    double sky_w = smoothstep(-0.01, 0.01, y);
    for (int c = 0; c < 3; c++) {
        double s = horizon[c] + (zenith[c] - horizon[c]) * k + glow * glow_col[c];
        rgb[c] = sky_w * s + (1 - sky_w) * ground[c];
    }
}

static void sky_row(void *ctx, int index)
{
    const sky_job *j = ctx;
    int w = j->out->size, n = j->n;
    int face = index / w, y = index % w;
    for (int x = 0; x < w; x++) {
        double acc[3] = {0, 0, 0}, wsum = 0;
        for (int sy = 0; sy < n; sy++) {
            double t = 2.0 * (y + (sy + 0.5) / n) / w - 1.0;
            for (int sx = 0; sx < n; sx++) {
                double s = 2.0 * (x + (sx + 0.5) / n) / w - 1.0;
                double r2 = 1.0 + s * s + t * t, wt = 1.0 / (r2 * sqrt(r2)), d[3], rgb[3];
                ss_face_st_to_dir(face, s, t, d);
                double inv = 1.0 / sqrt(r2);
                d[0] *= inv;
                d[1] *= inv;
                d[2] *= inv;
                sky_smooth(d, j->sun, rgb);
                for (int c = 0; c < 3; c++)
                    acc[c] += wt * rgb[c];
                wsum += wt;
            }
        }
        float *o = ss_cubemap_texel(j->out, 0, face, x, y);
        for (int c = 0; c < 3; c++)
            o[c] = (float)(acc[c] / wsum);
        o[3] = 1.0f;
    }
}

/* Splats the sun disk: rings of equal solid angle (uniform in cos of the angle from the
 * axis) times equal sectors, each point at the centre of its cell. */
static void add_sun(ss_cubemap *cm, const double sun[3])
{
    static const double col[3] = {1.0, 0.94, 0.86};
    double r = SKY_SUN_RADIUS_DEG * M_PI / 180.0;
    double omega = 2.0 * M_PI * (1.0 - cos(r));
    int w = cm->size;
    double texel = 2.0 / w;
    int rings = (int)ceil(8.0 * r / texel);
    if (rings < 32)
        rings = 32;
    if (rings > 256)
        rings = 256;
    int sectors = 4 * rings;
    double e = SKY_SUN_RADIANCE * omega / ((double)rings * sectors);
    /* Tangent frame around the sun axis (the axis is never vertical here). */
    double t1[3] = {sun[2], 0.0, -sun[0]};
    double l1 = sqrt(t1[0] * t1[0] + t1[2] * t1[2]);
    t1[0] /= l1;
    t1[2] /= l1;
    double t2[3] = {sun[1] * t1[2] - sun[2] * t1[1], sun[2] * t1[0] - sun[0] * t1[2],
                    sun[0] * t1[1] - sun[1] * t1[0]};
    for (int i = 0; i < rings; i++) {
        double cg = 1.0 - (1.0 - cos(r)) * (i + 0.5) / rings, sgm = sqrt(1.0 - cg * cg);
        for (int k = 0; k < sectors; k++) {
            double ph = 2.0 * M_PI * (k + 0.5) / sectors, cp = cos(ph), sp = sin(ph);
            float d[3];
            for (int c = 0; c < 3; c++)
                d[c] = (float)(cg * sun[c] + sgm * (cp * t1[c] + sp * t2[c]));
            double u, v;
            int face = ss_dir_to_texel(d, w, &u, &v);
            int x = (int)u, y = (int)v;
            x = x < 0 ? 0 : x >= w ? w - 1 : x;
            y = y < 0 ? 0 : y >= w ? w - 1 : y;
            double add = e / ss_texel_solid_angle(x, y, w);
            float *o = ss_cubemap_texel(cm, 0, face, x, y);
            for (int c = 0; c < 3; c++)
                o[c] = (float)(o[c] + add * col[c]);
        }
    }
}

ss_status ss_builtin_sky(int face_size, ss_cubemap *out, ss_error *err)
{
    memset(out, 0, sizeof *out);
    if (face_size < 1 || face_size > 32768)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "sky: invalid face size %d", face_size);
    ss_status st = ss_cubemap_alloc(out, face_size, 0, err);
    if (st != SS_OK)
        return st;
    sky_job j;
    j.out = out;
    sun_dir(j.sun);
    /* Sub-sample spacing at most half the glow's sigma (at the face centre, the widest texel). */
    double texel = 2.0 / face_size, sg = SKY_GLOW_SIGMA_DEG * M_PI / 180.0;
    int n = (int)ceil(texel / (0.5 * sg));
    j.n = n < 2 ? 2 : n > 16 ? 16 : n;
    ss_parallel_for(NULL, 0, 6 * face_size, sky_row, &j);
    add_sun(out, j.sun);
    ss_cubemap_build_mips(out, 0);
    return SS_OK;
}
