/* The low-band correction of an LD lookup (splitsum/lookup.h, "Low-band correction").
 *
 * Any lookup reads LD taps whose kernels differ from the true, clipped lobe. Split the radiance
 * into its L2 part L2(l) = a + b.l + l^T C l (the raw, unwindowed SH bands 0..2) and the rest.
 * The L2 part of the true integral needs only the lobe's first and second moments,
 *     Int L2 K = a + b.m + tr(C S),  m = E_K[l], S = E_K[l l^T],
 * and so does the L2 part of a zonal LD level at d (Funk-Hecke): m = E[c] d,
 * S = E[c^2] d d^T + (1 - E[c^2]) / 2 (I - d d^T), c = d.l. The high-pass cubes hold the LD
 * minus that part at every texel; the taps read them and the shader adds the true lobe's L2
 * term: the result is exact on any L2 environment, whatever the taps, and a constant
 * environment is untouched. It is a control variate in the sense of Monte Carlo integration;
 * the moments are exact integrals of the BRDF, not fits. */
#include <math.h>
#include <string.h>

#include "brdf/brdf.h"
#include "filter/lobe.h"
#include "lookup/grid_sample.h"
#include "splitsum/lookup.h"
#include "splitsum/render.h"

#define LB_SIDE 32 /* quadrature points per strategy along a side */
#define MW SS_LOOKUP_MOMENT_COLS
#define MH SS_LOOKUP_MOMENT_ROWS

typedef struct moment_sums {
    double w, mn, mt, snn, stt, snt;
} moment_sums;

static void sums_add(moment_sums *s, double w, const double l[3])
{
    /* local frame: n = +z, v in the +x half-plane, so the tangent towards R is -x */
    double ln = l[2], lt = -l[0];
    s->w += w;
    s->mn += w * ln;
    s->mt += w * lt;
    s->snn += w * ln * ln;
    s->stt += w * lt * lt;
    s->snt += w * ln * lt;
}

static void sums_store(const moment_sums *s, float *m5)
{
    double iw = s->w > 0.0 ? 1.0 / s->w : 0.0;
    m5[0] = (float)(s->mn * iw);
    m5[1] = (float)(s->mt * iw);
    m5[2] = (float)(s->snn * iw);
    m5[3] = (float)(s->stt * iw);
    m5[4] = (float)(s->snt * iw);
}

/* Moments of the GGX lobe with F = 1 (ggx[5]), of its Schlick part (1 - v.h)^5 alone (b[5]),
 * and of Charlie's lobe (ch[5]), at (n.v, r): the balance heuristic over each lobe's sampling
 * strategies on a stratified grid, as the fitter's truth. */
static void cell_moments(double nov, double r, ss_charlie_visibility vis, float ggx[5], float b[5], float ch[5])
{
    double v[3] = {sqrt(fmax(0.0, 1.0 - nov * nov)), 0.0, nov};
    rd_material m;
    rd_material_init(&m, SS_RENDER_METAL, r, vis);
    m.f0[0] = 1.0; /* channel 0: F = 1; channel 1: F = (1 - v.h)^5 */
    m.f0[1] = m.f0[2] = 0.0;
    m.f90 = 1.0;
    for (int c = 0; c < 3; c++)
        m.albedo[c] = 0.0;
    moment_sums sg = {0}, sb = {0}, sc = {0};
    for (int a = 0; a < LB_SIDE; a++)
        for (int q = 0; q < LB_SIDE; q++) {
            double l[3], f[3];
            if (!rd_brdf_sample(&m, 0, v, (a + 0.5) / LB_SIDE, (q + 0.5) / LB_SIDE, l))
                continue;
            double pdf = rd_brdf_pdf(&m, 0, v, l);
            if (!(pdf > 0.0))
                continue;
            rd_brdf_cos(&m, v, l, f);
            sums_add(&sg, f[0] / pdf, l);
            sums_add(&sb, f[1] / pdf, l);
        }
    rd_material_init(&m, SS_RENDER_SHEEN, r, vis);
    for (int c = 0; c < 3; c++)
        m.sheen[c] = 1.0;
    int ns = rd_strategy_count(&m);
    for (int s = 0; s < ns; s++)
        for (int a = 0; a < LB_SIDE; a++)
            for (int q = 0; q < LB_SIDE; q++) {
                double l[3], f[3], pdf = 0.0;
                if (!rd_brdf_sample(&m, s, v, (a + 0.5) / LB_SIDE, (q + 0.5) / LB_SIDE, l))
                    continue;
                for (int k = 0; k < ns; k++)
                    pdf += rd_brdf_pdf(&m, k, v, l);
                if (!(pdf > 0.0))
                    continue;
                rd_brdf_cos(&m, v, l, f);
                sums_add(&sc, f[0] / pdf, l);
            }
    sums_store(&sg, ggx);
    sums_store(&sb, b);
    sums_store(&sc, ch);
}

typedef struct moments_job {
    float *table;
    ss_charlie_visibility vis;
} moments_job;

static void moments_row(void *ctx, int j)
{
    const moments_job *job = ctx;
    for (int i = 0; i < MW; i++) {
        float k[3][5];
        double nov = cos(0.5 * M_PI * i / (MW - 1));
        cell_moments(nov > 0.01 ? nov : 0.01, (double)j / (MH - 1), job->vis, k[0], k[1], k[2]);
        for (int b = 0; b < 3; b++)
            memcpy(job->table + (((size_t)b * MH + j) * MW + i) * 4, k[b], 4 * sizeof(float));
        float *last = job->table + (((size_t)3 * MH + j) * MW + i) * 4;
        last[0] = k[0][4];
        last[1] = k[1][4];
        last[2] = k[2][4];
        last[3] = 0.0f;
    }
}

ss_status ss_lookup_moments_compute(ss_charlie_visibility vis, int threads, const ss_executor *ex, float *table,
                                    ss_error *err)
{
    if (!table)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "lookup moments: no output");
    moments_job job = {table, vis};
    ss_parallel_for(ex, threads, MH, moments_row, &job);
    return SS_OK;
}

void ss_lookup_level_moments(ss_lookup_lobe lobe, int hdrp_weight, double roughness, float out[2])
{
    ss_lobe fl = lobe == SS_LOOKUP_CHARLIE ? SS_LOBE_CHARLIE : SS_LOBE_GGX;
    double a = ss_lobe_alpha_for(fl, roughness);
    if (fl == SS_LOBE_GGX && a < 1e-6) { /* the mirror level */
        out[0] = out[1] = 1.0f;
        return;
    }
    /* GGX: over phi = atan(tan(theta_h) / alpha), where the lobe is spread evenly; Charlie: over c */
    enum { N = 1 << 14 };
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, phimax = atan(1.0 / a);
    for (int i = 0; i < N; i++) {
        double c, jac;
        if (fl == SS_LOBE_GGX) {
            double phi = (i + 0.5) / N * phimax, tp = tan(phi), th = atan(a * tp);
            c = cos(2.0 * th);
            jac = 2.0 * sin(2.0 * th) * a * (1.0 + tp * tp) / (1.0 + a * a * tp * tp);
        } else {
            c = (i + 0.5) / N;
            jac = 1.0;
        }
        double w = ss_lobe_weight(fl, hdrp_weight ? SS_WEIGHT_HDRP : SS_WEIGHT_KARIS, a, c) * jac;
        s0 += w;
        s1 += w * c;
        s2 += w * c * c;
    }
    out[0] = s0 > 0.0 ? (float)(s1 / s0) : 1.0f;
    out[1] = s0 > 0.0 ? (float)(s2 / s0) : 1.0f;
}

void ss_low_band_from_sh(const ss_sh *radiance, ss_low_band *out)
{
    memset(out, 0, sizeof *out);
    if (radiance->bands < 1)
        return;
    if (radiance->bands < 2) {
        for (int c = 0; c < 3; c++)
            out->a[c] = (float)(0.282095 * radiance->c[0][c]);
        return;
    }
    for (int c = 0; c < 3; c++) {
        const double k1 = 0.488603, k2 = 0.546274;
        out->a[c] = (float)(0.282095 * radiance->c[0][c] - (radiance->bands >= 3 ? 0.315392 * radiance->c[6][c] : 0.0));
        out->b[0][c] = (float)(k1 * radiance->c[3][c]);
        out->b[1][c] = (float)(k1 * radiance->c[1][c]);
        out->b[2][c] = (float)(k1 * radiance->c[2][c]);
        if (radiance->bands < 3)
            continue;
        out->cm[0][c] = (float)(k2 * radiance->c[8][c]);             /* xx */
        out->cm[1][c] = (float)(-k2 * radiance->c[8][c]);            /* yy */
        out->cm[2][c] = (float)(3.0 * 0.315392 * radiance->c[6][c]); /* zz */
        out->cm[3][c] = (float)(k2 * radiance->c[4][c]);             /* xy */
        out->cm[4][c] = (float)(k2 * radiance->c[5][c]);             /* yz */
        out->cm[5][c] = (float)(k2 * radiance->c[7][c]);             /* xz */
    }
}

/* x^T C y for channel c. */
static float quad(const ss_low_band *e, int c, const float x[3], const float y[3])
{
    const float(*m)[3] = e->cm;
    return x[0] * (m[0][c] * y[0] + m[3][c] * y[1] + m[5][c] * y[2]) + x[1] * (m[3][c] * y[0] + m[1][c] * y[1] + m[4][c] * y[2]) +
           x[2] * (m[5][c] * y[0] + m[4][c] * y[1] + m[2][c] * y[2]);
}

static float dot3(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Bilinear fetch of block `block` of the moment table at (x = acos(n.v) / (pi / 2), r). */
static void moment_sample(const float *table, int block, float x01, float r, float out[4])
{
    ss_grid_sample(table + (size_t)block * MH * MW * 4, MW, MH, x01, r, out);
}

void ss_lookup_low_band(const float *moments, const ss_low_band *env, ss_lookup_lobe lobe, const float n[3],
                        const float v[3], float r, const float schlick[3], float out[3])
{
    float nv = dot3(n, v), t[3], len = 0.0f;
    for (int c = 0; c < 3; c++) { /* the tangent towards R: -(v - (n.v) n), normalised */
        t[c] = nv * n[c] - v[c];
        len += t[c] * t[c];
    }
    len = len > 1e-12f ? 1.0f / sqrtf(len) : 0.0f; /* at n = v the lobe is symmetric about n */
    for (int c = 0; c < 3; c++)
        t[c] *= len;
    /* per kernel (GGX F = 1 and its Schlick part, or Charlie): m_n, m_t, s_nn, s_tt, s_nt */
    float k[2][5], last[4], x = acosf(nv < 1.0f ? nv : 1.0f) * (float)(2.0 / M_PI);
    moment_sample(moments, 3, x, r, last);
    int kernels = lobe == SS_LOOKUP_CHARLIE ? 1 : 2;
    for (int q = 0; q < kernels; q++) {
        int block = lobe == SS_LOOKUP_CHARLIE ? 2 : q;
        moment_sample(moments, block, x, r, k[q]);
        k[q][4] = last[block];
    }
    for (int c = 0; c < 3; c++) {
        float tr = env->cm[0][c] + env->cm[1][c] + env->cm[2][c];
        float b[3] = {env->b[0][c], env->b[1][c], env->b[2][c]};
        float nCn = quad(env, c, n, n), tCt = quad(env, c, t, t), nCt = quad(env, c, n, t);
        float bn = dot3(b, n), bt = dot3(b, t), truth[2];
        for (int q = 0; q < kernels; q++) {
            float sbb = 1.0f - k[q][2] - k[q][3];
            truth[q] = k[q][0] * bn + k[q][1] * bt + k[q][2] * nCn + k[q][3] * tCt + sbb * (tr - nCn - tCt) +
                       2.0f * k[q][4] * nCt;
        }
        float w = kernels == 2 ? schlick[c] : 0.0f;
        out[c] = (1.0f - w) * truth[0] + (kernels == 2 ? w * truth[1] : 0.0f);
    }
}

/* Level l of cm minus the L2 part of the zonal convolution of kernel moments m = (E[c], E[c^2]). */
static void subtract_l2(ss_cubemap *cm, int l, const float m[2], const ss_low_band *env)
{
    float tr[3];
    for (int c = 0; c < 3; c++)
        tr[c] = env->cm[0][c] + env->cm[1][c] + env->cm[2][c];
    int w = ss_level_size(cm->size, l);
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                float d[3], *p = ss_cubemap_texel(cm, l, f, x, y);
                ss_texel_dir(f, x, y, w, d);
                for (int c = 0; c < 3; c++) {
                    float dcd = quad(env, c, d, d), bd = env->b[0][c] * d[0] + env->b[1][c] * d[1] + env->b[2][c] * d[2];
                    p[c] -= env->a[c] + m[0] * bd + m[1] * dcd + 0.5f * (1.0f - m[1]) * (tr[c] - dcd);
                }
            }
}

ss_status ss_low_band_high_pass(ss_cubemap *ld, ss_lookup_lobe lobe, ss_mapping mapping, int hdrp_weight,
                                const ss_low_band *env, ss_error *err)
{
    if (!ld || !ld->data || !env)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "low band: invalid cube");
    for (int l = 0; l < ld->levels; l++) {
        float m[2];
        ss_lookup_level_moments(lobe, hdrp_weight, ss_level_roughness(mapping, l, ld->levels), m);
        subtract_l2(ld, l, m, env);
    }
    return SS_OK;
}

ss_status ss_low_band_high_pass_lambert(ss_cubemap *irr, const ss_low_band *env, ss_error *err)
{
    if (!irr || !irr->data || !env)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "low band: invalid Lambert cube");
    /* the normalised cosine lobe: E[c] = Int c^2 / Int c = 2/3, E[c^2] = Int c^3 / Int c = 1/2 */
    const float m[2] = {2.0f / 3.0f, 0.5f};
    for (int l = 0; l < irr->levels; l++)
        subtract_l2(irr, l, m, env);
    return SS_OK;
}
