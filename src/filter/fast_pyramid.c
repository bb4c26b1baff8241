/* The fast filter's source pyramid (fast_pyramid.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fast_pyramid.h"
#include "core/memory.h"

enum { PR, PG, PB, PY, M1X, M1Y, M1Z, M2XX, M2YY, M2ZZ, M2XY, M2XZ, M2YZ, PYR_RUN };
enum { OX, OY, OZ, DX, DY, DZ, MO, PYR_GEO };
enum { UX, UY, UZ, GXX, GYY, GZZ, GXY, GXZ, GYZ, PYR_LEV0 };
enum { RR, RG, RB, RY, PYR_ROW }; /* a row buffer: flux R G B and Y of one level-0 row */

/* The components of a symmetric tensor in the order xx, yy, zz, xy, xz, yz. */
static const int ia[6] = {0, 1, 2, 0, 0, 1}, ib[6] = {0, 1, 2, 1, 2, 2};
static const int pair[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};

/* Cache-line aligned: a 32-byte record then never straddles two lines (with malloc's 16-byte
 * alignment half the records did, depending on the heap: 10-20 % of the gather's time). */
static void *alloc_lines(size_t bytes)
{
    return ss_alloc_large(bytes);
}

static size_t parent_index(const ss_fast_pyramid *p, int lvl, int face, int x, int y)
{
    int w = ss_level_size(p->w0, lvl + 1);
    return ss_fast_pyramid_index(p->off, lvl + 1, w, face, x / 2, y / 2);
}

ss_status ss_fast_pyramid_alloc(ss_fast_pyramid *p, int w0, int levels, const signed char rot[6][3][3],
                                ss_error *err)
{
    memset(p, 0, sizeof *p);
    p->w0 = w0;
    p->levels = levels;
    /* Face f's texel (x, y) is face 0's rotated by the signed permutation M_f: its moments are
     * face 0's with components permuted and signs flipped, u_f[a] = s_a u_0[pi(a)] and
     * G_f[a][b] = s_a s_b G_0[pi(a)][pi(b)]. */
    for (int f = 0; f < 6; f++) {
        int pi[3] = {0, 1, 2}, sg[3] = {1, 1, 1};
        for (int a = 0; a < 3; a++)
            for (int c = 0; c < 3; c++)
                if (rot[f][a][c])
                    pi[a] = c, sg[a] = rot[f][a][c];
        for (int a = 0; a < 3; a++)
            p->src9[f][a] = (signed char)(UX + pi[a]), p->sgn9[f][a] = (float)sg[a];
        for (int q = 0; q < 6; q++) {
            p->src9[f][3 + q] = (signed char)(GXX + pair[pi[ia[q]]][pi[ib[q]]]);
            p->sgn9[f][3 + q] = (float)(sg[ia[q]] * sg[ib[q]]);
        }
    }
    for (int l = 0; l < p->levels; l++) {
        size_t w = (size_t)ss_level_size(w0, l);
        p->off[l + 1] = p->off[l] + 6 * w * w;
        if (!(p->om[l] = malloc(w * w * sizeof(float))))
            goto nomem;
    }
    size_t n0 = p->off[1], nu = p->off[p->levels] - n0, nu1 = nu ? nu : 1;
    p->nu = nu;
    size_t nf = (size_t)p->w0 * p->w0;
    p->lev0 = ss_alloc_large(nf * PYR_LEV0 * sizeof(float));
    p->rows = ss_alloc_large((size_t)6 * 2 * PYR_ROW * p->w0 * sizeof(float));
    p->run = ss_alloc_large(nu1 * PYR_RUN * sizeof(float));
    p->geo = ss_alloc_large(nu1 * PYR_GEO * sizeof(float));
    p->gpyr = alloc_lines(nu1 * SS_FAST_GNODE * sizeof(uint32_t));
    if (!p->lev0 || !p->rows || !p->run || !p->geo || !p->gpyr)
        goto nomem;
    p->bytes = (nf * PYR_LEV0 + (size_t)12 * PYR_ROW * p->w0 + nu * (PYR_RUN + PYR_GEO + SS_FAST_GNODE)) *
               sizeof(float);
    p->ngeo = nu * PYR_GEO;
    p->nlev0 = nf * PYR_LEV0;
    return SS_OK;
nomem:
    ss_fast_pyramid_free(p);
    return ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the pyramid");
}

void ss_fast_pyramid_geometry(ss_fast_pyramid *p, const ss_tree *t)
{
    size_t n0 = p->off[1], nu = p->nu, nf = (size_t)p->w0 * p->w0;
    for (int l = 0; l < p->levels; l++)
        memcpy(p->om[l], t->lv[l].om, (size_t)t->lv[l].w * t->lv[l].w * sizeof(float));
    for (int l = 1; l < p->levels; l++) {
        const ss_tree_level *L = &t->lv[l], *U = l + 1 < p->levels ? &t->lv[l + 1] : NULL;
        for (int f = 0; f < 6; f++)
            for (int y = 0; y < L->w; y++)
                for (int x = 0; x < L->w; x++) {
                    size_t i = ((size_t)f * L->w + y) * L->w + x, g = p->off[l] + i - n0;
                    size_t u = U ? ((size_t)f * U->w + y / 2) * U->w + x / 2 : 0;
                    p->geo[OX * nu + g] = L->ox[i], p->geo[OY * nu + g] = L->oy[i], p->geo[OZ * nu + g] = L->oz[i];
                    p->geo[DX * nu + g] = U ? L->ox[i] - U->ox[u] : 0.0f;
                    p->geo[DY * nu + g] = U ? L->oy[i] - U->oy[u] : 0.0f;
                    p->geo[DZ * nu + g] = U ? L->oz[i] - U->oz[u] : 0.0f;
                    p->geo[MO * nu + g] = L->mo[i];
                }
    }
    /* Face 0 only: the other faces' are rotations of it (above). */
    const ss_tree_level *L = &t->lv[0];
    for (int y = 0; y < L->w; y++)
        for (int x = 0; x < L->w; x++) {
            size_t i = (size_t)y * L->w + x;
            double o[3] = {L->ox[i], L->oy[i], L->oz[i]}, tt[6], h = 0.5 * L->mo[i], dd[3] = {0, 0, 0};
            ss_texel_second_moment(0, x, y, L->w, o, tt);
            if (p->levels > 1) {
                size_t q = parent_index(p, 0, 0, x, y) - n0;
                for (int c = 0; c < 3; c++)
                    dd[c] = o[c] - p->geo[(OX + c) * nu + q];
            }
            /* Moments of a unit flux about the parent's o: u = D - (m/2) o (E[l] = (1 - m/2) o),
             * G = T0 - (m/2)(D o^T + o D^T) + D D^T. */
            for (int c = 0; c < 3; c++)
                p->lev0[(UX + c) * nf + i] = (float)(dd[c] - h * o[c]);
            for (int c = 0; c < 6; c++) {
                int a = ia[c], b = ib[c];
                p->lev0[(GXX + c) * nf + i] = (float)(tt[c] - h * (dd[a] * o[b] + o[a] * dd[b]) + dd[a] * dd[b]);
            }
        }
}

ss_status ss_fast_pyramid_init(ss_fast_pyramid *p, const ss_tree *t, const signed char rot[6][3][3], ss_error *err)
{
    ss_status st = ss_fast_pyramid_alloc(p, t->lv[0].w, t->levels, rot, err);
    if (st == SS_OK)
        ss_fast_pyramid_geometry(p, t);
    return st;
}

void ss_fast_pyramid_free(ss_fast_pyramid *p)
{
    for (int l = 0; l < SS_MAX_LEVELS; l++)
        free(p->om[l]);
    free(p->lev0);
    free(p->rows);
    free(p->run);
    free(p->geo);
    free(p->gpyr);
    memset(p, 0, sizeof *p);
}

typedef float v8f __attribute__((vector_size(32)));
typedef int v8i __attribute__((vector_size(32)));

static inline v8f vsqrt(v8f x)
{
    v8f r;
    for (int i = 0; i < 8; i++)
        r[i] = sqrtf(x[i]); /* one vsqrtps with -fno-math-errno */
    return r;
}
static inline v8f sel(v8i m, v8f a, v8f b) { return (v8f)((m & (v8i)a) | (~m & (v8i)b)); }
static inline v8f vabs(v8f x) { return (v8f)((v8i)x & 0x7fffffff); }
/* Lanes 0 .. n-1 from p (n <= 8; the rest repeat lane 0, so they stay finite and unused). */
static inline v8f ldn(const float *p, int n)
{
    v8f v;
    if (n == 8) {
        memcpy(&v, p, sizeof v);
        return v;
    }
    for (int i = 0; i < 8; i++)
        v[i] = p[i < n ? i : 0];
    return v;
}
/* bfloat16 bits, rounded to nearest even (ss_bf16 on 8 lanes). */
static inline v8i bf16(v8f x)
{
    v8i b = (v8i)x;
    return (v8i)(((__typeof__(b))((unsigned __attribute__((vector_size(32))))b + 0x7FFFu +
                                   (((unsigned __attribute__((vector_size(32))))b >> 16) & 1u))) >>
                 16) & 0xFFFF;
}

/* Nodes g .. g + n - 1 (n <= 8): c, m and T from their moments, then their gather records, on 8 lanes.
 *
 * T's traceless tangent part becomes the vector a of the record (fast_table.h): in a tangent
 * basis e1, e2 at c the part is [[alpha, beta], [beta, -alpha]], alpha = (T11 - T22) / 2,
 * beta = T12, with eigenvalue lambda = |(alpha, beta)| along (alpha + lambda, beta) (or the same
 * axis as (beta, lambda - alpha) when alpha < 0), so a = that vector / sqrt(2 (lambda + |alpha|)).
 * e1 = c x the axis of c's smallest component, normalised; e2 = c x e1. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline void finish8(ss_fast_pyramid *p, size_t g, int n)
{
    const size_t nu = p->nu;
    const float *r = p->run + g, *geo = p->geo + g;
    const v8f one = {1, 1, 1, 1, 1, 1, 1, 1}, zero = {0, 0, 0, 0, 0, 0, 0, 0};
    v8f y = ldn(r + PY * nu, n), o[3] = {ldn(geo + OX * nu, n), ldn(geo + OY * nu, n), ldn(geo + OZ * nu, n)};
    v8f mo = ldn(geo + MO * nu, n);
    v8i lit = y > zero;
    v8f inv = sel(lit, one / sel(lit, y, one), zero);
    v8f v[3] = {ldn(r + M1X * nu, n) * inv, ldn(r + M1Y * nu, n) * inv, ldn(r + M1Z * nu, n) * inv};
    /* |o + v| = sqrt(1 + s), 1 - |o + v| = -s / (1 + |o + v|): no cancellation in d = c - o. */
    v8f s = 2.0f * (o[0] * v[0] + o[1] * v[1] + o[2] * v[2]) + v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    v8f nn = vsqrt(one + s), k = s / (one + nn), d[3], c[3], t[6];
    for (int q = 0; q < 3; q++) {
        d[q] = (v[q] - o[q] * k) / nn;
        c[q] = o[q] + d[q];
    }
    v8f h = 0.5f * mo;
    v8f iso[6] = {h * (one - o[0] * o[0]), h * (one - o[1] * o[1]), h * (one - o[2] * o[2]),
                  -h * o[0] * o[1],        -h * o[0] * o[2],        -h * o[1] * o[2]};
    for (int q = 0; q < 6; q++) {
        int a = ia[q], b = ib[q];
        t[q] = sel(lit, ldn(r + (M2XX + q) * nu, n) * inv - v[a] * d[b] - d[a] * v[b] + d[a] * d[b], iso[q]);
    }
    v8f m = t[0] + t[1] + t[2];
    m = sel(lit, sel(m > zero, m, zero), mo);

    v8f ax = vabs(c[0]), ay = vabs(c[1]), az = vabs(c[2]);
    v8i sx = (ax <= ay) & (ax <= az), sy = ~sx & (ay <= az);
    v8f ux = sel(sx, one, zero), uy = sel(sy, one, zero), uz = one - ux - uy;
    v8f e1[3] = {c[1] * uz - c[2] * uy, c[2] * ux - c[0] * uz, c[0] * uy - c[1] * ux}, e2[3];
    v8f n1 = one / vsqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    e1[0] *= n1, e1[1] *= n1, e1[2] *= n1;
    e2[0] = c[1] * e1[2] - c[2] * e1[1], e2[1] = c[2] * e1[0] - c[0] * e1[2], e2[2] = c[0] * e1[1] - c[1] * e1[0];
    v8f t1[3] = {t[0] * e1[0] + t[3] * e1[1] + t[4] * e1[2], t[3] * e1[0] + t[1] * e1[1] + t[5] * e1[2],
                 t[4] * e1[0] + t[5] * e1[1] + t[2] * e1[2]};
    v8f t2[3] = {t[0] * e2[0] + t[3] * e2[1] + t[4] * e2[2], t[3] * e2[0] + t[1] * e2[1] + t[5] * e2[2],
                 t[4] * e2[0] + t[5] * e2[1] + t[2] * e2[2]};
    v8f q11 = e1[0] * t1[0] + e1[1] * t1[1] + e1[2] * t1[2], q22 = e2[0] * t2[0] + e2[1] * t2[1] + e2[2] * t2[2];
    v8f alpha = 0.5f * (q11 - q22);
    v8f beta = e1[0] * t2[0] + e1[1] * t2[1] + e1[2] * t2[2];
    v8f lambda = vsqrt(alpha * alpha + beta * beta), den = 2.0f * (lambda + vabs(alpha));
    v8i pos = den > zero;
    v8f sc = sel(pos, one / vsqrt(sel(pos, den, one)), zero);
    v8i up = alpha >= zero;
    v8f p1 = sel(up, alpha + lambda, beta), p2 = sel(up, beta, lambda - alpha);
    v8f a[3] = {sc * (p1 * e1[0] + p2 * e2[0]), sc * (p1 * e1[1] + p2 * e2[1]), sc * (p1 * e1[2] + p2 * e2[2])};
    v8i w6 = bf16(m) << 16 | bf16(a[0]), w7 = bf16(a[1]) << 16 | bf16(a[2]);
    v8f rr = ldn(r + PR * nu, n), rg = ldn(r + PG * nu, n), rb = ldn(r + PB * nu, n);
    uint32_t *gr = p->gpyr + SS_FAST_GNODE * g;
    for (int i = 0; i < n; i++, gr += SS_FAST_GNODE) {
        float f6[6] = {rr[i], rg[i], rb[i], c[0][i], c[1][i], c[2][i]};
        memcpy(gr, f6, sizeof f6);
        gr[6] = (uint32_t)w6[i], gr[7] = (uint32_t)w7[i];
    }
}

/* Compiled for AVX2 and for the baseline, picked at load time (as fast_gather.c). */
#if defined(__x86_64__) && defined(__GNUC__) && defined(__ELF__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
static void finish_row(ss_fast_pyramid *p, size_t g0, size_t n)
{
    for (size_t j = 0; j < n; j += 8)
        finish8(p, g0 + j, n - j < 8 ? (int)(n - j) : 8);
}

/* Parent x of a row from child rows a (even) and b (odd): the four children are a[2x], a[2x + 1],
 * b[2x], b[2x + 1]. Each loop is one field, so it vectorises. */
static inline void sum4(float *restrict o, const float *restrict a, const float *restrict b, int w)
{
    for (int x = 0; x < w; x++)
        o[x] = (a[2 * x] + a[2 * x + 1]) + (b[2 * x] + b[2 * x + 1]);
}
static inline void add_dot4(float *restrict o, const float *restrict ya, const float *restrict yb,
                             const float *restrict ua, const float *restrict ub, float sign, int w)
{
    for (int x = 0; x < w; x++)
        o[x] += sign * ((ya[2 * x] * ua[2 * x] + ya[2 * x + 1] * ua[2 * x + 1]) +
                        (yb[2 * x] * ub[2 * x] + yb[2 * x + 1] * ub[2 * x + 1]));
}
static inline void add_tri4(float *restrict o, const float *restrict ya, const float *restrict yb,
                            const float *restrict ua, const float *restrict ub, const float *restrict va,
                            const float *restrict vb, int w)
{
    for (int x = 0; x < w; x++)
        o[x] += (ya[2 * x] * ua[2 * x] * va[2 * x] + ya[2 * x + 1] * ua[2 * x + 1] * va[2 * x + 1]) +
                (yb[2 * x] * ub[2 * x] * vb[2 * x] + yb[2 * x + 1] * ub[2 * x + 1] * vb[2 * x + 1]);
}

/* Row y of level 1 of one face from the level-0 rows 2y (ra) and 2y + 1 (rb), then its records:
 * the flux sums, and the moments from face 0's tabulated unit-flux moments, rotated. */
#if defined(__x86_64__) && defined(__GNUC__) && defined(__ELF__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
static void merge_row1(ss_fast_pyramid *p, int face, int y, const float *ra, const float *rb)
{
    const size_t nu = p->nu, nf = (size_t)p->w0 * p->w0;
    int w = ss_level_size(p->w0, 1), cw = 2 * w;
    size_t ca = (size_t)2 * y * cw, cb = ca + (size_t)cw;
    size_t g = ss_fast_pyramid_index(p->off, 1, w, face, 0, y) - p->off[1];
    float *r = p->run;
    for (int q = 0; q < 4; q++)
        sum4(r + (PR + q) * nu + g, ra + q * cw, rb + q * cw, w);
    const float *ya = ra + RY * cw, *yb = rb + RY * cw;
    for (int q = 0; q < 9; q++) {
        float *o = r + (M1X + q) * nu + g;
        const float *u = p->lev0 + p->src9[face][q] * nf;
        memset(o, 0, (size_t)w * sizeof *o);
        add_dot4(o, ya, yb, u + ca, u + cb, p->sgn9[face][q], w);
    }
    finish_row(p, g, (size_t)w);
}

/* Row y of level l >= 2 of one face from level l - 1 (fast_pyramid.h's sums), then its records. */
#if defined(__x86_64__) && defined(__GNUC__) && defined(__ELF__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
static void merge_row(ss_fast_pyramid *p, int l, int face, int y)
{
    const size_t n0 = p->off[1], nu = p->nu;
    int w = ss_level_size(p->w0, l), cw = 2 * w;
    size_t ca = ss_fast_pyramid_index(p->off, l - 1, cw, face, 0, 2 * y), cb = ca + (size_t)cw;
    size_t g = ss_fast_pyramid_index(p->off, l, w, face, 0, y) - n0;
    float *r = p->run;
    ca -= n0, cb -= n0;
    for (int q = 0; q < PYR_RUN; q++)
        sum4(r + q * nu + g, r + q * nu + ca, r + q * nu + cb, w);
    const float *ya = r + PY * nu + ca, *yb = r + PY * nu + cb;
    const float *dd[3] = {p->geo + DX * nu, p->geo + DY * nu, p->geo + DZ * nu};
    const float *m1[3] = {r + M1X * nu, r + M1Y * nu, r + M1Z * nu};
    for (int q = 0; q < 3; q++)
        add_dot4(r + (M1X + q) * nu + g, ya, yb, dd[q] + ca, dd[q] + cb, 1.0f, w);
    for (int q = 0; q < 6; q++) {
        int a = ia[q], b = ib[q];
        float *o = r + (M2XX + q) * nu + g;
        add_dot4(o, dd[a] + ca, dd[a] + cb, m1[b] + ca, m1[b] + cb, 1.0f, w);
        add_dot4(o, m1[a] + ca, m1[a] + cb, dd[b] + ca, dd[b] + cb, 1.0f, w);
        add_tri4(o, ya, yb, dd[a] + ca, dd[a] + cb, dd[b] + ca, dd[b] + cb, w);
    }
    finish_row(p, g, (size_t)w);
}

/* Level-0 row y of one face (s: the face's texels) as PYR_ROW rows of w0 floats: flux R G B and
 * luminous flux. The arrays never overlap (restrict: the loop vectorises). */
#if defined(__x86_64__) && defined(__GNUC__) && defined(__ELF__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
static void flux_row(const ss_fast_pyramid *p, const float *s, int y, float *row)
{
    const int w0 = p->w0;
    const float *restrict om = p->om[0] + (size_t)y * w0, *restrict in = s + (size_t)y * w0 * 4;
    float *restrict fr = row + RR * w0, *restrict fg = row + RG * w0, *restrict fb = row + RB * w0;
    float *restrict fy = row + RY * w0;
    for (int x = 0; x < w0; x++) {
        float a = om[x], r = in[4 * x], g = in[4 * x + 1], b = in[4 * x + 2];
        fr[x] = r * a, fg[x] = g * a, fb[x] = b * a, fy[x] = (0.2126f * r + 0.7152f * g + 0.0722f * b) * a;
    }
}

void ss_fast_pyramid_face(ss_fast_pyramid *p, const ss_cubemap *src, int face)
{
    const int w0 = p->w0;
    const float *s = ss_cubemap_face(src, 0, face);
    if (p->levels < 2)
        return; /* level 0 is the source itself (the gathers read it) */
    /* Level 0 two rows at a time, each pair merged into its level-1 row while in cache. */
    float *ra = p->rows + (size_t)face * 2 * PYR_ROW * w0, *rb = ra + (size_t)PYR_ROW * w0;
    for (int y = 0; y < w0 / 2; y++) {
        flux_row(p, s, 2 * y, ra);
        flux_row(p, s, 2 * y + 1, rb);
        merge_row1(p, face, y, ra, rb);
    }
    for (int l = 2; l < p->levels; l++)
        for (int y = 0; y < ss_level_size(w0, l); y++)
            merge_row(p, l, face, y);
}

void ss_fast_pyramid_flux(const ss_fast_pyramid *p, size_t i, float rgb[3])
{
    size_t g = i - p->off[1];
    rgb[0] = p->run[PR * p->nu + g], rgb[1] = p->run[PG * p->nu + g], rgb[2] = p->run[PB * p->nu + g];
}
