/* The lookup fitter (internal): a training set of environments that splitsum generates itself,
 * the exact shaded integral of a lobe against them, and the per-cell fit of the fetch direction
 * and level that minimises the shaded error (docs/render.md, "The fitted lookup").
 *
 * Nothing here reads a file: the maps in ../shared/data are for checking only. */
#ifndef SS_LOOKUP_FIT_H
#define SS_LOOKUP_FIT_H

#include "splitsum/cubemap.h"
#include "splitsum/error.h"
#include "splitsum/lookup.h"
#include "splitsum/lut.h"
#include "splitsum/parallel.h"

#define LK_MAX_CAPS 3
#define LK_SH_BANDS 5 /* log-radiance modulation up to l = 4 */

/* A spherical cap of constant radiance: a sun, a lamp, a window or a softbox. */
typedef struct lk_cap {
    double dir[3];
    double cos_radius;
    double radiance;
} lk_cap;

/* A monochrome environment: smooth(d) = base exp(sum a_lm Y_lm(d)) hz(d) plus caps, where
 * hz(d) = ground + (sky - ground) smoothstep(-w, w, d.y) is a soft horizon (sky = ground = 1:
 * none). `ggx` is its LD chain (linear mapping, full chain), `charlie` its Charlie chain. */
typedef struct lk_env {
    int family;
    double base, sky, ground, horizon_width;
    double sh[LK_SH_BANDS * LK_SH_BANDS];
    lk_cap cap[LK_MAX_CAPS];
    int caps;
    double mean; /* mean radiance over the sphere (of the rasterised cube) */
    ss_cubemap ggx, charlie, lambert; /* lambert: only with lk_fit_options.lambert, face charlie_size */
    /* with lk_fit_options.low_band: the rasterised cube's L2 radiance (ss_low_band_from_sh; the
     * environment is monochrome, the fit reads channel 0); ggx and charlie are then its high-pass
     * chains (ss_low_band_high_pass), lambert its high-pass Lambert cube */
    ss_low_band l2;
} lk_env;

typedef struct lk_fit_options {
    int envs;          /* training environments (default 24, six of each family) */
    int rotations;     /* world orientations of the shading frame per environment (default 48) */
    int ggx_size;      /* face width of the GGX LD chains (default 256, the size the docs' tables bake) */
    int charlie_size;  /* face width of the Charlie LD chains (default 32, as bake makes them) */
    int points;        /* quadrature points per strategy along a side: points^2 (default 24) */
    int lambert;       /* also build each environment's Lambert cube (lk_fit_sheen_mix, and with
                          low_band the Lambert blend, lk_fit_lambert_weight; default 0) */
    int low_band;      /* 1: fit for the low-band correction (splitsum/lookup.h): the taps read the
                          high-pass chains and are judged with a and the true lobe's L2 term
                          added, the tables of lookup_table_lb.c */
    ss_charlie_visibility vis;
    int threads;
    const ss_executor *executor;
} lk_fit_options;

typedef struct lk_training {
    lk_fit_options opt;
    lk_env *env;
    double (*rot)[9]; /* opt.rotations row-major rotation matrices (local -> world) */
} lk_training;

void lk_fit_options_default(lk_fit_options *o);

/* Generates the environments (deterministic), rasterises and prefilters them. */
ss_status lk_training_build(const lk_fit_options *o, lk_training *tr, ss_error *err);
void lk_training_free(lk_training *tr);

/* An equal-solid-angle Fibonacci set of n points over the cap of unit axis c: rings uniform in
 * the cosine, azimuths by the golden angle. Shared by the cap's rasterisation and its truth. */
typedef struct lk_cap_points {
    double c[3], t1[3], t2[3], cos_radius;
    long n;
} lk_cap_points;
void lk_cap_points_init(lk_cap_points *p, const double c[3], double cos_radius, long n);
void lk_cap_point(const lk_cap_points *p, long i, double d[3]);

/* The smooth part of an environment's radiance (caps excluded) in unit direction d. */
double lk_env_smooth(const lk_env *e, const double d[3]);

/* Result of one table cell: the fetch (tap k < taps: t[k] of mix(n, R, t), the roughness
 * r_lod[k] whose level to read and its weight w[k]; the weights sum to 1) and the weighted mean
 * absolute error relative to the environments' means, of this fetch and of the karis fetch. */
typedef struct lk_cell {
    int taps;
    float t[SS_LOOKUP_MAX_TAPS], r_lod[SS_LOOKUP_MAX_TAPS], w[SS_LOOKUP_MAX_TAPS];
    double err, err_karis;
} lk_cell;

/* Fits one cell alone (one tap): lobe at (n.v, r), from a coarse grid over the whole range. */
void lk_fit_cell(const lk_training *tr, ss_lookup_lobe lobe, double nov, double r, lk_cell *out);

/* Fits row `row` (r = lk_grid_r(row)) of the 1-, 2- or 4-tap table (4: GGX only) into cells[SS_LOOKUP_TABLE_SIZE],
 * as lk_fit_table does: from n.v = 1 down, each cell starting at its neighbour's solution. The
 * GGX 4-tap rows after the first fitted one (lk_row_continues) also continue from `prev`, the
 * previous row's cells as the table stores them (lk_table_row); elsewhere, or with prev NULL,
 * prev is not read. */
int lk_row_continues(ss_lookup_lobe lobe, int taps, int row);
void lk_fit_row(const lk_training *tr, ss_lookup_lobe lobe, int taps, int row, const lk_cell *prev, lk_cell *cells);

/* Row `row` of the GGX 1-, 2- or 4-tap table (layouts of splitsum/lookup.h; only the one of
 * `taps` is read) as cells: t, r_lod and w, no errors. */
void lk_table_row(const float *table, const float *table2, const float *table4, int taps, int row, lk_cell *cells);

/* The training-set error of the GGX `taps`-tap lookup at column col, roughness r, with the
 * cell interpolated between a and b at fraction f as the table's bilinear fetch interpolates
 * two rows (a cross-row consistency measure: between rows, the fetch is neither row's fit);
 * *bias (when not NULL) gets the signed mean error on the same scale. */
double lk_blend_error(const lk_training *tr, int taps, int col, double r, double f, const lk_cell *a, const lk_cell *b,
                      double *bias);

/* Fits the three tables (layouts of splitsum/lookup.h) into `table` (N^2 * 4 floats), `table2`
 * and `table4` (3 N^2 * 4 each); `cells` (may be NULL) gets 5 N^2 results: GGX 1 tap, GGX 2 taps,
 * Charlie 1 tap, Charlie 2 taps, GGX 4 taps. Bit-identical for any thread count: the 4-tap
 * rows run in sequence (one job, each row continuing from the one before), the others' rows in
 * parallel beside them. */
void lk_fit_table(const lk_training *tr, float *table, float *table2, float *table4, lk_cell *cells);

/* The sheen kernel experiment (docs/render.md): at one Charlie cell, the training-set error of
 * the 1-tap Charlie fetch against a fitted blend a Charlie(fetch) + (1 - a) K of it with a second
 * prefiltered kernel K of the bake set: the Lambert cube at n, or a GGX LD fetch of its own
 * direction and level. Needs a training set built with opt.lambert. */
typedef struct lk_sheen_mix {
    double err_karis, err_one, err_lambert, err_ggx, a_lambert, a_ggx;
} lk_sheen_mix;
void lk_fit_sheen_mix(const lk_training *tr, double nov, double r, lk_sheen_mix *out);

/* The Lambert blend weight beta (splitsum/lookup.h, ss_lookup_lambert_weight) of one cell of a
 * low-band table, its taps `cell` fixed: the beta in [0, 1] that minimises the training-set error
 * of (1 - beta) taps + beta lambert_high(n), exactly (a weighted median). *err and *err_taps get
 * the error with the blend and with the taps alone. Needs a training set built with opt.low_band
 * and opt.lambert. */
double lk_fit_lambert_weight(const lk_training *tr, ss_lookup_lobe lobe, double nov, double r, const lk_cell *cell,
                             double *err, double *err_taps);

/* One row of it: variant 0, 1, 2 (GGX 1, 2, 4 taps) or 3 (Charlie 1 tap) of row `row` into
 * beta[SS_LOOKUP_TABLE_SIZE]; err (may be NULL) gets 2 per column, as below. */
void lk_fit_lambert_row(const lk_training *tr, int variant, int row, const float *table, const float *table2,
                        const float *table4, float *beta, double *err);

/* The whole beta table (N^2 * 4 floats: GGX 1, 2, 4 taps, Charlie 1 tap) of the low-band tables
 * `table`, `table2`, `table4`; rows r < 3/31 (read at karis) get 0. err (may be NULL) gets 2 per
 * cell and variant: the error with the blend, and with the taps alone (NAN in those rows). Any
 * thread count gives the same bits. */
void lk_fit_lambert_table(const lk_training *tr, const float *table, const float *table2, const float *table4, float *beta,
                          double *err);

/* The table grid: n.v and r of texel index i (the n.v = 0 column is fitted at a small n.v). */
double lk_grid_nov(int i);
double lk_grid_r(int j);

#endif
