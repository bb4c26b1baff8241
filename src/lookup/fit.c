/* The per-cell fit of the fitted lookup.
 *
 * For a cell (n.v, r) and every training sample (an environment e seen in a world orientation
 * Q of the shading frame) the truth is the shaded integral T = Int L_e(Q l) f(v, l) (n.l) dl of
 * the lobe with F = 1 (the FGD table carries the Fresnel factor), and the split-sum value is
 * FGD * LD_e(d, r_lod) with FGD = Int f (n.l) dl. The fit picks the fetch direction d (an angle
 * phi from n towards R in the plane of incidence, negative on the view side) and r_lod that
 * minimise sum_e,Q |LD_e(d, r_lod) - T / FGD| / mean_e: the shaded error relative to each
 * environment's mean radiance, in L1 as the project's rel_l1 measures it. There is no free
 * scale: with LD normalised, a constant environment is reproduced whatever d and r_lod are, so
 * the white furnace stays exact. Two taps blend two such fetches with weights w and 1 - w; four
 * taps blend four with weights w0, w1, w2 and 1 - w0 - w1 - w2, all of them along the plane of
 * incidence: a stretched, clipped lobe sampled along its major axis (Cocco, Zanni & Chermain
 * 2024; a runtime filtered importance sampling with fitted rather than derived taps, Krivanek &
 * Colbert 2008). The weights sum to 1, so four taps keep the furnace exact as well.
 *
 * T is a deterministic quadrature: the smooth part by the lobe's own sampling strategies on a
 * stratified points x points grid (balance heuristic when there are two: Veach 1997), each cap
 * by an equal-solid-angle point set over the cap, dense enough for the lobe. Every cell uses
 * the same samples (common random numbers), and each row of the table is fitted from n.v = 1
 * down, every cell's search starting at its neighbour's solution (continuation), so the table
 * follows one branch of the objective and stays smooth where a cell has two near-equal minima.
 * The 4-tap table continues across rows as well: its rows are fitted in sequence from the
 * smoothest fitted one up, each cell starting from the better of its neighbour's solution and
 * the same cell of the previous row, its cost carrying the error at the half-row between the
 * two of the fetch the table's bilinear interpolation reads there (half_row). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "brdf/brdf.h"
#include "lookup/fit.h"
#include "splitsum/render.h"

#define LK_MIN_FIT_ROW 3 /* rows r < 3/31: the lobe is about a texel of the 256 cube wide; karis there */

double lk_grid_nov(int i)
{
    return i == 0 ? 0.01 : (double)i / (SS_LOOKUP_TABLE_SIZE - 1);
}

double lk_grid_r(int j)
{
    return (double)j / (SS_LOOKUP_TABLE_SIZE - 1);
}

typedef struct qpoint {
    double l[3], w;
} qpoint;

typedef struct sample {
    double y, weight; /* T / FGD and 1 / mean_e */
    float n[3], tr[3]; /* world normal and the unit tangent towards R */
    const ss_cubemap *ld;
    /* for the sheen kernel experiment (lk_fit_sheen_mix): the Lambert cube at n (E / pi, 1 for
     * a constant environment; with low_band its high-pass copy, what lk_fit_lambert_weight
     * blends in) and the GGX chain */
    float lambert;
    const ss_cubemap *ggx;
} sample;

static void lobe_material(ss_lookup_lobe lobe, double r, ss_charlie_visibility vis, rd_material *m)
{
    rd_material_init(m, lobe == SS_LOOKUP_CHARLIE ? SS_RENDER_SHEEN : SS_RENDER_METAL, r, vis);
    for (int c = 0; c < 3; c++) {
        m->f0[c] = 1.0;
        m->sheen[c] = lobe == SS_LOOKUP_CHARLIE ? 1.0 : 0.0;
        m->albedo[c] = 0.0;
    }
    m->f90 = 1.0;
}

/* The smooth-part quadrature of the lobe in the local frame; returns the point count. */
static int lobe_points(const rd_material *m, const double v[3], int side, qpoint *q)
{
    int ns = rd_strategy_count(m), count = 0;
    for (int s = 0; s < ns; s++)
        for (int a = 0; a < side; a++)
            for (int b = 0; b < side; b++) {
                double l[3], f[3], pdf = 0.0;
                if (!rd_brdf_sample(m, s, v, (a + 0.5) / side, (b + 0.5) / side, l))
                    continue;
                for (int k = 0; k < ns; k++)
                    pdf += rd_brdf_pdf(m, k, v, l);
                rd_brdf_cos(m, v, l, f);
                if (!(pdf > 0.0) || !(f[0] > 0.0))
                    continue;
                memcpy(q[count].l, l, sizeof l);
                q[count++].w = f[0] / (pdf * side * side);
            }
    return count;
}

static void rotate(const double m[9], const double a[3], double out[3])
{
    for (int r = 0; r < 3; r++)
        out[r] = m[3 * r] * a[0] + m[3 * r + 1] * a[1] + m[3 * r + 2] * a[2];
}

static void rotate_t(const double m[9], const double a[3], double out[3])
{
    for (int r = 0; r < 3; r++)
        out[r] = m[r] * a[0] + m[3 + r] * a[1] + m[6 + r] * a[2];
}

/* Int over the cap of f (n.l), local frame: the cap's equal-solid-angle point set (the same
 * one that splats the cap into the cube). */
static double cap_integral(const rd_material *m, const double v[3], const double c[3], double cos_radius, double lobe_width)
{
    double sin_radius = sqrt(fmax(0.0, 1.0 - cos_radius * cos_radius));
    if (c[2] < -sin_radius)
        return 0.0; /* wholly below the horizon */
    double radius = acos(cos_radius), ratio = radius / lobe_width;
    int n = (int)ceil(48.0 * ratio * ratio);
    n = n < 48 ? 48 : n > 1024 ? 1024 : n;
    lk_cap_points pts;
    lk_cap_points_init(&pts, c, cos_radius, n);
    double sum = 0.0;
    for (int i = 0; i < n; i++) {
        double l[3], f[3];
        lk_cap_point(&pts, i, l);
        rd_brdf_cos(m, v, l, f);
        sum += f[0];
    }
    return sum * 2.0 * M_PI * (1.0 - cos_radius) / n;
}

/* A fetch set: tap k at angle phi[k] from n (towards R) reading roughness r[k]; the last tap
 * weighs 1 minus the others. Parameter vectors: (phi0, r0), (phi0, r0, phi1, r1, w0) or
 * (phi0, r0, .. phi3, r3, w0, w1, w2): angles at the even indices below 2 taps. */
#define LK_DIMS(taps) (3 * (taps)-1)
#define LK_MAX_DIMS LK_DIMS(SS_LOOKUP_MAX_TAPS)

static int is_angle(int taps, int k)
{
    return k < 2 * taps && k % 2 == 0;
}

/* The taps' weights of parameter vector p, the last one 1 minus the others (in float, as the
 * table stores them); 0 when they do not make a convex combination. */
static int tap_weights(int taps, const double *p, float *w)
{
    w[0] = 1.0f;
    if (taps == 1)
        return 1;
    float last = 1.0f;
    for (int k = 0; k + 1 < taps; k++) {
        w[k] = (float)p[2 * taps + k];
        last -= w[k];
    }
    if (last < 0.0f) { /* float rounding of weights that sum to 1 may leave a hair below 0 */
        if (last < -1e-6f)
            return 0;
        last = 0.0f;
    }
    w[taps - 1] = last;
    return 1;
}

/* A fetch set as the sums read it: per tap the cosine and sine of its angle from n, its level
 * (0 .. 1 of the chain) and its weight. */
typedef struct fetch_set {
    int taps;
    float c[SS_LOOKUP_MAX_TAPS], sn[SS_LOOKUP_MAX_TAPS], lod01[SS_LOOKUP_MAX_TAPS], w[SS_LOOKUP_MAX_TAPS];
} fetch_set;

/* 0 when p's weights lie outside the simplex. */
static int fetch_set_init(int taps, const double *p, fetch_set *f)
{
    f->taps = taps;
    for (int k = 0; k < taps; k++) {
        f->c[k] = (float)cos(p[2 * k]);
        f->sn[k] = (float)sin(p[2 * k]);
        f->lod01[k] = (float)p[2 * k + 1];
    }
    return tap_weights(taps, p, f->w);
}

/* The lookup's LD for sample s: the weighted sum of its trilinear fetches. */
static float fetch_value(const fetch_set *f, const sample *s)
{
    float v = 0.0f, top = (float)(s->ld->levels - 1);
    for (int k = 0; k < f->taps; k++) {
        float d[3] = {f->c[k] * s->n[0] + f->sn[k] * s->tr[0], f->c[k] * s->n[1] + f->sn[k] * s->tr[1],
                      f->c[k] * s->n[2] + f->sn[k] * s->tr[2]};
        float ld[4];
        ss_cubemap_sample_trilinear(s->ld, f->lod01[k] * top, d, ld);
        v += f->w[k] * ld[0];
    }
    return v;
}

/* Weighted absolute error of a fetch set. */
static double objective(const sample *s, int count, int taps, const double *p)
{
    fetch_set f;
    if (!fetch_set_init(taps, p, &f))
        return HUGE_VAL; /* outside the simplex: the search steps back */
    double sum = 0.0;
    for (int i = 0; i < count; i++)
        sum += s[i].weight * fabs(fetch_value(&f, &s[i]) - s[i].y);
    return sum;
}

/* t of normalize(mix(n, R, t)) that points at angle phi from n, R at angle theta. */
static float lerp_factor(double phi, double theta)
{
    if (theta < 1e-9)
        return 1.0f;
    double tp = tan(phi);
    return (float)(tp / (sin(theta) + tp * (1.0 - cos(theta))));
}

static double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

/* The parameters (angles as phi / theta) of a cell at view angle theta, from the float values
 * the table stores: phi = atan2(t sin theta, 1 - t (1 - cos theta)) inverts lerp_factor, as
 * normalize(mix(n, R, t)) has those components along n and the tangent. A row's start from the
 * previous row is then the same whether that row was just fitted or read back from the
 * committed table, which is what lets tests/test_lookup.c refit one row of the chain alone. */
static void cell_params(const lk_cell *c, int taps, double theta, double *p)
{
    for (int k = 0; k < taps; k++) {
        double t = c->t[k];
        p[2 * k] = theta < 1e-6 ? 1.0 : atan2(t * sin(theta), 1.0 - t * (1.0 - cos(theta))) / theta;
        p[2 * k + 1] = c->r_lod[k];
    }
    for (int k = 0; k + 1 < taps; k++)
        p[2 * taps + k] = c->w[k];
}

/* The search parameters (angles in radians) of the fetch between stored cells a and b at
 * fraction f, interpolated as lookup.c's block_sample interpolates the texels. */
static void blend_params(const lk_cell *a, const lk_cell *b, float f, int taps, double theta, double *q)
{
    lk_cell c = *a;
    for (int k = 0; k < taps; k++) {
        c.t[k] = a->t[k] + f * (b->t[k] - a->t[k]);
        c.r_lod[k] = a->r_lod[k] + f * (b->r_lod[k] - a->r_lod[k]);
        c.w[k] = a->w[k] + f * (b->w[k] - a->w[k]);
    }
    cell_params(&c, taps, theta, q);
    for (int k = 0; k < 2 * taps; k += 2)
        q[k] *= theta;
}

/* The search's cost: the objective plus, when continuing from a neighbour's solution p0, a
 * proximal term that makes a step of LK_PROX_STEP in any parameter (angles as phi / theta)
 * cost LK_PROX of the objective there, so that a row follows one branch of the objective unless
 * another is clearly better. */
#define LK_PROX 0.02
#define LK_PROX_STEP 0.05
typedef struct search {
    const sample *s;
    int count, taps, dims;
    int mix; /* 0: the lookup's taps; LK_MIX_LAMBERT or LK_MIX_GGX: lk_fit_sheen_mix's kernels */
    double theta, lo[LK_MAX_DIMS], hi[LK_MAX_DIMS], p0[LK_MAX_DIMS], prox;
    /* the 4-tap table's continuation across rows: the same cell of the previous row as stored,
     * and the samples at the half-row r between the two (NULL: none) */
    const lk_cell *prev;
    const struct problem *half;
} search;

/* A Charlie tap (phi0, r0) weighing a blended with a second kernel weighing 1 - a: the Lambert
 * cube at n (p = phi0, r0, a) or a GGX LD tap (p = phi0, r0, phi1, r1, a). Both kernels are
 * normalised, so the blend keeps the furnace exact. */
#define LK_MIX_LAMBERT 1
#define LK_MIX_GGX 2
static double objective_mix(const search *z, const double *p)
{
    float c0 = (float)cos(p[0]), s0 = (float)sin(p[0]), l0 = (float)p[1];
    float c1 = (float)cos(p[2]), s1 = (float)sin(p[2]), l1 = (float)p[3];
    float a = (float)p[z->mix == LK_MIX_LAMBERT ? 2 : 4];
    double sum = 0.0;
    for (int i = 0; i < z->count; i++) {
        const sample *s = &z->s[i];
        float d[3], ld[4], other;
        for (int c = 0; c < 3; c++)
            d[c] = c0 * s->n[c] + s0 * s->tr[c];
        ss_cubemap_sample_trilinear(s->ld, l0 * (float)(s->ld->levels - 1), d, ld);
        if (z->mix == LK_MIX_LAMBERT) {
            other = s->lambert;
        } else {
            float g[4];
            for (int c = 0; c < 3; c++)
                d[c] = c1 * s->n[c] + s1 * s->tr[c];
            ss_cubemap_sample_trilinear(s->ggx, l1 * (float)(s->ggx->levels - 1), d, g);
            other = g[0];
        }
        sum += s->weight * fabs(a * ld[0] + (1.0f - a) * other - s->y);
    }
    return sum;
}

/* The objective of search z's fetch set (no proximal term). */
static double plain(const search *z, const double *p)
{
    return z->mix ? objective_mix(z, p) : objective(z->s, z->count, z->taps, p);
}

/* The proximal term towards anchor a of weight prox. */
static double proximal(const search *z, const double *p, const double *a, double prox)
{
    double d2 = 0.0;
    for (int k = 0; k < z->dims; k++) {
        double d = p[k] - a[k];
        if (is_angle(z->taps, k))
            d /= fmax(z->theta, 1e-6);
        d2 += d * d;
    }
    return prox * d2 / (LK_PROX_STEP * LK_PROX_STEP);
}

static double half_row(const search *z, const double *p);

/* The objective plus the proximal term towards the neighbouring cell of the row (p0) and, in
 * the 4-tap table's continuation across rows, the error at the half-row between this row and
 * the previous one of the fetch the table's bilinear interpolation reads there. */
static double cost(const search *z, const double *p)
{
    double j = plain(z, p);
    if (z->prox > 0.0)
        j += proximal(z, p, z->p0, z->prox);
    if (z->half)
        j += half_row(z, p);
    return j;
}

/* Compass search (Torczon 1997) from p with steps h, halved until every step is below 1e-4;
 * returns the cost at the end. */
static double compass(const search *z, double *p, double *h)
{
    double best = cost(z, p);
    for (;;) {
        int small = 1, moved = 0;
        for (int k = 0; k < z->dims; k++)
            small &= h[k] <= 1e-4;
        if (small)
            break;
        for (int k = 0; k < 2 * z->dims && !moved; k++) {
            int dim = k / 2;
            double q[LK_MAX_DIMS];
            for (int m = 0; m < z->dims; m++)
                q[m] = p[m];
            q[dim] = clampd(p[dim] + (k & 1 ? -h[dim] : h[dim]), z->lo[dim], z->hi[dim]);
            if (q[dim] == p[dim])
                continue;
            double j = cost(z, q);
            if (j < best) {
                best = j;
                p[dim] = q[dim];
                moved = 1;
            }
        }
        if (!moved)
            for (int k = 0; k < z->dims; k++)
                h[k] *= 0.5;
    }
    return best;
}

/* The samples of one cell: the truth of every (environment, orientation) and its frame. */
typedef struct problem {
    sample *s;
    int count;
    double wsum, theta, lo, hi, r;
    ss_lookup_lobe lobe;
} problem;

/* The objective at the half-row (z->half) of the fetch halfway between the previous row's cell
 * z->prev and this cell's p, interpolated as lookup.c's block_sample interpolates the stored
 * floats t, r_lod and w: a sphere of a roughness between two rows reads that fetch, which
 * neither row's own objective sees (docs/render.md: the first 4-tap table was worse than 2 taps
 * at r = 0.4, between rows 12 and 13, on four of five maps). */
static double half_row(const search *z, const double *p)
{
    float w[SS_LOOKUP_MAX_TAPS];
    if (!tap_weights(z->taps, p, w))
        return HUGE_VAL;
    lk_cell cur = *z->prev;
    for (int k = 0; k < z->taps; k++) {
        cur.t[k] = lerp_factor(p[2 * k], z->theta);
        cur.r_lod[k] = (float)p[2 * k + 1];
        cur.w[k] = w[k];
    }
    double q[LK_MAX_DIMS];
    blend_params(z->prev, &cur, 0.5f, z->taps, z->theta, q);
    return objective(z->half->s, z->half->count, z->taps, q);
}

static int problem_init(const lk_training *tr, ss_lookup_lobe lobe, double nov, double r, problem *pb)
{
    const lk_fit_options *o = &tr->opt;
    double theta = acos(clampd(nov, 0.0, 1.0));
    double v[3] = {sin(theta), 0.0, nov};
    rd_material m;
    lobe_material(lobe, r, o->vis, &m);
    int side = o->points, nq_max = 2 * side * side, count = o->envs * o->rotations;
    qpoint *q = malloc((size_t)nq_max * sizeof *q);
    sample *s = calloc((size_t)count, sizeof *s);
    if (!q || !s) {
        free(q);
        free(s);
        return 0;
    }
    int nq = lobe_points(&m, v, side, q);
    double fgd = 0.0;
    for (int k = 0; k < nq; k++)
        fgd += q[k].w;
    double lobe_width = lobe == SS_LOOKUP_CHARLIE ? 0.5 : fmax(2.0 * m.alpha, 0.02);
    const double nl[3] = {0.0, 0.0, 1.0}, tl[3] = {-1.0, 0.0, 0.0}; /* n and the tangent towards R */
    double wsum = 0.0;
    for (int e = 0; e < o->envs; e++) {
        const lk_env *env = &tr->env[e];
        for (int k = 0; k < o->rotations; k++) {
            const double *rot = tr->rot[k];
            double t = 0.0, tlow = 0.0, d[3], nw[3], tw[3];
            for (int p = 0; p < nq; p++) {
                rotate(rot, q[p].l, d);
                t += q[p].w * lk_env_smooth(env, d);
                if (o->low_band) { /* the true lobe's L2 term, b.l + l^T C l, over the same points */
                    const float(*b)[3] = env->l2.b, (*c)[3] = env->l2.cm;
                    tlow += q[p].w * (b[0][0] * d[0] + b[1][0] * d[1] + b[2][0] * d[2] + c[0][0] * d[0] * d[0] +
                                      c[1][0] * d[1] * d[1] + c[2][0] * d[2] * d[2] +
                                      2.0 * (c[3][0] * d[0] * d[1] + c[4][0] * d[1] * d[2] + c[5][0] * d[0] * d[2]));
                }
            }
            for (int c = 0; c < env->caps; c++) {
                double cl[3];
                rotate_t(rot, env->cap[c].dir, cl);
                t += env->cap[c].radiance * cap_integral(&m, v, cl, env->cap[c].cos_radius, lobe_width);
            }
            sample *sp = &s[e * o->rotations + k];
            rotate(rot, nl, nw);
            rotate(rot, tl, tw);
            for (int c = 0; c < 3; c++) {
                sp->n[c] = (float)nw[c];
                sp->tr[c] = (float)tw[c];
            }
            /* with the low-band correction the chains are high-pass (lk_env), and the shader adds
             * a and the true lobe's L2 term: the taps must match the rest */
            sp->y = fgd > 0.0 ? (t - tlow) / fgd - (o->low_band ? env->l2.a[0] : 0.0) : 0.0;
            sp->weight = 1.0 / env->mean;
            sp->ld = lobe == SS_LOOKUP_CHARLIE ? &env->charlie : &env->ggx;
            sp->ggx = &env->ggx;
            if (env->lambert.data) {
                float irr[4];
                ss_cubemap_sample_bilinear(&env->lambert, 0, sp->n, irr);
                sp->lambert = irr[0];
            }
            wsum += sp->weight;
        }
    }
    free(q);
    pb->s = s;
    pb->count = count;
    pb->wsum = wsum;
    pb->theta = theta;
    pb->r = r;
    pb->lobe = lobe;
    pb->lo = lobe == SS_LOOKUP_CHARLIE ? -(0.5 * M_PI - 0.5 * theta) + 0.02 : -0.5 * theta;
    pb->hi = theta;
    if (theta < 1e-6)
        pb->lo = pb->hi = 0.0;
    return 1;
}

static void search_init(const problem *pb, int taps, search *z)
{
    memset(z, 0, sizeof *z);
    z->s = pb->s;
    z->count = pb->count;
    z->taps = taps;
    z->dims = LK_DIMS(taps);
    z->theta = pb->theta;
    for (int k = 0; k < taps; k++) {
        z->lo[2 * k] = pb->lo;
        z->hi[2 * k] = pb->hi;
        z->lo[2 * k + 1] = 0.0;
        z->hi[2 * k + 1] = 1.0;
    }
    for (int k = 2 * taps; k < z->dims; k++) {
        z->lo[k] = 0.0;
        z->hi[k] = 1.0;
    }
}

/* The coarse-to-fine steps of a search from scratch (start = 0) or from a neighbour (1). */
static void initial_steps(const problem *pb, const search *z, int start, double *h)
{
    for (int k = 0; k < z->dims; k++)
        h[k] = is_angle(z->taps, k) ? (pb->hi - pb->lo) / (start ? 32.0 : 8.0) : start ? 0.025 : 0.1;
}

/* Four taps from two: each tap of the 2-tap optimum two = (phi0, r0, phi1, r1, w) split into
 * two equal halves spread by +-spread along the plane of incidence. At spread 0 the 4-tap search
 * starts at exactly the 2-tap error, but there the pair is a saddle a coordinate search rarely
 * leaves (moving one half moves the pair's centroid too), so solve() also tries spread pairs. */
static void split_two_to_four(const double *two, double spread, double *q)
{
    for (int k = 0; k < 2; k++) {
        q[4 * k] = two[2 * k] - spread;
        q[4 * k + 2] = two[2 * k] + spread;
        q[4 * k + 1] = q[4 * k + 3] = two[2 * k + 1];
    }
    q[8] = q[9] = 0.5 * two[4];
    q[10] = 0.5 * (1.0 - two[4]);
}

/* Four taps in a canonical order: by angle from R towards the view side (ties: the sharper
 * first). The objective does not care which tap is which, but the table is interpolated
 * between rows fitted independently, and a blend of tap 2 of one row with tap 2 of the next is
 * only a fetch between them when both rows number their taps the same way. */
static void sort_four(double *q)
{
    double tap[4][3];
    for (int k = 0; k < 4; k++) {
        tap[k][0] = q[2 * k];
        tap[k][1] = q[2 * k + 1];
        tap[k][2] = k < 3 ? q[8 + k] : 1.0 - q[8] - q[9] - q[10];
    }
    for (int a = 1; a < 4; a++) /* insertion sort: stable, four items */
        for (int b = a; b > 0 && (tap[b][0] > tap[b - 1][0] || (tap[b][0] == tap[b - 1][0] && tap[b][1] < tap[b - 1][1])); b--)
            for (int c = 0; c < 3; c++) {
                double x = tap[b][c];
                tap[b][c] = tap[b - 1][c];
                tap[b - 1][c] = x;
            }
    for (int k = 0; k < 4; k++) {
        q[2 * k] = tap[k][0];
        q[2 * k + 1] = tap[k][1];
        if (k < 3)
            q[8 + k] = tap[k][2];
    }
}

/* One start point qs (clamped to z's box here) searched with z's initial steps; q and *best
 * take the result when it beats *best. */
static void search_from(const problem *pb, const search *z, double *qs, double *best, double *q)
{
    double h[LK_MAX_DIMS];
    for (int k = 0; k < z->dims; k++)
        qs[k] = clampd(qs[k], z->lo[k], z->hi[k]);
    initial_steps(pb, z, 0, h);
    double j = compass(z, qs, h);
    if (j < *best) {
        *best = j;
        memcpy(q, qs, (size_t)z->dims * sizeof *q);
    }
}

/* The sheen's two kernels from its 1-tap optimum q = (phi, r_lod): the Charlie tap alone (a = 1,
 * exactly the 1-tap error) or blended half and half with a GGX tap at R, level r; searched from
 * `fresh` of these (1: both, the better kept; 0: only the blend, kept if clearly better than q). */
static void sheen_two_kernels(const problem *pb, const search *z, int fresh, double *q)
{
    double best = fresh ? INFINITY : 0.98 * plain(z, q), qs[LK_MAX_DIMS];
    search zs = *z;
    zs.prox = 0.0;
    for (int st = fresh ? 0 : 1; st < 2; st++) {
        qs[0] = q[0];
        qs[1] = q[1];
        qs[2] = st ? pb->theta : q[0];
        qs[3] = st ? pb->r : q[1];
        qs[4] = st ? 0.5 : 1.0;
        search_from(pb, &zs, qs, &best, q);
    }
}

/* Solves one cell. p (parameters, angles as phi / theta on the way in and out) is the start
 * when `start`; otherwise one tap starts from the best of a coarse grid, two taps from the
 * one-tap optimum split into a sharper and a blurrier fetch, and four taps from the two-tap
 * optimum (split_two_to_four). The sheen's two taps are two kernels: tap 0 reads the Charlie
 * cube, tap 1 the GGX cube (LK_MIX_GGX), whose wider, differently shaped lobe supplies what
 * one Charlie level lacks (docs/render.md); a row's continuation may stick at a = 1, so every
 * cell also tries the blend afresh. `prev` (NULL: none) is the same cell of the previous row as
 * the table stores it and `half` the samples at the half-row between the two: the cost then
 * carries the error there of the interpolated fetch (half_row), and the search starts from
 * whichever of p and prev costs less, so that the table keeps one branch from row to row
 * unless this row's own error gains more than the half-row loses. */
static void solve(const problem *pb, int taps, int start, double *p, const lk_cell *prev, const problem *half, lk_cell *out)
{
    search z;
    search_init(pb, taps, &z);
    if (pb->lobe == SS_LOOKUP_CHARLIE && taps == 2)
        z.mix = LK_MIX_GGX;
    double q[LK_MAX_DIMS] = {0}, h[LK_MAX_DIMS];
    for (int k = 0; k < z.dims; k++)
        q[k] = is_angle(taps, k) ? p[k] * pb->theta : p[k];
    if (!start) {
        double bj = INFINITY, g[2];
        search z1;
        search_init(pb, 1, &z1);
        for (int a = 0; a < 9; a++)
            for (int b = 0; b <= 10; b++) {
                g[0] = pb->lo + (pb->hi - pb->lo) * a / 8.0;
                g[1] = b / 10.0;
                double j = objective(pb->s, pb->count, 1, g);
                if (j < bj) {
                    bj = j;
                    q[0] = g[0];
                    q[1] = g[1];
                }
            }
        if (taps >= 2) {
            double h1[2] = {(pb->hi - pb->lo) / 8.0, 0.1};
            compass(&z1, q, h1);
        }
        if (z.mix) {
            sheen_two_kernels(pb, &z, 1, q);
        } else if (taps >= 2) {
            q[2] = q[0];
            q[3] = clampd(q[1] + 0.1, 0.0, 1.0);
            q[1] = clampd(q[1] - 0.1, 0.0, 1.0);
            q[4] = 0.5;
        }
        if (taps == 4) { /* the 2-tap cell's own search, then its split */
            search z2;
            double h2[5];
            search_init(pb, 2, &z2);
            initial_steps(pb, &z2, 0, h2);
            for (int k = 0; k < z2.dims; k++)
                q[k] = clampd(q[k], z2.lo[k], z2.hi[k]);
            compass(&z2, q, h2);
            double two[5], best = INFINITY, qs[LK_MAX_DIMS];
            memcpy(two, q, sizeof two);
            for (int s = 0; s < 3; s++) { /* spreads 0, 1/16 and 1/8 of the angle range */
                split_two_to_four(two, (pb->hi - pb->lo) * (s == 0 ? 0.0 : s == 1 ? 0.0625 : 0.125), qs);
                search_from(pb, &z, qs, &best, q);
            }
        }
    }
    initial_steps(pb, &z, start, h);
    for (int k = 0; k < z.dims; k++) {
        q[k] = clampd(q[k], z.lo[k], z.hi[k]);
        z.p0[k] = q[k];
    }
    if (start)
        z.prox = LK_PROX * plain(&z, q);
    if (prev) {
        double qp[LK_MAX_DIMS];
        z.prev = prev;
        z.half = half;
        cell_params(prev, taps, pb->theta, qp);
        for (int k = 0; k < z.dims; k++)
            qp[k] = clampd(is_angle(taps, k) ? qp[k] * pb->theta : qp[k], z.lo[k], z.hi[k]);
        if (cost(&z, qp) < cost(&z, q))
            memcpy(q, qp, sizeof q);
    }
    compass(&z, q, h);
    if (z.mix && start)
        sheen_two_kernels(pb, &z, 0, q);
    if (taps == 4)
        sort_four(q);
    double karis[2] = {pb->theta, pb->r};
    out->taps = taps;
    out->err_karis = objective(pb->s, pb->count, 1, karis) / pb->wsum;
    out->err = plain(&z, q) / pb->wsum;
    tap_weights(taps, q, out->w);
    for (int k = 0; k < taps; k++) {
        out->t[k] = lerp_factor(q[2 * k], pb->theta);
        out->r_lod[k] = (float)q[2 * k + 1];
    }
    for (int k = taps; k < SS_LOOKUP_MAX_TAPS; k++) {
        out->t[k] = out->t[0];
        out->r_lod[k] = out->r_lod[0];
        out->w[k] = 0.0f;
    }
    for (int k = 0; k < z.dims; k++)
        p[k] = is_angle(taps, k) ? (pb->theta > 1e-6 ? q[k] / pb->theta : 1.0) : q[k];
}

static void cell_default(double r, int taps, lk_cell *c)
{
    memset(c, 0, sizeof *c);
    c->taps = taps;
    for (int k = 0; k < SS_LOOKUP_MAX_TAPS; k++) {
        c->t[k] = 1.0f;
        c->r_lod[k] = (float)r;
        c->w[k] = k < taps ? 1.0f / (float)taps : 0.0f;
    }
}

/* The start vector of a row's first cell (unused: it starts from scratch), sized for any taps. */
static void row_start(double r, int taps, double *p)
{
    for (int k = 0; k < LK_DIMS(taps); k++)
        p[k] = is_angle(taps, k) ? 1.0 : k < 2 * taps ? r : 1.0 / taps;
}

void lk_fit_cell(const lk_training *tr, ss_lookup_lobe lobe, double nov, double r, lk_cell *out)
{
    problem pb;
    double p[LK_MAX_DIMS];
    row_start(r, 1, p);
    cell_default(r, 1, out);
    if (!problem_init(tr, lobe, nov, r, &pb))
        return;
    solve(&pb, 1, 0, p, NULL, NULL, out);
    free(pb.s);
}

void lk_fit_sheen_mix(const lk_training *tr, double nov, double r, lk_sheen_mix *out)
{
    memset(out, 0, sizeof *out);
    problem pb;
    double p[LK_MAX_DIMS];
    row_start(r, 1, p);
    lk_cell one;
    if (!problem_init(tr, SS_LOOKUP_CHARLIE, nov, r, &pb))
        return;
    solve(&pb, 1, 0, p, NULL, NULL, &one); /* the 1-tap optimum: p = (phi / theta, r_lod) */
    out->err_one = one.err;
    out->err_karis = one.err_karis;
    double phi = p[0] * pb.theta;
    for (int mix = LK_MIX_LAMBERT; mix <= LK_MIX_GGX; mix++) {
        search z;
        search_init(&pb, mix == LK_MIX_LAMBERT ? 1 : 2, &z);
        z.mix = mix;
        if (mix == LK_MIX_LAMBERT) {
            z.dims = 3;
            z.lo[2] = 0.0;
            z.hi[2] = 1.0;
        }
        /* starts: the 1-tap optimum alone (a = 1: exactly its error, so the blend can only gain)
         * and half of it blended with the second kernel (GGX: read at R, level r) */
        double best = INFINITY, q[LK_MAX_DIMS], h[LK_MAX_DIMS], keep[LK_MAX_DIMS] = {0};
        for (int st = 0; st < 2; st++) {
            q[0] = phi;
            q[1] = p[1];
            if (mix == LK_MIX_LAMBERT) {
                q[2] = st ? 0.5 : 1.0;
            } else {
                q[2] = st ? pb.theta : phi;
                q[3] = st ? r : p[1];
                q[4] = st ? 0.5 : 1.0;
            }
            for (int k = 0; k < z.dims; k++)
                q[k] = clampd(q[k], z.lo[k], z.hi[k]);
            initial_steps(&pb, &z, 0, h);
            double j = compass(&z, q, h);
            if (j < best) {
                best = j;
                memcpy(keep, q, sizeof keep);
            }
        }
        if (mix == LK_MIX_LAMBERT) {
            out->err_lambert = best / pb.wsum;
            out->a_lambert = keep[2];
        } else {
            out->err_ggx = best / pb.wsum;
            out->a_ggx = keep[4];
        }
    }
    free(pb.s);
}

/* The Lambert blend (splitsum/lookup.h, ss_lookup_lambert_weight): with the cell's taps fixed,
 * sum_i w_i |u_i + beta (h_i - u_i) - y_i| over beta in [0, 1], u_i the taps' high-pass value, h_i
 * the high-pass Lambert cube at n. As a function of beta it is sum_i w_i |b_i| |beta - x_i| (b_i =
 * h_i - u_i, x_i = (y_i - u_i) / b_i) plus the terms with b_i = 0: convex and piecewise linear,
 * so its minimiser is the weighted median of the x_i, clamped to [0, 1]. */
typedef struct breakpoint {
    double x, w;
    int i;
} breakpoint;

static int breakpoint_cmp(const void *pa, const void *pb)
{
    const breakpoint *a = pa, *b = pb;
    return a->x < b->x ? -1 : a->x > b->x ? 1 : a->i - b->i; /* ties by index: the same order on every run */
}

static double blend_error(const double *u, const sample *s, int count, double beta)
{
    double sum = 0.0;
    for (int i = 0; i < count; i++)
        sum += s[i].weight * fabs(u[i] + beta * (s[i].lambert - u[i]) - s[i].y);
    return sum;
}

double lk_fit_lambert_weight(const lk_training *tr, ss_lookup_lobe lobe, double nov, double r, const lk_cell *cell,
                             double *err, double *err_taps)
{
    problem pb;
    *err = *err_taps = NAN;
    if (!tr->opt.lambert || !problem_init(tr, lobe, nov, r, &pb))
        return 0.0;
    double p[LK_MAX_DIMS];
    cell_params(cell, cell->taps, pb.theta, p);
    for (int k = 0; k < 2 * cell->taps; k += 2)
        p[k] *= pb.theta;
    fetch_set f;
    double *u = malloc((size_t)pb.count * sizeof *u);
    breakpoint *b = malloc((size_t)pb.count * sizeof *b);
    if (!u || !b || !fetch_set_init(cell->taps, p, &f)) {
        free(u);
        free(b);
        free(pb.s);
        return 0.0;
    }
    int nb = 0;
    double total = 0.0;
    for (int i = 0; i < pb.count; i++) {
        const sample *s = &pb.s[i];
        u[i] = fetch_value(&f, s);
        double slope = s->lambert - u[i];
        if (slope != 0.0) {
            b[nb].x = (s->y - u[i]) / slope;
            b[nb].w = s->weight * fabs(slope);
            b[nb].i = i;
            total += b[nb++].w;
        }
    }
    qsort(b, (size_t)nb, sizeof *b, breakpoint_cmp);
    double beta = 0.0, acc = 0.0;
    for (int k = 0; k < nb; k++) {
        acc += b[k].w;
        if (acc >= 0.5 * total) {
            beta = b[k].x;
            break;
        }
    }
    beta = clampd(beta, 0.0, 1.0);
    *err = blend_error(u, pb.s, pb.count, beta) / pb.wsum;
    *err_taps = blend_error(u, pb.s, pb.count, 0.0) / pb.wsum;
    free(u);
    free(b);
    free(pb.s);
    return beta;
}

void lk_fit_lambert_row(const lk_training *tr, int variant, int row, const float *table, const float *table2,
                        const float *table4, float *beta, double *err)
{
    const int n = SS_LOOKUP_TABLE_SIZE;
    lk_cell cells[SS_LOOKUP_TABLE_SIZE];
    ss_lookup_lobe lobe = variant == 3 ? SS_LOOKUP_CHARLIE : SS_LOOKUP_GGX;
    if (variant < 3) {
        lk_table_row(table, table2, table4, 1 << variant, row, cells);
    } else { /* the Charlie 1-tap cells: channels 2 and 3 of the 1-tap table */
        for (int i = 0; i < n; i++) {
            const float *q = table + ((size_t)row * n + i) * 4;
            memset(&cells[i], 0, sizeof cells[i]);
            cells[i].taps = 1;
            cells[i].t[0] = q[2];
            cells[i].r_lod[0] = q[3];
            cells[i].w[0] = 1.0f;
        }
    }
    for (int i = 0; i < n; i++) {
        double e = NAN, e0 = NAN, b = 0.0;
        if (row >= LK_MIN_FIT_ROW) /* below, the table reads karis: a lobe about a texel wide */
            b = lk_fit_lambert_weight(tr, lobe, lk_grid_nov(i), lk_grid_r(row), &cells[i], &e, &e0);
        beta[i] = (float)b;
        if (err) {
            err[2 * i] = e;
            err[2 * i + 1] = e0;
        }
    }
}

typedef struct lambert_job {
    const lk_training *tr;
    const float *table, *table2, *table4;
    float *beta;
    double *err;
} lambert_job;

static void lambert_row(void *ctx, int index)
{
    const lambert_job *j = ctx;
    const int n = SS_LOOKUP_TABLE_SIZE;
    int variant = index / n, row = index % n;
    float b[SS_LOOKUP_TABLE_SIZE];
    double *err = j->err ? j->err + ((size_t)variant * n * n + (size_t)row * n) * 2 : NULL;
    lk_fit_lambert_row(j->tr, variant, row, j->table, j->table2, j->table4, b, err);
    for (int i = 0; i < n; i++)
        j->beta[((size_t)row * n + i) * 4 + variant] = b[i];
}

void lk_fit_lambert_table(const lk_training *tr, const float *table, const float *table2, const float *table4, float *beta,
                          double *err)
{
    lambert_job j = {tr, table, table2, table4, beta, err};
    ss_parallel_for(tr->opt.executor, tr->opt.threads, 4 * SS_LOOKUP_TABLE_SIZE, lambert_row, &j);
}

int lk_row_continues(ss_lookup_lobe lobe, int taps, int row)
{
    return lobe == SS_LOOKUP_GGX && taps == 4 && row > LK_MIN_FIT_ROW;
}

void lk_fit_row(const lk_training *tr, ss_lookup_lobe lobe, int taps, int row, const lk_cell *prev, lk_cell *cells)
{
    const int n = SS_LOOKUP_TABLE_SIZE;
    double r = lk_grid_r(row), p[LK_MAX_DIMS];
    if (!lk_row_continues(lobe, taps, row))
        prev = NULL;
    row_start(r, taps, p);
    for (int i = n - 1; i >= 0; i--) {
        lk_cell *c = &cells[i];
        cell_default(r, taps, c);
        problem pb, half;
        if (row < LK_MIN_FIT_ROW || !problem_init(tr, lobe, lk_grid_nov(i), r, &pb))
            continue;
        int cont = prev && problem_init(tr, lobe, lk_grid_nov(i), r - 0.5 / (n - 1), &half);
        solve(&pb, taps, i < n - 2, p, cont ? &prev[i] : NULL, cont ? &half : NULL, c);
        free(pb.s);
        if (cont)
            free(half.s);
    }
}

void lk_table_row(const float *table, const float *table2, const float *table4, int taps, int row, lk_cell *cells)
{
    const int n = SS_LOOKUP_TABLE_SIZE;
    for (int i = 0; i < n; i++) {
        lk_cell *c = &cells[i];
        size_t cell = (size_t)row * n + i;
        memset(c, 0, sizeof *c);
        c->taps = taps;
        for (int k = 0; k < taps; k++) {
            const float *q = taps == 1 ? table + cell * 4
                           : taps == 2 ? table2 + cell * 4 + 2 * k
                                       : table4 + ((size_t)(k / 2) * n * n + cell) * 4 + 2 * (k % 2);
            c->t[k] = q[0];
            c->r_lod[k] = q[1];
            c->w[k] = taps == 1 ? 1.0f : taps == 2 ? (k == 0 ? table2[((size_t)2 * n * n + cell) * 4] : 1.0f - c->w[0])
                                                   : table4[((size_t)2 * n * n + cell) * 4 + k];
        }
    }
}

/* The signed counterpart of objective(): the weighted sum of LD(fetch) - T / FGD. */
static double signed_error(const sample *s, int count, int taps, const double *p)
{
    fetch_set f;
    if (!fetch_set_init(taps, p, &f))
        return NAN;
    double sum = 0.0;
    for (int i = 0; i < count; i++)
        sum += s[i].weight * (fetch_value(&f, &s[i]) - s[i].y);
    return sum;
}

double lk_blend_error(const lk_training *tr, int taps, int col, double r, double f, const lk_cell *a, const lk_cell *b,
                      double *bias)
{
    problem pb;
    if (!problem_init(tr, SS_LOOKUP_GGX, lk_grid_nov(col), r, &pb))
        return NAN;
    double p[LK_MAX_DIMS];
    blend_params(a, b, (float)f, taps, pb.theta, p);
    double e = objective(pb.s, pb.count, taps, p) / pb.wsum;
    if (bias)
        *bias = signed_error(pb.s, pb.count, taps, p) / pb.wsum;
    free(pb.s);
    return e;
}

typedef struct table_job {
    const lk_training *tr;
    float *table, *table2, *table4;
    lk_cell *cells;
} table_job;

/* Stores row `row` of the lobe's `taps`-tap table. */
static void store_row(const table_job *j, int lobe, int taps, int row, const lk_cell *c)
{
    const int n = SS_LOOKUP_TABLE_SIZE;
    for (int i = 0; i < n; i++) {
        size_t cell = (size_t)row * n + i;
        if (taps == 1) {
            j->table[cell * 4 + 2 * lobe] = c[i].t[0];
            j->table[cell * 4 + 2 * lobe + 1] = c[i].r_lod[0];
        } else if (taps == 2) {
            float *q = j->table2 + ((size_t)lobe * n * n + cell) * 4;
            q[0] = c[i].t[0];
            q[1] = c[i].r_lod[0];
            q[2] = c[i].t[1];
            q[3] = c[i].r_lod[1];
            j->table2[((size_t)2 * n * n + cell) * 4 + lobe] = c[i].w[0];
        } else {
            for (int k = 0; k < 4; k++) {
                float *q = j->table4 + ((size_t)(k / 2) * n * n + cell) * 4 + 2 * (k % 2);
                q[0] = c[i].t[k];
                q[1] = c[i].r_lod[k];
                j->table4[((size_t)2 * n * n + cell) * 4 + k] = c[i].w[k];
            }
        }
        if (j->cells)
            j->cells[((size_t)(taps == 4 ? 4 : lobe * 2 + (taps - 1))) * n * n + cell] = c[i];
    }
}

/* Job 0: the GGX 4-tap table, its rows in sequence from the smoothest fitted row up, each
 * continuing from the previous one as stored (lk_table_row). Then one job per row of the 1- and
 * 2-tap tables (lobe, taps, row), the rough rows, which cost the most, first. */
static void table_row(void *ctx, int index)
{
    const table_job *j = ctx;
    const int n = SS_LOOKUP_TABLE_SIZE;
    lk_cell c[SS_LOOKUP_TABLE_SIZE], prev[SS_LOOKUP_TABLE_SIZE];
    if (index == 0) {
        for (int row = 0; row < n; row++) {
            if (row > 0)
                lk_table_row(NULL, NULL, j->table4, 4, row - 1, prev);
            lk_fit_row(j->tr, SS_LOOKUP_GGX, 4, row, prev, c);
            store_row(j, 0, 4, row, c);
        }
        return;
    }
    index -= 1;
    int lobe = index / (2 * n), taps = 1 + (index / n) % 2, row = n - 1 - index % n;
    lk_fit_row(j->tr, (ss_lookup_lobe)lobe, taps, row, NULL, c);
    store_row(j, lobe, taps, row, c);
}

void lk_fit_table(const lk_training *tr, float *table, float *table2, float *table4, lk_cell *cells)
{
    const int n = SS_LOOKUP_TABLE_SIZE;
    table_job j = {tr, table, table2, table4, cells};
    for (int k = 0; k < n * n; k++) /* the weights block's unused channels */
        table2[((size_t)2 * n * n + k) * 4 + 2] = table2[((size_t)2 * n * n + k) * 4 + 3] = 0.0f;
    ss_parallel_for(tr->opt.executor, tr->opt.threads, 1 + 4 * n, table_row, &j);
}
