/* Weight tables of the fast filter: a data-independent version of method_convolve.c's cut.
 *
 * For the output direction d, the source pyramid is traversed from its coarsest level; a node
 * at angle delta from d with angular radius rho is accepted when, over psi in
 * [delta - rho, delta + rho],
 *     2 rho max |W'| / W <= eps     or     2 rho max |W'| <= eps kappa W_mean
 * (relative variation, or a variation negligible against the lobe's mean: the far tail and the
 * horizon), or when its share of the lobe times its squared relative variation,
 *     W(delta - rho) Omega (2 rho max |W'| / W)^2 <= share Int W dOmega,
 * is small: the far tail, where shares are tiny, gets coarse nodes. The test cannot see the
 * radiance; the run time weights each coarse node at its luminous-flux centroid (fast_table.h),
 * which is what keeps a sun inside a coarse node right. The cut is soft (a node with ratio r in
 * (1/2, 1) is taken with weight 2 (1 - r) and its children with the rest) so the weights, and
 * the error, vary continuously from texel to texel: a hard cut makes steps along rows and
 * columns (seams). Level-0 texels near the axis of a narrow lobe get the texel integral of W
 * (ss_texel_integral), so the table is exact for a piecewise-constant source there. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fast_table.h"
#include "splitsum/parallel.h"
#include "lobe.h"
#include "variation.h"

#define HALF_PI 1.5707963267948966
/* Tolerances at scale 1, by measurement (bench_convolve_accuracy --method fast, 128 from 128,
 * linear mapping, 4 real maps; worst level rel_l1 / worst seam / weights). With the nodes' full
 * second-order term (fast_table.h): EPS 1.5, SHARE 0.05: 0.049 % / 3.8 / 2.58 M; EPS 2 with
 * SHARE 0.5: 0.14 % / 4.1 / 1.22 M; 0.75: 0.19 % / 4.9 / 1.10 M; 1: 0.23 % / 5.1 / 1.03 M;
 * 2: 0.77 % (blender_studio) / 4.6 / 0.88 M. KAPPA 0.2 instead of 0.05: seams of 13-15 (big
 * nodes across the horizon, where W ends). With the isotropic term alone, EPS 1.5 and SHARE 0.05
 * were needed for 0.18 %. */
/* Charlie's and Lambert's tolerances relative to GGX's (eps and share both; measured with
 * bench_convolve_accuracy --method fast on the 4 maps, docs/fast.md). Charlie 128 from 128:
 * (with a hard horizon bound, below) 1.0: worst level rel_l1 0.86 % (blender_studio, its 1 x 1 to 4 x 4 levels, whose share test
 * admits nodes too coarse for its wide lobes); 0.3: 0.85 %; 0.1: 0.22 %, energy within 0.07 %
 * on levels >= 4 wide. Lambert 32 from 128: 1: rel_l1 2e-5 but seam 26 (a ratio of error steps,
 * blind to their size), 1.9 M weights, 100 ms; 8: 0.02 %, seam 3.75; 16: <= 0.17 %, seam <= 2.45,
 * 0.13 M weights, 8-16 ms. */
#define CHARLIE_EPS 0.1
#define LAMBERT_EPS 16.0
/* ... and at alpha's floor (level 0 of a chain: the horizon band thinner than a texel), as
 * method_convolve.c's SS_CONVOLVE_CHARLIE_FLOOR_EPS: measured, level 0 at 128 from 128 on the 4
 * maps, worst rel_l1 0.03 % at 1 (80 M of the context's 107 M weights), 0.13 % (seam <= 3.32)
 * at 4 (56 M), 3.3 % at 10 (46 M). */
#define CHARLIE_FLOOR_EPS 4.0
/* The widest node at the horizon for Charlie: 2 rho exp((hi - pi/2) / rho) <= eps
 * CHARLIE_HORIZON (rad; cut() below). Without it, nodes of the top levels straddle the
 * horizon and the ramp's second-order guess loses 2.5 % of level 1's energy (blender_sunrise,
 * 128). Measured with CHARLIE_EPS (128 from 128, the 4 maps; worst rel_l1, worst seam on levels
 * >= 32 wide, weights): a hard bound of 0.01 at the horizon only, eps 0.1: 0.22 %, 10.2, 62 M;
 * the fade with 0.05, eps 0.1: 0.079 %, 3.11, 107 M (the default); 0.05, eps 0.3: 0.095 %
 * (sunrise), 4.2, 79 M; 0.05 or 0.1, eps 1: 0.8 %, 6.0, 50-58 M. */
#define CHARLIE_HORIZON 0.05
#define KAPPA 0.05
#define EPS 2.0
#define SHARE 0.5
#define SUBTEXEL_Q 16.0
#define SUBTEXEL_MAX 32

typedef struct entries {
    uint32_t *idx;
    float *s;
    unsigned char *fixed;
    size_t n, cap;
    int fail;
} entries;

static void push(entries *e, uint32_t i, double s, int fixed)
{
    if (e->fail)
        return;
    if (e->n == e->cap) {
        size_t cap = e->cap ? 2 * e->cap : 1024;
        uint32_t *ni = realloc(e->idx, cap * sizeof *ni);
        if (ni)
            e->idx = ni;
        float *ns = ni ? realloc(e->s, cap * sizeof *ns) : NULL;
        if (ns)
            e->s = ns;
        unsigned char *nf = ns ? realloc(e->fixed, cap) : NULL;
        if (!nf) {
            e->fail = 1;
            return;
        }
        e->fixed = nf;
        e->cap = cap;
    }
    e->idx[e->n] = i;
    e->s[e->n] = (float)s;
    e->fixed[e->n] = (unsigned char)fixed;
    e->n++;
}

typedef struct table_ctx {
    const ss_tree *t;
    const size_t *off;
    const uint32_t *gnode; /* a constant source's pyramid, gather records (fast_table.h) */
    ss_kernel k;
    ss_variation var;
    double eps, floor_w, w0, share_tol;
    double horizon; /* the widest node (2 rho, at eps 1) across the horizon; 0: no bound */
    double peak; /* the angle where W is largest (GGX, Lambert: the axis; Charlie: near the horizon) */
    int kind;    /* the level's (fast_table.h), k1 and k2 its parameters: the coarse nodes' weight */
    float k1, k2;
    int w;
    entries *rows;    /* one list per job */
    volatile const int *cancel;
} table_ctx;

static double angle_to(const double d[3], double x, double y, double z)
{
    double ex = d[0] - x, ey = d[1] - y, ez = d[2] - z;
    return 2.0 * asin(fmin(1.0, 0.5 * sqrt(ex * ex + ey * ey + ez * ez)));
}

/* Sub-texel cells per side for a level-0 texel at e = |d - l|^2 (texel_sum.h's rule). */
static int subdivision(const table_ctx *c, double omega, double e)
{
    double psi = 2.0 * asin(fmin(1.0, 0.5 * sqrt(e)));
    double r = c->w0 > 0 ? ss_kernel_eval(&c->k, e) / c->w0 : 1.0;
    double s = ceil(SUBTEXEL_Q * sqrt(omega) / (c->k.width + psi) * sqrt(sqrt(r)));
    return s < 1 ? 1 : s > SUBTEXEL_MAX ? SUBTEXEL_MAX : (int)s;
}

/* The node's weight for the normalisation. A coarse node: what the run time computes for a
 * constant source (fast_gather.h: W at the centroid with the tensor's second-order term, times
 * the node's summed solid angle), so a constant probe is reproduced; a level-0 texel: W at its
 * centroid with its moment term, or near a narrow lobe's axis its texel integral. */
static double node_weight(const table_ctx *c, int p, int f, int x, int y, size_t i, uint32_t gi, const double d[3],
                          int horizon)
{
    const ss_tree_level *L = &c->t->lv[p];
    if (p > 0) {
        const uint32_t *n = c->gnode + SS_FAST_GNODE * ((size_t)gi / 4);
        float om;
        memcpy(&om, n, sizeof om); /* the flux of a constant 1: the summed solid angle */
        double w = c->kind == 1   ? ss_fast_node_weight(c->k1, d, n, horizon)
                   : c->kind == 4 ? ss_fast_node_weight_hdrp(c->k1, c->k2, d, n, horizon)
                                  : ss_fast_node_weight_ramp(c->k1, d, n);
        return w * om;
    }
    double ex = d[0] - L->ox[i], ey = d[1] - L->oy[i], ez = d[2] - L->oz[i], e = ex * ex + ey * ey + ez * ez;
    int s = subdivision(c, L->om[i], e);
    if (s > 1)
        return ss_texel_integral(&c->k, f, x, y, L->w, s, L->om[i], d);
    if (c->kind == 4)
        return ss_fast_texel_weight_hdrp(c->k1, c->k2, e, L->mo[i]) * L->om[i];
    return ss_kernel_eval_node(&c->k, e, L->mo[i]) * L->om[i];
}

/* Appends the cut for d to out; returns the sum of its weights. */
static double cut(const table_ctx *c, const double d[3], entries *out)
{
    double den = 0;
    const ss_tree *t = c->t;
    int top = t->levels - 1, wt = t->lv[top].w;
    int stack[4 * SS_MAX_LEVELS + 4][3];
    double share[4 * SS_MAX_LEVELS + 4];
    for (int f = 0; f < 6; f++)
        for (int ty = 0; ty < wt; ty++)
            for (int tx = 0; tx < wt; tx++) {
                int sp = 1;
                stack[0][0] = top, stack[0][1] = tx, stack[0][2] = ty;
                share[0] = 1.0;
                while (sp > 0) {
                    sp--;
                    int p = stack[sp][0], x = stack[sp][1], y = stack[sp][2];
                    double sh = share[sp];
                    const ss_tree_level *L = &t->lv[p];
                    size_t i = ((size_t)f * L->w + y) * L->w + x;
                    double delta = angle_to(d, L->x[i], L->y[i], L->z[i]), rho = L->rho[i];
                    double lo = delta - rho, hi = delta + rho;
                    if (lo >= HALF_PI)
                        continue;
                    double keep = 1.0;
                    if (p > 0) {
                        double v = 2.0 * rho;
                        double r1 = v * ss_variation_max(c->var.grel, lo, hi) / c->eps;
                        double r2 = v * ss_variation_max(c->var.gabs, lo, hi) / (c->eps * c->floor_w);
                        /* The node's share of the lobe times its squared relative variation:
                         * its error once the gradient term removes the first order. */
                        double rv = v * ss_variation_max(c->var.grel, lo, hi);
                        double at = c->peak < lo ? lo : c->peak > hi ? hi : c->peak; /* W's largest */
                        double wat = ss_kernel_at_angle(&c->k, at > 0 ? at : 0);
                        double r3 = wat * L->om[i] * rv * rv / c->share_tol;
                        if (!(rv < INFINITY)) {
                            /* Charlie's axis, where W = 0 and W'/W is unbounded: the same error
                             * bound written with |W'|, Omega (2 rho |W'|)^2 / W, at W's largest. */
                            double va = v * ss_variation_max(c->var.gabs, lo, hi);
                            r3 = wat > 0 ? L->om[i] * va * va / (wat * c->share_tol) : INFINITY;
                        }
                        double r = r1 < r2 ? r1 : r2;
                        r = r < r3 ? r : r3;
                        /* A node near or across the horizon, where Charlie's weight peaks and
                         * n.l ends it: the ramp (fast_table.h) is a second-order guess there,
                         * and the tests above see only W / (n.l), so such nodes stay narrow.
                         * The bound fades as exp((hi - pi/2) / rho) away from the horizon: a
                         * switch at hi = pi/2 (measured) made a step from texel to texel, seam
                         * 10.6 on blender_sunrise's level 1 at 64, 2.35 with the fade. */
                        double across = (hi - HALF_PI) / rho; /* <= 2: how far it reaches past */
                        double r4 = c->horizon > 0 ? exp(across) * v / (c->eps * c->horizon) : 0.0;
                        r = r > r4 ? r : r4;
                        keep = r <= 0.5 ? 1.0 : r >= 1.0 ? 0.0 : 2.0 * (1.0 - r);
                    }
                    if (keep > 0) {
                        size_t pi = ss_fast_pyramid_index(c->off, p, L->w, f, x, y);
                        uint32_t gi = (uint32_t)(4 * (pi - (p ? c->off[1] : 0))); /* fast_table.h */
                        /* A GGX node across the horizon of d: weighted with the horizon ramp,
                         * its share stored negative (fast_table.h). */
                        int hz = p > 0 && hi > HALF_PI && (c->kind == 1 || c->kind == 4);
                        double wgt = sh * keep * node_weight(c, p, f, x, y, i, gi, d, hz);
                        /* A coarse node is kept even where a constant source gives it no
                         * weight (its centre below the horizon of d): the run time weights it
                         * at its flux centroid, which a bright source in its upper part lifts
                         * above the horizon. Dropped, such a node lost a low sun as d's horizon
                         * passed it (a dark line, -15 % of the LD, on blender_sunrise rotated
                         * 41 degrees, level 2 of 128). */
                        if (wgt > 0 || p > 0) {
                            /* Level 0 is uniform inside each texel: its weight is final, and
                             * it multiplies the texel's radiance. */
                            push(out, gi, p == 0 ? wgt : hz ? -sh * keep : sh * keep, p == 0);
                            den += wgt;
                        }
                        if (keep >= 1.0)
                            continue;
                    }
                    for (int ch = 3; ch >= 0; ch--) {
                        stack[sp][0] = p - 1;
                        stack[sp][1] = 2 * x + (ch & 1);
                        stack[sp][2] = 2 * y + (ch >> 1);
                        share[sp] = sh * (1.0 - keep);
                        sp++;
                    }
                }
            }
    return den;
}

/* Kernel entries are gathered in blocks of SS_FAST_BLOCK (fast_gather.h): each texel's run is
 * padded to whole blocks. */
static size_t kernel_pad(size_t n) { return (SS_FAST_BLOCK - n % SS_FAST_BLOCK) % SS_FAST_BLOCK; }

/* ---- the symmetries of face 0 ----
 * The square of face 0 has 8 symmetries (x -> w-1-x, y -> w-1-y, x <-> y), and each is a
 * symmetry of the whole cube (a reflection or rotation that maps face 0 onto itself) that maps
 * the pyramid onto itself texel for texel. The kernel is zonal, so the cut of the mirrored
 * texel is the mirrored cut: only the texels of one eighth of the face (the canonical ones,
 * x <= w-1-x, y <= w-1-y, x <= y) are cut, and the others get their canonical texel's entries
 * with every node mapped. Symmetry g: bit 0 swaps x and y, bit 1 flips x, bit 2 flips y, in
 * that order. */

/* Where symmetry g takes a texel of face f: to face h, (x, y) -> (u, v) read from (y, x) when
 * swap, then flipped (w-1-u) per axis. */
typedef struct sym_face {
    signed char h, swap, flip_x, flip_y;
} sym_face;

typedef struct sym_table {
    sym_face f[8][6];
} sym_table;

/* Face 0 (+X) is dir = (1, -t, -s): flipping s negates z, flipping t negates y, swapping s and
 * t swaps y and z. */
static void sym_matrix(int g, int m[3][3])
{
    int p[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    if (g & 1)
        p[1][1] = p[2][2] = 0, p[1][2] = p[2][1] = 1;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            m[r][c] = p[r][c] * (r == 2 && (g & 2) ? -1 : 1) * (r == 1 && (g & 4) ? -1 : 1);
}

static void apply(int m[3][3], const double v[3], double o[3])
{
    for (int r = 0; r < 3; r++)
        o[r] = m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2];
}

static int same(const double a[3], const double b[3], double sign)
{
    return a[0] == sign * b[0] && a[1] == sign * b[1] && a[2] == sign * b[2];
}

static void sym_build(sym_table *t)
{
    for (int g = 0; g < 8; g++) {
        int m[3][3];
        sym_matrix(g, m);
        for (int f = 0; f < 6; f++) {
            double n[3], sx[3], ty[3], mn[3], ms[3], mt[3];
            ss_face_st_to_dir(f, 0, 0, n);
            ss_face_st_to_dir(f, 1, 0, sx);
            ss_face_st_to_dir(f, 0, 1, ty);
            for (int a = 0; a < 3; a++)
                sx[a] -= n[a], ty[a] -= n[a];
            apply(m, n, mn);
            apply(m, sx, ms);
            apply(m, ty, mt);
            sym_face *o = &t->f[g][f];
            for (int h = 0; h < 6; h++) {
                double nh[3], sh[3], th[3];
                ss_face_st_to_dir(h, 0, 0, nh);
                if (!same(mn, nh, 1))
                    continue;
                ss_face_st_to_dir(h, 1, 0, sh);
                ss_face_st_to_dir(h, 0, 1, th);
                for (int a = 0; a < 3; a++)
                    sh[a] -= nh[a], th[a] -= nh[a];
                o->h = (signed char)h;
                /* M S_f = +-S_h: s' = +-s; M S_f = +-T_h: t' = +-s (and then s' comes from t). */
                o->swap = !same(ms, sh, 1) && !same(ms, sh, -1);
                if (o->swap)
                    o->flip_x = same(mt, sh, -1), o->flip_y = same(ms, th, -1);
                else
                    o->flip_x = same(ms, sh, -1), o->flip_y = same(mt, th, -1);
            }
        }
    }
}

/* Table index i (fast_table.h; fixed: a level-0 entry) under symmetry g. */
static uint32_t sym_index(const sym_table *st, const ss_tree *t, const size_t *off, int g, uint32_t i, int fixed)
{
    size_t k = i / 4 + (fixed ? 0 : off[1]);
    int p = fixed ? 0 : 1;
    while (k >= off[p + 1])
        p++;
    size_t w = (size_t)t->lv[p].w, r = k - off[p];
    int face = (int)(r / (w * w));
    r -= (size_t)face * w * w;
    size_t y = r / w, x = r - y * w;
    const sym_face *s = &st->f[g][face];
    size_t u = s->swap ? y : x, v = s->swap ? x : y;
    if (s->flip_x)
        u = w - 1 - u;
    if (s->flip_y)
        v = w - 1 - v;
    size_t to = ss_fast_pyramid_index(off, p, (int)w, s->h, (int)u, (int)v) - (p ? off[1] : 0);
    return (uint32_t)(4 * to);
}

/* The canonical texel of (x, y) on a w face, and the symmetry that takes it to (x, y). */
static int canonical(int w, int x, int y, int *cx, int *cy)
{
    int x2 = x < w - 1 - x ? x : w - 1 - x, y2 = y < w - 1 - y ? y : w - 1 - y;
    int g = (x2 > y2) | (x != x2) << 1 | (y != y2) << 2;
    *cx = x2 < y2 ? x2 : y2;
    *cy = x2 < y2 ? y2 : x2;
    return g;
}

#define CHUNK 8 /* canonical texels per job */

typedef struct texel_cut {
    uint32_t first, count, nfixed, nhorizon; /* entries in its chunk's list */
    float inv_den;
} texel_cut;

typedef struct sym_ctx {
    table_ctx *c;
    sym_table st;
    int nc;            /* canonical texels */
    int (*cxy)[2];     /* their (x, y), row by row */
    int *ci;           /* w * w: canonical texel index of each face-0 texel */
    texel_cut *tc;     /* per canonical texel */
    ss_fast_level *lv; /* assembly */
} sym_ctx;

/* Cuts of CHUNK canonical texels, each kept in one list, fixed entries first within a texel's
 * run only at assembly (a stable partition keeps the traversal order, so the table does not
 * depend on the thread count). */
static void chunk_job(void *vctx, int j)
{
    sym_ctx *s = vctx;
    table_ctx *c = s->c;
    entries *e = &c->rows[j];
    if (c->cancel && *c->cancel)
        return; /* the caller sees the flag */
    int end = (j + 1) * CHUNK < s->nc ? (j + 1) * CHUNK : s->nc;
    for (int k = j * CHUNK; k < end; k++) {
        float fd[3];
        ss_texel_dir(0, s->cxy[k][0], s->cxy[k][1], c->w, fd);
        double d[3] = {fd[0], fd[1], fd[2]};
        size_t n0 = e->n;
        double den = cut(c, d, e);
        if (e->fail)
            return;
        size_t nf = 0, nh = 0;
        for (size_t i = n0; i < e->n; i++)
            nf += e->fixed[i], nh += !e->fixed[i] && e->s[i] < 0; /* across the horizon: s < 0 */
        s->tc[k] = (texel_cut){(uint32_t)n0, (uint32_t)(e->n - n0), (uint32_t)nf, (uint32_t)nh,
                               den > 0 ? (float)(1.0 / den) : 0.0f};
    }
}

/* One row of face 0 from the canonical cuts. */
static void assemble_job(void *vctx, int y)
{
    sym_ctx *s = vctx;
    table_ctx *c = s->c;
    ss_fast_level *lv = s->lv;
    int w = c->w;
    for (int x = 0; x < w; x++) {
        int cx, cy, g = canonical(w, x, y, &cx, &cy);
        size_t t = (size_t)y * w + x;
        int k = s->ci[(size_t)cy * w + cx];
        const texel_cut *tc = &s->tc[k];
        const entries *e = &c->rows[k / CHUNK];
        size_t pos = lv->start[t], fpos = pos, kpos = pos + tc->nfixed;
        size_t hpos = pos + tc->count - tc->nhorizon, end = hpos + tc->nhorizon;
        lv->split[t] = (uint32_t)kpos;
        lv->inv_den[t] = tc->inv_den;
        /* Fixed entries, then the kernel entries, then those across the horizon: few blocks
         * then hold a lane that takes the ramp. */
        for (size_t j = tc->first; j < (size_t)tc->first + tc->count; j++) {
            int fixed = e->fixed[j];
            size_t dst = fixed ? fpos++ : e->s[j] < 0 ? hpos++ : kpos++;
            lv->idx[dst] = g ? sym_index(&s->st, c->t, c->off, g, e->idx[j], fixed) : e->idx[j];
            lv->s[dst] = e->s[j];
        }
        /* Zero weights on a copy of the last node (finite, so 0 W L = 0). */
        for (pos = end; pos < lv->start[t + 1]; pos++) {
            lv->idx[pos] = lv->idx[pos - 1];
            lv->s[pos] = 0.0f;
        }
    }
}

ss_status ss_fast_table_build(ss_fast_level *lv, ss_lobe lobe, ss_weight weight, const ss_tree *t,
                              const size_t *off, const uint32_t *gnode, double scale, int threads, const ss_executor *ex, volatile const int *cancel,
                              ss_error *err)
{
    table_ctx *c = calloc(1, sizeof *c);
    sym_ctx *s = calloc(1, sizeof *s);
    int w = lv->w, h = (w + 1) / 2;
    size_t tex = (size_t)w * w;
    int nc = h * (h + 1) / 2, nchunks = (nc + CHUNK - 1) / CHUNK;
    ss_status st = SS_OK;
    if (!c || !s) {
        st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the table builder");
        goto done;
    }
    c->t = t;
    c->off = off;
    c->gnode = gnode;
    c->w = w;
    ss_kernel_init(&c->k, lobe, weight, lv->alpha);
    c->kind = lv->kind, c->k1 = lv->k1, c->k2 = lv->k2;
    double kscale = lobe == SS_LOBE_CHARLIE ? CHARLIE_EPS : lobe == SS_LOBE_LAMBERT ? LAMBERT_EPS : 1.0;
    if (lobe == SS_LOBE_CHARLIE && lv->alpha <= SS_LOBE_CHARLIE_MIN_ALPHA)
        kscale *= CHARLIE_FLOOR_EPS;
    c->eps = EPS * scale * kscale;
    /* Charlie's weight peaks at the horizon, where n.l ends it: the node weight integrates
     * that kink (the ramp, fast_table.h), so the cut needs only W / (n.l) to be smooth across a
     * node (method_convolve.c does the same). */
    ss_variation_build(&c->var, &c->k, lobe == SS_LOBE_CHARLIE ? 2 : 0);
    c->floor_w = KAPPA * c->var.mean;
    c->horizon = lobe == SS_LOBE_CHARLIE ? CHARLIE_HORIZON : 0.0;
    /* The kernels are unimodal in psi: the largest W over a node's range is at the peak clamped
     * to the range (a grid of 4096 steps locates it well within any node's width). */
    for (int j = 1, best = 0; j <= 4096; j++)
        if (ss_kernel_at_angle(&c->k, j * HALF_PI / 4096) > ss_kernel_at_angle(&c->k, best * HALF_PI / 4096))
            best = j, c->peak = j * HALF_PI / 4096;
    c->w0 = ss_kernel_eval(&c->k, 0.0);
    c->share_tol = SHARE * scale * kscale * 2.0 * M_PI * c->var.mean;
    c->cancel = cancel;
    s->c = c;
    s->lv = lv;
    s->nc = nc;
    sym_build(&s->st);
    c->rows = calloc((size_t)nchunks, sizeof *c->rows);
    s->cxy = malloc((size_t)nc * sizeof *s->cxy);
    s->ci = malloc(tex * sizeof *s->ci);
    s->tc = malloc((size_t)nc * sizeof *s->tc);
    lv->inv_den = malloc(tex * sizeof *lv->inv_den);
    lv->start = malloc((tex + 1) * sizeof *lv->start);
    lv->split = malloc(tex * sizeof *lv->split);
    if (!c->rows || !s->cxy || !s->ci || !s->tc || !lv->inv_den || !lv->start || !lv->split) {
        st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the table of a %d level", w);
        goto done;
    }
    int k = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x <= y; x++) {
            s->cxy[k][0] = x, s->cxy[k][1] = y;
            s->ci[(size_t)y * w + x] = k++;
        }
    ss_parallel_for(ex, threads, nchunks, chunk_job, s);
    if (cancel && *cancel) {
        st = ss_error_set(err, SS_ERR_INTERRUPTED, "fast filter: interrupted");
        goto done;
    }
    for (int j = 0; j < nchunks; j++)
        if (c->rows[j].fail) {
            st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the weights of a %d level", w);
            goto done;
        }
    size_t total = 0;
    for (int y = 0; y < w; y++)
        for (int x = 0; x < w; x++) {
            int cx, cy;
            canonical(w, x, y, &cx, &cy);
            const texel_cut *tc = &s->tc[s->ci[(size_t)cy * w + cx]];
            lv->start[(size_t)y * w + x] = (uint32_t)(total < UINT32_MAX ? total : UINT32_MAX);
            total += tc->count + kernel_pad(tc->count - tc->nfixed);
        }
    if (total > UINT32_MAX) {
        st = ss_error_set(err, SS_ERR_LIMIT, "fast filter: the %d level needs more than 2^32 weights", w);
        goto done;
    }
    lv->start[tex] = (uint32_t)total;
    lv->idx = malloc((total ? total : 1) * sizeof *lv->idx);
    lv->s = malloc((total ? total : 1) * sizeof *lv->s);
    if (!lv->idx || !lv->s) {
        st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate %zu weights", total);
        goto done;
    }
    ss_parallel_for(ex, threads, w, assemble_job, s);
done:
    if (c && c->rows)
        for (int j = 0; j < nchunks; j++) {
            free(c->rows[j].idx);
            free(c->rows[j].s);
            free(c->rows[j].fixed);
        }
    if (c)
        free(c->rows);
    if (s) {
        free(s->cxy);
        free(s->ci);
        free(s->tc);
    }
    free(s);
    free(c);
    if (st != SS_OK)
        ss_fast_table_free(lv);
    return st;
}

void ss_fast_table_free(ss_fast_level *lv)
{
    free(lv->start);
    free(lv->split);
    free(lv->idx);
    free(lv->s);
    free(lv->inv_den);
    lv->start = lv->split = lv->idx = NULL;
    lv->s = lv->inv_den = NULL;
}
