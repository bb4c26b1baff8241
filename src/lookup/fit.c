/* The per-cell fit of the fitted lookup.
 *
 * For a cell (n.v, r) and every training sample (an environment e seen in a world orientation
 * Q of the shading frame) the truth is the shaded integral T = Int L_e(Q l) f(v, l) (n.l) dl of
 * the lobe with F = 1 (the FGD table carries the Fresnel factor), and the split-sum value is
 * FGD * LD_e(d, r_lod) with FGD = Int f (n.l) dl. The fit picks the fetch direction d (an angle
 * phi from n towards R in the plane of incidence, negative on the view side) and r_lod that
 * minimise sum_e,Q |LD_e(d, r_lod) - T / FGD| / mean_e: the shaded error relative to each
 * environment's mean radiance, in L1 as the project's rel_l1 measures it. There is no free scale: with LD normalised, a constant
 * environment is reproduced whatever d and r_lod are, so the white furnace stays exact.
 *
 * T is a deterministic quadrature: the smooth part by the lobe's own sampling strategies on a
 * stratified points x points grid (balance heuristic when there are two: Veach 1997), each cap
 * by an equal-solid-angle point set over the cap, dense enough for the lobe. Every cell uses
 * the same samples (common random numbers), and each row of the table is fitted from n.v = 1
 * down, every cell's search starting at its neighbour's solution (continuation), so the table
 * follows one branch of the objective and stays smooth where a cell has two near-equal minima. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "brdf/brdf.h"
#include "lookup/fit.h"
#include "splitsum/render.h"

#define LK_MIN_FIT_ROW 3 /* rows r < 3/31: the lobe is below the 128 cube's texels; karis there */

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

/* Int over the cap of f (n.l), local frame: an equal-solid-angle Fibonacci set of points
 * (the same construction that splats the cap into the cube, src/lookup/fit_env.c). */
static double cap_integral(const rd_material *m, const double v[3], const double c[3], double cos_radius, double lobe_width)
{
    double sin_radius = sqrt(fmax(0.0, 1.0 - cos_radius * cos_radius));
    if (c[2] < -sin_radius)
        return 0.0; /* wholly below the horizon */
    double radius = acos(cos_radius), ratio = radius / lobe_width;
    int n = (int)ceil(48.0 * ratio * ratio);
    n = n < 48 ? 48 : n > 1024 ? 1024 : n;
    double ax[3] = {fabs(c[0]) < 0.9 ? 1.0 : 0.0, fabs(c[0]) < 0.9 ? 0.0 : 1.0, 0.0}, t1[3], t2[3];
    t1[0] = c[1] * ax[2] - c[2] * ax[1];
    t1[1] = c[2] * ax[0] - c[0] * ax[2];
    t1[2] = c[0] * ax[1] - c[1] * ax[0];
    double len = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    for (int k = 0; k < 3; k++)
        t1[k] /= len;
    t2[0] = c[1] * t1[2] - c[2] * t1[1];
    t2[1] = c[2] * t1[0] - c[0] * t1[2];
    t2[2] = c[0] * t1[1] - c[1] * t1[0];
    double golden = M_PI * (3.0 - sqrt(5.0)), sum = 0.0;
    for (int i = 0; i < n; i++) {
        double z = 1.0 - (1.0 - cos_radius) * (i + 0.5) / n, s = sqrt(fmax(0.0, 1.0 - z * z)), phi = golden * i;
        double l[3], f[3];
        for (int k = 0; k < 3; k++)
            l[k] = z * c[k] + s * (cos(phi) * t1[k] + sin(phi) * t2[k]);
        rd_brdf_cos(m, v, l, f);
        sum += f[0];
    }
    return sum * 2.0 * M_PI * (1.0 - cos_radius) / n;
}

/* Weighted absolute error of the fetch at angle phi and roughness r_lod. */
static double objective(const sample *s, int count, double phi, double r_lod)
{
    float c = (float)cos(phi), sn = (float)sin(phi);
    double sum = 0.0;
    for (int i = 0; i < count; i++) {
        float d[3] = {c * s[i].n[0] + sn * s[i].tr[0], c * s[i].n[1] + sn * s[i].tr[1], c * s[i].n[2] + sn * s[i].tr[2]};
        float ld[4];
        ss_cubemap_sample_trilinear(s[i].ld, (float)(r_lod * (s[i].ld->levels - 1)), d, ld);
        sum += s[i].weight * fabs(ld[0] - s[i].y);
    }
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

/* The search's cost: the objective plus, when continuing from a neighbour's solution (p0, q0),
 * a proximal term that makes a step of LK_PROX_STEP in phi / theta or r_lod cost LK_PROX of the
 * objective there, so that the row follows one branch unless another is clearly better. */
#define LK_PROX 0.02
#define LK_PROX_STEP 0.05
typedef struct search {
    const sample *s;
    int count;
    double theta, p0, q0, prox;
} search;

static double cost(const search *z, double p, double q)
{
    double j = objective(z->s, z->count, p, q);
    if (z->prox > 0.0) {
        double du = (p - z->p0) / fmax(z->theta, 1e-6), dq = q - z->q0;
        j += z->prox * (du * du + dq * dq) / (LK_PROX_STEP * LK_PROX_STEP);
    }
    return j;
}

/* From (*phi, *r_lod) when `start`, else from the best of a coarse grid over the whole range: a
 * compass search (Torczon 1997) down to steps of 1e-4. *best gets the objective without the
 * proximal term. */
static void minimise(const sample *s, int count, double lo, double hi, double theta, int start, double *phi,
                     double *r_lod, double *best)
{
    search z = {s, count, theta, 0.0, 0.0, 0.0};
    double bp = 0.0, br = 0.0, bj = INFINITY, hp = (hi - lo) / 8.0, hr = 0.1;
    if (start) {
        bp = z.p0 = clampd(*phi, lo, hi);
        br = z.q0 = clampd(*r_lod, 0.0, 1.0);
        bj = objective(s, count, bp, br);
        z.prox = LK_PROX * bj;
        hp = (hi - lo) / 32.0;
        hr = 0.025;
    } else {
        for (int a = 0; a < 9; a++)
            for (int b = 0; b <= 10; b++) {
                double p = hi > lo ? lo + (hi - lo) * a / 8.0 : lo, q = b / 10.0;
                double j = objective(s, count, p, q);
                if (j < bj) {
                    bj = j;
                    bp = p;
                    br = q;
                }
            }
    }
    while (hp > 1e-4 || hr > 1e-4) {
        const double dp[4] = {hp, -hp, 0.0, 0.0}, dr[4] = {0.0, 0.0, hr, -hr};
        int moved = 0;
        for (int k = 0; k < 4; k++) {
            double p = clampd(bp + dp[k], lo, hi), q = clampd(br + dr[k], 0.0, 1.0);
            if (p == bp && q == br)
                continue;
            double j = cost(&z, p, q);
            if (j < bj) {
                bj = j;
                bp = p;
                br = q;
                moved = 1;
                break;
            }
        }
        if (!moved) {
            hp *= 0.5;
            hr *= 0.5;
        }
    }
    *phi = bp;
    *r_lod = br;
    *best = objective(s, count, bp, br);
}

/* One cell; with `start`, the search begins at *u (phi / theta) and *r_lod of the neighbouring cell,
 * and both get this cell's solution. */
static void fit_cell(const lk_training *tr, ss_lookup_lobe lobe, double nov, double r, int start, double *u,
                     double *r0, lk_cell *out)
{
    const lk_fit_options *o = &tr->opt;
    double theta = acos(clampd(nov, 0.0, 1.0));
    double v[3] = {sin(theta), 0.0, nov};
    rd_material m;
    lobe_material(lobe, r, o->vis, &m);
    int side = o->points, nq_max = 2 * side * side, count = o->envs * o->rotations;
    qpoint *q = malloc((size_t)nq_max * sizeof *q);
    sample *s = calloc((size_t)count, sizeof *s);
    out->t = 1.0f;
    out->r_lod = (float)r;
    out->err = out->err_karis = 0.0;
    if (!q || !s) {
        free(q);
        free(s);
        return;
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
            double t = 0.0, d[3], nw[3], tw[3];
            for (int p = 0; p < nq; p++) {
                rotate(rot, q[p].l, d);
                t += q[p].w * lk_env_smooth(env, d);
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
            sp->y = fgd > 0.0 ? t / fgd : 0.0;
            sp->weight = 1.0 / env->mean;
            sp->ld = lobe == SS_LOOKUP_CHARLIE ? &env->charlie : &env->ggx;
            wsum += sp->weight;
        }
    }
    out->err_karis = objective(s, count, theta, r) / wsum;
    double lo = lobe == SS_LOOKUP_CHARLIE ? -(0.5 * M_PI - 0.5 * theta) + 0.02 : -0.5 * theta, hi = theta;
    if (theta < 1e-6)
        lo = hi = 0.0;
    double phi = *u * theta, r_lod = *r0, best;
    minimise(s, count, lo, hi, theta, start, &phi, &r_lod, &best);
    *u = theta > 1e-6 ? phi / theta : 1.0;
    *r0 = r_lod;
    out->t = lerp_factor(phi, theta);
    out->r_lod = (float)r_lod;
    out->err = best / wsum;
    free(q);
    free(s);
}

void lk_fit_cell(const lk_training *tr, ss_lookup_lobe lobe, double nov, double r, lk_cell *out)
{
    double u = 1.0, r0 = r;
    fit_cell(tr, lobe, nov, r, 0, &u, &r0, out);
}

void lk_fit_row(const lk_training *tr, ss_lookup_lobe lobe, int row, lk_cell *cells)
{
    const int n = SS_LOOKUP_TABLE_SIZE;
    double r = lk_grid_r(row), u = 1.0, r0 = r;
    for (int i = n - 1; i >= 0; i--) {
        lk_cell *c = &cells[i];
        c->t = 1.0f;
        c->r_lod = (float)r;
        c->err = c->err_karis = 0.0;
        if (row >= LK_MIN_FIT_ROW)
            fit_cell(tr, lobe, lk_grid_nov(i), r, i < n - 2, &u, &r0, c);
    }
}

typedef struct table_job {
    const lk_training *tr;
    float *table;
    lk_cell *cells;
} table_job;

static void table_row(void *ctx, int index)
{
    const table_job *j = ctx;
    const int n = SS_LOOKUP_TABLE_SIZE;
    int lobe = index / n, row = n - 1 - index % n; /* the rough rows cost the most: first */
    lk_cell c[SS_LOOKUP_TABLE_SIZE];
    lk_fit_row(j->tr, (ss_lookup_lobe)lobe, row, c);
    for (int i = 0; i < n; i++) {
        size_t cell = (size_t)row * n + i;
        j->table[cell * 4 + 2 * lobe] = c[i].t;
        j->table[cell * 4 + 2 * lobe + 1] = c[i].r_lod;
        if (j->cells)
            j->cells[(size_t)lobe * n * n + cell] = c[i];
    }
}

void lk_fit_table(const lk_training *tr, float *table, lk_cell *cells)
{
    table_job j = {tr, table, cells};
    ss_parallel_for(tr->opt.executor, tr->opt.threads, 2 * SS_LOOKUP_TABLE_SIZE, table_row, &j);
}
