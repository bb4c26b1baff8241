/* The float kernels of nodes whose weight needs a log and an exp (Charlie) or the horizon ramp:
 * branch-free, library-call-free forms that gcc vectorises, shared by the exact-sum loops
 * (texel_sum.c) and the fast filter's gather (fast_gather.c). Internal header. */
#ifndef SS_FILTER_KERNEL_NODE_H
#define SS_FILTER_KERNEL_NODE_H

#include <stdint.h>
#include <string.h>

static inline float bits_to_float(int32_t i)
{
    float f;
    memcpy(&f, &i, sizeof f);
    return f;
}

static inline int32_t float_to_bits(float f)
{
    int32_t i;
    memcpy(&i, &f, sizeof i);
    return i;
}

/* cond ? a : b as a bit mask: gcc's if-conversion gives up on the Charlie loop's many float
 * selects (measured, gcc 12: "control flow in loop"), a mask it vectorises. */
static inline float pick(int cond, float a, float b)
{
    int32_t mask = -(int32_t)(cond != 0);
    return bits_to_float((float_to_bits(a) & mask) | (float_to_bits(b) & ~mask));
}

/* log(x) for normal x > 0 in float lanes, without a library call so that the Charlie loops
 * vectorise: x = m 2^k with m in [sqrt(1/2), sqrt(2)), log(1 + f) = f - f^2/2 + f^3 P(f), the
 * minimax polynomial and the split ln 2 = 0.693359375 - 2.12194440e-4 of Cephes' logf
 * (S. L. Moshier, Cephes Math Library). Measured against double log: <= 2 float ulps
 * (tests/test_lobes.c). */
static inline float fast_logf(float x)
{
    int32_t ix = float_to_bits(x);
    int32_t k = ((ix >> 23) & 0xff) - 126;
    float m = bits_to_float((ix & 0x007fffff) | 0x3f000000); /* in [1/2, 1) */
    int32_t lo = m < 0.70710678f;
    k -= lo;
    float f = pick(lo, m + m, m) - 1.0f, z = f * f, fk = (float)k;
    float y = 7.0376836292e-2f;
    y = y * f - 1.1514610310e-1f;
    y = y * f + 1.1676998740e-1f;
    y = y * f - 1.2420140846e-1f;
    y = y * f + 1.4249322787e-1f;
    y = y * f - 1.6668057665e-1f;
    y = y * f + 2.0000714765e-1f;
    y = y * f - 2.4999993993e-1f;
    y = y * f + 3.3333331174e-1f;
    y = y * f * z;
    y += -2.12194440e-4f * fk;
    y += -0.5f * z;
    return f + y + 0.693359375f * fk;
}

/* exp(t) for t in [-87, 0] in float lanes: t = n ln 2 + r, |r| <= ln 2 / 2, exp(r) by Cephes'
 * expf polynomial, 2^n from the exponent bits. */
static inline float fast_expf(float t)
{
    int32_t n = (int32_t)(t * 1.44269504089f + 128.5f) - 128; /* round(t / ln 2); t + ... > 0 */
    float fn = (float)n;
    float r = t - 0.693359375f * fn + 2.12194440e-4f * fn, z = r * r;
    float y = 1.9875691500e-4f;
    y = y * r + 1.3981999507e-3f;
    y = y * r + 8.3334519073e-3f;
    y = y * r + 4.1665795894e-2f;
    y = y * r + 1.6666665459e-1f;
    y = y * r + 5.0000001201e-1f;
    y = y * z + r + 1.0f;
    return y * bits_to_float((n + 127) << 23);
}

/* sqrt(x) for normal x > 0 in float lanes (sqrtf sets errno, which keeps gcc from vectorising
 * it): the classic bit-level guess of 1/sqrt(x) and three Newton steps (relative error < 1e-6;
 * it only sets a smoothing width below). */
static inline float fast_sqrtf(float x)
{
    float r = bits_to_float(0x5f3759df - (float_to_bits(x) >> 1));
    for (int i = 0; i < 3; i++)
        r = r * (1.5f - 0.5f * x * r * r);
    return x * r;
}

/* The horizon of a node whose flux centroid has n.l = c and flux second moment m: c spreads
 * over [c - a, c + a], a^2 = 3 var(n.l) = 3 (m/2) (1 - c^2); rho is the part of that range
 * above the horizon. Charlie's node weight and the GGX ramp below share it. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline float horizon_spread(float c, float m, float *rho)
{
    float s2 = 1.0f - c * c;
    float a = fast_sqrtf(1.5f * m * pick(s2 > 0.0f, s2, 0.0f) + 1e-30f);
    float r = 0.5f * (c + a) / a;
    r = pick(r < 1.0f, r, 1.0f);
    *rho = pick(r > 0.0f, r, 0.0f);
    return a;
}

/* The horizon ramp of a node whose kernel is W = c Z near n's horizon (Z smooth there: GGX
 * karis's 1 / (1 + k1 e)^2; the hdrp weight, whose Z is not, has its own in fast_table.h): w is
 * the node's second-order weight (W + its node terms, at the flux centroid's c), z the kernel's
 * Z there, m the flux second moment. Across the node's range of c (horizon_spread) max(c, 0)
 * has its kink: the zeroth-order term becomes the mean of max(c, 0) over the range, a rho^2,
 * and the node terms are scaled by rho^2 and bounded by it, as Charlie's (below). Where
 * c >= a: w where it and c are positive, the bits of the weight without the ramp. A point-like
 * weight at the centroid is the lower bound of the mean (max is convex): a bright light crossing
 * the horizon of d was missed by up to 18 % of a dark texel's LD (pmndrs_studio, level 3 of
 * 128, docs/fast.md). */
static inline float ss_horizon_ramp(float c, float m, float w, float z)
{
    float rho, a = horizon_spread(c, m, &rho);
    float cm = a * rho * rho * z, h = (w - c * z) * rho * rho;
    h = pick(h < cm, h, cm);
    h = pick(h > -cm, h, -cm);
    float plain = pick((w > 0.0f) & (c > 0.0f), w, 0.0f);
    return pick(c < a, cm + h, plain);
}

/* Charlie W = c g, g = (e/2)^p = sin^2(theta_h)^(1/(2 alpha)) (Estevez & Kulla 2017, up to the
 * constant of ss_lobe_weight), as exp(p log(e/2)) with the exponent clamped at -80 as
 * ss_lobe_weight does. With W_e = g (p c / e - 1/2) and W_ee = g p (p c - 1 - e/2) / e^2,
 *     Lap W = g ((4 p / e) ((1 - e/4)(p c - 1 - e/2) + c^2) - 2 c),
 * the same second-order node term as GGX's. Unlike GGX's, Charlie's W is not smooth at its axis
 * when p < 2 (alpha > 1/4: W ~ theta^(2p), Lap W ~ theta^(2p - 2)), where a node that nearly
 * contains the axis would get an unbounded term: the term is clamped to [-W, W], which leaves
 * it untouched wherever the expansion holds (it is a small fraction of W there) and bounds the
 * few nodes next to the axis, whose weight W ~ theta^(2p) is small anyway. 0 on the axis itself
 * (e = 0, where D_c = 0; p = 0 is Lambert, W = max(c, 0), whose axis value is 1) and for nodes wholly below the horizon (g is taken as its horizon
 * value 1 for the part of a straddling node below it). Against texel integrals by subdivided
 * quadrature the term with the horizon ramp cut the reference's error 6-8x (docs/prefilter.md). */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline float ss_charlie_node_weight(float p, float e, float m)
{
    float c = 1.0f - 0.5f * e;
    float es = pick(e > 1e-20f, e, 1e-20f);
    float t = p * fast_logf(0.5f * es);
    t = pick(t > -80.0f, t, -80.0f);
    t = pick(t < 0.0f, t, 0.0f);
    float g = fast_expf(t);
    float h = 0.25f * m * ((4.0f * p / es) * ((1.0f - 0.25f * e) * (p * c - 1.0f - 0.5f * e) + c * c) - 2.0f * c);
    /* The horizon (horizon_spread): the kink of max(c, 0) there is convex while the lobe just
     * above it is concave: the mean of max(c, 0) over the node's range, R = a rho^2, and the
     * Laplacian term for the part above, rho^2 h. */
    float rho, a = horizon_spread(c, m, &rho);
    float cm = pick(c < a, a * rho * rho, c);
    cm = pick((e > 0.0f) | (p == 0.0f), cm, 0.0f);
    h *= rho * rho;
    h = pick(h < cm, h, cm);
    h = pick(h > -cm, h, -cm);
    return g * (cm + h);
}


#endif
