/* The portable gather (fast_gather.h): GCC / clang vector extensions, 8 kernel entries per
 * block; kernel runs are padded to whole blocks by the table. */
#include <math.h>
#include <string.h>

#include "fast_gather.h"
#include "kernel_node.h"

typedef float v4f __attribute__((vector_size(16)));
typedef float v8f __attribute__((vector_size(32)));
typedef int v8i __attribute__((vector_size(32)));

/* ss_fast_node_weight (fast_table.h) on 8 lanes, given q; the clamps as masks. Pointers,
 * not values: an AVX-sized vector passed by value would change the ABI without AVX. */
static inline void ggx_node_weight8(float k1, const v8f *pe, const v8f *pm, const v8f *pq, const v8f *ps, v8f *out)
{
    v8f e = *pe, m = *pm, q = *pq;
    const v8f one = {1, 1, 1, 1, 1, 1, 1, 1}, zero = {0, 0, 0, 0, 0, 0, 0, 0};
    v8f c = one - 0.5f * e;
    v8f iu = one / (one + k1 * e), iu2 = iu * iu, iu3 = iu2 * iu;
    v8f we = -0.5f * iu2 - 2.0f * k1 * c * iu3;
    v8f wee = 2.0f * k1 * iu3 + 6.0f * k1 * k1 * c * iu2 * iu2;
    v8f w = c * iu2 + m * c * we + 2.0f * q * wee;
    v8i keep = (w > zero) & (c > zero);
    *out = (v8f)((v8i)w & keep);
    /* Nodes across the horizon (a negative share, fast_table.h) take the ramp. */
    for (int i = 0; i < 8; i++)
        if ((*ps)[i] < 0.0f)
            (*out)[i] = ss_horizon_ramp(c[i], m[i], w[i], iu2[i]);
}

/* GGX hdrp (ss_fast_node_weight_hdrp, fast_table.h, in float): the karis form times Smith's V
 * with the product's derivatives. */
static inline void hdrp_node_weight8(float k1, float a2, const v8f *pe, const v8f *pm, const v8f *pq, const v8f *ps,
                                     v8f *out)
{
    for (int i = 0; i < 8; i++) {
        float e = (*pe)[i], m = (*pm)[i], q = (*pq)[i];
        float c = 1.0f - 0.5f * e, iu = 1.0f / (1.0f + k1 * e), iu2 = iu * iu, iu3 = iu2 * iu;
        float f = c * iu2, fe = -0.5f * iu2 - 2.0f * k1 * c * iu3, fee = 2.0f * k1 * iu3 + 6.0f * k1 * k1 * c * iu2 * iu2;
        float sq = sqrtf(c * c * (1.0f - a2) + a2), h = c + sq, h1 = 1.0f + c * (1.0f - a2) / sq;
        float h2 = (1.0f - a2) * a2 / (sq * sq * sq), g = 0.5f / h;
        float gc = -0.5f * h1 / (h * h), gcc = 0.5f * (2.0f * h1 * h1 / (h * h * h) - h2 / (h * h));
        float ge = -0.5f * gc, gee = 0.25f * gcc;
        float we = fe * g + f * ge, wee = fee * g + 2.0f * fe * ge + f * gee;
        float w = (f * g + m * c * we + 2.0f * q * wee) / ((float)M_PI * a2);
        float scale = 1.0f / ((float)M_PI * a2);
        /* across the horizon: fast_table.h's ramp (in double; this path is scalar anyway) */
        (*out)[i] = (*ps)[i] < 0.0f ? (float)ss_hdrp_horizon_ramp_d(c, m, w, f * g * scale, iu2, a2, scale)
                                    : c > 0.0f && w > 0.0f ? w : 0.0f;
    }
}

/* Charlie, Lambert (ss_fast_node_weight_ramp, fast_table.h, in float): the kernel entries
 * [e, e2) in chunks, the weights in one loop over a chunk, which gcc vectorises (kernel_node.h's
 * form is branch-free for that; a loop over a block's 8 lanes it did not: 60 % of the time). */
#define RAMP_CHUNK 256
static void ramp_run(const ss_fast_src *s, const ss_fast_level *lv, uint32_t e, uint32_t e2, int face,
                     const float d[3], v4f *acc)
{
    float ev[RAMP_CHUNK], mv[RAMP_CHUNK], wv[RAMP_CHUNK];
    const float p = lv->k1;
    while (e < e2) {
        uint32_t n = e2 - e < RAMP_CHUNK ? e2 - e : RAMP_CHUNK;
        for (uint32_t i = 0; i < n; i++) {
            const uint32_t *r = ss_fast_node(s, ss_fast_rot(s->permu + face, lv->idx[e + i]));
            float v[6];
            memcpy(v, r, sizeof v);
            float rx = d[0] - v[3], ry = d[1] - v[4], rz = d[2] - v[5];
            ev[i] = rx * rx + ry * ry + rz * rz;
            mv[i] = ss_bf16_hi(r[6]);
        }
        for (uint32_t i = 0; i < n; i++)
            wv[i] = ss_charlie_node_weight(p, ev[i], mv[i]);
        for (uint32_t i = 0; i < n; i++) {
            v4f L;
            memcpy(&L, ss_fast_node(s, ss_fast_rot(s->permu + face, lv->idx[e + i])), sizeof L);
            L[3] = 0.0f;
            *acc += (wv[i] * lv->s[e + i]) * L;
        }
        e += n;
    }
}

static void gather_texel(const ss_fast_src *s, const ss_fast_level *lv, size_t t, int face, const float d[3],
                         float *o)
{
    const float k1 = lv->k1;
    uint32_t e = lv->start[t], e1 = lv->split[t], e2 = lv->start[t + 1];
    v4f acc = {0, 0, 0, 0};
    for (; e < e1; e++) {
        v4f L;
        memcpy(&L, ss_fast_texel(s, ss_fast_rot(s->perm0 + face, lv->idx[e])), sizeof L);
        acc += lv->s[e] * L;
    }
    if (lv->kind != 1 && lv->kind != 4) {
        ramp_run(s, lv, e, e2, face, d, &acc);
        e = e2;
    }
    for (; e < e2; e += 8) {
        float fl[8][4];
        v8f m, sw, e8, q;
        for (int i = 0; i < 8; i++) {
            const uint32_t *n = ss_fast_node(s, ss_fast_rot(s->permu + face, lv->idx[e + i]));
            float v[6];
            memcpy(v, n, sizeof v);
            float rx = d[0] - v[3], ry = d[1] - v[4], rz = d[2] - v[5];
            float a0 = ss_bf16_lo(n[6]), a1 = ss_bf16_hi(n[7]), a2 = ss_bf16_lo(n[7]);
            float g0 = v[4] * a2 - v[5] * a1, g1 = v[5] * a0 - v[3] * a2, g2 = v[3] * a1 - v[4] * a0;
            float da = rx * a0 + ry * a1 + rz * a2, dg = rx * g0 + ry * g1 + rz * g2;
            m[i] = ss_bf16_hi(n[6]);
            e8[i] = rx * rx + ry * ry + rz * rz;
            q[i] = 0.5f * m[i] * e8[i] * (1.0f - 0.25f * e8[i]) + da * da - dg * dg;
            fl[i][0] = v[0], fl[i][1] = v[1], fl[i][2] = v[2], fl[i][3] = 0.0f;
        }
        memcpy(&sw, lv->s + e, sizeof sw);
        v8f wt;
        if (lv->kind == 4)
            hdrp_node_weight8(k1, lv->k2, &e8, &m, &q, &sw, &wt);
        else
            ggx_node_weight8(k1, &e8, &m, &q, &sw, &wt);
        for (int i = 0; i < 8; i++)
            wt[i] *= fabsf(sw[i]);
        for (int i = 0; i < 8; i++) {
            v4f L;
            memcpy(&L, fl[i], sizeof L);
            acc += wt[i] * L;
        }
    }
    float inv = lv->inv_den[t];
    o[0] = acc[0] * inv, o[1] = acc[1] * inv, o[2] = acc[2] * inv, o[3] = 1.0f;
}

void ss_fast_gather_row(const ss_fast_src *s, const ss_fast_level *lv, int y, float *const out[6])
{
    int w = lv->w;
    for (int x = 0; x < w; x++)
        for (int face = 0; face < 6; face++) {
            float d[3];
            ss_texel_dir(face, x, y, w, d);
            size_t t = (size_t)y * w + x;
            gather_texel(s, lv, t, face, d, out[face] + t * 4);
        }
}
