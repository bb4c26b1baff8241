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
#include "variation.h"

#define HALF_PI 1.5707963267948966
/* Tolerances at scale 1, by measurement (bench_convolve_accuracy --method fast, 128 from 128,
 * linear mapping, 4 real maps; worst level rel_l1 / worst seam / weights). With the nodes' full
 * second-order term (fast_table.h): EPS 1.5, SHARE 0.05: 0.049 % / 3.8 / 2.58 M; EPS 2 with
 * SHARE 0.5: 0.14 % / 4.1 / 1.22 M; 0.75: 0.19 % / 4.9 / 1.10 M; 1: 0.23 % / 5.1 / 1.03 M;
 * 2: 0.77 % (blender_studio) / 4.6 / 0.88 M. KAPPA 0.2 instead of 0.05: seams of 13-15 (big
 * nodes across the horizon, where W ends). With the isotropic term alone, EPS 1.5 and SHARE 0.05
 * were needed for 0.18 %. */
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
    int w;
    entries *rows;    /* one per row of face 0 */
    uint32_t *count;  /* entries per texel */
    uint32_t *nfixed; /* fixed entries per texel */
    float *inv_den;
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
static double node_weight(const table_ctx *c, int p, int f, int x, int y, size_t i, uint32_t gi, const double d[3])
{
    const ss_tree_level *L = &c->t->lv[p];
    if (p > 0) {
        const uint32_t *n = c->gnode + SS_FAST_GNODE * ((size_t)gi / 4);
        float om;
        memcpy(&om, n, sizeof om); /* the flux of a constant 1: the summed solid angle */
        return ss_fast_node_weight(c->k.k1, d, n) * om;
    }
    double ex = d[0] - L->ox[i], ey = d[1] - L->oy[i], ez = d[2] - L->oz[i], e = ex * ex + ey * ey + ez * ez;
    int s = subdivision(c, L->om[i], e);
    if (s > 1)
        return ss_texel_integral(&c->k, f, x, y, L->w, s, L->om[i], d);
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
                        double r3 = ss_kernel_at_angle(&c->k, lo > 0 ? lo : 0) * L->om[i] * rv * rv / c->share_tol;
                        double r = r1 < r2 ? r1 : r2;
                        r = r < r3 ? r : r3;
                        keep = r <= 0.5 ? 1.0 : r >= 1.0 ? 0.0 : 2.0 * (1.0 - r);
                    }
                    if (keep > 0) {
                        size_t pi = ss_fast_pyramid_index(c->off, p, L->w, f, x, y);
                        uint32_t gi = (uint32_t)(4 * (pi - (p ? c->off[1] : 0))); /* fast_table.h */
                        double wgt = sh * keep * node_weight(c, p, f, x, y, i, gi, d);
                        if (wgt > 0) {
                            /* Level 0 is uniform inside each texel: its weight is final, and
                             * it multiplies the texel's radiance. */
                            push(out, gi, p == 0 ? wgt : sh * keep, p == 0);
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

/* One row of face 0: each texel's cut, fixed entries first (a stable partition keeps the
 * traversal order, so the table does not depend on the thread count). */
static void row_job(void *vctx, int y)
{
    table_ctx *c = vctx;
    entries *e = &c->rows[y];
    if (c->cancel && *c->cancel)
        return; /* the caller sees the flag */
    for (int x = 0; x < c->w; x++) {
        float fd[3];
        ss_texel_dir(0, x, y, c->w, fd);
        double d[3] = {fd[0], fd[1], fd[2]};
        size_t n0 = e->n;
        double den = cut(c, d, e);
        if (e->fail)
            return;
        size_t nf = 0;
        for (size_t j = n0; j < e->n; j++)
            nf += e->fixed[j];
        size_t t = (size_t)y * c->w + x;
        c->count[t] = (uint32_t)(e->n - n0);
        c->nfixed[t] = (uint32_t)nf;
        c->inv_den[t] = den > 0 ? (float)(1.0 / den) : 0.0f;
    }
}

ss_status ss_fast_table_build(ss_fast_level *lv, const ss_tree *t, const size_t *off, const uint32_t *gnode,
                              double scale, int threads, const ss_executor *ex, volatile const int *cancel,
                              ss_error *err)
{
    table_ctx *c = calloc(1, sizeof *c);
    int w = lv->w;
    size_t tex = (size_t)w * w;
    if (!c)
        return ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the table builder");
    c->t = t;
    c->off = off;
    c->gnode = gnode;
    c->w = w;
    c->eps = EPS * scale;
    ss_kernel_init(&c->k, SS_LOBE_GGX, SS_WEIGHT_KARIS, lv->alpha);
    lv->k1 = c->k.k1;
    ss_variation_build(&c->var, &c->k, 0);
    c->floor_w = KAPPA * c->var.mean;
    c->w0 = ss_kernel_eval(&c->k, 0.0);
    c->share_tol = SHARE * scale * 2.0 * M_PI * c->var.mean;
    c->rows = calloc((size_t)w, sizeof *c->rows);
    c->count = calloc(tex, sizeof *c->count);
    c->nfixed = calloc(tex, sizeof *c->nfixed);
    lv->inv_den = c->inv_den = malloc(tex * sizeof *lv->inv_den);
    lv->start = malloc((tex + 1) * sizeof *lv->start);
    lv->split = malloc(tex * sizeof *lv->split);
    ss_status st = SS_OK;
    if (!c->rows || !c->count || !c->nfixed || !lv->inv_den || !lv->start || !lv->split) {
        st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the table of a %d level", w);
        goto done;
    }
    c->cancel = cancel;
    ss_parallel_for(ex, threads, w, row_job, c);
    if (cancel && *cancel) {
        st = ss_error_set(err, SS_ERR_INTERRUPTED, "fast filter: interrupted");
        goto done;
    }
    size_t total = 0;
    for (int y = 0; y < w; y++)
        if (c->rows[y].fail) {
            st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the weights of a %d level", w);
            goto done;
        }
    for (size_t i = 0; i < tex; i++)
        total += c->count[i] + kernel_pad(c->count[i] - c->nfixed[i]);
    if (total > UINT32_MAX) {
        st = ss_error_set(err, SS_ERR_LIMIT, "fast filter: the %d level needs more than 2^32 weights", w);
        goto done;
    }
    lv->idx = malloc((total ? total : 1) * sizeof *lv->idx);
    lv->s = malloc((total ? total : 1) * sizeof *lv->s);
    if (!lv->idx || !lv->s) {
        st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate %zu weights", total);
        goto done;
    }
    size_t pos = 0, t0 = 0;
    for (int y = 0; y < w; y++) {
        const entries *e = &c->rows[y];
        size_t j = 0;
        for (int x = 0; x < w; x++, t0++) {
            lv->start[t0] = (uint32_t)pos;
            lv->split[t0] = (uint32_t)(pos + c->nfixed[t0]);
            size_t fpos = pos, kpos = pos + c->nfixed[t0];
            for (size_t k = 0; k < c->count[t0]; k++, j++) {
                size_t dst = e->fixed[j] ? fpos++ : kpos++;
                lv->idx[dst] = e->idx[j];
                lv->s[dst] = e->s[j];
            }
            pos += c->count[t0];
            /* Zero weights on a copy of the last node (finite, so 0 W L = 0). */
            for (size_t k = kernel_pad(c->count[t0] - c->nfixed[t0]); k > 0; k--, pos++) {
                lv->idx[pos] = lv->idx[pos - 1];
                lv->s[pos] = 0.0f;
            }
        }
    }
    lv->start[tex] = (uint32_t)pos;
done:
    if (c->rows)
        for (int y = 0; y < w; y++) {
            free(c->rows[y].idx);
            free(c->rows[y].s);
            free(c->rows[y].fixed);
        }
    free(c->rows);
    free(c->count);
    free(c->nfixed);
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
