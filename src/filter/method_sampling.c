/* The sampling methods (SS_METHOD_BRDF, SS_METHOD_ENV, SS_METHOD_MIS): Monte Carlo estimates of
 *     LD(n) = Int L(l) W(n, l) dl / Int W(n, l) dl       (n = v, prefilter.h)
 * per output texel, by self-normalised importance sampling
 *     LD ~ sum_i L(l_i) W(l_i) / q(l_i)  /  sum_i W(l_i) / q(l_i)
 * so a constant environment returns exactly that constant, whatever the sample set.
 *
 * BRDF sampling draws l through the half vector h of the lobe's NDF: pdf(l) = pdf(h) / (4 v.h)
 * and with v = n, v.h = n.h, so for GGX pdf(l) = D(h) (n.h) / (4 n.h) = D / 4 (Karis 2013;
 * the Khronos sampler forgets the 1/(4 v.h) Jacobian for Charlie: NOTES section 3).
 * By default no sample is wasted below the horizon: n.l > 0 <=> (n.h)^2 > 1/2, which for GGX
 * is xi < 1 / (1 + a^2) in cos^2(theta_h) = (1 - xi) / (1 + (a^2 - 1) xi), so xi is drawn from
 * that range and pdf(l) = (1 + a^2) D / 4 (NOTES section 3). With opt->horizon_reject (the hdrp
 * preset) the whole range is drawn and HDRP's replacement is modelled: the point count M >= N
 * grows until N points land above the horizon (HDRP ComputeGgxIblSampleData / IBLFilterGGX
 * BuildGgxIblSample), the others are dropped, and each kept sample owns Os = 1 / (M pdf).
 *
 * Filtered importance sampling (Colbert & Krivanek 2007, GPU Gems 3 ch. 20): a sample of pdf p
 * among N owns Os = 1 / (N p) and reads the source pyramid at lod = 0.5 log2(Os / Op) + bias,
 * Op the level-0 texel solid angle at that direction: (2 / W)^2 / ||c||^3 with c = l / max|l_i|
 * (equivalently 4 / W^2 * max|l_i|^3 for unit l), not HDRP's average 4 pi / (6 W^2), which is
 * used only with opt->fis_average_omega (then, unless lod_bias is given, bias = alpha as HDRP).
 *
 * Environment sampling: texels of source level 0 are drawn with probability P_j proportional to
 * (Y_j + floor) Omega_j (Vose's alias method), then a point uniform in the texel's face-plane
 * square; its solid-angle pdf is exactly P_j (W^2 / 4) ||d||^3 with d the face-plane point (the
 * Jacobian of the gnomonic projection, dA = ||d||^3 dw). The floor (1e-3 of the mean luminance)
 * keeps q > 0 wherever W > 0, without which the self-normalised denominator would be biased.
 * MIS (Veach 1997): the balance heuristic over the pooled samples, q = N_b p_b + N_e p_e with
 * N_b = ceil(N / 2) BRDF and N_e = floor(N / 2) env samples. ENV and MIS read the source at
 * level 0 (bilinear), without FIS: a blurred read is not what the env density describes, and
 * FIS in the pooled estimator (footprint 1 / q or 1 / (N_b p_b)) blurs bright texels into dark
 * surroundings where the MIS weights of BRDF samples are high. Measured (64 cube, 256 spp,
 * pmndrs_studio / blender_sunrise, mean rel_l1 of levels 1-6): MIS without FIS 0.040 / 0.099,
 * with FIS at 1 / q 0.343 / 0.411; BRDF with FIS (bias 0) 0.116 / 0.142. ENV alone is poor for
 * narrow lobes: almost no env sample lands in the lobe, and the self-normalised ratio is then
 * dominated by a few tail samples on bright texels (measured rel_l1 0.3-7 on levels 1-6 of a 128
 * cube at 256 spp); it is there as MIS's second strategy and for wide lobes.
 *
 * Decorrelation across texels (opt->decorrelation, sequence.h): per-texel Owen scrambling
 * (Burley 2020), none (one pattern for every texel: HDRP), Cranley-Patterson shift, XOR
 * scramble, random rotation about n, a shift from a void-and-cluster blue-noise mask or from the R2
 * lattice dither, or
 * frame-free sampling with the shared pattern. Frame-free sampling (opt->frame = NONE, or that
 * decorrelation) draws c uniform on the sphere in world coordinates, so no tangent basis exists;
 * c.n is uniform in [-1, 1] and the direction of c's tangential part is uniform and independent
 * of it, so mapping c.n affinely onto [z_min, 1] keeps c uniform on the cap above z_min (the
 * bounded cap of Eto & Tokuyoshi 2023: z_min = (a^2 - 1) / (a^2 + 1) keeps every GGX l above
 * the horizon), then h = normalize(a (m - (m.n) n) + (m.n) n) with m = n + c (Dupuy & Benyoub
 * 2023, spherical caps, with v = n) and l = 2 (n.h) h - n. With v = n every microfacet normal is
 * visible (G1(n) = 1) so that VNDF is D(h) (n.h): the pdf is the same D / 4 (times 1 + a^2 on
 * the cap), which tests/test_sampling.c checks against a histogram of cos(theta_h). A shared
 * world-space c-set still correlates the errors of neighbouring texels: measured seam 3.0-4.3
 * on level 1 of a 128 cube (vs 1.5-2.5 with Owen scrambling), as NOTES section 3 warns.
 *
 * Output is bit-identical for any thread count: each job computes whole rows of one face and
 * all sums run in sample order. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cancel.h"
#include "frame.h"
#include "lobe.h"
#include "lobe_sample.h"
#include "methods.h"
#include "sequence.h"

/* FIS lod bias when opt->lod_bias is NaN and the average-omega HDRP mode is off. Measured
 * against ss_reference (GGX karis, linear mapping, 64 cube from the pmndrs_studio,
 * blender_sunrise and blender_forest maps, Owen-scrambled Sobol, Duff frame), mean rel_l1 of
 * levels 1-6 for bias 0 / 0.5 / 1:
 *     64 spp:  0.191 0.172 0.229 | 0.206 0.156 0.182 | 0.044 0.054 0.083
 *     256 spp: 0.116 0.094 0.096 | 0.142 0.086 0.083 | 0.026 0.022 0.029
 * averaged 0.121 / 0.097 / 0.117: 0.5 is kept. */
#define SS_DEFAULT_LOD_BIAS 0.5

/* ---- environment distribution ---- */

typedef struct env_dist {
    int w;           /* source level-0 face width */
    size_t count;    /* 6 w^2 */
    float *prob;     /* alias acceptance probability */
    uint32_t *alias; /* alias index */
    float *p;        /* P_j, normalised */
} env_dist;

static void env_free(env_dist *e)
{
    free(e->prob);
    free(e->alias);
    free(e->p);
    memset(e, 0, sizeof *e);
}

/* Vose (1991), "A linear algorithm for generating random numbers with a given distribution":
 * scale to mean 1, pair each small entry with a large one. Deterministic: fixed scan order. */
static ss_status env_build(env_dist *e, const ss_cubemap *src, ss_error *err)
{
    memset(e, 0, sizeof *e);
    int w = src->size;
    size_t n = (size_t)6 * (size_t)w * (size_t)w;
    if (n > (size_t)UINT32_MAX || n > SIZE_MAX / sizeof(double))
        return ss_error_set(err, SS_ERR_LIMIT, "prefilter: environment distribution of %d-texel faces is too large", w);
    e->w = w;
    e->count = n;
    e->prob = malloc(n * sizeof *e->prob);
    e->alias = malloc(n * sizeof *e->alias);
    e->p = malloc(n * sizeof *e->p);
    double *scaled = malloc(n * sizeof *scaled);
    uint32_t *small = malloc(n * sizeof *small), *large = malloc(n * sizeof *large);
    if (!e->prob || !e->alias || !e->p || !scaled || !small || !large) {
        free(scaled);
        free(small);
        free(large);
        env_free(e);
        return ss_error_set(err, SS_ERR_NOMEM, "prefilter: out of memory for the environment distribution");
    }
    double ysum = 0.0, osum = 0.0;
    for (size_t j = 0; j < n; j++) {
        const float *t = src->level[0] + j * 4;
        int x = (int)(j % (size_t)w), y = (int)(j / (size_t)w % (size_t)w);
        double om = ss_texel_solid_angle(x, y, w);
        double lum = 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2];
        scaled[j] = lum > 0.0 && isfinite(lum) ? lum : 0.0;
        ysum += scaled[j] * om;
        osum += om;
    }
    double floor_y = ysum > 0.0 ? 1e-3 * ysum / osum : 1.0;
    double total = 0.0;
    for (size_t j = 0; j < n; j++) {
        int x = (int)(j % (size_t)w), y = (int)(j / (size_t)w % (size_t)w);
        scaled[j] = (scaled[j] + floor_y) * ss_texel_solid_angle(x, y, w);
        total += scaled[j];
    }
    size_t ns = 0, nl = 0;
    for (size_t j = 0; j < n; j++) {
        e->p[j] = (float)(scaled[j] / total);
        scaled[j] *= (double)n / total;
        if (scaled[j] < 1.0)
            small[ns++] = (uint32_t)j;
        else
            large[nl++] = (uint32_t)j;
    }
    while (ns && nl) {
        uint32_t s = small[--ns], l = large[nl - 1];
        e->prob[s] = (float)scaled[s];
        e->alias[s] = l;
        scaled[l] -= 1.0 - scaled[s];
        if (scaled[l] < 1.0) {
            nl--;
            small[ns++] = l;
        }
    }
    while (nl) {
        uint32_t l = large[--nl];
        e->prob[l] = 1.0f;
        e->alias[l] = l;
    }
    while (ns) { /* round-off leftovers */
        uint32_t s = small[--ns];
        e->prob[s] = 1.0f;
        e->alias[s] = s;
    }
    free(scaled);
    free(small);
    free(large);
    return SS_OK;
}

/* Solid-angle pdf of direction l (unit) under the env distribution. */
static double env_pdf(const env_dist *e, const double l[3])
{
    double s, t;
    int f = ss_dir_to_face_st(l, &s, &t);
    int w = e->w;
    int x = (int)floor((s + 1.0) * 0.5 * w), y = (int)floor((t + 1.0) * 0.5 * w);
    x = x < 0 ? 0 : x >= w ? w - 1 : x;
    y = y < 0 ? 0 : y >= w ? w - 1 : y;
    double d2 = 1.0 + s * s + t * t;
    return e->p[((size_t)f * w + y) * w + x] * (0.25 * w * w) * d2 * sqrt(d2);
}

/* Draws a direction from two uniforms (texel choice, alias coin) and two jitter uniforms;
 * returns its solid-angle pdf. */
static double env_sample(const env_dist *e, const double u[2], const double jit[2], double l[3])
{
    size_t j = (size_t)(u[0] * (double)e->count);
    if (j >= e->count)
        j = e->count - 1;
    if (u[1] >= e->prob[j])
        j = e->alias[j];
    int w = e->w;
    int f = (int)(j / ((size_t)w * w)), y = (int)(j / (size_t)w % (size_t)w), x = (int)(j % (size_t)w);
    double s = 2.0 * (x + jit[0]) / w - 1.0, t = 2.0 * (y + jit[1]) / w - 1.0, d[3];
    ss_face_st_to_dir(f, s, t, d);
    double d2 = 1.0 + s * s + t * t, len = sqrt(d2);
    for (int i = 0; i < 3; i++)
        l[i] = d[i] / len;
    return e->p[j] * (0.25 * w * w) * d2 * len;
}

/* ---- per-level state ---- */

typedef struct level_job {
    const ss_run *run;
    int level, w;    /* output level and its face width */
    ss_lobe_sampler ls;
    int n_brdf, n_env; /* samples per texel of each kind */
    int m_brdf;       /* BRDF points drawn per texel (> n_brdf when below-horizon ones are replaced) */
    int frame_free;
    double bias, log2_op_avg; /* FIS */
    int use_fis;
    env_dist env;
} level_job;

/* Automatic samples per texel. The error of these estimators is noise that falls as N^-1/2
 * (measured: mean rel_l1 over levels 1-6, 64 cube, Owen Sobol, BRDF+FIS, pmndrs / sunrise /
 * forest: 64 spp 0.172 0.156 0.054, 256 spp 0.094 0.086 0.022, 1024 spp 0.043 0.073 0.012;
 * MIS 1024 spp 0.016 0.060 0.020), and a level costs 6 W^2 N samples, so the narrow-lobe large
 * levels get 256 and the small levels, whose wide lobes see the most of the environment and
 * cost nothing, get more: 256 for W >= 32, 512 for W >= 8, else 1024. */
static int auto_samples(int w_out)
{
    return w_out >= 32 ? 256 : w_out >= 8 ? 512 : 1024;
}

static void seq_setup(const level_job *lj, int face, int x, int y, uint32_t salt, ss_seq_texel *tx, double *rot)
{
    const ss_prefilter_options *opt = lj->run->opt;
    uint32_t seed = ss_texel_seed(face, x, y, lj->level, opt->seed ^ salt);
    memset(tx, 0, sizeof *tx);
    *rot = 0.0;
    switch (opt->decorrelation) {
    case SS_DECORRELATE_OWEN:
        tx->owen = 1;
        tx->owen_seed = seed;
        break;
    case SS_DECORRELATE_CRANLEY_PATTERSON:
        tx->shift[0] = ss_hash_combine(seed, 11u);
        tx->shift[1] = ss_hash_combine(seed, 12u);
        break;
    case SS_DECORRELATE_XOR:
        tx->xor_mask[0] = ss_hash_combine(seed, 21u);
        tx->xor_mask[1] = ss_hash_combine(seed, 22u);
        break;
    case SS_DECORRELATE_ROTATION:
        *rot = 2.0 * M_PI * (ss_hash_combine(seed, 31u) * (1.0 / 4294967296.0));
        break;
    case SS_DECORRELATE_BLUE_NOISE:
        ss_blue_noise_shift(lj->run->blue_noise, face, x, y, opt->seed ^ salt ^ (uint32_t)lj->level * 0x632be5abu,
                            tx->shift);
        break;
    case SS_DECORRELATE_R2:
        ss_r2_shift(face, x, y, opt->seed ^ salt ^ (uint32_t)lj->level * 0x632be5abu, tx->shift);
        break;
    case SS_DECORRELATE_NONE:
    case SS_DECORRELATE_FRAME_FREE:
    default:
        if (opt->sequence == SS_SEQUENCE_SOBOL && salt) {
            /* the env pattern is still one shared set, just not the BRDF one */
            tx->owen = 1;
            tx->owen_seed = ss_hash_combine(opt->seed, salt);
        }
        break;
    }
}

/* FIS lod for a sample whose pooled sample density (samples per steradian) is q. */
static float fis_lod(const level_job *lj, const double l[3], double q)
{
    if (!lj->use_fis)
        return 0.0f;
    if (!(q > 0.0))
        return (float)(lj->run->src->levels - 1);
    double log2_op = lj->log2_op_avg;
    if (!lj->run->opt->fis_average_omega) {
        double m = fmax(fabs(l[0]), fmax(fabs(l[1]), fabs(l[2])));
        int w = lj->run->src->size;
        log2_op = log2(4.0 / ((double)w * w)) + 3.0 * log2(m);
    }
    return (float)(0.5 * (-log2(q) - log2_op) + lj->bias);
}

static void shade_texel(const level_job *lj, int face, int x, int y, float out[3])
{
    const ss_run *run = lj->run;
    const ss_prefilter_options *opt = run->opt;
    const ss_cubemap *src = run->src;
    int w = lj->w;
    double d[3], n[3], t[3], b[3];
    ss_face_st_to_dir(face, 2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / w - 1.0, d);
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int i = 0; i < 3; i++)
        n[i] = d[i] / len;
    ss_frame_build(opt->frame == SS_FRAME_PIXAR_SIGNED ? SS_FRAME_PIXAR_SIGNED : SS_FRAME_DUFF, n, t, b);

    double num[3] = {0, 0, 0}, den = 0.0;
    ss_seq_texel tx;
    double rot;
    int pooled = lj->n_env > 0 && lj->n_brdf > 0;

    if (lj->n_brdf > 0) {
        seq_setup(lj, face, x, y, 0u, &tx, &rot);
        if (!lj->frame_free && rot != 0.0)
            ss_frame_rotate(t, b, rot);
        double rot_ff = lj->frame_free ? rot : 0.0;
        for (int i = 0; i < lj->m_brdf; i++) {
            double u[2], l[3];
            ss_seq_point(opt->sequence, (uint32_t)i, (uint32_t)lj->m_brdf, &tx, u);
            double nl = ss_lobe_sample_direction(&lj->ls, lj->frame_free, n, t, b, rot_ff, u, l);
            if (nl <= 0.0)
                continue; /* only with horizon_reject: HDRP drops (and has replaced) these */
            double pdf = ss_lobe_sample_pdf(&lj->ls, nl), wgt, q = lj->m_brdf * pdf;
            if (pooled) {
                q = lj->n_brdf * pdf + lj->n_env * env_pdf(&lj->env, l);
                wgt = q > 0.0 ? ss_lobe_weight(opt->lobe, opt->weight, lj->ls.a, nl) / q : 0.0;
            } else {
                wgt = ss_lobe_sample_ratio(&lj->ls, nl);
            }
            if (!(wgt > 0.0))
                continue;
            float fl[3] = {(float)l[0], (float)l[1], (float)l[2]}, s[4];
            ss_cubemap_sample_trilinear(src, fis_lod(lj, l, q), fl, s);
            for (int c = 0; c < 3; c++)
                num[c] += wgt * s[c];
            den += wgt;
        }
    }
    if (lj->n_env > 0) {
        seq_setup(lj, face, x, y, 0x6e76u, &tx, &rot);
        uint32_t jseed = ss_texel_seed(face, x, y, lj->level, opt->seed ^ 0x4a17u);
        if (opt->decorrelation == SS_DECORRELATE_NONE || opt->decorrelation == SS_DECORRELATE_FRAME_FREE)
            jseed = ss_hash_combine(opt->seed, 0x4a17u);
        for (int i = 0; i < lj->n_env; i++) {
            double u[2], l[3], jit[2];
            ss_seq_point(opt->sequence, (uint32_t)i, (uint32_t)lj->n_env, &tx, u);
            jit[0] = ss_hash_combine(jseed, 2u * (uint32_t)i) * (1.0 / 4294967296.0);
            jit[1] = ss_hash_combine(jseed, 2u * (uint32_t)i + 1u) * (1.0 / 4294967296.0);
            double pe = env_sample(&lj->env, u, jit, l);
            double nl = l[0] * n[0] + l[1] * n[1] + l[2] * n[2];
            double wv = ss_lobe_weight(opt->lobe, opt->weight, lj->ls.a, nl);
            if (!(wv > 0.0))
                continue;
            double q = pooled ? lj->n_brdf * ss_lobe_sample_pdf(&lj->ls, nl) + lj->n_env * pe : lj->n_env * pe;
            if (!(q > 0.0))
                continue;
            double wgt = wv / q;
            float fl[3] = {(float)l[0], (float)l[1], (float)l[2]}, s[4];
            ss_cubemap_sample_trilinear(src, fis_lod(lj, l, q), fl, s);
            for (int c = 0; c < 3; c++)
                num[c] += wgt * s[c];
            den += wgt;
        }
    }
    for (int c = 0; c < 3; c++)
        out[c] = den > 0.0 ? (float)(num[c] / den) : 0.0f;
}

static void row_job(void *ctx, int index)
{
    const level_job *lj = ctx;
    if (ss_run_cancelled(lj->run))
        return;
    int face = index / lj->w, y = index % lj->w;
    for (int x = 0; x < lj->w; x++) {
        float *o = ss_cubemap_texel(lj->run->out, lj->level, face, x, y);
        shade_texel(lj, face, x, y, o);
        o[3] = 1.0f;
    }
}

/* HDRP's replacement: the smallest M >= n whose M-point shared set has at least n points
 * above the horizon. */
static int replaced_count(const level_job *lj, int n)
{
    const ss_prefilter_options *opt = lj->run->opt;
    if (lj->ls.lobe == SS_LOBE_LAMBERT)
        return n;
    for (int m = n; m < 64 * n + 64; m++) {
        int above = 0;
        for (int i = 0; i < m && above < n; i++) {
            double u[2];
            ss_seq_point(opt->sequence, (uint32_t)i, (uint32_t)m, NULL, u);
            /* frame-free: c.z = 1 - 2 u0 stands in for c.n (exact for n = +z) */
            if (ss_lobe_sample_nl(&lj->ls, u[0]) > 0.0)
                above++;
        }
        if (above >= n)
            return m;
    }
    return 64 * n + 64;
}

static ss_status sampling_level(const ss_run *run, int level, ss_error *err);

/* Luminance rel_l1 between level `level` of a and b, by solid angle: sum |Ya - Yb| / sum Yb. */
static double level_rel_l1(const ss_cubemap *a, const ss_cubemap *b, int level)
{
    int w = ss_level_size(a->size, level);
    double num = 0, den = 0;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                const float *p = ss_cubemap_texel(a, level, f, x, y), *q = ss_cubemap_texel(b, level, f, x, y);
                double om = ss_texel_solid_angle(x, y, w);
                double ya = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2], yb = 0.2126 * q[0] + 0.7152 * q[1] + 0.0722 * q[2];
                num += om * fabs(ya - yb), den += om * fabs(yb);
            }
    return den > 0 ? num / den : 0.0;
}

/* --target-error: the noise of a sampling estimator falls as N^-1/2 (measured: see
 * auto_samples), so two pilot runs of PILOT samples with different seeds measure it for this
 * map and level: E|a - b| = sqrt(2) E|a - mean| for independent noise, and the level gets
 * N = PILOT (noise / target)^2 samples (at least PILOT, at most 2^20). The bias of the estimator
 * (FIS) is not seen by the pilots; the measured rel_l1 against the exact LD is in
 * docs/prefilter.md. */
#define PILOT 16
static ss_status sampling_target(const ss_run *run, int level, ss_error *err)
{
    ss_prefilter_options o = *run->opt;
    o.target_error = 0;
    o.progress = NULL;
    ss_cubemap pa, pb;
    ss_status st = ss_cubemap_alloc(&pa, run->out->size, run->out->levels, err);
    if (st != SS_OK)
        return st;
    if ((st = ss_cubemap_alloc(&pb, run->out->size, run->out->levels, err)) != SS_OK) {
        ss_cubemap_free(&pa);
        return st;
    }
    ss_run r = *run;
    r.opt = &o;
    o.level_samples[level] = PILOT;
    o.seed = ss_hash_combine(run->opt->seed, 0x7a11u);
    r.out = &pa;
    if ((st = sampling_level(&r, level, err)) == SS_OK) {
        o.seed = ss_hash_combine(run->opt->seed, 0x7a12u);
        r.out = &pb;
        st = sampling_level(&r, level, err);
    }
    double noise = st == SS_OK ? level_rel_l1(&pa, &pb, level) / sqrt(2.0) : 0.0;
    ss_cubemap_free(&pa);
    ss_cubemap_free(&pb);
    if (st != SS_OK)
        return st;
    double n = PILOT * (noise / run->opt->target_error) * (noise / run->opt->target_error);
    o.level_samples[level] = n < PILOT ? PILOT : n > (1 << 20) ? (1 << 20) : (int)ceil(n);
    o.seed = run->opt->seed;
    r.out = run->out;
    return sampling_level(&r, level, err);
}

ss_status ss_method_sampling(const ss_run *run, int level, ss_error *err)
{
    if (run->opt->target_error > 0)
        return sampling_target(run, level, err);
    return sampling_level(run, level, err);
}

static ss_status sampling_level(const ss_run *run, int level, ss_error *err)
{
    const ss_prefilter_options *opt = run->opt;
    if (opt->method != SS_METHOD_BRDF && opt->method != SS_METHOD_ENV && opt->method != SS_METHOD_MIS)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "prefilter: method %d is not a sampling method", (int)opt->method);
    if ((unsigned)opt->sequence > SS_SEQUENCE_FIBONACCI || (unsigned)opt->decorrelation > SS_DECORRELATE_R2 ||
        (unsigned)opt->frame > SS_FRAME_NONE)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "prefilter: invalid sequence, decorrelation or frame");
    level_job lj;
    memset(&lj, 0, sizeof lj);
    lj.run = run;
    lj.level = level;
    lj.w = ss_level_size(run->out->size, level);
    ss_lobe_sampler_init(&lj.ls, opt, run->roughness[level]);
    lj.frame_free = opt->frame == SS_FRAME_NONE || opt->decorrelation == SS_DECORRELATE_FRAME_FREE;

    int n = 0;
    if (level < SS_MAX_LEVELS && opt->level_samples[level] > 0)
        n = opt->level_samples[level];
    else if (opt->samples > 0)
        n = opt->samples;
    else
        n = auto_samples(lj.w);
    if (n > (1 << 20))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "prefilter: %d samples per texel is too many (at most %d)", n,
                            1 << 20);
    if (opt->method == SS_METHOD_BRDF) {
        lj.n_brdf = n;
    } else if (opt->method == SS_METHOD_ENV) {
        lj.n_env = n;
    } else {
        lj.n_brdf = (n + 1) / 2;
        lj.n_env = n / 2;
    }
    lj.m_brdf = lj.n_brdf;
    if (lj.n_brdf > 0 && lj.ls.reject)
        lj.m_brdf = replaced_count(&lj, lj.n_brdf);

    lj.use_fis = opt->fis != 0 && opt->method == SS_METHOD_BRDF;
    int w0 = run->src->size;
    lj.log2_op_avg = log2(4.0 * M_PI / (6.0 * (double)w0 * w0));
    if (isfinite(opt->lod_bias))
        lj.bias = opt->lod_bias;
    else if (opt->fis_average_omega)
        lj.bias = lj.ls.a; /* HDRP */
    else
        lj.bias = SS_DEFAULT_LOD_BIAS;

    if (lj.n_env > 0) {
        ss_status st = env_build(&lj.env, run->src, err);
        if (st != SS_OK)
            return st;
    }
    int jobs = 6 * lj.w;
    ss_parallel_for(opt->executor, opt->threads, jobs, row_job, &lj);
    env_free(&lj.env);
    if (ss_run_cancelled(run))
        return ss_error_set(err, SS_ERR_INTERRUPTED, "prefilter: interrupted");
    return SS_OK;
}
