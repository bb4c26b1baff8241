/* Shared machinery of the exact-sum methods (reference, convolve). Internal header.
 *
 *  - a texel tree: the source pyramid as per-level SoA arrays (unit centre, exact solid angle,
 *    L * Omega, angular radius) so inner loops are a dot product, the kernel and accumulation;
 *  - the kernel W(n.l) up to a constant factor (the factor cancels in LD), evaluated from
 *    e = |n - l|^2 = 2 (1 - n.l) so narrow lobes keep their precision near the axis;
 *  - the blocked, vectorisable sum  acc += (sum W Omega, sum W L Omega)  in a fixed order;
 *  - sub-texel quadrature of the narrow lobe over level-0 texels near the lobe axis. */
#ifndef SS_FILTER_TEXEL_SUM_H
#define SS_FILTER_TEXEL_SUM_H

#include <stddef.h>

#include "splitsum/cubemap.h"
#include "splitsum/prefilter.h"

typedef struct ss_tree_level {
    int w;                /* face width */
    size_t n;             /* 6 w^2 texels, index (face * w + y) * w + x */
    float *x, *y, *z;     /* unit direction through the texel centre */
    float *om;            /* exact solid angle */
    float *lr, *lg, *lb;  /* mean radiance times the solid angle */
    float *rho;           /* angle from the centre to the farthest texel corner */
    float *ox, *oy, *oz;  /* solid-angle centroid direction of the node's area */
    float *cx, *cy, *cz;  /* luminous-flux-weighted centroid (level 0: = o) */
    float *mo, *mc;       /* second moments E|l - o|^2 (by solid angle), E|l - c|^2 (by flux) */
} ss_tree_level;

typedef struct ss_tree {
    int levels;           /* levels 0 .. levels-1 halve exactly, so a node's 4 children partition it */
    ss_tree_level lv[SS_MAX_LEVELS];
    const ss_cubemap *src;
    float *data;
} ss_tree;

ss_status ss_tree_build(ss_tree *t, const ss_cubemap *src, ss_error *err);
void ss_tree_free(ss_tree *t);

typedef struct ss_kernel {
    ss_lobe lobe;
    ss_weight weight;
    double alpha;  /* as used (Charlie floored, see texel_sum.c) */
    double width;  /* angular scale of the lobe's detail near its axis */
    int kind;      /* fast path: 0 generic (ss_lobe_weight), 1 GGX karis, 2 Lambert, 3 Charlie */
    float k1;      /* GGX karis: W = c / (1 + k1 e)^2; Charlie: W = c (e/2)^k1, k1 = 1/(2 alpha) */
} ss_kernel;

void ss_kernel_init(ss_kernel *k, ss_lobe lobe, ss_weight weight, double alpha);

/* W for e = |n - l|^2 (c = 1 - e/2), up to the kernel's constant factor; 0 below the horizon. */
double ss_kernel_eval(const ss_kernel *k, double e);

/* W + (m / 4) Lap W: the integral of W over a patch with centroid at e and second moment m,
 * divided by its solid angle, to second order (spherical Laplacian of the zonal kernel; the
 * fast kernels only, else plain W). */
double ss_kernel_eval_node(const ss_kernel *k, double e, double m);

/* Charlie's node weight W + (m / 4) Lap W for W = c (e/2)^p with the horizon ramp and the
 * axis clamp (kernel_node.h's float form, ss_charlie_node_weight), in double; p = 0 is Lambert
 * W = max(c, 0) with the same ramp. */
double ss_charlie_node_weight_d(double p, double e, double m);

/* GGX karis W + (m / 4) Lap W at e for W = c / (1 + k1 e)^2 (ss_kernel_eval_node's fast path)
 * in float, clamped at 0, for the vectorised inner loops. For a zonal W(c), c = 1 - e/2:
 * Lap W = (1 - c^2) W_cc - 2 c W_c = 4 e (1 - e/4) W_ee + 4 c W_e; with u = 1 + k1 e,
 * W_e = -1/(2 u^2) - 2 k1 c / u^3, W_ee = 2 k1 / u^3 + 6 k1^2 c / u^4. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline float ss_ggx_node_weight(float k1, float e, float m)
{
    float c = 1.0f - 0.5f * e;
    float iu = 1.0f / (1.0f + k1 * e), iu2 = iu * iu, iu3 = iu2 * iu;
    float we = -0.5f * iu2 - 2.0f * k1 * c * iu3;
    float wee = 2.0f * k1 * iu3 + 6.0f * k1 * k1 * c * iu2 * iu2;
    float w = c * iu2 + 0.25f * m * (4.0f * e * (1.0f - 0.25f * e) * wee + 4.0f * c * we);
    w = w > 0.0f ? w : 0.0f;
    return c > 0.0f ? w : 0.0f;
}

/* acc[0] += sum_i W_i om_i, acc[1..3] += sum_i W_i (L om)_i over n texels of a level's arrays,
 * W_i evaluated at the centroids (x, y, z) with second moments mo (ss_kernel_eval_node), for the
 * unit output direction d. Summed in float lanes over fixed blocks and added in double: the
 * result depends only on the inputs. */
void ss_kernel_accumulate(const ss_kernel *k, const float *x, const float *y, const float *z, const float *om,
                          const float *mo, const float *lr, const float *lg, const float *lb, size_t n,
                          const float d[3], double acc[4]);

/* The same for coarse nodes standing for the level-0 texels under them: W at the solid-angle
 * centroid o for the weights and at the luminance centroid c for the radiance, so both are exact
 * to first order in the node size (a sun inside a node is weighted where it is), plus the
 * second-order term (m / 4) Lap W (Lap: the spherical Laplacian of the zonal kernel, m: the
 * node's second moment) for the fast kernels, which removes the convexity bias of a midpoint
 * rule in the tail. */
void ss_kernel_accumulate_nodes(const ss_kernel *k, const float *const a[12], size_t n, const float d[3],
                                double acc[4]);

/* Sub-texel quadrature: the exact integral of a piecewise-constant source is
 * sum_j L_j Int_{texel j} W, so near the axis of a narrow lobe each level-0 texel j gets an
 * s_j x s_j subdivision, s_j = ceil(q sqrt(Omega_j) / (width + psi_j) (W(psi_j)/W(0))^(1/4))
 * (psi_j: its angle from d). Returns the angular radius beyond which s_j = 1 everywhere
 * (<= 0: no texel is subdivided). */
double ss_subtexel_radius(const ss_kernel *k, const ss_tree *t, double q);

/* Adds sum_j L_j (Int_j W - W_node(o_j, m_j) Omega_j) and the same for the weights over the level-0 texels
 * within `radius` of d (double precision throughout). */
void ss_subtexel_correct(const ss_kernel *k, const ss_tree *t, double q, double radius, const double d[3],
                         double acc[4]);

/* E[(l - o)(l - o)^T] over level-0 texel (f, x, y) of a w cube by solid angle, about the unit
 * direction o: xx, yy, zz, xy, xz, yz (the 4 x 4 Gauss-Legendre rule of the tree's moments). */
void ss_texel_second_moment(int f, int x, int y, int w, const double o[3], double t[6]);

/* Int_{texel} W over s x s cells in face coordinates, 2 x 2 Gauss points per cell, with the
 * exact Jacobian (1 + s^2 + t^2)^(-3/2), the weights rescaled to the exact solid angle `omega`. */
double ss_texel_integral(const ss_kernel *k, int face, int x, int y, int w, int s, double omega, const double d[3]);

/* Default sub-texel quality (measured: see tests/test_reference.c). */
#define SS_SUBTEXEL_Q 16.0

#endif
