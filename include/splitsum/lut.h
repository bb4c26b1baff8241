/* splitsum/lut.h - pre-integrated BRDF tables (the split-sum second factor, "FGD" / "DFG").
 *
 * Integrals (hemisphere around n, v in the x-z plane with n.v = mu, alpha = r^2 for perceptual
 * roughness r, Fc = (1 - v.h)^5, Schlick F = f0 + (f90 - f0) Fc):
 *   A = Int (1 - Fc) D V (n.l) dl,   B = Int Fc D V (n.l) dl        specular = f0 A + f90 B
 *       D: GGX; V: height-correlated Smith, V = 0.5 / (n.l S(v) + n.v S(l)),
 *       S(x) = sqrt((n.x)^2 (1 - a^2) + a^2) (Heitz 2014)
 *   Disney diffuse  Dd = Int Fd (n.l) / pi dl, Fd the renormalised Burley diffuse of Frostbite
 *       (Lagarde & de Rousiers 2014, listing 18): bias = 0.5 r, factor = 1 + r (1/1.51 - 1),
 *       fd90 = bias + 2 r (l.h)^2, Fd = (1 + (fd90 - 1)(1 - n.l)^5)(1 + (fd90 - 1)(1 - n.v)^5) factor
 *   Charlie sheen   S = Int D_c V_s (n.l) dl, D_c = (2 + 1/a) sin(theta_h)^(1/a) / (2 pi)
 *       V_s: Ashikhmin 1 / (4 (n.l + n.v - n.l n.v)) (default), or the Charlie visibility
 *       1 / ((1 + Lambda(n.v) + Lambda(n.l)) 4 n.l n.v) with the fitted Lambda of
 *       Estevez & Kulla 2017 (Imageworks, "Production Friendly Microfacet Sheen BRDF").
 * Check: A + B at n.v = 1, r = 1 is exactly 1 - ln 2.
 *
 * Layouts (which channels a table stores, in order):
 *   karis         R = A, G = B                         (UE4; three.js DFGLUTData)
 *   multiscatter  R = B, G = A + B                     (Filament dfg.inc, Babylon; E = mix(R, G, f0))
 *   hdrp          R = B, G = A + B, B = Dd - 0.5       (HDRP PreIntegratedFGD_GGXDisneyDiffuse:
 *                                                       GGXSpecularFGD = lerp(R, G, f0), Dd = B + 0.5)
 * then, appended in this order when requested and not already stored: Dd (karis / multiscatter),
 * S (Charlie). At most 4 channels.
 *
 * Axes (texel centres): column i has x = (i + 0.5) / N with x = n.v (default) or x = sqrt(n.v)
 * (HDRP's parametrisation); row j (rows top to bottom in memory, so row 0 is the first row
 * uploaded, texture coordinate v = 0 in Vulkan and GL) has perceptual roughness
 * r = (j + 0.5) / N. Sample as texture(lut, vec2(x(n.v), r)) with no flip; clamp-to-edge.
 * With `endpoints` set, texel i holds i / (N - 1) on both axes instead: HDRP samples its FGD at
 * Remap01ToHalfTexelCoord(float2(sqrt(NdotV), perceptualRoughness), N) = (0.5 + x (N - 1)) / N,
 * which puts x = 0 and x = 1 on the first and last texel centres.
 *
 * Integration is deterministic (fixed quadrature rules; no random numbers): GGX by the visible
 * normal distribution (spherical caps, Dupuy & Benyoub 2023), whose estimator G2 / G1 is bounded
 * and vanishes smoothly at the horizon, on a Gauss-Legendre x midpoint grid; Disney over the
 * cosine-weighted hemisphere; Charlie over its half-vector CDF with the exact azimuth range of
 * n.l > 0. Accuracy is measured in tests/test_lut.c and docs/lut.md.
 */
#ifndef SPLITSUM_LUT_H
#define SPLITSUM_LUT_H

#include <stddef.h>

#include "splitsum/error.h"
#include "splitsum/image.h"
#include "splitsum/parallel.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ss_lut_layout { SS_LUT_KARIS = 0, SS_LUT_MULTISCATTER, SS_LUT_HDRP } ss_lut_layout;
typedef enum ss_lut_x { SS_LUT_X_NOV = 0, SS_LUT_X_SQRT_NOV } ss_lut_x;
typedef enum ss_charlie_visibility { SS_CHARLIE_V_ASHIKHMIN = 0, SS_CHARLIE_V_CHARLIE } ss_charlie_visibility;

/* Channel groups (bit set). */
enum { SS_LUT_GGX = 1, SS_LUT_DISNEY = 2, SS_LUT_CHARLIE = 4 };

typedef struct ss_lut_options {
    int size;                  /* N x N, default 128, at most 4096 */
    ss_lut_layout layout;      /* default multiscatter */
    ss_lut_x x_axis;           /* default n.v (hdrp layout: set sqrt-nov yourself if wanted) */
    unsigned channels;         /* SS_LUT_* bits, default SS_LUT_GGX; hdrp implies DISNEY */
    ss_charlie_visibility charlie_visibility;
    int endpoints;             /* 0: texel centres (i + 0.5) / N (default); 1: texel i holds
                                  i / (N - 1), HDRP's Remap01ToHalfTexelCoord convention */
    int threads;               /* <= 0: all CPUs */
    const ss_executor *executor;
} ss_lut_options;

void ss_lut_options_default(ss_lut_options *opt);

/* Point integrals (n.v in (0, 1], perceptual roughness r in [0, 1]). */
void ss_fgd_ggx(double nov, double roughness, double *a, double *b);
double ss_fgd_disney(double nov, double roughness);
double ss_fgd_charlie(double nov, double roughness, ss_charlie_visibility vis);

/* The Charlie visibility of Estevez & Kulla 2017 (fitted Lambda), for alpha = r^2. */
double ss_charlie_lambda(double cos_theta, double alpha);

/* Number of channels a table with these options stores (1..4), 0 when invalid. */
int ss_lut_channel_count(const ss_lut_options *opt);
/* Name of stored channel k ("A", "B", "A+B", "disney", "disney-0.5", "charlie"), or NULL. */
const char *ss_lut_channel_name(const ss_lut_options *opt, int k);

/* n.v and roughness at texel (i, j) of an N table. */
double ss_lut_texel_nov(const ss_lut_options *opt, int i);
double ss_lut_texel_roughness(const ss_lut_options *opt, int j);

/* Computes the table: out is allocated here (N x N, ss_lut_channel_count channels). Threaded
 * over rows; bit-identical for any thread count. */
ss_status ss_lut_compute(const ss_lut_options *opt, ss_image *out, ss_error *err);

/* The "splitsum.lut" JSON describing layout, channels and axes. Returns the length, or -1 when
 * it does not fit. */
int ss_lut_json(const ss_lut_options *opt, char *buf, size_t n);

/* Names and parsing ("karis", "multiscatter", "hdrp"; "nov", "sqrt-nov"; "ashikhmin", "charlie");
 * parse functions return -1 for an unknown name. ss_parse_lut_channels parses a comma list
 * "ggx,disney,charlie" into bits (0 on error). */
const char *ss_lut_layout_name(ss_lut_layout v);
const char *ss_lut_x_name(ss_lut_x v);
const char *ss_charlie_visibility_name(ss_charlie_visibility v);
int ss_parse_lut_layout(const char *s);
int ss_parse_lut_x(const char *s);
int ss_parse_charlie_visibility(const char *s);
unsigned ss_parse_lut_channels(const char *s);

/* Writes the table as a C header: `static const uint16_t <name>[N * N * C]` (IEEE halves) or,
 * with as_float, `static const float`, rows in memory order, with the layout, axes and channel
 * order in a comment. Atomic (temporary file + rename). */
ss_status ss_lut_write_header(const char *path, const ss_image *lut, const ss_lut_options *opt, const char *name,
                              int as_float, ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
