/* Anti-aliased equirect -> cube resampling.
 *
 * Each cube texel is the solid-angle-weighted mean of the equirect over the texel's footprint.
 * Two parts, so that small suns keep their energy exactly:
 *  - the excess of the brightest pixels (luminance above 32 x the map's mean) is splatted: each
 *    such pixel is cut into m x m cells of exact solid angle and each cell's energy is added to
 *    the texel under it, divided by that texel's exact solid angle (energy kept to rounding);
 *  - the capped remainder is gathered: an n x n grid of sub-samples per texel, each a bilinear
 *    read (wrapping in u), weighted by ds dt / (1 + s^2 + t^2)^(3/2), the Jacobian of the face
 *    projection. n makes the sub-sample spacing at the face centre (where a texel spans the
 *    largest angle, 2 / W radians) at most half an equirect pixel, so every pixel under a texel
 *    is hit. Maps far finer than the cube are first halved exactly by area to bound the cost.
 * Measured (test_io_energy): the cube's mean matches the equirect's sin-theta-weighted mean
 * to 0.006 % on the real maps, a 0.5-3 degree sun to 0.001 %; gathering alone (spacing one
 * pixel) was off by up to 2.7 % for a 0.5 degree sun and 0.7 % on blender_sunrise.
 *
 * Mapping (io.h): azimuth phi = 2 pi (u - 1/2), polar angle theta = pi v,
 *     dir = (-sin(phi) sin(theta), cos(theta), cos(phi) sin(theta)),
 * so u = 0.5 -> +Z, u = 0.25 -> +X, u = 0.75 -> -X, v = 0 -> +Y.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/memory.h"
#include "io/formats.h"
#include "splitsum/io.h"
#include "splitsum/parallel.h"

#ifndef SS_EQ_SUB_PER_PIXEL
#define SS_EQ_SUB_PER_PIXEL 2
#endif
#define SS_EQ_MAX_SUB 64 /* caps the cost of tiny cubes from huge maps (then ~1/64 texel spacing) */


/* A bilinear read's horizontal part: the two columns and the weight of the second, for u in
 * [0, 1) (wraps). A side face's is the same for every row of a column (eq_job.col). */
typedef struct eq_cols {
    long x0, x1;
    double ax;
} eq_cols;

static eq_cols eq_columns(const ss_image *eq, double u)
{
    int w = eq->width;
    double fx = u * w - 0.5;
    double x0f = floor(fx);
    eq_cols c = {(long)x0f, 0, fx - x0f};
    c.x0 = c.x0 < 0 ? c.x0 + w : c.x0 >= w ? c.x0 - w : c.x0; /* u in [0, 1): x0 in [-1, w - 1] */
    c.x1 = c.x0 + 1 < w ? c.x0 + 1 : 0;
    return c;
}

typedef struct eq_job {
    const ss_image *eq;
    ss_cubemap *out;
    int n;
    double a;        /* the rotation (radians): azimuth phi -> phi + a */
    eq_cols *col;    /* per side face (+X -X +Z -Z) and sub-sample column: the read's columns */
    int mirror;      /* the sub-sample columns' s are exactly antisymmetric: s(c) = -s(cols - 1 - c) */
} eq_job;

/* Its vertical part, for v in [0, 1] (clamps): the two rows and the weight of the second. */
typedef struct eq_rows {
    const float *r0, *r1;
    double ay;
} eq_rows;

static eq_rows eq_rows_at(const ss_image *eq, double v)
{
    int w = eq->width, h = eq->height, ch = eq->channels;
    double fy = v * h - 0.5;
    double y0f = floor(fy);
    long y0 = (long)y0f, y1 = y0 + 1;
    y0 = y0 < 0 ? 0 : y0 > h - 1 ? h - 1 : y0;
    y1 = y1 < 0 ? 0 : y1 > h - 1 ? h - 1 : y1;
    eq_rows r = {eq->data + (size_t)y0 * (size_t)w * (size_t)ch, eq->data + (size_t)y1 * (size_t)w * (size_t)ch,
                 fy - y0f};
    return r;
}

/* acc += wt * the bilinear read at (c, r). */
static void eq_bilinear_add(const ss_image *eq, eq_cols c, eq_rows r, double wt, double acc[3])
{
    int ch = eq->channels;
    double ax = c.ax, ay = r.ay;
    const float *p00 = r.r0 + (size_t)c.x0 * ch, *p10 = r.r0 + (size_t)c.x1 * ch, *p01 = r.r1 + (size_t)c.x0 * ch,
                *p11 = r.r1 + (size_t)c.x1 * ch;
    double w00 = (1 - ax) * (1 - ay) * wt, w10 = ax * (1 - ay) * wt, w01 = (1 - ax) * ay * wt, w11 = ax * ay * wt;
    for (int k = 0; k < 3; k++) {
        int i = ch >= 3 ? k : 0;
        acc[k] += w00 * p00[i] + w10 * p10[i] + w01 * p01[i] + w11 * p11[i];
    }
}

/* Azimuth phi (+ the rotation) to u in [0, 1). */
static double eq_u(double phi)
{
    double u = 0.5 + phi / (2.0 * M_PI);
    u -= floor(u);
    return u < 1.0 ? u : 0.0;
}

/* Face coordinate (s or t, in [-1, 1]) of sub-sample k of n along texel i of a face of fs:
 * the one formula of the grid, so that its symmetry test and its samples agree bit for bit. */
static double eq_sub(int i, int k, int n, int fs)
{
    return 2.0 * (i + (k + 0.5) / n) / fs - 1.0;
}

/* atan2, odd in y by construction (y < 0: -atan2(-y, x)), so that a mirrored sample's azimuth
 * is exactly the negated one whatever the libm. */
static double atan2_odd(double y, double x)
{
    return y < 0.0 ? -atan2(-y, x) : atan2(y, x);
}

/* What one sub-sample (s, t) shares between the six faces: the Jacobian, the vertical part of
 * the side faces' read (dy = -t / |d| on each) and of +-Y's (dy = +-1 / |d|), and +-Y's
 * azimuths atan2(-s, +-t). A sample at -s has the same Jacobian and vertical parts and the
 * negated azimuths; one at -t the same Jacobian and +-Y parts, +-Y's azimuths swapped, and the
 * side faces' vertical part of dy = t / |d| (side_flip). */
typedef struct eq_sample {
    double wt, phi_py, phi_ny;
    eq_rows side, py, ny, side_flip;
} eq_sample;

static eq_sample eq_sample_at(const ss_image *eq, double s, double t, int flip)
{
    double r2 = 1.0 + s * s + t * t, r = sqrt(r2);
    double vs = acos(fmax(-1.0, fmin(1.0, -t / r))) / M_PI, vy = acos(1.0 / r) / M_PI;
    eq_sample q = {1.0 / (r2 * r), atan2_odd(-s, t), atan2_odd(-s, -t), eq_rows_at(eq, vs), eq_rows_at(eq, vy),
                   eq_rows_at(eq, 1.0 - vy), {0}};
    if (flip)
        q.side_flip = eq_rows_at(eq, acos(fmax(-1.0, fmin(1.0, t / r))) / M_PI);
    return q;
}

/* Adds one sample row of texel x to its six faces' sums. mirror: the samples are those of the
 * texel mirrored in s, read right to left with their azimuths negated; flip: those of the
 * texel mirrored in t. */
static void eq_add_row(const eq_job *j, int x, const eq_sample *q, int mirror, int flip, double acc[6][3], double *wsum)
{
    static const int side[4] = {SS_FACE_PX, SS_FACE_NX, SS_FACE_PZ, SS_FACE_NZ};
    int n = j->n, cols = j->out->size * n;
    double sg = mirror ? -1.0 : 1.0;
    for (int sx = 0; sx < n; sx++) {
        const eq_sample *p = &q[mirror ? n - 1 - sx : sx];
        int col = x * n + sx;
        eq_rows rs = flip ? p->side_flip : p->side;
        double phi_py = flip ? p->phi_ny : p->phi_py, phi_ny = flip ? p->phi_py : p->phi_ny;
        for (int k = 0; k < 4; k++)
            eq_bilinear_add(j->eq, j->col[k * cols + col], rs, p->wt, acc[side[k]]);
        eq_bilinear_add(j->eq, eq_columns(j->eq, eq_u(sg * phi_py + j->a)), p->py, p->wt, acc[SS_FACE_PY]);
        eq_bilinear_add(j->eq, eq_columns(j->eq, eq_u(sg * phi_ny + j->a)), p->ny, p->wt, acc[SS_FACE_NY]);
        *wsum += p->wt;
    }
}

static void eq_store(const eq_job *j, int x, int y, double acc[6][3], double wsum)
{
    for (int f = 0; f < 6; f++) {
        float *o = ss_cubemap_texel(j->out, 0, f, x, y);
        o[0] = (float)(acc[f][0] / wsum);
        o[1] = (float)(acc[f][1] / wsum);
        o[2] = (float)(acc[f][2] / wsum);
        o[3] = 1.0f;
    }
}

#define EQ_PAIR_MAX_SUB 8 /* row pairs keep a texel's n x n samples on the stack */

/* Row y of all six faces (with the mirror, rows y and fs - 1 - y). The faces share their
 * sub-sample grid (s, t), so what depends only on it is computed once per sample for all of
 * them (eq_sample); a side face's azimuth, so the horizontal part of its read, depends on s
 * alone (eq_job.col). Where the grid is exactly symmetric (eq_job.mirror: power-of-two sizes),
 * texels fs - 1 - x and, for n <= EQ_PAIR_MAX_SUB, rows fs - 1 - y reuse texel (x, y)'s samples,
 * each texel in its own order, so the sums are the same bits. Azimuth of dir d:
 * atan2(-d_x, d_z) (io.h's mapping); a rotation by a adds a. */
static void eq_row(void *ctx, int job)
{
    const eq_job *j = ctx;
    int fs = j->out->size, n = j->n, rows = j->mirror && n <= EQ_PAIR_MAX_SUB;
    int y = job, ym = fs - 1 - y, ypair = rows && ym != y;
    eq_sample q[SS_EQ_MAX_SUB > EQ_PAIR_MAX_SUB * EQ_PAIR_MAX_SUB ? SS_EQ_MAX_SUB : EQ_PAIR_MAX_SUB * EQ_PAIR_MAX_SUB];
    for (int x = 0; x < (j->mirror ? (fs + 1) / 2 : fs); x++) {
        int xm = fs - 1 - x, pair = j->mirror && xm != x;
        double acc[4][6][3] = {{{0}}}, wsum[4] = {0, 0, 0, 0};
        for (int sy = 0; sy < n; sy++) {
            eq_sample *qr = q + (rows ? sy * n : 0);
            double t = eq_sub(y, sy, n, fs);
            for (int sx = 0; sx < n; sx++)
                qr[sx] = eq_sample_at(j->eq, eq_sub(x, sx, n, fs), t, ypair);
            eq_add_row(j, x, qr, 0, 0, acc[0], &wsum[0]);
            if (pair)
                eq_add_row(j, xm, qr, 1, 0, acc[1], &wsum[1]);
        }
        for (int sy = 0; ypair && sy < n; sy++) { /* row ym's sample row sy is row y's n - 1 - sy, flipped */
            const eq_sample *qr = q + (n - 1 - sy) * n;
            eq_add_row(j, x, qr, 0, 1, acc[2], &wsum[2]);
            if (pair)
                eq_add_row(j, xm, qr, 1, 1, acc[3], &wsum[3]);
        }
        eq_store(j, x, y, acc[0], wsum[0]);
        if (pair)
            eq_store(j, xm, y, acc[1], wsum[1]);
        if (ypair) {
            eq_store(j, x, ym, acc[2], wsum[2]);
            if (pair)
                eq_store(j, xm, ym, acc[3], wsum[3]);
        }
    }
}

/* Halves an equirect (even sizes only), each output pixel the solid-angle-weighted mean of its
 * 2 x 2 children (row weights cos(theta0) - cos(theta1)), so the integral is kept exactly. */
static ss_status halve(const ss_image *in, ss_image *out, ss_error *err)
{
    int w = in->width / 2, h = in->height / 2, ch = in->channels;
    ss_status st = ss_image_alloc(out, w, h, ch, err);
    if (st != SS_OK)
        return st;
    for (int y = 0; y < h; y++) {
        double w0 = cos(M_PI * (2 * y) / in->height) - cos(M_PI * (2 * y + 1) / in->height);
        double w1 = cos(M_PI * (2 * y + 1) / in->height) - cos(M_PI * (2 * y + 2) / in->height);
        double inv = 1.0 / (2.0 * (w0 + w1));
        const float *r0 = in->data + (size_t)(2 * y) * (size_t)in->width * (size_t)ch;
        const float *r1 = r0 + (size_t)in->width * (size_t)ch;
        float *o = out->data + (size_t)y * (size_t)w * (size_t)ch;
        for (int x = 0; x < w; x++)
            for (int c = 0; c < ch; c++) {
                size_t a = (size_t)(2 * x) * (size_t)ch + (size_t)c, b = a + (size_t)ch;
                o[(size_t)x * (size_t)ch + (size_t)c] =
                    (float)((w0 * ((double)r0[a] + r0[b]) + w1 * ((double)r1[a] + r1[b])) * inv);
            }
    }
    return SS_OK;
}

/* Splits off the excess of the brightest pixels (luminance above `thr`) into `bright` and
 * leaves the capped remainder in `base` (a copy). Returns the number of bright pixels. */
static size_t split_bright(const ss_image *eq, double thr, ss_image *base, float *bright)
{
    size_t n = (size_t)eq->width * (size_t)eq->height, count = 0;
    int ch = eq->channels;
    for (size_t i = 0; i < n; i++) {
        float *b = base->data + i * (size_t)ch, *x = bright + i * 3;
        double rgb[3];
        for (int c = 0; c < 3; c++)
            rgb[c] = b[ch >= 3 ? c : 0];
        double y = 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
        x[0] = x[1] = x[2] = 0.0f;
        if (y > thr) {
            double keep = thr / y;
            for (int c = 0; c < 3; c++)
                x[c] = (float)(rgb[c] * (1.0 - keep));
            for (int c = 0; c < (ch >= 3 ? 3 : 1); c++)
                b[c] = (float)(b[c] * keep);
            count++;
        }
    }
    return count;
}

/* Adds the bright excess to level 0 exactly: each pixel is cut into m x m cells of exact solid
 * angle, and each cell's energy goes to the texel under its centre (divided by the texel's
 * solid angle), so the total energy of the excess is kept to rounding. Serial, fixed order. */
static void splat_bright(const ss_image *eq, const float *bright, ss_cubemap *out, double cr, double sr, int m)
{
    int W = eq->width, H = eq->height, fs = out->size;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const float *e = bright + ((size_t)y * (size_t)W + (size_t)x) * 3;
            if (e[0] == 0.0f && e[1] == 0.0f && e[2] == 0.0f)
                continue;
            for (int sy = 0; sy < m; sy++) {
                double v0 = (y + (double)sy / m) / H, v1 = (y + (sy + 1.0) / m) / H;
                double om = (cos(M_PI * v0) - cos(M_PI * v1)) * 2.0 * M_PI / ((double)W * m);
                double th = M_PI * 0.5 * (v0 + v1);
                for (int sx = 0; sx < m; sx++) {
                    double u = (x + (sx + 0.5) / m) / W, ph = 2.0 * M_PI * (u - 0.5);
                    double ex = -sin(ph) * sin(th), ey = cos(th), ez = cos(ph) * sin(th);
                    float d[3] = {(float)(ex * cr + ez * sr), (float)ey, (float)(-ex * sr + ez * cr)};
                    double tu, tv;
                    int face = ss_dir_to_texel(d, fs, &tu, &tv);
                    int tx = (int)tu, ty = (int)tv;
                    tx = tx < 0 ? 0 : tx >= fs ? fs - 1 : tx;
                    ty = ty < 0 ? 0 : ty >= fs ? fs - 1 : ty;
                    double k = om / ss_texel_solid_angle(tx, ty, fs);
                    float *o = ss_cubemap_texel(out, 0, face, tx, ty);
                    for (int c = 0; c < 3; c++)
                        o[c] = (float)(o[c] + k * e[c]);
                }
            }
        }
}

ss_status ss_equirect_to_cube(const ss_image *eq, int face_size, double rotate_deg, ss_cubemap *out,
                              ss_error *err)
{
    return ss_equirect_to_cube_levels(eq, face_size, rotate_deg, 0, out, err);
}

ss_status ss_equirect_to_cube_levels(const ss_image *eq, int face_size, double rotate_deg, int levels, ss_cubemap *out,
                                     ss_error *err)
{
    memset(out, 0, sizeof *out);
    if (!eq || !eq->data || eq->width < 1 || eq->height < 1 || eq->channels < 1 || eq->channels > 4)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "equirect: invalid source image");
    if (face_size < 1)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "equirect: invalid face size %d", face_size);
    if (!isfinite(rotate_deg))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "equirect: rotation is not a finite number");
    double texel = 2.0 / face_size;
    ss_status st;
    /* The bright excess (above 32 x the mean luminance: suns, lamps) is splatted exactly; the
     * capped rest is gathered. */
    ss_image base;
    if ((st = ss_image_alloc(&base, eq->width, eq->height, eq->channels, err)) != SS_OK)
        return st;
    size_t npx = (size_t)eq->width * (size_t)eq->height;
    memcpy(base.data, eq->data, npx * (size_t)eq->channels * sizeof(float));
    float *bright = ss_alloc_large(npx * 3 * sizeof(float));
    if (!bright) {
        ss_image_free(&base);
        return ss_error_set(err, SS_ERR_NOMEM, "equirect: cannot allocate %zu pixels", npx);
    }
    double mean = 0, wsum = 0;
    for (int y = 0; y < eq->height; y++) {
        double wy = cos(M_PI * y / eq->height) - cos(M_PI * (y + 1) / eq->height), row = 0;
        for (int x = 0; x < eq->width; x++) {
            const float *p = eq->data + ((size_t)y * (size_t)eq->width + (size_t)x) * (size_t)eq->channels;
            row += eq->channels >= 3 ? 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2] : p[0];
        }
        mean += wy * row;
        wsum += wy * eq->width;
    }
    mean /= wsum;
    size_t nbright = mean > 0 ? split_bright(eq, 32.0 * mean, &base, bright) : 0;

    /* Far more equirect pixels than cube texels: halve the map first (exactly, by area), as
     * long as a pixel stays at most a quarter texel wide; the sub-sample count stays bounded. */
    ss_image cur = base, tmp;
    int owned = 1;
    while (cur.width % 2 == 0 && cur.height % 2 == 0 && cur.height >= 2 &&
           2.0 * fmin(2.0 * M_PI / cur.width, M_PI / cur.height) <= 0.25 * texel) {
        if ((st = halve(&cur, &tmp, err)) != SS_OK) {
            if (owned)
                ss_image_free(&cur);
            free(bright);
            return st;
        }
        if (owned)
            ss_image_free(&cur);
        cur = tmp;
        owned = 1;
    }
    st = ss_cubemap_alloc(out, face_size, levels, err);
    if (st != SS_OK) {
        if (owned)
            ss_image_free(&cur);
        free(bright);
        return st;
    }
    double pixel = fmin(2.0 * M_PI / cur.width, M_PI / cur.height);
    double nn = ceil(SS_EQ_SUB_PER_PIXEL * texel / pixel);
    int n = nn < 2 ? 2 : nn > SS_EQ_MAX_SUB ? SS_EQ_MAX_SUB : (int)nn;
    double a = fmod(rotate_deg, 360.0) * M_PI / 180.0;
    size_t cols = (size_t)face_size * (size_t)n;
    eq_cols *col = malloc(4 * cols * sizeof *col);
    if (!col) {
        if (owned)
            ss_image_free(&cur);
        free(bright);
        ss_cubemap_free(out);
        return ss_error_set(err, SS_ERR_NOMEM, "equirect: cannot allocate %zu columns", cols);
    }
    /* Side faces' azimuths, atan2(-d_x, d_z): +X d = (1, -t, -s), -X (-1, -t, s), +Z (s, -t, 1),
     * -Z (-s, -t, -1) (cubemap.h). The grid mirrors exactly when s(c) = -s(cols - 1 - c) for
     * every column. */
    int mirror = 1;
    for (size_t c = 0; c < cols; c++) {
        size_t m = cols - 1 - c;
        double sc = eq_sub((int)(c / (size_t)n), (int)(c % (size_t)n), n, face_size);
        mirror &= sc == -eq_sub((int)(m / (size_t)n), (int)(m % (size_t)n), n, face_size);
        col[c] = eq_columns(&cur, eq_u(atan2(-1.0, -sc) + a));
        col[cols + c] = eq_columns(&cur, eq_u(atan2(1.0, sc) + a));
        col[2 * cols + c] = eq_columns(&cur, eq_u(atan2(-sc, 1.0) + a));
        col[3 * cols + c] = eq_columns(&cur, eq_u(atan2(sc, -1.0) + a));
    }
    eq_job j = {&cur, out, n, a, col, mirror};
    ss_parallel_for(NULL, 0, mirror && n <= EQ_PAIR_MAX_SUB ? (face_size + 1) / 2 : face_size, eq_row, &j);
    free(col);
    if (owned)
        ss_image_free(&cur);
    if (nbright > 0) {
        /* Cells of at most an eighth of the smallest texel (a corner texel spans ~1/3 of the
         * centre one): every texel under a bright pixel gets its share. */
        double px = fmax(2.0 * M_PI / eq->width, M_PI / eq->height);
        int m = (int)ceil(24.0 * px / texel);
        m = m < 4 ? 4 : m > 32 ? 32 : m;
        splat_bright(eq, bright, out, cos(a), sin(a), m);
    }
    free(bright);
    ss_cubemap_build_mips(out, 0);
    return SS_OK;
}
