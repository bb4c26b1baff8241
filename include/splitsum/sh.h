/* splitsum/sh.h - spherical-harmonic projection of a cubemap and diffuse irradiance.
 *
 * Basis: real, orthonormal over the sphere (Int Y_i Y_j dw = delta_ij), written in the cubemap's
 * own frame (cubemap.h; +Y is up in the environment) with z as the polar axis of the formulas,
 * and WITHOUT the Condon-Shortley phase, so the first bands are (x, y, z a unit direction):
 *     Y00  = 0.282095
 *     Y1-1 = 0.488603 y     Y10 = 0.488603 z     Y11 = 0.488603 x
 *     Y2-2 = 1.092548 xy    Y2-1 = 1.092548 yz   Y20 = 0.315392 (3 z^2 - 1)
 *     Y21  = 1.092548 xz    Y22 = 0.546274 (x^2 - y^2)
 * and in general Y_lm = sqrt(2) K_lm P_l^|m|(z) {cos, sin}(|m| phi) for m {>, <} 0, K_l0 P_l(z) for
 * m = 0. Coefficient order: index l (l + 1) + m, m = -l .. l; each coefficient holds RGB.
 *
 * Projection: c_lm = sum over every texel of L(d) Y_lm(d) Omega, with the exact texel solid angle
 * (the 6 W^2 texels sum to 4 pi). Irradiance: E_lm = A_l c_lm with the clamped-cosine factors of
 * Ramamoorthi & Hanrahan 2001: A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4, A_l = 0 for odd l > 1, and
 * A_l = 2 pi (-1)^(l/2 - 1) / ((l + 2)(l - 1)) * l! / (2^l ((l/2)!)^2) for even l. E(n) is
 * irradiance (W/m^2 style, no 1/pi): a Lambertian surface of albedo rho shows rho E(n) / pi.
 *
 * Windowing (Sloan 2017, "Deringing Spherical Harmonics"): each band l is scaled by
 *     hann     w_l = (1 + cos(pi l / W)) / 2 for l < W, else 0
 *     lanczos  w_l = sinc(pi l / W) = sin(pi l / W) / (pi l / W) for l < W, else 0
 * with cutoff W (default bands + 1; larger W = gentler). auto: Hann with the largest cutoff
 * W <= 64 bands that keeps the reconstruction (irradiance or radiance, whichever is written)
 * non-negative in every channel on a 8192-point Fibonacci sphere (W = 1 leaves only the DC
 * term, which is non-negative, so a cutoff always exists).
 */
#ifndef SPLITSUM_SH_H
#define SPLITSUM_SH_H

#include <stddef.h>

#include "splitsum/cubemap.h"
#include "splitsum/error.h"
#include "splitsum/parallel.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SS_SH_MAX_BANDS 8 /* l = 0 .. 7 */
#define SS_SH_MAX_COEFFS (SS_SH_MAX_BANDS * SS_SH_MAX_BANDS)

typedef enum ss_sh_window { SS_SH_WINDOW_NONE = 0, SS_SH_WINDOW_HANN, SS_SH_WINDOW_LANCZOS, SS_SH_WINDOW_AUTO } ss_sh_window;

typedef struct ss_sh {
    int bands;                     /* 1 .. SS_SH_MAX_BANDS; bands^2 coefficients */
    double c[SS_SH_MAX_COEFFS][3]; /* RGB per coefficient, order l (l + 1) + m */
} ss_sh;

/* The bands^2 basis values at a direction (need not be normalised, must not be zero). */
void ss_sh_basis(int bands, const double dir[3], double *y);

/* Projects level `level` of a cubemap (radiance coefficients c_lm). Threaded over faces, summed
 * in face order: bit-identical for any thread count. */
ss_status ss_sh_project(const ss_cubemap *cm, int level, int bands, int threads, const ss_executor *ex, ss_sh *out,
                        ss_error *err);

/* A_l of the clamped cosine (above). */
double ss_sh_cosine_factor(int l);

/* Radiance coefficients -> irradiance coefficients (in place: c_lm *= A_l). */
void ss_sh_to_irradiance(ss_sh *sh);

/* Evaluates sum c_lm Y_lm(dir). */
void ss_sh_eval(const ss_sh *sh, const double dir[3], double rgb[3]);

/* Window factor of band l (cutoff W > 0). */
double ss_sh_window_factor(ss_sh_window kind, int l, double cutoff);

/* Scales each band by its window factor (hann / lanczos; none and auto leave sh unchanged). */
void ss_sh_apply_window(ss_sh *sh, ss_sh_window kind, double cutoff);

/* Smallest value of the reconstruction over any channel on the 8192-point Fibonacci sphere. */
double ss_sh_min_value(const ss_sh *sh);

/* auto: finds the largest Hann cutoff that keeps `sh` non-negative, applies it and returns it
 * (0 when sh is already non-negative unwindowed and is left unchanged). */
double ss_sh_auto_window(ss_sh *sh);

/* ---- output ---- */

typedef enum ss_sh_format { SS_SH_JSON = 0, SS_SH_C, SS_SH_TXT } ss_sh_format;

typedef struct ss_sh_meta {
    int irradiance;      /* 1: coefficients are irradiance E_lm (A_l applied); 0: radiance c_lm */
    ss_sh_window window; /* as applied */
    double cutoff;       /* the window's cutoff W (0: none) */
    const char *source;  /* input name for the record, may be NULL */
} ss_sh_meta;

/* Formats the coefficients: JSON (bands, order, basis, quantity, window, coefficients as
 * [[r, g, b], ...]), a C header (static const float name[n][3] with the conventions in a comment)
 * or text (one "l m r g b" line each). Returns the length it needs (like snprintf; the output
 * is complete when the return is < n), -1 on error. */
int ss_sh_format_text(const ss_sh *sh, const ss_sh_meta *meta, ss_sh_format fmt, char *buf, size_t n);

/* Writes ss_sh_format_text's output to a file atomically. */
ss_status ss_sh_save(const char *path, const ss_sh *sh, const ss_sh_meta *meta, ss_sh_format fmt, ss_error *err);

const char *ss_sh_window_name(ss_sh_window v);
int ss_parse_sh_window(const char *s);

#ifdef __cplusplus
}
#endif
#endif
