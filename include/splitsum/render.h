/* splitsum/render.h - material previews: split-sum shading next to a Monte Carlo ground truth.
 *
 * A grid of spheres (rows: materials, columns: perceptual roughness 0 .. 1 in equal steps) seen
 * by an orthographic camera looking along -Z (+Y up, view vector v = +Z for every pixel), the
 * environment behind them through a 90-degree pinhole. Each sphere pixel is shaded twice:
 *
 *   split-sum (what a real-time shader does, docs/shading.md), once per lookup (splitsum/lookup.h):
 *     (dir, r_lod) = the lookup's fetch; lod = the LD cube's mapping of r_lod;
 *     LD = trilinear(ggx, dir, lod); FGD = bilinear(lut, (n.v, r)); specular = LD (f0 A + f90 B);
 *     diffuse = albedo E(n) / pi with E the SH irradiance (or albedo LD_lambert(n), the Lambert
 *     irradiance cube, which stores E / pi); sheen = color LD_charlie(dir_c, lod_c) S(n.v, r).
 *   ground truth: Int L(l) f(v, l) (n.l) dl of the full BRDF f against the source environment
 *     (bilinear radiance at level 0), by multiple importance sampling (balance heuristic) of
 *     BRDF samples (GGX visible normals, Heitz 2018; cosine for diffuse; Charlie half vectors)
 *     and environment samples (texel CDF by luminance x solid angle), per-pixel seeded:
 *     deterministic and bit-identical for any thread count. The samples are split into two
 *     independent halves; half their difference measures the truth's own noise.
 *
 * Materials (fixed parameters so that the numbers are comparable between runs):
 *   metal       f = D F V, f0 = (1.00, 0.78, 0.34) (gold), f90 = 1
 *   dielectric  f = albedo / pi + D F V, albedo = (0.75, 0.25, 0.20), f0 = 0.04, f90 = 1
 *   sheen       f = color D_c V_s, color = (0.9, 0.9, 0.9), no base layer
 * D = GGX, V = height-correlated Smith, F = Schlick at v.h (single scattering: no multiple-
 * scattering compensation on either side); D_c = Charlie with alpha floored at the LD's floor;
 * V_s = the LUT's Charlie visibility.
 */
#ifndef SPLITSUM_RENDER_H
#define SPLITSUM_RENDER_H

#include <stdint.h>

#include "splitsum/cubemap.h"
#include "splitsum/error.h"
#include "splitsum/image.h"
#include "splitsum/io.h"
#include "splitsum/lookup.h"
#include "splitsum/lut.h"
#include "splitsum/parallel.h"
#include "splitsum/prefilter.h"
#include "splitsum/sh.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { SS_RENDER_METAL = 1, SS_RENDER_DIELECTRIC = 2, SS_RENDER_SHEEN = 4 };
#define SS_RENDER_MAX_COLS 16
#define SS_RENDER_MAX_LOOKUPS SS_LOOKUP_COUNT

/* Where the dielectric's diffuse comes from. */
typedef enum ss_render_diffuse { SS_RENDER_DIFFUSE_SH = 0, SS_RENDER_DIFFUSE_CUBE } ss_render_diffuse;

/* The split-sum set a renderer samples, plus the source environment for the ground truth. */
typedef struct ss_render_set {
    ss_cubemap source;   /* level 0: ground truth and background */
    ss_cubemap ggx;      /* GGX LD chain */
    ss_mapping ggx_mapping;
    ss_cubemap charlie;  /* Charlie LD chain (levels == 0: none) */
    ss_mapping charlie_mapping;
    ss_cubemap lambert;  /* Lambert irradiance cube, E / pi (levels == 0: none) */
    ss_image lut;        /* FGD table */
    ss_lut_options lut_opt; /* layout, channels, x axis, endpoints, visibility of `lut` */
    ss_sh sh;            /* irradiance coefficients */
    int source_is_ggx_level0; /* 1: the bake's source could not be reloaded or did not match,
                                 so the ground truth integrates the GGX cube's level 0 */
} ss_render_set;

/* Builds the set in memory from an environment: the source's pyramid level of face size
 * `size` (<= 0: min(source, 64)) is the ground-truth source and is prefiltered with the default
 * GGX options; Charlie at min(size, 32); SH L2 irradiance with the automatic window; a
 * multiscatter + Charlie FGD table of lut_size (<= 0: 128), texels at the end points; a Lambert
 * cube at min(size, 32) from the level of twice its size: the same choices as `splitsum bake`. */
ss_status ss_render_set_from_environment(const ss_cubemap *env, int size, int lut_size, int threads,
                                         const ss_executor *ex, ss_render_set *set, ss_error *err);

/* Reads a folder written by `splitsum bake` (manifest.json, ggx.ktx2, charlie.ktx2, sh.json,
 * dfg.exr; lambert.ktx2 when present) and reloads the source named in the manifest (limits may be NULL). When it cannot be
 * loaded or its pyramid level does not match the GGX cube's level 0 (rel_l1 > 2 %, e.g. a bake
 * with --rotate), level 0 of ggx.ktx2 is used as the source. */
ss_status ss_render_set_load_bake(const char *dir, const ss_limits *limits, ss_render_set *set, ss_error *err);

void ss_render_set_free(ss_render_set *set);

typedef struct ss_render_options {
    int size;            /* width of one panel in pixels (default 288); cells are size / cols */
    int cols;            /* roughness columns, 2 .. SS_RENDER_MAX_COLS (default 6) */
    unsigned materials;  /* SS_RENDER_* bits (default all three; sheen needs a Charlie cube) */
    int samples;         /* ground truth: BRDF samples = environment samples per pixel (default 256) */
    ss_lookup lookup[SS_RENDER_MAX_LOOKUPS]; /* the lookups to render side by side, each once */
    int lookups;            /* how many (0: one, karis, or filament when dominant_direction) */
    int dominant_direction; /* 1 with lookups == 0: the filament lookup (the flag's older form) */
    int sheen_at_normal;    /* the peers' sheen fetch: 0 at R (Khronos sample viewer, default); 1 at n */
    ss_render_diffuse diffuse; /* dielectric diffuse: SH (default) or the Lambert cube */
    int taps;               /* the fitted lookup's variant: 1 (default, 0 means 1), 2 or 4 taps */
    int low_band;           /* 1: every lookup's specular and sheen with the low-band correction
                               (splitsum/lookup.h) from the source's L2 radiance: the taps read the
                               high-pass cubes, the fitted lookup its tables fitted for it; 0: none
                               (default) */
    int oracle_bins;        /* > 0: also the 1-tap floor (ss_render_oracle) over this many n.v bins,
                               at most SS_RENDER_ORACLE_MAX_BINS; 0: none (default) */
    uint32_t seed;
    int threads;         /* <= 0: all CPUs */
    const ss_executor *executor;
} ss_render_options;

void ss_render_options_default(ss_render_options *opt);

typedef struct ss_render_sphere {
    int material;        /* SS_RENDER_* */
    double roughness;    /* perceptual */
    long long pixels;
    double rel_l1;       /* sum |Y_split - Y_truth| / sum Y_truth over the sphere's pixels */
    double rel_mean;     /* (sum Y_split - sum Y_truth) / sum Y_truth: the bias of the mean */
    double truth_noise;  /* sum |Y_half1 - Y_half2| / 2 / sum Y_truth: the ground truth's own noise
                            (mean absolute deviation), the floor under rel_l1 */
} ss_render_sphere;

#define SS_RENDER_ORACLE_MAX_BINS 128
/* The 1-tap floor of one sphere: per n.v bin (bin b holds n.v in [b, b + 1) / bins), the fetch
 * angle as a fraction s of the angle from n to R (negative: the view side of n) and the LD level
 * (0 .. levels - 1 of the cube the material reads) that minimise the sphere's L1 error against
 * the ground truth of this run (NaN for a bin without pixels). */
typedef struct ss_render_oracle_sphere {
    int material;
    double roughness;
    double s[SS_RENDER_ORACLE_MAX_BINS], lod[SS_RENDER_ORACLE_MAX_BINS];
} ss_render_oracle_sphere;
/* The floor under every 1-tap lookup (src/render/oracle.c): on each metal and sheen sphere, the
 * one-fetch lookup in the plane of incidence whose direction and level depend on n.v alone,
 * chosen to fit the ground truth of the renders it is fitted to. On those renders no table
 * fitted elsewhere can beat it (up to the bins' resolution); it is a measurement, not a lookup
 * a shader could use. The dielectric spheres are not searched (split and errors are lookup 0's). */
typedef struct ss_render_oracle {
    int bins;                 /* 0: not computed */
    ss_image split;           /* as split[0], with the floor's fetch on the metal and sheen spheres */
    ss_render_sphere sphere[3 * SS_RENDER_MAX_COLS];
    ss_render_oracle_sphere fit[3 * SS_RENDER_MAX_COLS];
} ss_render_oracle;
typedef struct ss_render_result {
    int rows, cols, cell;
    int lookups;           /* panels: split[k] and sphere[k] are lookup[k]'s */
    ss_lookup lookup[SS_RENDER_MAX_LOOKUPS];
    ss_image split[SS_RENDER_MAX_LOOKUPS]; /* linear RGBA, size x rows * cell; A = 1 on sphere pixels,
                                              0 on the background */
    ss_image truth;        /* the same layout; one truth for every lookup */
    ss_image noise;        /* 1 channel: per-pixel |Y_half1 - Y_half2| / 2 of the ground truth */
    ss_render_sphere sphere[SS_RENDER_MAX_LOOKUPS][3 * SS_RENDER_MAX_COLS];
    int spheres;           /* rows * cols, row-major */
    ss_render_oracle oracle; /* with oracle_bins > 0 */
} ss_render_result;

ss_status ss_render(const ss_render_set *set, const ss_render_options *opt, ss_render_result *res, ss_error *err);
void ss_render_result_free(ss_render_result *res);
/* The 1-tap floor over `count` renders (1 .. 32) of one layout (spheres, materials, size), each
 * with its set: one fetch per (sphere, n.v bin) for all of them, fitted to the renders whose
 * bit is set in fit_mask (each render's sphere weighing by its rel_l1; bias_weight > 0 adds
 * that many times each bin's |signed error|, to find the floor of tables that keep the mean
 * too), then applied to every
 * render: out[m] (count entries, freed with ss_render_oracle_free) holds render m's image,
 * errors and fetches. All bits: the floor of any one table on those renders; all but m's: how
 * a table fitted to the others does on render m. ss_render's oracle_bins is this with one
 * render. */
ss_status ss_render_oracle_fit(const ss_render_set *const *sets, const ss_render_result *const *res, int count,
                               unsigned fit_mask, int bins, double bias_weight, int threads, const ss_executor *ex,
                               ss_render_oracle *out, ss_error *err);
void ss_render_oracle_free(ss_render_oracle *o);

/* One PNG, three panels side by side with a 4-pixel black gap: split-sum, ground truth (both
 * linear * 2^exposure, tonemapped, sRGB as ss_save_preview), and the difference: on sphere
 * pixels the relative luminance error e = (Y_split - Y_truth) / Y_truth as red (e > 0) or blue
 * (e < 0) with intensity min(|e| / 0.25, 1) (full colour = 25 %), the background dark grey.
 * With several lookups, one such strip per lookup, stacked top to bottom in their order with a
 * 4-pixel gap. */
ss_status ss_render_save_png(const char *path, const ss_render_result *res, float exposure, ss_tonemap tonemap,
                             ss_error *err);

const char *ss_render_material_name(int material);

#ifdef __cplusplus
}
#endif
#endif
