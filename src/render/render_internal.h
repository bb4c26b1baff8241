/* Internal interface of src/render: the environment sampler, the shader-side lookups,
 * the per-pixel random numbers (src/core/rng.h) and a small JSON scanner for bakes (the BRDFs are in src/brdf). */
#ifndef SS_RENDER_INTERNAL_H
#define SS_RENDER_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "splitsum/render.h"
#include "brdf/brdf.h"
#include "core/rng.h"
#include "metrics/luminance.h" /* ss_luma: every error and sampling weight of src/render is in it */

/* ---- environment importance sampling over the texels of level 0 ---- */
typedef struct rd_env {
    int w;
    size_t n;       /* 6 w^2 */
    double *cdf;    /* n + 1 entries, cdf[0] = 0, cdf[n] = 1 */
} rd_env;

ss_status rd_env_build(const ss_cubemap *cm, rd_env *e, ss_error *err);
void rd_env_free(rd_env *e);
/* A world direction (unit) and its solid-angle density. */
void rd_env_sample(const rd_env *e, double u1, double u2, double u3, double dir[3], double *pdf);
double rd_env_pdf(const rd_env *e, const double dir[3]);

/* ---- the shader side ---- */
/* LD lod of perceptual roughness r for a chain of `levels` levels under a mapping. */
double rd_lod_from_roughness(ss_mapping m, double r, int levels);
/* Bilinear, clamp-to-edge lookup of a table at (x, r) with its axes; out gets every channel. */
void rd_lut_sample(const ss_image *lut, const ss_lut_options *o, double nov, double r, float out[4]);
/* Index of the stored channel named `name`, -1 if absent. */
int rd_lut_channel(const ss_lut_options *o, const char *name);

/* ---- the split-sum factor and the sphere grid (render.c) ---- */
/* Where the FGD table keeps its channels. */
typedef struct rd_fgd {
    int a, b, charlie; /* channel indices; a < 0: the layout stores B and A + B */
} rd_fgd;
void rd_fgd_init(const ss_lut_options *o, rd_fgd *fgd);
/* What multiplies LD in the split-sum shading of a metal or dielectric (f0 A + f90 B, the
 * specular part) or sheen (colour S) pixel of roughness r at n.v, per channel; with schlick not
 * NULL, also the Schlick part's share (f90 - f0) B / (f0 A + f90 B) of a specular pixel (the
 * low-band correction's weight; left as it is for sheen). */
void rd_split_factor(const ss_render_set *s, const rd_fgd *fgd, int kind, double r, double nv, double k[3],
                     float schlick[3]);
/* The normal of pixel (x, y) of a sphere (+Z towards the camera); returns the sphere's roughness. */
double rd_sphere_normal(const ss_render_result *res, int x, int y, double n[3]);
/* The per-sphere errors of the split-sum image `split` against the truth, summed in pixel order. */
void rd_sphere_errors(const ss_render_result *res, const int row_kind[3], const ss_image *split, ss_render_sphere *out);

/* ---- JSON scanning (bake metadata) ---- */
/* Position just after `"key":` (and blanks) at or after `from`, within [from, end); NULL if none. */
const char *rd_json_find(const char *from, const char *end, const char *key);
/* Reads a JSON string at p into out (escapes \" \\ \/ \n \t \uXXXX below 128); NULL on error. */
const char *rd_json_string(const char *p, char *out, size_t n);
/* Reads up to max numbers of a flat or nested array at p ("[[1, 2], [3]]" gives 1 2 3); returns
 * the count, -1 on a syntax error or overflow. */
int rd_json_numbers(const char *p, double *out, int max);
/* Reads a whole small text file (at most max bytes) into a NUL-terminated buffer. */
ss_status rd_read_text(const char *path, size_t max, char **out, ss_error *err);

#endif
