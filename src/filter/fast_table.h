/* The weight tables of the fast filter (fastfilter.h): for one output level, the adaptive cut of
 * the source pyramid for every texel of face 0. Other faces reuse face 0's cuts through the
 * cube's rotations (the kernel is zonal, so the rotated cut of a texel is the cut of the rotated
 * texel). Internal header.
 *
 * A texel's entries come in two runs. Fixed entries [start, split) are level-0 texels, whose
 * weight does not depend on the radiance: s is the texel's integral of W times its share of the
 * cut, and it multiplies the texel's radiance L (the source texel itself). Kernel entries
 * [split, next start) are coarser nodes, in whole blocks of SS_FAST_BLOCK (padded with zero
 * weights): s is the node's share of the cut (stored negative for a GGX node across the horizon
 * of the texel's direction, which the run time weights with the horizon ramp, kernel_node.h;
 * those come last in the run), and the run time
 * evaluates W at the node's luminous-flux centroid with its flux second moment, so a bright
 * texel inside a coarse node is weighted where it is (the default method's treatment, made
 * into a gather). inv_den is 1 / sum of the weights at the solid-angle centroids: the
 * normalisation does not depend on the radiance either. */
#ifndef SS_FILTER_FAST_TABLE_H
#define SS_FILTER_FAST_TABLE_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "texel_sum.h"

#define SS_FAST_BLOCK 8

/* A pyramid node (levels >= 1) as the gathers read it, SS_FAST_GNODE 32-bit words (32 bytes:
 * the gather's cost follows the bytes it touches): flux R G B and c (3) as floats, then
 * (m, a_x) and (a_y, a_z) as pairs of bfloat16 (the high 16 bits of a float; an 8-bit mantissa
 * is enough for the second-order terms they carry). c, m and T are the luminous flux's centroid
 * E[l] / |E[l]|, E|l - c|^2 and E[(l - c)(l - c)^T]. To second order in the node size T is
 * (m / 2)(I - c c^T) + a a^T - (c x a)(c x a)^T: its isotropic part in the tangent plane and
 * its traceless part, which has two degrees of freedom: a tangent vector a, |a|^2 the eigenvalue
 * and a along its axis (fast_pyramid.c). */
#define SS_FAST_GNODE 8

static inline uint32_t ss_bf16(float v)
{
    uint32_t b;
    memcpy(&b, &v, sizeof b);
    return (b + 0x7FFFu + ((b >> 16) & 1u)) >> 16; /* round to nearest even */
}
static inline float ss_bf16_hi(uint32_t w)
{
    float f;
    w &= 0xFFFF0000u;
    memcpy(&f, &w, sizeof f);
    return f;
}
static inline float ss_bf16_lo(uint32_t w)
{
    float f;
    w <<= 16;
    memcpy(&f, &w, sizeof f);
    return f;
}

/* The node's kernel weight at direction d (with the horizon ramp where horizon is set):
 * W + m c W_e + 2 q W_ee with q = r^T T r, r = d - c,
 * the second-order expansion of the mean of W = c / (1 + k1 e)^2 over the node's flux. With T as
 * above and r.c = -e/2: q = (m / 2) e (1 - e/4) + (r.a)^2 - (r.(c x a))^2 (r, not d: the bfloat16 a is
 * tangent only to 2^-9, and d.a = r.a + c.a would carry that into near nodes' q, where r is
 * small). The isotropic part
 * alone is texel_sum.h's (m / 4) Lap W; the rest is there because the radial and the tangential
 * curvature of a zonal kernel differ (W_rr - W_tt = 4 e (1 - e/4) W_ee) and a node's flux need
 * not spread evenly. In double, for the tables; the gathers have the float forms. */
/* A node's second-order terms seen from d: e = |d - centroid|^2, its flux second moment m and
 * q = m e (1 - e/4) / 2 + (d.a)^2 - (d.g)^2 (the tensor's traceless part, a and g = centroid x
 * a), so that W + m c W_e + 2 q W_ee is the node's weight for a kernel W(e). */
static inline void ss_fast_node_terms(const double d[3], const uint32_t *n, double *e, double *m, double *q)
{
    float v[6];
    memcpy(v, n, sizeof v);
    double r[3] = {d[0] - v[3], d[1] - v[4], d[2] - v[5]};
    *e = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    *m = ss_bf16_hi(n[6]);
    double a[3] = {ss_bf16_lo(n[6]), ss_bf16_hi(n[7]), ss_bf16_lo(n[7])};
    double g[3] = {v[4] * a[2] - v[5] * a[1], v[5] * a[0] - v[3] * a[2], v[3] * a[1] - v[4] * a[0]};
    double da = r[0] * a[0] + r[1] * a[1] + r[2] * a[2], dg = r[0] * g[0] + r[1] * g[1] + r[2] * g[2];
    *q = 0.5 * *m * *e * (1.0 - 0.25 * *e) + da * da - dg * dg;
}

/* kernel_node.h's horizon_spread in double: the half-width a of the node's range of n.l, and
 * rho, the part of the range above the horizon. */
static inline double ss_horizon_spread_d(double c, double m, double *rho)
{
    double a = sqrt(1.5 * m * fmax(0.0, 1.0 - c * c) + 1e-30);
    *rho = fmax(0.0, fmin(1.0, 0.5 * (c + a) / a));
    return a;
}

/* kernel_node.h's ss_horizon_ramp in double, for the tables' normalisation. */
static inline double ss_horizon_ramp_d(double c, double m, double w, double z)
{
    double rho, a = ss_horizon_spread_d(c, m, &rho);
    if (!(c < a))
        return c > 0 && w > 0 ? w : 0.0;
    double cm = a * rho * rho * z, h = (w - c * z) * rho * rho;
    return cm + fmax(-cm, fmin(cm, h));
}

static inline double ss_fast_node_weight(float k1, const double d[3], const uint32_t *n, int horizon)
{
    double e, m, q;
    ss_fast_node_terms(d, n, &e, &m, &q);
    double c = 1.0 - 0.5 * e, iu = 1.0 / (1.0 + k1 * e), iu2 = iu * iu, iu3 = iu2 * iu;
    double we = -0.5 * iu2 - 2.0 * k1 * c * iu3, wee = 2.0 * k1 * iu3 + 6.0 * (double)k1 * k1 * c * iu2 * iu2;
    double w = c * iu2 + m * c * we + 2.0 * q * wee;
    return horizon ? ss_horizon_ramp_d(c, m, w, iu2) : c > 0 && w > 0 ? w : 0.0;
}

/* GGX with the hdrp weight, D V (n.l): W = f g with f = c / u^2 (karis) and g the
 * height-correlated Smith V at n.v = 1 (Heitz 2014), V = 0.5 / h, h = c + s,
 * s = sqrt(c^2 (1 - a^2) + a^2), over pi a^2 (so that W is ss_lobe_weight's D V (n.l), the scale
 * of the exact level-0 entries). The node weight is the karis one's second-order form,
 * W + m c W_e + 2 q W_ee, with the product's derivatives in e (c = 1 - e/2):
 * W_e = f_e g + f g_e, W_ee = f_ee g + 2 f_e g_e + f g_ee; g_e = -g_c / 2, g_ee = g_cc / 4,
 * g_c = -h' / (2 h^2), g_cc = (2 h'^2 / h^3 - h'' / h^2) / 2, h' = 1 + c (1 - a^2) / s,
 * h'' = (1 - a^2) a^2 / s^3. k2 = a^2. */
static inline void ss_fast_hdrp_kernel(float k1, float k2, double e, double *w, double *we, double *wee)
{
    double c = 1.0 - 0.5 * e, iu = 1.0 / (1.0 + k1 * e), iu2 = iu * iu, iu3 = iu2 * iu;
    double f = c * iu2, fe = -0.5 * iu2 - 2.0 * k1 * c * iu3, fee = 2.0 * k1 * iu3 + 6.0 * (double)k1 * k1 * c * iu2 * iu2;
    double a2 = k2, sq = sqrt(c * c * (1.0 - a2) + a2), h = c + sq, h1 = 1.0 + c * (1.0 - a2) / sq;
    double h2 = (1.0 - a2) * a2 / (sq * sq * sq), g = 0.5 / h;
    double gc = -0.5 * h1 / (h * h), gcc = 0.5 * (2.0 * h1 * h1 / (h * h * h) - h2 / (h * h));
    double ge = -0.5 * gc, gee = 0.25 * gcc, scale = 1.0 / (M_PI * a2);
    *w = f * g * scale;
    *we = (fe * g + f * ge) * scale;
    *wee = (fee * g + 2.0 * fe * ge + f * gee) * scale;
}

/* The horizon ramp of the hdrp weight, whose W / c = D V is not smooth there (V ~ 1 / (2 c) down
 * to c ~ alpha): the mean of c V(c) over the node's range of c (kernel_node.h's ss_horizon_ramp;
 * V(c) = 0.5 / (c + sqrt(c^2 (1 - a2) + a2)), a2 = alpha^2) by 4-point Gauss-Legendre over the
 * part above the horizon, times D's iu^2 and scale; w0 is the zeroth-order term at c. */
static inline double ss_hdrp_horizon_ramp_d(double c, double m, double w, double w0, double iu2, double a2,
                                            double scale)
{
    double rho, a = ss_horizon_spread_d(c, m, &rho);
    if (!(c < a))
        return c > 0 && w > 0 ? w : 0.0;
    static const double x[2] = {0.33998104358485626, 0.86113631159405258}, gw[2] = {0.65214515486254614, 0.34785484513745386};
    if (!(c + a > 0.0))
        return 0.0;
    double lo = fmax(0.0, c - a), hi = c + a, mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo), mean = 0.0;
    for (int i = 0; i < 4; i++) {
        double t = mid + (i & 1 ? -half : half) * x[i >> 1];
        mean += gw[i >> 1] * t * 0.5 / (t + sqrt(t * t * (1.0 - a2) + a2));
    }
    mean *= half / (2.0 * a);
    double cm = mean * iu2 * scale, h = (w - w0) * rho * rho;
    return cm + fmax(-cm, fmin(cm, h));
}

static inline double ss_fast_node_weight_hdrp(float k1, float k2, const double d[3], const uint32_t *n, int horizon)
{
    double e, m, q, w, we, wee;
    ss_fast_node_terms(d, n, &e, &m, &q);
    double c = 1.0 - 0.5 * e, w0;
    ss_fast_hdrp_kernel(k1, k2, e, &w, &we, &wee);
    w0 = w;
    w += m * c * we + 2.0 * q * wee;
    if (!horizon)
        return c > 0 && w > 0 ? w : 0.0;
    double iu = 1.0 / (1.0 + k1 * e);
    return ss_hdrp_horizon_ramp_d(c, m, w, w0, iu * iu, k2, 1.0 / (M_PI * k2));
}

/* A level-0 texel's hdrp weight with its moment m (texel_sum.c's ss_kernel_eval_node form:
 * W + m/4 times the Laplacian, 4 e (1 - e/4) W_ee + 4 c W_e). */
static inline double ss_fast_texel_weight_hdrp(float k1, float k2, double e, double m)
{
    double c = 1.0 - 0.5 * e, w, we, wee;
    if (c <= 0.0)
        return 0.0;
    ss_fast_hdrp_kernel(k1, k2, e, &w, &we, &wee);
    w += 0.25 * m * (4.0 * e * (1.0 - 0.25 * e) * wee + 4.0 * c * we);
    return w > 0.0 ? w : 0.0;
}

/* The node weight of the other kernels (Charlie, W = c (e/2)^p; Lambert, p = 0): the isotropic
 * second-order term with the horizon ramp (texel_sum.h's ss_charlie_node_weight_d, which
 * method_convolve.c's nodes use), at the node's flux centroid with its flux second moment m.
 * The ramp integrates the kink of max(c, 0) over a node that straddles the horizon, where
 * Charlie's weight peaks; the traceless part of T is left out (as convolve does). */
static inline double ss_fast_node_weight_ramp(float p, const double d[3], const uint32_t *n)
{
    float v[6];
    memcpy(v, n, sizeof v);
    double r[3] = {d[0] - v[3], d[1] - v[4], d[2] - v[5]}, e = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    return ss_charlie_node_weight_d(p, e, ss_bf16_hi(n[6]));
}

typedef struct ss_fast_level {
    int w;           /* face width of the output level */
    double roughness, alpha;
    float k1;        /* GGX karis: W = c / (1 + k1 e)^2 (texel_sum.h) */
    uint32_t *start; /* w * w + 1 offsets; texel (x, y) of face 0 at y * w + x */
    uint32_t *split; /* w * w: first kernel entry of each texel */
    uint32_t *idx;   /* table index: 4 k for level-0 texel k (the pyramid index) in fixed
                        entries, 4 g for node off[1] + g in kernel entries. 4 x the index is the
                        byte offset into a rotation table and a quarter of the byte offset into
                        the flux (16-byte texels) or the gather records (32 bytes), so the
                        gathers address all three without arithmetic. */
    float *s;
    float *inv_den;  /* w * w */
    int kind;        /* ss_kernel's: 1 GGX karis (k1 above, ss_fast_node_weight); 4 GGX hdrp
                        (k1 and k2 = alpha^2, ss_fast_node_weight_hdrp); otherwise the
                        kernel W = c (e/2)^k1 with its horizon ramp (ss_fast_node_weight_ramp):
                        3 Charlie (k1 = 1 / (2 alpha)), 2 Lambert (k1 = 0). Appended, so readers
                        of the GGX fields keep their layout. */
    float k2;
} ss_fast_level;

/* Index of texel (face, x, y) of pyramid level p: off[p] + (face * w + y) * w + x. */
static inline uint32_t ss_fast_pyramid_index(const size_t *off, int p, int w, int face, int x, int y)
{
    return (uint32_t)(off[p] + ((size_t)face * w + y) * w + x);
}

/* Builds lv's table (lv->w, lv->alpha, lv->k1 and lv->kind set) for the lobe and weight over the geometry of tree t, whose level offsets
 * are off; gnode: the gather records of a constant source's pyramid, for the normalisation.
 * scale multiplies the cut's tolerances (1 = the measured default). Jobs go through ex /
 * threads; a nonzero *cancel stops the build with SS_ERR_INTERRUPTED. */
ss_status ss_fast_table_build(ss_fast_level *lv, ss_lobe lobe, ss_weight weight, const ss_tree *t,
                              const size_t *off, const uint32_t *gnode, double scale, int threads, const ss_executor *ex, volatile const int *cancel,
                              ss_error *err);
void ss_fast_table_free(ss_fast_level *lv);

#endif
