/* The default method: a deterministic, noise-free convolution over an adaptive cut of the
 * source pyramid (texel_sum.h's tree: solid-angle-weighted means, exact solid angles).
 *
 * Output texels are grouped in tiles of T x T texels of one face; each tile's cut serves every
 * texel of its footprint (the 2T x 2T texels around its centre). For a footprint (centre m,
 * angular radius tau) the pyramid is traversed from its coarsest level; a node (centre angle d
 * from m, angular radius rho, mean luminance Y) is accepted when, over psi in
 * [d - tau - rho, d + tau + rho],
 *     2 rho max |W'(psi)| / W(psi) <= eps                       (relative variation), or
 *     2 rho max |W'(psi)| <= eps kappa W_mean Ybar / (Y + Ybar)   (absolute, scaled by brightness)
 * The second test lets dark nodes in the far tail and at the horizon be coarse, while a bright
 * node (a sun) must meet a bound that shrinks with its luminance: the first-order error of a
 * node is (W(l) - W(centre)) (L - LD) Omega. |W'| and |W'|/W are tabulated per level; their
 * interval maxima come from sparse tables, so a test costs O(1). Nodes beyond every texel's
 * horizon are skipped; level-0 nodes are always accepted, and so is level 0 wherever the
 * reference subdivides texels (near the axis of a narrow lobe), so its sub-texel correction
 * applies unchanged. Every texel then sums, over the cut, W at each node's solid-angle centroid
 * times Omega and W at its luminous-flux centroid times L Omega, each with the node's
 * second-moment term (texel_sum.h): a sun inside a coarse node is weighted where it is, and the
 * convexity of the tail does not bias the normalisation. Measured (blender_sunrise, 128 from
 * 256): centre-only weights gave 0.56 % worst rel_l1 at eps 1.5; centroids + moments 0.08 %.
 *
 * Texels blend the results of the (up to) 4 tiles whose centres surround them with bilinear
 * weights: a cut changes abruptly from one tile to the next, and so would the (small) error, a
 * step at every tile boundary (measured: seam 18.8 at level 1 with 8 x 8 tiles, unblended).
 * Blended, the error is continuous. The tile size follows alpha / texel angle; on the narrow
 * levels that is 1 (a cut per texel), which measured fastest there.
 * Accuracy against ss_reference: bench/bench_convolve_accuracy.c. */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "cancel.h"
#include "lobe.h"
#include "methods.h"
#include "texel_sum.h"
#include "variation.h"

#define TILE 8
/* Default of opt->tolerance, chosen by measurement (bench/bench_convolve_accuracy, 128 from 256,
 * blender_studio): 2.0 gives rel_l1 <= 0.09 % but a level-2 seam score of 3.73; 1.5 gives 2.87
 * for 17 % more time; 1.0 gives 3.10 for 32 % more. */
#define SS_CONVOLVE_EPS 1.5
#define SS_CONVOLVE_KAPPA 0.05
/* Charlie's tolerance relative to GGX's. It was 1/3 (an absolute 0.5) while Charlie's nodes
 * were weighted at their centroids only (worst energy error 0.77 % at tolerance 2, 0.13 % at 0.5
 * on pmndrs_studio, tests/test_lobes.c). With the second-order node term and the horizon ramp
 * (texel_sum.c) and the tables on W / (n.l) (build_tables), measured on blender_sunrise, 64 from
 * 256: tolerance 0.5: worst rel_l1 1.3e-4, 53 s; 1.0: 4.1e-4; 1.5: 7.9e-4 (its 1 x 1 level; the
 * others <= 3.0e-4), energy within 0.08 %, level-1 seam 2.1, 25 s. */
#define SS_CONVOLVE_CHARLIE_EPS_SCALE 1.0
/* ... and at alpha's floor (level 0 of a chain), where the band at the horizon is thinner than
 * a source texel and the cut is a ring of level-0 nodes around every texel's horizon (70 % of the
 * time of a 64 cube): measured, blender_sunrise 64 from 256, level 0: rel_l1 5.6e-8 at
 * tolerance 1.5, 2e-5 at 4, 1.6e-3 at 8. */
#define SS_CONVOLVE_CHARLIE_FLOOR_EPS 4.0
#define BRIGHT 4.0

typedef struct conv_ctx {
    const ss_run *run;
    int level, w, T, tiles; /* tile size, tiles per face side */
    ss_kernel k;
    const ss_tree *tree;
    double q, radius, eps, floor_w, ybar;
    ss_variation var;
    double *slots;           /* per output texel of the level, 4 slots (tile parity) x 4 sums */
    atomic_int stop, nomem;
} conv_ctx;

#define HALF_PI 1.5707963267948966

/* The variation tables (variation.h). Charlie: they bound the variation of g = W / (n.l) only.
 * Its weight peaks at the horizon, where the n.l factor's kink would force level-0 nodes on a
 * ring several texels wide around every texel's horizon; the node weight (texel_sum.c)
 * integrates that kink over the node's spread of n.l (a ramp), so only g must be smooth across
 * a node. */
static void build_tables(conv_ctx *c)
{
    ss_variation_build(&c->var, &c->k, c->k.lobe == SS_LOBE_CHARLIE);
    c->floor_w = SS_CONVOLVE_KAPPA * c->var.mean;
}

typedef struct cut {
    float *a[12]; /* ox oy oz om mo cx cy cz mc lr lg lb */
    size_t n, cap;
    float *mem;
} cut;

/* Grows the cut's arrays: 0 on failure. */
static int cut_grow(cut *ct)
{
    size_t cap = ct->cap ? 2 * ct->cap : 4096;
    if (cap > SIZE_MAX / 12 / sizeof(float))
        return 0;
    float *mem = malloc(cap * 12 * sizeof(float));
    if (!mem)
        return 0;
    for (int a = 0; a < 12; a++) {
        if (ct->n)
            memcpy(mem + a * cap, ct->a[a], ct->n * sizeof(float));
        ct->a[a] = mem + a * cap;
    }
    free(ct->mem);
    ct->mem = mem;
    ct->cap = cap;
    return 1;
}

/* Inlined: it runs once per node of every cut (perf: a quarter of the Charlie level-0 time as a
 * call). */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline int cut_push(cut *ct, const ss_tree_level *L, size_t i, float share)
{
    if (ct->n == ct->cap && !cut_grow(ct))
        return 0;
    const float *src[12] = {L->ox, L->oy, L->oz, L->om, L->mo, L->cx, L->cy, L->cz, L->mc, L->lr, L->lg, L->lb};
    for (int a = 0; a < 12; a++)
        ct->a[a][ct->n] = src[a][i];
    /* A node taken in part (see build_cut) counts with its share of solid angle and flux. */
    ct->a[3][ct->n] *= share;
    ct->a[9][ct->n] *= share;
    ct->a[10][ct->n] *= share;
    ct->a[11][ct->n] *= share;
    ct->n++;
    return 1;
}

static double angle_between(const double m[3], const ss_tree_level *L, size_t i)
{
    double ex = m[0] - L->x[i], ey = m[1] - L->y[i], ez = m[2] - L->z[i];
    return 2.0 * asin(fmin(1.0, 0.5 * sqrt(ex * ex + ey * ey + ez * ez)));
}

/* How far node i is from acceptable: <= 1 passes one of the two tests. */
static double node_ratio(const conv_ctx *c, const ss_tree_level *L, size_t i, double rho, double lo, double hi)
{
    double v = 2.0 * rho, yb = c->ybar;
    double y = (0.2126 * L->lr[i] + 0.7152 * L->lg[i] + 0.0722 * L->lb[i]) / L->om[i];
    /* A node much brighter than the mean (a sun) carries much of LD alone: its error does not
     * average out with others, so its relative bound shrinks with its brightness. */
    double tight = yb > 0 && y > BRIGHT * yb ? BRIGHT * yb / y : 1.0;
    double r1 = v * ss_variation_max(c->var.grel, lo, hi) / (c->eps * tight);
    double fl = yb > 0 ? c->floor_w * yb / (y + yb) : c->floor_w;
    double r2 = fl > 0 ? v * ss_variation_max(c->var.gabs, lo, hi) / (c->eps * fl) : INFINITY;
    return r1 < r2 ? r1 : r2;
}

/* The cut of the tree for a footprint with centre m and radius tau. 0 on allocation failure. */
static int build_cut(const conv_ctx *c, const double m[3], double tau, cut *ct)
{
    const ss_tree *t = c->tree;
    int top = t->levels - 1, wt = t->lv[top].w;
    double force = c->radius > 0 ? c->radius : -1.0;
    int stack[4 * SS_MAX_LEVELS + 4][3]; /* level, x, y */
    float share[4 * SS_MAX_LEVELS + 4];  /* the part of the node still to be accounted for */
    ct->n = 0;
    for (int f = 0; f < 6; f++)
        for (int ty = 0; ty < wt; ty++)
            for (int tx = 0; tx < wt; tx++) {
                int sp = 1;
                stack[0][0] = top;
                stack[0][1] = tx;
                stack[0][2] = ty;
                share[0] = 1.0f;
                while (sp > 0) {
                    sp--;
                    int p = stack[sp][0], x = stack[sp][1], y = stack[sp][2];
                    float sh = share[sp];
                    const ss_tree_level *L = &t->lv[p];
                    size_t i = ((size_t)f * L->w + y) * L->w + x;
                    if (p == 0) {
                        /* Level 0 is always taken: only the horizon test needs its angle, and
                         * none above the horizon of m (e <= 2) can fail it. */
                        double ex = m[0] - L->x[i], ey = m[1] - L->y[i], ez = m[2] - L->z[i];
                        if (!(ex * ex + ey * ey + ez * ez <= 2.0) && angle_between(m, L, i) - tau - L->rho[i] >= HALF_PI)
                            continue;
                        if (!cut_push(ct, L, i, sh))
                            return 0;
                        continue;
                    }
                    double d = angle_between(m, L, i), rho = L->rho[i];
                    double lo = d - tau - rho, hi = d + tau + rho;
                    if (lo >= HALF_PI)
                        continue; /* below every texel's horizon */
                    /* A soft cut: a node whose ratio r lies in (1/2, 1) is taken with weight
                     * 2 (1 - r) and its children with the rest, so the cut, and with it the
                     * error, changes continuously from one output texel to the next (a hard
                     * threshold makes coherent steps along rows and columns: seams). */
                    double keep = 0.0;
                    if (p == 0)
                        keep = 1.0;
                    else if (lo > force + rho) {
                        double r = node_ratio(c, L, i, rho, lo, hi);
                        keep = r <= 0.5 ? 1.0 : r >= 1.0 ? 0.0 : 2.0 * (1.0 - r);
                        /* The level-0 region of the sub-texel correction fades in as well. */
                        if (force > 0) {
                            double fade = (lo / (force + rho) - 1.0) * 2.0;
                            keep *= fade >= 1.0 ? 1.0 : fade;
                        }
                    }
                    if (keep > 0) {
                        if (!cut_push(ct, L, i, (float)(sh * keep)))
                            return 0;
                        if (keep >= 1.0)
                            continue;
                    }
                    float rest = (float)(sh * (1.0 - keep));
                    for (int ch = 3; ch >= 0; ch--) {
                        stack[sp][0] = p - 1;
                        stack[sp][1] = 2 * x + (ch & 1);
                        stack[sp][2] = 2 * y + (ch >> 1);
                        share[sp] = rest;
                        sp++;
                    }
                }
            }
    return 1;
}

/* The two tiles along one axis whose centres surround texel x, and the weight of the first:
 * tile centres sit at (i + 0.5) T; beyond the outer centres the nearest tile takes it all. */
static void tile_pair(int x, int T, int tiles, int *i0, int *i1, double *w0)
{
    double u = (x + 0.5) / T - 0.5;
    int a = (int)floor(u);
    double f = u - a;
    if (a < 0) {
        a = 0;
        f = 0;
    }
    if (a >= tiles - 1) {
        a = tiles - 1;
        f = 0;
    }
    *i0 = a;
    *i1 = f > 0 ? a + 1 : a;
    *w0 = 1.0 - f;
}

static void conv_job(void *vctx, int index)
{
    conv_ctx *c = vctx;
    if (atomic_load(&c->stop) || ss_run_cancelled(c->run)) {
        atomic_store(&c->stop, 1);
        return;
    }
    int w = c->w, T = c->T, tiles = c->tiles;
    int face = index / (tiles * tiles), r = index % (tiles * tiles), ti = r % tiles, tj = r / tiles;
    /* Footprint: every texel for which this tile is one of its surrounding tiles, i.e.
     * (x + 0.5) / T - 0.5 in (i - 1, i + 1), plus the clamped borders. */
    int fx0 = ti == 0 ? 0 : (int)floor(T * (ti - 0.5) - 0.5), fx1 = ti == tiles - 1 ? w : (int)ceil(T * (ti + 1.5) - 0.5) + 1;
    int fy0 = tj == 0 ? 0 : (int)floor(T * (tj - 0.5) - 0.5), fy1 = tj == tiles - 1 ? w : (int)ceil(T * (tj + 1.5) - 0.5) + 1;
    fx0 = fx0 < 0 ? 0 : fx0;
    fy0 = fy0 < 0 ? 0 : fy0;
    fx1 = fx1 > w ? w : fx1;
    fy1 = fy1 > w ? w : fy1;

    double m[3];
    ss_face_st_to_dir(face, 2.0 * (ti + 0.5) * T / w - 1.0, 2.0 * (tj + 0.5) * T / w - 1.0, m);
    /* A partial last tile: centre on what it covers. Not for T = 1: a texel's own tile is never
     * partial, and [fx0, fx1) is one texel wider than what it covers, so this moved the cut of
     * every face's last row and column half a texel off its texel (measured, Charlie level 1 of
     * 64: a seam score of 6.9 at the last row of +X). */
    if (T > 1 && (ti == tiles - 1 || tj == tiles - 1))
        ss_face_st_to_dir(face, (double)(fx0 + fx1) / w - 1.0, (double)(fy0 + fy1) / w - 1.0, m);
    double nm = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]), tau = 0;
    for (int i = 0; i < 3; i++)
        m[i] /= nm;
    for (int y = fy0; y < fy1; y++) {
        int j0, j1;
        double wy;
        tile_pair(y, T, tiles, &j0, &j1, &wy);
        if (j0 != tj && j1 != tj)
            continue;
        for (int x = fx0; x < fx1; x++) {
            int i0, i1;
            double wx;
            tile_pair(x, T, tiles, &i0, &i1, &wx);
            if (i0 != ti && i1 != ti)
                continue;
            float d[3];
            ss_texel_dir(face, x, y, w, d);
            double ex = m[0] - d[0], ey = m[1] - d[1], ez = m[2] - d[2];
            double ang = 2.0 * asin(fmin(1.0, 0.5 * sqrt(ex * ex + ey * ey + ez * ez)));
            if (ang > tau)
                tau = ang;
        }
    }
    tau = tau * (1.0 + 1e-6) + 1e-6;

    cut ct = {{0}, 0, 0, NULL};
    if (!build_cut(c, m, tau, &ct)) {
        free(ct.mem);
        atomic_store(&c->nomem, 1);
        atomic_store(&c->stop, 1);
        return;
    }
    for (int y = fy0; y < fy1; y++) {
        int j0, j1;
        double wy;
        tile_pair(y, T, tiles, &j0, &j1, &wy);
        if (j0 != tj && j1 != tj)
            continue;
        for (int x = fx0; x < fx1; x++) {
            int i0, i1;
            double wx;
            tile_pair(x, T, tiles, &i0, &i1, &wx);
            if (i0 != ti && i1 != ti)
                continue;
            float fd[3];
            ss_texel_dir(face, x, y, w, fd);
            double *acc = c->slots + ((((size_t)face * w + y) * w + x) * 4 + (size_t)((ti & 1) + 2 * (tj & 1))) * 4;
            acc[0] = acc[1] = acc[2] = acc[3] = 0;
            ss_kernel_accumulate_nodes(&c->k, (const float *const *)ct.a, ct.n, fd, acc);
        }
    }
    free(ct.mem);
}

typedef struct blend_ctx {
    conv_ctx *c;
} blend_ctx;

/* One face row: blend the tile results, add the sub-texel correction, divide. */
static void blend_job(void *vctx, int row)
{
    conv_ctx *c = ((blend_ctx *)vctx)->c;
    if (atomic_load(&c->stop))
        return;
    int w = c->w, face = row / w, y = row % w;
    int j0, j1;
    double wy;
    tile_pair(y, c->T, c->tiles, &j0, &j1, &wy);
    for (int x = 0; x < w; x++) {
        int i0, i1;
        double wx;
        tile_pair(x, c->T, c->tiles, &i0, &i1, &wx);
        const double *s = c->slots + (((size_t)face * w + y) * w + x) * 16;
        float fd[3];
        ss_texel_dir(face, x, y, w, fd);
        double d[3] = {fd[0], fd[1], fd[2]}, corr[4] = {0, 0, 0, 0};
        /* The correction is the same for every cut (each holds level 0 near the axis). */
        ss_subtexel_correct(&c->k, c->tree, c->q, c->radius, d, corr);
        int ti[2] = {i0, i1}, tj[2] = {j0, j1};
        double wts[2][2] = {{wx * wy, (1 - wx) * wy}, {wx * (1 - wy), (1 - wx) * (1 - wy)}};
        double ld[3] = {0, 0, 0};
        for (int b = 0; b < 2; b++)
            for (int a = 0; a < 2; a++) {
                double wt = wts[b][a];
                if (wt == 0)
                    continue;
                /* Each cut gives a complete estimate; blend the normalised results. */
                const double *v = s + ((ti[a] & 1) + 2 * (tj[b] & 1)) * 4;
                double den = v[0] + corr[0];
                for (int ch = 0; ch < 3; ch++)
                    ld[ch] += den > 0 ? wt * (v[ch + 1] + corr[ch + 1]) / den : 0.0;
            }
        float *o = ss_cubemap_texel(c->run->out, c->level, face, x, y);
        for (int ch = 0; ch < 3; ch++)
            o[ch] = (float)ld[ch];
        o[3] = 1.0f;
    }
}

ss_status ss_method_convolve(const ss_run *run, int level, ss_error *err)
{
    conv_ctx *c = malloc(sizeof *c);
    if (!c)
        return ss_error_set(err, SS_ERR_NOMEM, "convolve: cannot allocate %zu bytes", sizeof *c);
    memset(c, 0, sizeof *c);
    ss_tree tree;
    ss_status st = ss_tree_build(&tree, run->src, err);
    if (st != SS_OK) {
        free(c);
        return st;
    }
    c->run = run;
    c->level = level;
    c->w = ss_level_size(run->out->size, level);
    {
        /* A tile's footprint must stay small against the lobe (alpha), or its cut must be as
         * fine as its nearest texel needs everywhere: measured, T = 1 (a cut per texel) is the
         * fastest on the narrow levels, and alpha / texel angle gives that. */
        int T = (int)floor(ss_lobe_alpha(run->roughness[level]) * c->w / 2);
        c->T = T < 1 ? 1 : T > TILE ? TILE : T > c->w ? c->w : T;
    }
    c->tiles = (c->w + c->T - 1) / c->T;
    size_t texels = 6 * (size_t)c->w * (size_t)c->w;
    c->slots = texels <= SIZE_MAX / 16 / sizeof(double) ? malloc(texels * 16 * sizeof(double)) : NULL;
    if (!c->slots) {
        ss_tree_free(&tree);
        free(c);
        return ss_error_set(err, SS_ERR_NOMEM, "convolve: cannot allocate the tile sums of level %d", level);
    }
    ss_kernel_init(&c->k, run->opt->lobe, run->opt->weight, ss_lobe_alpha(run->roughness[level]));
    c->tree = &tree;
    c->q = SS_SUBTEXEL_Q;
    c->radius = ss_subtexel_radius(&c->k, &tree, c->q);
    c->eps = run->opt->tolerance > 0 ? run->opt->tolerance : SS_CONVOLVE_EPS;
    if (run->opt->lobe == SS_LOBE_CHARLIE && !(run->opt->tolerance > 0))
        c->eps = ss_lobe_alpha(run->roughness[level]) <= SS_LOBE_CHARLIE_MIN_ALPHA ? SS_CONVOLVE_CHARLIE_FLOOR_EPS
                                                                                  : c->eps * SS_CONVOLVE_CHARLIE_EPS_SCALE;
    const ss_tree_level *top = &tree.lv[tree.levels - 1];
    double ysum = 0, osum = 0;
    for (size_t i = 0; i < top->n; i++) {
        ysum += 0.2126 * top->lr[i] + 0.7152 * top->lg[i] + 0.0722 * top->lb[i];
        osum += top->om[i];
    }
    c->ybar = osum > 0 ? ysum / osum : 0;
    atomic_init(&c->stop, 0);
    atomic_init(&c->nomem, 0);
    build_tables(c);
    ss_parallel_for(run->opt->executor, run->opt->threads, 6 * c->tiles * c->tiles, conv_job, c);
    blend_ctx bc = {c};
    if (!atomic_load(&c->stop))
        ss_parallel_for(run->opt->executor, run->opt->threads, 6 * c->w, blend_job, &bc);
    ss_tree_free(&tree);
    free(c->slots);
    int nomem = atomic_load(&c->nomem), stop = atomic_load(&c->stop);
    free(c);
    if (nomem)
        return ss_error_set(err, SS_ERR_NOMEM, "convolve: cannot allocate the cut of a tile at level %d", level);
    if (stop)
        return ss_error_set(err, SS_ERR_INTERRUPTED, "convolve: interrupted at level %d", level);
    return SS_OK;
}
