/* Internal interface of src/render: the environment sampler, the shader-side lookups,
 * the per-pixel random numbers (src/core/rng.h) and a small JSON scanner for bakes (the BRDFs are in src/brdf). */
#ifndef SS_RENDER_INTERNAL_H
#define SS_RENDER_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "splitsum/render.h"
#include "brdf/brdf.h"
#include "core/rng.h"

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
