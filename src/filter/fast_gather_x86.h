/* The x86-64 gather (fast_gather.h), GCC / clang only: target attributes, so the rest of the
 * library stays baseline and the choice is made at run time. Included by fast_gather_avx2.c
 * (AVX2 + FMA) and fast_gather_avx512.c (AVX-512F/VL: 16 kernel entries per block on 512-bit
 * registers, 32 registers; measured 5-15 % faster than the AVX2 build on this machine's Zen 5);
 * each defines SS_GATHER_TARGET, SS_GATHER_CPU (the __builtin_cpu_supports test), SS_GATHER_GET
 * (the getter's name) and, for the second, SS_GATHER_512.
 *
 * Fixed entries: the six faces share a texel's table, so each entry's index and weight are read
 * once and its six level-0 texels go two faces per 256-bit register (three independent FMA
 * chains). Kernel entries, 8 (or 16) per block and one face at a time: the node records (8
 * words each) are read whole, their halves regrouped one record per 128-bit lane and
 * transposed within the lanes, which gives R, G, B, c and the packed (m, a) as vectors; the kernel
 * (ss_fast_node_weight) runs on all lanes and the flux accumulates in three vector sums, added
 * across lanes once per texel and face. */
#include "fast_gather.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

#define AVX2 __attribute__((target(SS_GATHER_TARGET)))

AVX2 static inline __m256 load2(const float *lo, const float *hi)
{
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(lo)), _mm_loadu_ps(hi), 1);
}

/* The 8-lane (AVX2) and 16-lane (AVX-512) blocks share their arithmetic: each piece below is
 * written once, for a register width W of 256 or 512 bits, and instantiated for both;
 * SS_V(W, op) names the intrinsic _mm<W>_<op>. */
#define SS_V(W, op) _mm##W##_##op

/* Rows a0..a3 (4 floats per 128-bit lane) to columns, per lane. */
#define SS_DEFINE_TRANSPOSE4(W)                                                                     \
    AVX2 static inline void transpose4_##W(__m##W a0, __m##W a1, __m##W a2, __m##W a3, __m##W *c0, \
                                           __m##W *c1, __m##W *c2, __m##W *c3)                     \
    {                                                                                               \
        __m##W t0 = SS_V(W, unpacklo_ps)(a0, a1), t1 = SS_V(W, unpackhi_ps)(a0, a1);               \
        __m##W t2 = SS_V(W, unpacklo_ps)(a2, a3), t3 = SS_V(W, unpackhi_ps)(a2, a3);               \
        *c0 = SS_V(W, shuffle_ps)(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));                                \
        *c1 = SS_V(W, shuffle_ps)(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));                                \
        *c2 = SS_V(W, shuffle_ps)(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));                                \
        *c3 = SS_V(W, shuffle_ps)(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));                                \
    }

/* w where the lane's cosine c is positive, else 0. */
AVX2 static inline __m256 keep_lit256(__m256 w, __m256 c)
{
    return _mm256_and_ps(w, _mm256_cmp_ps(c, _mm256_setzero_ps(), _CMP_GT_OQ));
}

/* The horizon ramp (kernel_node.h's ss_horizon_ramp) for W = c z: both its pieces, on every
 * lane, once the caller knows that some lane needs it. */
#define SS_DEFINE_RAMP(W)                                                                           \
    AVX2 static inline __m##W ramp##W(__m##W w, __m##W c, __m##W a2, __m##W z)                      \
    {                                                                                               \
        const __m##W zero = SS_V(W, setzero_ps)(), one = SS_V(W, set1_ps)(1.0f);                    \
        __m##W a = SS_V(W, sqrt_ps)(a2);                                                            \
        __m##W rho = SS_V(W, mul_ps)(SS_V(W, set1_ps)(0.5f), SS_V(W, div_ps)(SS_V(W, add_ps)(c, a), a)); \
        rho = SS_V(W, max_ps)(SS_V(W, min_ps)(rho, one), zero);                                     \
        __m##W rr = SS_V(W, mul_ps)(rho, rho);                                                      \
        __m##W cm = SS_V(W, mul_ps)(SS_V(W, mul_ps)(a, rr), z);                                     \
        __m##W h = SS_V(W, mul_ps)(SS_V(W, fnmadd_ps)(c, z, w), rr);                                \
        h = SS_V(W, max_ps)(SS_V(W, min_ps)(h, cm), SS_V(W, sub_ps)(zero, cm));                     \
        return SS_V(W, add_ps)(cm, h);                                                              \
    }                                                                                               \
    /* a^2 = 1.5 m (1 - c^2) (+ 1e-30, as the scalar form), the ramp's half-width squared. */       \
    AVX2 static inline __m##W ramp_a2_##W(__m##W c, __m##W m)                                       \
    {                                                                                               \
        __m##W s2 = SS_V(W, max_ps)(SS_V(W, fnmadd_ps)(c, c, SS_V(W, set1_ps)(1.0f)), SS_V(W, setzero_ps)()); \
        return SS_V(W, fmadd_ps)(SS_V(W, mul_ps)(SS_V(W, set1_ps)(1.5f), m), s2, SS_V(W, set1_ps)(1e-30f)); \
    }

SS_DEFINE_RAMP(256)

/* A lane's weight times its share s: w where it and c are positive, or, for a node across the
 * horizon (s stored negative, fast_table.h), the horizon ramp. The table puts those nodes last
 * in a texel's run, so few blocks take the ramp. */
AVX2 static inline __m256 lit256(__m256 w, __m256 c, __m256 m, __m256 z, __m256 s)
{
    const __m256 zero = _mm256_setzero_ps();
    __m256 plain = keep_lit256(_mm256_max_ps(w, zero), c);
    int hz = _mm256_movemask_ps(s); /* the sign bits */
    if (!hz)
        return _mm256_mul_ps(s, plain);
    __m256 a2 = ramp_a2_256(c, m), as = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), s);
    __m256 ramp = ramp256(w, c, a2, z);
    /* the ramp where the scalar form takes it: c < a */
    ramp = _mm256_blendv_ps(plain, ramp, _mm256_or_ps(_mm256_cmp_ps(c, zero, _CMP_LE_OQ),
                                                      _mm256_cmp_ps(_mm256_mul_ps(c, c), a2, _CMP_LT_OQ)));
    return _mm256_mul_ps(as, _mm256_blendv_ps(plain, ramp, s));
}

/* One block's kernel entries after their records are transposed: R G B, c and the packed (m, a)
 * per lane (fast_table.h), sw the table's shares; the flux weighted by ss_fast_node_weight
 * (fast_table.h) is added to ar, ag, ab.
 *
 * q = r^T T r is formed as (m/2 - |a|^2) e (1 - e/4) + 2 (r.a)^2: c x a and the tangent part of a
 * span the tangent plane with equal lengths, so (r.(c x a))^2 = |a|^2 |r_t|^2 - (r.a)^2, to
 * within the bfloat16 rounding of a (six operations fewer per block). The weight, in powers of
 * iu = 1 / (1 + k1 e): W + m c W_e + 2 q W_ee = iu^2 (A + iu (B + iu C)), A = c (1 - m/2),
 * B = 4 k1 q - 2 k1 m c^2, C = 12 k1^2 c q. */
#define SS_DEFINE_NODE_SUM(W)                                                                       \
    AVX2 static inline void node_sum##W(__m##W k1, __m##W dx, __m##W dy, __m##W dz, __m##W r, __m##W g, \
                                        __m##W b, __m##W cx, __m##W cy, __m##W cz, __m##W w6, __m##W w7, \
                                        const float *sw, __m##W *ar, __m##W *ag, __m##W *ab)       \
    {                                                                                               \
        const __m##W quarter = SS_V(W, set1_ps)(0.25f), half = SS_V(W, set1_ps)(0.5f);             \
        const __m##W one = SS_V(W, set1_ps)(1.0f);                                                  \
        const __m##W##i hi16 = SS_V(W, set1_epi32)((int)0xFFFF0000u);                              \
        __m##W m = SS_V(W, castsi##W##_ps)(SS_V(W, and_si##W)(SS_V(W, castps_si##W)(w6), hi16));  \
        __m##W a0 = SS_V(W, castsi##W##_ps)(SS_V(W, slli_epi32)(SS_V(W, castps_si##W)(w6), 16));  \
        __m##W a1 = SS_V(W, castsi##W##_ps)(SS_V(W, and_si##W)(SS_V(W, castps_si##W)(w7), hi16)); \
        __m##W a2 = SS_V(W, castsi##W##_ps)(SS_V(W, slli_epi32)(SS_V(W, castps_si##W)(w7), 16));  \
        __m##W ex = SS_V(W, sub_ps)(dx, cx), ey = SS_V(W, sub_ps)(dy, cy), ez = SS_V(W, sub_ps)(dz, cz); \
        __m##W e = SS_V(W, fmadd_ps)(ez, ez, SS_V(W, fmadd_ps)(ey, ey, SS_V(W, mul_ps)(ex, ex)));  \
        __m##W aa = SS_V(W, fmadd_ps)(a2, a2, SS_V(W, fmadd_ps)(a1, a1, SS_V(W, mul_ps)(a0, a0))); \
        __m##W ra = SS_V(W, fmadd_ps)(ez, a2, SS_V(W, fmadd_ps)(ey, a1, SS_V(W, mul_ps)(ex, a0))); \
        __m##W s2 = SS_V(W, mul_ps)(e, SS_V(W, fnmadd_ps)(quarter, e, one));                       \
        __m##W q = SS_V(W, fmadd_ps)(SS_V(W, add_ps)(ra, ra), ra,                                  \
                                     SS_V(W, mul_ps)(SS_V(W, fmsub_ps)(half, m, aa), s2));         \
        __m##W k2 = SS_V(W, add_ps)(k1, k1), k4 = SS_V(W, add_ps)(k2, k2);                         \
        __m##W k12 = SS_V(W, mul_ps)(SS_V(W, mul_ps)(SS_V(W, set1_ps)(12.0f), k1), k1);            \
        __m##W c = SS_V(W, fnmadd_ps)(half, e, one);                                               \
        __m##W iu = SS_V(W, div_ps)(one, SS_V(W, fmadd_ps)(k1, e, one));                           \
        __m##W mc = SS_V(W, mul_ps)(m, c);                                                         \
        __m##W A = SS_V(W, fnmadd_ps)(half, mc, c);                                                \
        __m##W B = SS_V(W, fmsub_ps)(k4, q, SS_V(W, mul_ps)(k2, SS_V(W, mul_ps)(mc, c)));          \
        __m##W C = SS_V(W, mul_ps)(SS_V(W, mul_ps)(k12, c), q);                                    \
        __m##W h = SS_V(W, fmadd_ps)(iu, SS_V(W, fmadd_ps)(iu, C, B), A);                          \
        __m##W iu2 = SS_V(W, mul_ps)(iu, iu), s = SS_V(W, loadu_ps)(sw);                            \
        __m##W wt = lit##W(SS_V(W, mul_ps)(iu2, h), c, m, iu2, s);                                  \
        *ar = SS_V(W, fmadd_ps)(wt, r, *ar);                                                       \
        *ag = SS_V(W, fmadd_ps)(wt, g, *ag);                                                       \
        *ab = SS_V(W, fmadd_ps)(wt, b, *ab);                                                       \
    }

SS_DEFINE_TRANSPOSE4(256)
SS_DEFINE_NODE_SUM(256)

/* The lane sums of r, g and b at once. */
AVX2 static inline void hsum3(__m256 r, __m256 g, __m256 b, float out[3])
{
    __m256 h = _mm256_hadd_ps(_mm256_hadd_ps(r, g), _mm256_hadd_ps(b, b));
    float v[4];
    _mm_storeu_ps(v, _mm_add_ps(_mm256_castps256_ps128(h), _mm256_extractf128_ps(h, 1)));
    out[0] = v[0], out[1] = v[1], out[2] = v[2];
}

/* Kernel entries e .. e + 7 of one face (perm NULL: face 0) for direction (dx, dy, dz), added
 * to the flux sums ar, ag, ab. */
AVX2 static inline void block8(const ss_fast_src *s, const ss_fast_level *lv, uint32_t e, const uint32_t *perm,
                               __m256 k1, __m256 dx, __m256 dy, __m256 dz, __m256 *ar, __m256 *ag, __m256 *ab)
{
    const uint32_t *ix = lv->idx + e;
    __m256 lo[4], hi[4];
    for (int j = 0; j < 4; j++) {
        const float *p0 = (const float *)(const void *)ss_fast_node(s, ss_fast_rot(perm, ix[j]));
        const float *p1 = (const float *)(const void *)ss_fast_node(s, ss_fast_rot(perm, ix[4 + j]));
        __m256 v0 = _mm256_loadu_ps(p0), v1 = _mm256_loadu_ps(p1); /* whole records, as block16 */
        lo[j] = _mm256_permute2f128_ps(v0, v1, 0x20);
        hi[j] = _mm256_permute2f128_ps(v0, v1, 0x31);
    }
    __m256 r, g, b, cx, cy, cz, w6, w7;
    transpose4_256(lo[0], lo[1], lo[2], lo[3], &r, &g, &b, &cx);
    transpose4_256(hi[0], hi[1], hi[2], hi[3], &cy, &cz, &w6, &w7);
    node_sum256(k1, dx, dy, dz, r, g, b, cx, cy, cz, w6, w7, lv->s + e, ar, ag, ab);
}

#ifdef SS_GATHER_512
/* The same on 16 lanes (zmm): 4 records per register, one per 128-bit lane, transposed within
 * the lanes; half the arithmetic and shuffles per entry of block8. */
AVX2 static inline __m512 load2r(const float *p0, const float *p1) /* two whole records */
{
    __m512d v = _mm512_castpd256_pd512(_mm256_castps_pd(_mm256_loadu_ps(p0)));
    return _mm512_castpd_ps(_mm512_insertf64x4(v, _mm256_castps_pd(_mm256_loadu_ps(p1)), 1));
}

/* w where c > 0, else 0. */
AVX2 static inline __m512 keep_lit512(__m512 w, __m512 c)
{
    return _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(c, _mm512_setzero_ps(), _CMP_GT_OQ), w);
}

SS_DEFINE_RAMP(512)

AVX2 static inline __m512 lit512(__m512 w, __m512 c, __m512 m, __m512 z, __m512 s)
{
    const __m512 zero = _mm512_setzero_ps();
    __m512 plain = keep_lit512(_mm512_max_ps(w, zero), c);
    __mmask16 hz = _mm512_cmp_ps_mask(s, zero, _CMP_LT_OQ);
    if (!hz)
        return _mm512_mul_ps(s, plain);
    __m512 a2 = ramp_a2_512(c, m);
    __mmask16 near = hz & (_mm512_cmp_ps_mask(c, zero, _CMP_LE_OQ) | _mm512_cmp_ps_mask(_mm512_mul_ps(c, c), a2, _CMP_LT_OQ));
    __m512 as = _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(s), _mm512_set1_epi32(0x7fffffff)));
    return _mm512_mul_ps(as, _mm512_mask_mov_ps(plain, near, ramp512(w, c, a2, z)));
}

SS_DEFINE_TRANSPOSE4(512)
SS_DEFINE_NODE_SUM(512)

AVX2 static inline void block16(const ss_fast_src *s, const ss_fast_level *lv, uint32_t e, const uint32_t *perm,
                                __m512 k1, __m512 dx, __m512 dy, __m512 dz, __m512 *ar, __m512 *ag, __m512 *ab)
{
    /* Four records at a time: with all sixteen addresses live at once, gcc 12 spilled them and
     * recomputed the indices (the block ran 20 % slower). Whole 32-byte records are read and
     * their halves regrouped by one shuffle per register: half the loads of reading each
     * 16-byte half into its 128-bit lane (6 % on level 1 of a 128 cube). */
    const uint32_t *ix = lv->idx + e;
    __m512 lo[4], hi[4];
    for (int j = 0; j < 4; j++) {
        const float *p0 = (const float *)(const void *)ss_fast_node(s, ss_fast_rot(perm, ix[j]));
        const float *p1 = (const float *)(const void *)ss_fast_node(s, ss_fast_rot(perm, ix[4 + j]));
        const float *p2 = (const float *)(const void *)ss_fast_node(s, ss_fast_rot(perm, ix[8 + j]));
        const float *p3 = (const float *)(const void *)ss_fast_node(s, ss_fast_rot(perm, ix[12 + j]));
        __m512 v01 = load2r(p0, p1), v23 = load2r(p2, p3);
        lo[j] = _mm512_shuffle_f32x4(v01, v23, _MM_SHUFFLE(2, 0, 2, 0)); /* p0..p3's first halves */
        hi[j] = _mm512_shuffle_f32x4(v01, v23, _MM_SHUFFLE(3, 1, 3, 1));
    }
    __m512 r, g, b, cx, cy, cz, w6, w7;
    transpose4_512(lo[0], lo[1], lo[2], lo[3], &r, &g, &b, &cx);
    transpose4_512(hi[0], hi[1], hi[2], hi[3], &cy, &cz, &w6, &w7);
    node_sum512(k1, dx, dy, dz, r, g, b, cx, cy, cz, w6, w7, lv->s + e, ar, ag, ab);
}
#endif

/* The kernel entries [e, e2) of one face (perm NULL: face 0) for direction d. */
AVX2 static inline void kernel_run(const ss_fast_src *s, const ss_fast_level *lv, uint32_t e, uint32_t e2,
                                   const uint32_t *perm, const float d[3], float out[3])
{
    const __m256 k1 = _mm256_set1_ps(lv->k1);
    const __m256 dx = _mm256_set1_ps(d[0]), dy = _mm256_set1_ps(d[1]), dz = _mm256_set1_ps(d[2]);
    __m256 ar = _mm256_setzero_ps(), ag = ar, ab = ar;
#ifdef SS_GATHER_512
    const __m512 k16 = _mm512_set1_ps(lv->k1);
    const __m512 xx = _mm512_set1_ps(d[0]), yy = _mm512_set1_ps(d[1]), zz = _mm512_set1_ps(d[2]);
    __m512 br = _mm512_setzero_ps(), bg = br, bb = br;
    for (; e + 16 <= e2; e += 16)
        block16(s, lv, e, perm, k16, xx, yy, zz, &br, &bg, &bb);
#define SS_HI256(v) _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1))
    ar = _mm256_add_ps(_mm512_castps512_ps256(br), SS_HI256(br));
    ag = _mm256_add_ps(_mm512_castps512_ps256(bg), SS_HI256(bg));
    ab = _mm256_add_ps(_mm512_castps512_ps256(bb), SS_HI256(bb));
#undef SS_HI256
#endif
    for (; e < e2; e += 8)
        block8(s, lv, e, perm, k1, dx, dy, dz, &ar, &ag, &ab);
    hsum3(ar, ag, ab, out);
}

AVX2 static void gather_row_avx2(const ss_fast_src *s, const ss_fast_level *lv, int y, float *const out[6])
{
    int w = lv->w;
    for (int x = 0; x < w; x++) {
        size_t t = (size_t)y * w + x;
        uint32_t e0 = lv->start[t], e1 = lv->split[t], e2 = lv->start[t + 1];
        __m256 a01 = _mm256_setzero_ps(), a23 = a01, a45 = a01;
        for (uint32_t e = e0; e < e1; e++) {
            uint32_t i = lv->idx[e];
            __m256 sw = _mm256_broadcast_ss(lv->s + e);
            const float *l[6];
            for (int face = 0; face < 6; face++)
                l[face] = ss_fast_texel(s, ss_fast_rot(s->perm0 + face, i));
            a01 = _mm256_fmadd_ps(sw, load2(l[0], l[1]), a01);
            a23 = _mm256_fmadd_ps(sw, load2(l[2], l[3]), a23);
            a45 = _mm256_fmadd_ps(sw, load2(l[4], l[5]), a45);
        }
        float fixed[6][4];
        _mm_storeu_ps(fixed[0], _mm256_castps256_ps128(a01));
        _mm_storeu_ps(fixed[1], _mm256_extractf128_ps(a01, 1));
        _mm_storeu_ps(fixed[2], _mm256_castps256_ps128(a23));
        _mm_storeu_ps(fixed[3], _mm256_extractf128_ps(a23, 1));
        _mm_storeu_ps(fixed[4], _mm256_castps256_ps128(a45));
        _mm_storeu_ps(fixed[5], _mm256_extractf128_ps(a45, 1));
        float inv = lv->inv_den[t], d0[3];
        ss_texel_dir(0, x, y, w, d0);
        for (int face = 0; face < 6; face++) {
            float d[3], k[3] = {0, 0, 0};
            ss_fast_face_dir(s, face, d0, d);
            if (e2 > e1) {
                if (face == 0)
                    kernel_run(s, lv, e1, e2, NULL, d, k);
                else {
                    const uint32_t *pf = s->permu + face;
                    if (!pf)
                        __builtin_unreachable(); /* never NULL: no NULL test per entry */
                    kernel_run(s, lv, e1, e2, pf, d, k);
                }
            }
            float *o = out[face] + t * 4;
            o[0] = (fixed[face][0] + k[0]) * inv;
            o[1] = (fixed[face][1] + k[1]) * inv;
            o[2] = (fixed[face][2] + k[2]) * inv;
            o[3] = 1.0f;
        }
    }
}

ss_fast_gather_fn SS_GATHER_GET(void)
{
    __builtin_cpu_init();
    return SS_GATHER_CPU ? gather_row_avx2 : NULL;
}

#else

ss_fast_gather_fn SS_GATHER_GET(void) { return NULL; }

#endif
