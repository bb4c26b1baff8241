/* Texel tree, kernel evaluation, blocked sums and sub-texel quadrature for the exact-sum
 * methods. See texel_sum.h. */
#include "texel_sum.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "kernel_node.h"
#include "lobe.h"

/* Charlie's sin(theta_h)^(1/a) underflows to 0 everywhere in double below a ~ 5e-4 (the whole
 * weight then sits on a sliver at the horizon); the floor keeps the kernel finite and
 * normalisable. */
#define SS_CHARLIE_MIN_ALPHA 2e-3

#define SS_TREE_ARRAYS 16

/* Mean direction of n weighted unit directions u_a with second moments m_a (a direction set
 * with |E[l]| = 1 - m/2): returns the normalised centroid and its second moment
 * m = E|l - o|^2 = 2 (1 - |E[l]|), computed from differences |u_a - u_b|^2 so that m keeps its
 * relative precision when it is tiny (|E|^2 = S^2 - Q below). */
static void merge_moments(int n, const double *w, const double (*u)[3], const double *m, double out[3], double *mout,
                          const float fallback[3])
{
    double W = 0;
    for (int a = 0; a < n; a++)
        W += w[a];
    if (!(W > 0)) {
        for (int c = 0; c < 3; c++)
            out[c] = fallback[c];
        *mout = -1; /* caller decides */
        return;
    }
    double e[3] = {0, 0, 0}, one_minus_s = 0, q = 0;
    for (int a = 0; a < n; a++) {
        double g = w[a] / W * (1.0 - 0.5 * m[a]);
        for (int c = 0; c < 3; c++)
            e[c] += g * u[a][c];
        one_minus_s += w[a] / W * 0.5 * m[a];
        for (int b = 0; b < a; b++) {
            double gb = w[b] / W * (1.0 - 0.5 * m[b]);
            double dx = u[a][0] - u[b][0], dy = u[a][1] - u[b][1], dz = u[a][2] - u[b][2];
            q += g * gb * (dx * dx + dy * dy + dz * dz); /* = 1/2 sum over ordered pairs */
        }
    }
    double sv = 1.0 - one_minus_s, e2 = sv * sv - q, en = sqrt(e2 > 0 ? e2 : 0);
    double one_minus_e = (one_minus_s * (1.0 + sv) + q) / (1.0 + en);
    double ne = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    for (int c = 0; c < 3; c++)
        out[c] = ne > 0 ? e[c] / ne : fallback[c];
    *mout = 2.0 * one_minus_e;
}

/* The 4 x 4 Gauss-Legendre points of texel (x, y) of face f in (s, t): unit directions and
 * weights with the Jacobian (1 + s^2 + t^2)^(-3/2). */
static void texel_gauss16(int f, int x, int y, int w, double wts[16], double dirs[16][3])
{
    static const double gx[4] = {0.5 - 0.43056815579702629, 0.5 - 0.16999052179242813, 0.5 + 0.16999052179242813,
                                 0.5 + 0.43056815579702629};
    static const double gw[4] = {0.17392742256872693, 0.32607257743127307, 0.32607257743127307, 0.17392742256872693};
    int k = 0;
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 4; i++, k++) {
            double s = 2.0 * (x + gx[i]) / w - 1.0, t = 2.0 * (y + gx[j]) / w - 1.0, v[3];
            ss_face_st_to_dir(f, s, t, v);
            double inv = 1.0 / sqrt(1.0 + s * s + t * t);
            wts[k] = gw[i] * gw[j] * inv * inv * inv;
            for (int c = 0; c < 3; c++)
                dirs[k][c] = v[c] * inv;
        }
}

/* Level 0: the solid-angle centroid and second moment of texel (x, y) of face f. */
static void texel_moments(int f, int x, int y, int w, double o[3], double *m)
{
    double wts[16], dirs[16][3], ms[16] = {0};
    texel_gauss16(f, x, y, w, wts, dirs);
    float fb[3];
    ss_texel_dir(f, x, y, w, fb);
    merge_moments(16, wts, (const double(*)[3])dirs, ms, o, m, fb);
}

void ss_texel_second_moment(int f, int x, int y, int w, const double o[3], double t[6])
{
    double wts[16], dirs[16][3], sw = 0, acc[6] = {0, 0, 0, 0, 0, 0};
    texel_gauss16(f, x, y, w, wts, dirs);
    for (int k = 0; k < 16; k++) {
        double r[3] = {dirs[k][0] - o[0], dirs[k][1] - o[1], dirs[k][2] - o[2]}, wt = wts[k];
        acc[0] += wt * r[0] * r[0], acc[1] += wt * r[1] * r[1], acc[2] += wt * r[2] * r[2];
        acc[3] += wt * r[0] * r[1], acc[4] += wt * r[0] * r[2], acc[5] += wt * r[1] * r[2];
        sw += wt;
    }
    for (int c = 0; c < 6; c++)
        t[c] = acc[c] / sw;
}

/* Centroids and second moments of node i (face f, texel x, y) from its four children in the
 * finer level C: by solid angle (o, mo) and by luminous flux (c, mc). */
static void centroids(const ss_tree_level *C, ss_tree_level *L, int f, int x, int y, size_t i)
{
    double wo[4], wc[4], uo[4][3], uc[4][3], mo[4], mc[4], o[3], c[3], m;
    for (int k = 0; k < 4; k++) {
        size_t j = ((size_t)f * C->w + 2 * y + (k >> 1)) * C->w + 2 * x + (k & 1);
        wo[k] = C->om[j];
        wc[k] = 0.2126 * C->lr[j] + 0.7152 * C->lg[j] + 0.0722 * C->lb[j];
        uo[k][0] = C->ox[j], uo[k][1] = C->oy[j], uo[k][2] = C->oz[j];
        uc[k][0] = C->cx[j], uc[k][1] = C->cy[j], uc[k][2] = C->cz[j];
        mo[k] = C->mo[j];
        mc[k] = C->mc[j];
    }
    float ctr[3] = {L->x[i], L->y[i], L->z[i]};
    merge_moments(4, wo, (const double(*)[3])uo, mo, o, &m, ctr);
    L->ox[i] = (float)o[0], L->oy[i] = (float)o[1], L->oz[i] = (float)o[2];
    L->mo[i] = (float)(m > 0 ? m : 0);
    float oc[3] = {L->ox[i], L->oy[i], L->oz[i]};
    merge_moments(4, wc, (const double(*)[3])uc, mc, c, &m, oc);
    if (m < 0) { /* a black node: its luminance centroid is its centroid */
        L->cx[i] = L->ox[i], L->cy[i] = L->oy[i], L->cz[i] = L->oz[i];
        L->mc[i] = L->mo[i];
    } else {
        L->cx[i] = (float)c[0], L->cy[i] = (float)c[1], L->cz[i] = (float)c[2];
        L->mc[i] = (float)m;
    }
}

ss_status ss_tree_build(ss_tree *t, const ss_cubemap *src, ss_error *err)
{
    memset(t, 0, sizeof *t);
    t->src = src;
    int levels = 1;
    while (levels < src->levels) {
        int w = ss_level_size(src->size, levels - 1);
        if (w < 2 || (w & 1) || ss_level_size(src->size, levels) != w / 2)
            break;
        levels++;
    }
    size_t total = 0;
    for (int p = 0; p < levels; p++) {
        size_t w = (size_t)ss_level_size(src->size, p);
        size_t n = 6 * w * w;
        if (n > SIZE_MAX / sizeof(float) / SS_TREE_ARRAYS / 2 || total > SIZE_MAX / sizeof(float) / 2 - n * SS_TREE_ARRAYS)
            return ss_error_set(err, SS_ERR_LIMIT, "prefilter: source face size %d too large for the texel tree",
                                src->size);
        total += n * SS_TREE_ARRAYS;
    }
    t->data = malloc(total * sizeof(float));
    if (!t->data)
        return ss_error_set(err, SS_ERR_NOMEM, "prefilter: cannot allocate %zu bytes for the texel tree",
                            total * sizeof(float));
    t->levels = levels;
    float *q = t->data;
    for (int p = 0; p < levels; p++) {
        ss_tree_level *L = &t->lv[p];
        int w = ss_level_size(src->size, p);
        L->w = w;
        L->n = 6 * (size_t)w * (size_t)w;
        float **arr[SS_TREE_ARRAYS] = {&L->x,  &L->y,  &L->z,  &L->om, &L->lr, &L->lg, &L->lb,
                                       &L->rho, &L->ox, &L->oy, &L->oz, &L->cx, &L->cy, &L->cz, &L->mo, &L->mc};
        for (int a = 0; a < SS_TREE_ARRAYS; a++) {
            *arr[a] = q;
            q += L->n;
        }
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                double om = ss_texel_solid_angle(x, y, w);
                /* The angle from a texel centre to its farthest corner is the same on every face
                 * (the faces are rotations of one another in (s, t)): measure it on +X. */
                double s0 = 2.0 * x / w - 1.0, s1 = 2.0 * (x + 1) / w - 1.0;
                double t0 = 2.0 * y / w - 1.0, t1 = 2.0 * (y + 1) / w - 1.0;
                double cs[4][2] = {{s0, t0}, {s1, t0}, {s0, t1}, {s1, t1}}, rho = 0, cd[3];
                ss_face_st_to_dir(SS_FACE_PX, 0.5 * (s0 + s1), 0.5 * (t0 + t1), cd);
                double nc = sqrt(cd[0] * cd[0] + cd[1] * cd[1] + cd[2] * cd[2]);
                for (int c = 0; c < 4; c++) {
                    double v[3];
                    ss_face_st_to_dir(SS_FACE_PX, cs[c][0], cs[c][1], v);
                    double nv = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
                    double dot = (v[0] * cd[0] + v[1] * cd[1] + v[2] * cd[2]) / (nv * nc);
                    double a = acos(dot > 1 ? 1 : dot);
                    if (a > rho)
                        rho = a;
                }
                float frho = (float)(rho * (1.0 + 1e-6) + 1e-6); /* never below the true radius */
                for (int f = 0; f < 6; f++) {
                    size_t i = ((size_t)f * w + y) * w + x;
                    float d[3];
                    ss_texel_dir(f, x, y, w, d);
                    L->x[i] = d[0];
                    L->y[i] = d[1];
                    L->z[i] = d[2];
                    L->om[i] = (float)om;
                    const float *px = ss_cubemap_texel(src, p, f, x, y);
                    L->lr[i] = (float)(px[0] * om);
                    L->lg[i] = (float)(px[1] * om);
                    L->lb[i] = (float)(px[2] * om);
                    L->rho[i] = frho;
                    if (p == 0) {
                        double o[3], m;
                        texel_moments(f, x, y, w, o, &m);
                        L->ox[i] = L->cx[i] = (float)o[0];
                        L->oy[i] = L->cy[i] = (float)o[1];
                        L->oz[i] = L->cz[i] = (float)o[2];
                        L->mo[i] = L->mc[i] = (float)m;
                    } else {
                        centroids(&t->lv[p - 1], L, f, x, y, i);
                    }
                }
            }
    }
    return SS_OK;
}

void ss_tree_free(ss_tree *t)
{
    free(t->data);
    memset(t, 0, sizeof *t);
}

void ss_kernel_init(ss_kernel *k, ss_lobe lobe, ss_weight weight, double alpha)
{
    memset(k, 0, sizeof *k);
    k->lobe = lobe;
    k->weight = weight;
    if (lobe == SS_LOBE_CHARLIE && alpha < SS_CHARLIE_MIN_ALPHA)
        alpha = SS_CHARLIE_MIN_ALPHA;
    k->alpha = alpha;
    /* Only GGX has detail finer than the hemisphere near its axis (the l-lobe is ~2 alpha wide);
     * Charlie and Lambert are smooth there. */
    k->width = lobe == SS_LOBE_GGX ? alpha : 1.0;
    if (lobe == SS_LOBE_GGX && weight == SS_WEIGHT_KARIS && alpha > 0) {
        /* D (n.l) = a^2 c / (pi t^2), t = (n.h)^2 (a^2 - 1) + 1 = ((1 - c)(1 - a^2) + 2 a^2) / 2
         * (Walter et al. 2007 with (n.h)^2 = (1 + c)/2). With 1 - c = e/2 and t = a^2 u:
         * u = 1 + e (1 - a^2) / (4 a^2), W = c / u^2 = D (n.l) pi a^2: no pow, no sqrt. */
        double a2 = alpha * alpha;
        k->kind = 1;
        k->k1 = (float)((1.0 - a2) / (4.0 * a2));
    } else if (lobe == SS_LOBE_CHARLIE) {
        /* Charlie: W = c (e/2)^p, p = 1/(2a), as ss_lobe_weight (for any weight: hdrp's V is
         * GGX's, the Charlie weight has none). */
        k->kind = 3;
        k->k1 = (float)(0.5 / alpha);
    } else if (lobe == SS_LOBE_LAMBERT) {
        k->kind = 2;
    }
}

double ss_kernel_eval(const ss_kernel *k, double e)
{
    double c = 1.0 - 0.5 * e;
    if (c <= 0.0)
        return 0.0;
    if (k->kind == 1) {
        double u = 1.0 + (double)k->k1 * e;
        return c / (u * u);
    }
    if (k->kind == 2)
        return c;
    return ss_lobe_weight(k->lobe, k->weight, k->alpha, c);
}

#if defined(__GNUC__)
#define SS_INLINE __attribute__((always_inline)) inline
#else
#define SS_INLINE inline
#endif
/* gcc and clang on x86-64 without AVX2 enabled already: the fast loops get an AVX2 clone. */
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__AVX2__) && !defined(__FMA__) && !defined(__FP_FAST_FMAF)
#define SS_HAVE_AVX2_CLONE 1
#else
#define SS_HAVE_AVX2_CLONE 0
#endif

#define LANES 8
#define BLOCK 1024
#if defined(__GNUC__) && !defined(__clang__)
#define SS_IVDEP _Pragma("GCC ivdep")
#else
#define SS_IVDEP
#endif

/* W + (m / 4) Lap W for a zonal W(c): GGX in texel_sum.h (ss_ggx_node_weight). Lambert W = c:
 * Lap W = -2c. Clamped at 0 (a node straddling the horizon). */
static inline float node_weight_lambert(float e, float m)
{
    float c = 1.0f - 0.5f * e;
    float w = c * (1.0f - 0.5f * m);
    return 0.5f * (w + fabsf(w));
}

/* Loops specialised per kernel, without branches, so gcc vectorises them. */
#define NODE_WEIGHT(kind, k1, e, m)                                                                          \
    ((kind) == 1 ? ss_ggx_node_weight(k1, e, m) : (kind) == 3 ? ss_charlie_node_weight(k1, e, m)                  \
                                                           : node_weight_lambert(e, m))

/* ss_charlie_node_weight in double (texel_sum.h) */
double ss_charlie_node_weight_d(double p, double e, double m)
{
    if (!(e > 0.0) && p > 0.0)
        return 0.0;
    e = e > 0.0 ? e : 0.0;
    double c = 1.0 - 0.5 * e, t = p > 0.0 ? fmin(0.0, fmax(-80.0, p * log(0.5 * e))) : 0.0, g = exp(t);
    double h = 0.25 * m * ((p > 0.0 ? (4.0 * p / e) * ((1.0 - 0.25 * e) * (p * c - 1.0 - 0.5 * e) + c * c) : 0.0) - 2.0 * c);
    double a = sqrt(1.5 * m * fmax(0.0, 1.0 - c * c)) + 1e-30, rho = fmax(0.0, fmin(1.0, 0.5 * (c + a) / a));
    double cm = c < a ? a * rho * rho : c;
    h *= rho * rho;
    h = h < cm ? h : cm;
    h = h > -cm ? h : -cm;
    return g * (cm + h);
}

double ss_kernel_eval_node(const ss_kernel *k, double e, double m)
{
    if (k->kind == 3)
        return ss_charlie_node_weight_d(k->k1, e, m);
    double c = 1.0 - 0.5 * e;
    if (c <= 0.0)
        return 0.0;
    double w, lap;
    if (k->kind == 1) {
        double k1 = k->k1, iu = 1.0 / (1.0 + k1 * e), iu2 = iu * iu, iu3 = iu2 * iu;
        w = c * iu2;
        double we = -0.5 * iu2 - 2.0 * k1 * c * iu3;
        double wee = 2.0 * k1 * iu3 + 6.0 * k1 * k1 * c * iu2 * iu2;
        lap = 4.0 * e * (1.0 - 0.25 * e) * wee + 4.0 * c * we;
    } else if (k->kind == 2) {
        w = c;
        lap = -2.0 * c;
    } else {
        return ss_kernel_eval(k, e);
    }
    w += 0.25 * m * lap;
    return w > 0.0 ? w : 0.0;
}

SS_INLINE static void accumulate_fast(int kind, float k1, const float *restrict x, const float *restrict y,
                            const float *restrict z, const float *restrict om, const float *restrict mo,
                            const float *restrict lr, const float *restrict lg, const float *restrict lb, size_t n,
                            const float d[3], double acc[4])
{
    const float nx = d[0], ny = d[1], nz = d[2];
    for (size_t b = 0; b < n; b += BLOCK) {
        size_t end = b + BLOCK < n ? b + BLOCK : n, i = b;
        float aw[LANES] = {0}, ar[LANES] = {0}, ag[LANES] = {0}, ab[LANES] = {0};
#define TEXEL_LOOP(WEIGHT)                                                                                   \
    for (; i + LANES <= end; i += LANES)                                                                     \
        SS_IVDEP for (int l = 0; l < LANES; l++)                                                             \
        {                                                                                                    \
            float dx = nx - x[i + l], dy = ny - y[i + l], dz = nz - z[i + l];                                \
            float e = dx * dx + dy * dy + dz * dz, m = mo[i + l];                                            \
            float w = WEIGHT;                                                                                \
            aw[l] += w * om[i + l];                                                                          \
            ar[l] += w * lr[i + l];                                                                          \
            ag[l] += w * lg[i + l];                                                                          \
            ab[l] += w * lb[i + l];                                                                          \
        }
        if (kind == 1) {
            TEXEL_LOOP(ss_ggx_node_weight(k1, e, m))
        } else if (kind == 3) {
            TEXEL_LOOP(ss_charlie_node_weight(k1, e, m))
        } else {
            TEXEL_LOOP(node_weight_lambert(e, m))
        }
#undef TEXEL_LOOP
        for (; i < end; i++) {
            float dx = nx - x[i], dy = ny - y[i], dz = nz - z[i];
            float w = NODE_WEIGHT(kind, k1, dx * dx + dy * dy + dz * dz, mo[i]);
            aw[0] += w * om[i];
            ar[0] += w * lr[i];
            ag[0] += w * lg[i];
            ab[0] += w * lb[i];
        }
        double sw = 0, sr = 0, sg = 0, sb = 0;
        for (int l = 0; l < LANES; l++) {
            sw += aw[l];
            sr += ar[l];
            sg += ag[l];
            sb += ab[l];
        }
        acc[0] += sw;
        acc[1] += sr;
        acc[2] += sg;
        acc[3] += sb;
    }
}

/* The fast loops once more for AVX2, chosen at run time: 8 float lanes where SSE2 has 4 (the
 * build targets baseline x86-64). Without FMA (not enabled here, so nothing is contracted) each
 * lane does the same IEEE operations in the same order and the LANES accumulators are summed
 * the same way: the results are bit-identical to the SSE2 loops'. */
#if SS_HAVE_AVX2_CLONE
__attribute__((target("avx2"))) static void accumulate_fast_avx2(int kind, float k1, const float *x, const float *y,
                                                                 const float *z, const float *om, const float *mo,
                                                                 const float *lr, const float *lg, const float *lb,
                                                                 size_t n, const float d[3], double acc[4])
{
    accumulate_fast(kind, k1, x, y, z, om, mo, lr, lg, lb, n, d, acc);
}

static int have_avx2(void)
{
    return __builtin_cpu_supports("avx2");
}
#endif

void ss_kernel_accumulate(const ss_kernel *k, const float *x, const float *y, const float *z, const float *om,
                          const float *mo, const float *lr, const float *lg, const float *lb, size_t n,
                          const float d[3], double acc[4])
{
    if (k->kind != 0) {
#if SS_HAVE_AVX2_CLONE
        if (have_avx2()) {
            accumulate_fast_avx2(k->kind, k->k1, x, y, z, om, mo, lr, lg, lb, n, d, acc);
            return;
        }
#endif
        accumulate_fast(k->kind, k->k1, x, y, z, om, mo, lr, lg, lb, n, d, acc);
        return;
    }
    for (size_t b = 0; b < n; b += BLOCK) {
        size_t end = b + BLOCK < n ? b + BLOCK : n;
        double sw = 0, sr = 0, sg = 0, sb = 0;
        for (size_t i = b; i < end; i++) {
            double dx = d[0] - x[i], dy = d[1] - y[i], dz = d[2] - z[i];
            double w = ss_kernel_eval(k, dx * dx + dy * dy + dz * dz);
            sw += w * om[i];
            sr += w * lr[i];
            sg += w * lg[i];
            sb += w * lb[i];
        }
        acc[0] += sw;
        acc[1] += sr;
        acc[2] += sg;
        acc[3] += sb;
    }
}

SS_INLINE static void accumulate_nodes_fast(int kind, float k1, const float *const arr[12], size_t n,
                                            const float d[3], double acc[4])
{
    const float *restrict ox = arr[0], *restrict oy = arr[1], *restrict oz = arr[2], *restrict om = arr[3];
    const float *restrict mo = arr[4], *restrict cx = arr[5], *restrict cy = arr[6], *restrict cz = arr[7];
    const float *restrict mc = arr[8], *restrict lr = arr[9], *restrict lg = arr[10], *restrict lb = arr[11];
    const float nx = d[0], ny = d[1], nz = d[2];
    for (size_t b = 0; b < n; b += BLOCK) {
        size_t end = b + BLOCK < n ? b + BLOCK : n, i = b;
        float aw[LANES] = {0}, ar[LANES] = {0}, ag[LANES] = {0}, ab[LANES] = {0};
#define NODE_LOOP(WEIGHT)                                                                                    \
    for (; i + LANES <= end; i += LANES)                                                                     \
        SS_IVDEP for (int l = 0; l < LANES; l++)                                                             \
        {                                                                                                    \
            float dx = nx - ox[i + l], dy = ny - oy[i + l], dz = nz - oz[i + l];                             \
            float gx = nx - cx[i + l], gy = ny - cy[i + l], gz = nz - cz[i + l];                             \
            float e = dx * dx + dy * dy + dz * dz, m = mo[i + l];                                            \
            float w = WEIGHT;                                                                                \
            e = gx * gx + gy * gy + gz * gz;                                                                 \
            m = mc[i + l];                                                                                   \
            float w2 = WEIGHT;                                                                               \
            aw[l] += w * om[i + l];                                                                          \
            ar[l] += w2 * lr[i + l];                                                                         \
            ag[l] += w2 * lg[i + l];                                                                         \
            ab[l] += w2 * lb[i + l];                                                                         \
        }
        if (kind == 1) {
            NODE_LOOP(ss_ggx_node_weight(k1, e, m))
        } else if (kind == 3) {
            NODE_LOOP(ss_charlie_node_weight(k1, e, m))
        } else {
            NODE_LOOP(node_weight_lambert(e, m))
        }
#undef NODE_LOOP
        for (; i < end; i++) {
            float dx = nx - ox[i], dy = ny - oy[i], dz = nz - oz[i];
            float gx = nx - cx[i], gy = ny - cy[i], gz = nz - cz[i];
            float w = NODE_WEIGHT(kind, k1, dx * dx + dy * dy + dz * dz, mo[i]);
            float w2 = NODE_WEIGHT(kind, k1, gx * gx + gy * gy + gz * gz, mc[i]);
            aw[0] += w * om[i];
            ar[0] += w2 * lr[i];
            ag[0] += w2 * lg[i];
            ab[0] += w2 * lb[i];
        }
        double sw = 0, sr = 0, sg = 0, sb = 0;
        for (int l = 0; l < LANES; l++) {
            sw += aw[l];
            sr += ar[l];
            sg += ag[l];
            sb += ab[l];
        }
        acc[0] += sw;
        acc[1] += sr;
        acc[2] += sg;
        acc[3] += sb;
    }
}

#if SS_HAVE_AVX2_CLONE
__attribute__((target("avx2"))) static void accumulate_nodes_fast_avx2(int kind, float k1, const float *const arr[12],
                                                                       size_t n, const float d[3], double acc[4])
{
    accumulate_nodes_fast(kind, k1, arr, n, d, acc);
}

#endif

void ss_kernel_accumulate_nodes(const ss_kernel *k, const float *const a[12], size_t n, const float d[3],
                                double acc[4])
{
    if (k->kind != 0) {
#if SS_HAVE_AVX2_CLONE
        if (have_avx2()) {
            accumulate_nodes_fast_avx2(k->kind, k->k1, a, n, d, acc);
            return;
        }
#endif
        accumulate_nodes_fast(k->kind, k->k1, a, n, d, acc);
        return;
    }
    for (size_t b = 0; b < n; b += BLOCK) {
        size_t end = b + BLOCK < n ? b + BLOCK : n;
        double sw = 0, sr = 0, sg = 0, sb = 0;
        for (size_t i = b; i < end; i++) {
            double dx = d[0] - a[0][i], dy = d[1] - a[1][i], dz = d[2] - a[2][i];
            double gx = d[0] - a[5][i], gy = d[1] - a[6][i], gz = d[2] - a[7][i];
            double w = ss_kernel_eval(k, dx * dx + dy * dy + dz * dz);
            double w2 = ss_kernel_eval(k, gx * gx + gy * gy + gz * gz);
            sw += w * a[3][i];
            sr += w2 * a[9][i];
            sg += w2 * a[10][i];
            sb += w2 * a[11][i];
        }
        acc[0] += sw;
        acc[1] += sr;
        acc[2] += sg;
        acc[3] += sb;
    }
}

double ss_texel_integral(const ss_kernel *k, int face, int x, int y, int w, int s, double omega, const double d[3])
{
    /* s x s cells, 2 x 2 Gauss-Legendre points per cell (offsets 1/2 -+ 1/(2 sqrt 3)): fourth
     * order in the cell size, so the result converges fast as s grows. */
    static const double g[2] = {0.21132486540518713, 0.78867513459481287};
    double h = 2.0 / ((double)w * s), s0 = 2.0 * x / w - 1.0, t0 = 2.0 * y / w - 1.0;
    double sum_wj = 0, sum_j = 0;
    for (int j = 0; j < 2 * s; j++) {
        double t = t0 + (j / 2 + g[j & 1]) * h;
        for (int i = 0; i < 2 * s; i++) {
            double sc = s0 + (i / 2 + g[i & 1]) * h, v[3];
            ss_face_st_to_dir(face, sc, t, v);
            double r2 = 1.0 + sc * sc + t * t, inv = 1.0 / sqrt(r2);
            double jac = inv * inv * inv; /* d Omega = ds dt / (1 + s^2 + t^2)^(3/2) */
            double ex = d[0] - v[0] * inv, ey = d[1] - v[1] * inv, ez = d[2] - v[2] * inv;
            sum_wj += ss_kernel_eval(k, ex * ex + ey * ey + ez * ez) * jac;
            sum_j += jac;
        }
    }
    return omega * sum_wj / sum_j;
}

#define SS_SUBTEXEL_MAX 64

/* Gauss cells of side h = theta / s on a lobe of local scale (width + psi) leave a relative error
 * ~ (h / (width + psi))^4 of the texel's share W(psi) / W(0) of the kernel; asking the error
 * of every texel to stay below q^-4 of the peak's gives
 *     s = ceil(q theta / (width + psi) (W(psi) / W(0))^(1/4)). */
static double subdivision_real(const ss_kernel *k, double q, double theta, double e, double w0)
{
    double psi = 2.0 * asin(fmin(1.0, 0.5 * sqrt(e)));
    double r = w0 > 0 ? ss_kernel_eval(k, e) / w0 : 1.0;
    return q * theta / (k->width + psi) * sqrt(sqrt(r));
}

static int subdivision(const ss_kernel *k, double q, double omega, double e, double w0)
{
    double s = ceil(subdivision_real(k, q, sqrt(omega), e, w0));
    return s < 1 ? 1 : s > SS_SUBTEXEL_MAX ? SS_SUBTEXEL_MAX : (int)s;
}

double ss_subtexel_radius(const ss_kernel *k, const ss_tree *t, double q)
{
    if (k->lobe != SS_LOBE_GGX)
        return -1.0; /* Charlie and Lambert have no detail finer than the hemisphere */
    /* The largest level-0 texel is at a face centre. */
    double maxom = 0;
    const ss_tree_level *L = &t->lv[0];
    for (size_t i = 0; i < L->n; i++)
        if (L->om[i] > maxom)
            maxom = L->om[i];
    /* The largest psi at which s > 1, scanning down from the horizon in steps small against
     * the texel (s decreases with psi). */
    double theta = sqrt(maxom), w0 = ss_kernel_eval(k, 0.0), step = 0.25 * theta;
    for (double psi = 0.5 * M_PI; psi > 0; psi -= step) {
        double sn = sin(0.5 * psi);
        if (subdivision_real(k, q, theta, 4.0 * sn * sn, w0) > 1.0)
            return psi + step;
    }
    return subdivision_real(k, q, theta, 0.0, w0) > 1.0 ? step : -1.0;
}

void ss_subtexel_correct(const ss_kernel *k, const ss_tree *t, double q, double radius, const double d[3],
                         double acc[4])
{
    if (radius <= 0)
        return;
    double w0 = ss_kernel_eval(k, 0.0);
    int top = t->levels - 1, wt = t->lv[top].w;
    int stack[4 * SS_MAX_LEVELS + 4][4]; /* level, face, x, y */
    for (int f = 0; f < 6; f++)
        for (int ty = 0; ty < wt; ty++)
            for (int tx = 0; tx < wt; tx++) {
                int sp = 0;
                stack[sp][0] = top;
                stack[sp][1] = f;
                stack[sp][2] = tx;
                stack[sp][3] = ty;
                sp++;
                while (sp > 0) {
                    sp--;
                    int p = stack[sp][0], x = stack[sp][2], y = stack[sp][3];
                    const ss_tree_level *L = &t->lv[p];
                    size_t i = ((size_t)f * L->w + y) * L->w + x;
                    double ex = d[0] - L->x[i], ey = d[1] - L->y[i], ez = d[2] - L->z[i];
                    double e = ex * ex + ey * ey + ez * ez;
                    double ang = 2.0 * asin(fmin(1.0, 0.5 * sqrt(e)));
                    if (ang - L->rho[i] > radius)
                        continue;
                    if (p > 0) {
                        for (int c = 0; c < 4; c++) {
                            stack[sp][0] = p - 1;
                            stack[sp][1] = f;
                            stack[sp][2] = 2 * x + (c & 1);
                            stack[sp][3] = 2 * y + (c >> 1);
                            sp++;
                        }
                        continue;
                    }
                    /* Inside the region every texel is subdivided (s >= 2), so the region's own
                     * result converges as s doubles; outside, the second-moment rule holds. */
                    int s = subdivision(k, q, L->om[i], e, w0);
                    s = s < 2 ? 2 : s;
                    /* Replace what the texel sum added for this texel (W at its centroid with the
                     * second-moment term) by the subdivided integral. */
                    double om = L->om[i];
                    double gx = d[0] - L->ox[i], gy = d[1] - L->oy[i], gz = d[2] - L->oz[i];
                    double dw = ss_texel_integral(k, f, x, y, L->w, s, om, d) -
                                ss_kernel_eval_node(k, gx * gx + gy * gy + gz * gz, L->mo[i]) * om;
                    const float *px = ss_cubemap_texel(t->src, 0, f, x, y);
                    acc[0] += dw;
                    acc[1] += dw * px[0];
                    acc[2] += dw * px[1];
                    acc[3] += dw * px[2];
                }
            }
}
