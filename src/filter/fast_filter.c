/* The fast filter context (fastfilter.h): tables, the cube rotations that map face 0's table
 * onto the other faces, the in-context source pyramid, and the jobs. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fast_table.h"
#include "lobe.h"
#include "splitsum/fastfilter.h"

#define BAND 16 /* rows per stage-1 job */

typedef float v4f __attribute__((vector_size(16)));
typedef int v4i __attribute__((vector_size(16)));

typedef float v8f __attribute__((vector_size(32)));
typedef int v8i __attribute__((vector_size(32)));

/* ss_ggx_node_weight (texel_sum.h) on 8 lanes; the clamps as masks. Without AVX the compiler
 * splits the lanes into two SSE halves. */
static inline void ggx_node_weight8(float k1, const v8f *pe, const v8f *pm, v8f *out)
{
    v8f e = *pe, m = *pm;
    const v8f one = {1, 1, 1, 1, 1, 1, 1, 1}, zero = {0, 0, 0, 0, 0, 0, 0, 0};
    v8f c = one - 0.5f * e;
    v8f iu = one / (one + k1 * e), iu2 = iu * iu, iu3 = iu2 * iu;
    v8f we = -0.5f * iu2 - 2.0f * k1 * c * iu3;
    v8f wee = 2.0f * k1 * iu3 + 6.0f * k1 * k1 * c * iu2 * iu2;
    v8f w = c * iu2 + 0.25f * m * (4.0f * e * (one - 0.25f * e) * wee + 4.0f * c * we);
    v8i keep = (w > zero) & (c > zero);
    *out = (v8f)((v8i)w & keep);
}

typedef struct job {
    int level, y0, y1; /* rows y0 .. y1-1 of one level, all six faces */
} job;

struct ss_fast_filter {
    ss_fast_filter_desc d;
    int levels, plevels, src_shift; /* output levels; pyramid levels; source = size << src_shift */
    size_t off[SS_MAX_LEVELS + 1];  /* pyramid texel offsets per level */
    float *flux0;                   /* level 0: 4 floats per texel: flux L Omega (R G B), Y Omega */
    float *pyr;                     /* levels >= 1 (from index off[1] on): 8 floats per texel: flux
                                       (R G B), m_c, c (3), luminous flux Y Omega; c, m_c: the
                                       luminous-flux centroid and second moment E|l - c|^2
                                       (texel_sum.h). Fixed entries read only level 0, kernel
                                       entries only levels >= 1, so each gets a dense array. */
    float *geo;                     /* 4 floats per pyramid texel: solid-angle centroid o, m_o */
    float *om[SS_MAX_LEVELS];       /* exact solid angle of the texels of one face, per level */
    uint32_t *perm[6];              /* face-0-relative index -> index for output face f (NULL for 0) */
    ss_fast_level lv[SS_MAX_LEVELS];
    job *jobs;
    int njobs;
    size_t bytes, weights;
};

void ss_fast_filter_desc_default(ss_fast_filter_desc *d, int size)
{
    memset(d, 0, sizeof *d);
    d->source_size = size;
    d->size = size;
    d->mapping = SS_MAPPING_LINEAR;
    d->threads = 0;
}

/* Face bases (s, t, n): dir = n + s S + t T (cubemap.h's table). */
static const int basis[6][3][3] = {
    {{0, 0, -1}, {0, -1, 0}, {1, 0, 0}},  {{0, 0, 1}, {0, -1, 0}, {-1, 0, 0}}, {{1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
    {{1, 0, 0}, {0, 0, -1}, {0, -1, 0}},  {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}},  {{-1, 0, 0}, {0, -1, 0}, {0, 0, -1}},
};

/* The rotation M_f = B_f B_0^T (B: the basis as columns) takes face 0's texel (x, y) to face f's
 * texel (x, y); a signed permutation, so it maps pyramid texels onto pyramid texels exactly. */
static ss_status build_perm(ss_fast_filter *f, int face, ss_error *err)
{
    int m[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            int s = 0;
            for (int k = 0; k < 3; k++)
                s += basis[face][k][r] * basis[0][k][c];
            m[r][c] = s;
        }

    uint32_t *p = malloc(f->off[f->plevels] * sizeof *p);
    if (!p)
        return ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the face rotations");
    for (int lvl = 0; lvl < f->plevels; lvl++) {
        int w = ss_level_size(f->d.source_size, lvl);
        for (int g = 0; g < 6; g++)
            for (int y = 0; y < w; y++)
                for (int x = 0; x < w; x++) {
                    double s = 2.0 * (x + 0.5) / w - 1.0, t = 2.0 * (y + 0.5) / w - 1.0, v[3];
                    for (int c = 0; c < 3; c++)
                        v[c] = basis[g][2][c] + s * basis[g][0][c] + t * basis[g][1][c];
                    float r[3];
                    for (int a = 0; a < 3; a++)
                        r[a] = (float)(m[a][0] * v[0] + m[a][1] * v[1] + m[a][2] * v[2]);
                    double u, vv;
                    int h = ss_dir_to_texel(r, w, &u, &vv);
                    int xi = (int)floor(u), yi = (int)floor(vv);
                    xi = xi < 0 ? 0 : xi >= w ? w - 1 : xi;
                    yi = yi < 0 ? 0 : yi >= w ? w - 1 : yi;
                    p[ss_fast_pyramid_index(f->off, lvl, w, g, x, y)] = ss_fast_pyramid_index(f->off, lvl, w, h, xi, yi);
                }
    }
    f->perm[face] = p;
    return SS_OK;
}

static ss_status build_jobs(ss_fast_filter *f, ss_error *err)
{
    int n = 0;
    for (int pass = 0; pass < 2; pass++) {
        n = 0;
        for (int l = 0; l < f->levels; l++) {
            int w = ss_level_size(f->d.size, l);
            for (int y0 = 0; y0 < w; y0 += BAND) {
                if (pass == 1)
                    f->jobs[n] = (job){l, y0, y0 + BAND < w ? y0 + BAND : w};
                n++;
            }
        }
        if (pass == 0 && !(f->jobs = malloc((size_t)n * sizeof *f->jobs)))
            return ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the job list");
    }
    f->njobs = n;
    return SS_OK;
}

ss_status ss_fast_filter_create(const ss_fast_filter_desc *d, ss_fast_filter **out, ss_error *err)
{
    *out = NULL;
    if (d->size < 1 || d->source_size < d->size || d->size > 65536)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "fast filter: invalid sizes (source %d, output %d)",
                            d->source_size, d->size);
    int shift = 0;
    while ((d->size << shift) < d->source_size)
        shift++;
    if ((d->size << shift) != d->source_size)
        return ss_error_set(err, SS_ERR_INVALID_ARG,
                            "fast filter: source size %d is not the output size %d times a power of two",
                            d->source_size, d->size);
    /* A pyramid has at most 8 w^2 texels (6 faces, 4/3 for the levels): indices are 32-bit. */
    if ((unsigned long long)d->source_size * (unsigned long long)d->source_size * 8ULL > UINT32_MAX)
        return ss_error_set(err, SS_ERR_LIMIT, "fast filter: a source of face width %d is too large (at most 16384)",
                            d->source_size);
    int full = ss_full_chain_levels(d->size);
    if (d->levels < 0 || d->levels > full)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "fast filter: %d levels (a %d cube has at most %d)", d->levels,
                            d->size, full);
    ss_fast_filter *f = calloc(1, sizeof *f);
    if (!f)
        return ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the context");
    f->d = *d;
    f->levels = d->levels ? d->levels : full;
    f->src_shift = shift;
    ss_status st;
    ss_cubemap geo = {0};
    ss_tree tree = {0};
    if ((st = ss_cubemap_alloc(&geo, d->source_size, 0, err)) != SS_OK)
        goto fail;
    if ((st = ss_tree_build(&tree, &geo, err)) != SS_OK)
        goto fail;
    f->plevels = tree.levels;
    for (int p = 0; p < f->plevels; p++) {
        size_t w = (size_t)tree.lv[p].w;
        f->off[p + 1] = f->off[p] + 6 * w * w;
        if (!(f->om[p] = malloc(w * w * sizeof(float)))) {
            st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the pyramid");
            goto fail;
        }
        memcpy(f->om[p], tree.lv[p].om, w * w * sizeof(float));
        f->bytes += w * w * sizeof(float);
    }
    if (!(f->geo = malloc(f->off[f->plevels] * 4 * sizeof(float)))) {
        st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the pyramid");
        goto fail;
    }
    f->bytes += f->off[f->plevels] * 4 * sizeof(float);
    for (int p = 0; p < f->plevels; p++)
        for (size_t i = 0; i < tree.lv[p].n; i++) {
            float *g = f->geo + 4 * (f->off[p] + i);
            g[0] = tree.lv[p].ox[i], g[1] = tree.lv[p].oy[i], g[2] = tree.lv[p].oz[i], g[3] = tree.lv[p].mo[i];
        }
    if (f->src_shift >= f->plevels) {
        st = ss_error_set(err, SS_ERR_INVALID_ARG, "fast filter: source size %d does not halve down to %d",
                          d->source_size, d->size);
        goto fail;
    }
    size_t upper = f->off[f->plevels] - f->off[1];
    f->flux0 = malloc(f->off[1] * 4 * sizeof(float));
    f->pyr = malloc((upper ? upper : 1) * 8 * sizeof(float));
    if (!f->flux0 || !f->pyr) {
        st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the pyramid");
        goto fail;
    }
    f->bytes += (f->off[1] * 4 + upper * 8) * sizeof(float);
    for (int face = 1; face < 6; face++) {
        if ((st = build_perm(f, face, err)) != SS_OK)
            goto fail;
        f->bytes += f->off[f->plevels] * sizeof(uint32_t);
    }
    double scale = d->tolerance > 0 ? d->tolerance : SS_FAST_FILTER_TOLERANCE;
    for (int l = 1; l < f->levels; l++) {
        ss_fast_level *lv = &f->lv[l];
        lv->w = ss_level_size(d->size, l);
        lv->roughness = ss_level_roughness(d->mapping, l, f->levels);
        lv->alpha = ss_lobe_alpha(lv->roughness);
        if (lv->alpha <= 0)
            continue; /* a mirror: the pyramid's area average (copy_band) */
        if ((st = ss_fast_table_build(lv, &tree, f->off, scale, d->threads, d->executor, d->cancel, err)) != SS_OK)
            goto fail;
        size_t n = lv->start[(size_t)lv->w * lv->w];
        f->weights += n;
        f->bytes += n * (sizeof(uint32_t) + sizeof(float)) + ((size_t)lv->w * lv->w) * 3 * sizeof(uint32_t);
    }
    f->lv[0].roughness = ss_level_roughness(d->mapping, 0, f->levels);
    if ((st = build_jobs(f, err)) != SS_OK)
        goto fail;
    ss_tree_free(&tree);
    ss_cubemap_free(&geo);
    *out = f;
    return SS_OK;
fail:
    ss_tree_free(&tree);
    ss_cubemap_free(&geo);
    ss_fast_filter_destroy(f);
    return st;
}

void ss_fast_filter_destroy(ss_fast_filter *f)
{
    if (!f)
        return;
    for (int l = 0; l < SS_MAX_LEVELS; l++) {
        ss_fast_table_free(&f->lv[l]);
        free(f->om[l]);
    }
    for (int i = 0; i < 6; i++)
        free(f->perm[i]);
    free(f->pyr);
    free(f->flux0);
    free(f->geo);
    free(f->jobs);
    free(f);
}

size_t ss_fast_filter_bytes(const ss_fast_filter *f) { return f->bytes; }
size_t ss_fast_filter_weights(const ss_fast_filter *f) { return f->weights; }

double ss_fast_filter_roughness(const ss_fast_filter *f, int level)
{
    return level >= 0 && level < f->levels ? f->lv[level].roughness : 0.0;
}

int ss_fast_filter_jobs(const ss_fast_filter *f, int stage)
{
    return stage == 0 ? 6 : stage == 1 ? f->njobs : 0;
}

void ss_fast_filter_job_info(const ss_fast_filter *f, int j, int *level, int *y0, int *y1)
{
    const job *jb = &f->jobs[j];
    *level = jb->level, *y0 = jb->y0, *y1 = jb->y1;
}

ss_status ss_fast_filter_check(const ss_fast_filter *f, const ss_cubemap *src, const ss_cubemap *out, ss_error *err)
{
    if (!src || src->size != f->d.source_size || src->levels < 1 || !src->level[0])
        return ss_error_set(err, SS_ERR_INVALID_ARG, "fast filter: the source must have face width %d",
                            f->d.source_size);
    if (!out || out->size != f->d.size || out->levels < f->levels)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "fast filter: the output must have face width %d and %d levels",
                            f->d.size, f->levels);
    for (int l = 0; l < f->levels; l++)
        if (!out->level[l])
            return ss_error_set(err, SS_ERR_INVALID_ARG, "fast filter: output level %d has no memory", l);
    return SS_OK;
}

static inline const float *node(const ss_fast_filter *f, uint32_t i)
{
    return f->pyr + 8 * ((size_t)i - f->off[1]);
}

/* One face of the pyramid. Level 0: each texel's flux, and its solid-angle centroid and moment
 * (the source is uniform inside a texel). Coarser levels: fluxes add up (children partition
 * their parent: ss_tree_build keeps only levels that halve exactly); c and m_c merge as in
 * texel_sum.c, weighted by luminous flux: E[l] = sum_k a_k (1 - m_k / 2) c_k / sum_k a_k,
 * c = E / |E|, m = 2 (1 - |E|). A black node keeps its solid-angle centroid. */
static void pyramid_face(ss_fast_filter *f, const ss_cubemap *src, int face)
{
    int w0 = f->d.source_size;
    const float *s = ss_cubemap_face(src, 0, face), *om = f->om[0];
    size_t base = ss_fast_pyramid_index(f->off, 0, w0, face, 0, 0);
    for (size_t i = 0; i < (size_t)w0 * w0; i++, s += 4) {
        float *o = f->flux0 + 4 * (base + i), a = om[i];
        o[0] = s[0] * a, o[1] = s[1] * a, o[2] = s[2] * a;
        o[3] = (0.2126f * s[0] + 0.7152f * s[1] + 0.0722f * s[2]) * a;
    }
    for (int p = 1; p < f->plevels; p++) {
        int w = ss_level_size(w0, p), cw = 2 * w;
        size_t c0 = ss_fast_pyramid_index(f->off, p - 1, cw, face, 0, 0), p0 = ss_fast_pyramid_index(f->off, p, w, face, 0, 0);
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                size_t k[4];
                k[0] = c0 + (size_t)2 * y * cw + 2 * x, k[1] = k[0] + 1, k[2] = k[0] + cw, k[3] = k[2] + 1;
                float *po = f->pyr + 8 * (p0 + (size_t)y * w + x - f->off[1]);
                const float *g = f->geo + 4 * (p0 + (size_t)y * w + x);
                float flux[3] = {0, 0, 0}, e[3] = {0, 0, 0}, sa = 0;
                for (int j = 0; j < 4; j++) {
                    /* A level-0 child is uniform: its centroid and moment are its geometry's. */
                    const float *ch, *cg;
                    float a, cm;
                    if (p == 1) {
                        ch = f->flux0 + 4 * k[j], cg = f->geo + 4 * k[j];
                        a = ch[3], cm = cg[3];
                    } else {
                        ch = f->pyr + 8 * (k[j] - f->off[1]), cg = ch + 4;
                        a = ch[7], cm = ch[3];
                    }
                    float am = a * (1.0f - 0.5f * cm);
                    for (int q = 0; q < 3; q++) {
                        flux[q] += ch[q];
                        e[q] += am * cg[q];
                    }
                    sa += a;
                }
                float n = sqrtf(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
                po[0] = flux[0], po[1] = flux[1], po[2] = flux[2], po[7] = sa;
                if (sa > 0 && n > 0) {
                    float m = 2.0f * (1.0f - n / sa);
                    po[3] = m > 0 ? m : 0.0f;
                    po[4] = e[0] / n, po[5] = e[1] / n, po[6] = e[2] / n;
                } else {
                    po[3] = g[3], po[4] = g[0], po[5] = g[1], po[6] = g[2];
                }
            }
    }
}

/* A level with r = 0: the source itself, or its exact area average (a pyramid level). */
static void copy_band(const ss_fast_filter *f, const ss_cubemap *src, ss_cubemap *out, const job *jb, int face)
{
    int l = jb->level, w = ss_level_size(f->d.size, l), p = l + f->src_shift;
    float *dst = ss_cubemap_face(out, l, face);
    if (p == 0) {
        size_t row = (size_t)w * 4;
        memcpy(dst + jb->y0 * row, ss_cubemap_face(src, 0, face) + jb->y0 * row,
               (size_t)(jb->y1 - jb->y0) * row * sizeof(float));
        return;
    }
    size_t base = ss_fast_pyramid_index(f->off, p, w, face, 0, 0);
    for (size_t i = (size_t)jb->y0 * w; i < (size_t)jb->y1 * w; i++) {
        const float *n = node(f, (uint32_t)(base + i));
        float inv = 1.0f / f->om[p][i], *o = dst + i * 4;
        o[0] = n[0] * inv, o[1] = n[1] * inv, o[2] = n[2] * inv, o[3] = 1.0f;
    }
}

/* One output texel of one face: its fixed entries, then its kernel entries 8 at a time (the
 * summation order is fixed, so the result does not depend on the lane count). */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline void gather_texel(const ss_fast_filter *f, const ss_fast_level *lv, size_t t, const uint32_t *perm,
                                const float d[3], float *o)
{
    const float k1 = lv->k1;
    uint32_t e = lv->start[t], e1 = lv->split[t], e2 = lv->start[t + 1];
    v4f acc = {0, 0, 0, 0};
    for (; e < e1; e++) {
        v4f L;
        memcpy(&L, f->flux0 + 4 * (size_t)(perm ? perm[lv->idx[e]] : lv->idx[e]), sizeof L);
        acc += lv->s[e] * L;
    }
    for (; e + 8 <= e2; e += 8) {
        const float *n[8];
        v8f cx, cy, cz, m, sw;
        for (int i = 0; i < 8; i++) {
            n[i] = node(f, perm ? perm[lv->idx[e + i]] : lv->idx[e + i]);
            m[i] = n[i][3], cx[i] = n[i][4], cy[i] = n[i][5], cz[i] = n[i][6];
        }
        memcpy(&sw, lv->s + e, sizeof sw);
        v8f dx = d[0] - cx, dy = d[1] - cy, dz = d[2] - cz;
        v8f e8 = dx * dx + dy * dy + dz * dz, wt;
        ggx_node_weight8(k1, &e8, &m, &wt);
        wt *= sw;
        for (int i = 0; i < 8; i++) {
            v4f L;
            memcpy(&L, n[i], sizeof L);
            acc += wt[i] * L;
        }
    }
    for (; e < e2; e++) {
        const float *n = node(f, perm ? perm[lv->idx[e]] : lv->idx[e]);
        float dx = d[0] - n[4], dy = d[1] - n[5], dz = d[2] - n[6];
        v4f L;
        memcpy(&L, n, sizeof L);
        acc += lv->s[e] * ss_ggx_node_weight(k1, dx * dx + dy * dy + dz * dz, n[3]) * L;
    }
    float inv = lv->inv_den[t];
    o[0] = acc[0] * inv, o[1] = acc[1] * inv, o[2] = acc[2] * inv, o[3] = 1.0f;
}

/* The gather, compiled for AVX2 and for the baseline, picked at load time (gcc / clang function
 * multiversioning). AVX2 without FMA does the same IEEE operations per lane, so both give the
 * same bits. Faces are innermost: a texel's entries come from memory once and stay in L1 for
 * the other five faces (measured at 256: 78 -> 64 ms on 2 threads). */
#if defined(__x86_64__) && defined(__GNUC__) && defined(__ELF__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
static void run_band(const ss_fast_filter *f, const ss_cubemap *src, ss_cubemap *out, const job *jb)
{
    int l = jb->level, w = ss_level_size(f->d.size, l);
    const ss_fast_level *lv = &f->lv[l];
    if (!lv->start) {
        for (int face = 0; face < 6; face++)
            copy_band(f, src, out, jb, face);
        return;
    }
    for (int y = jb->y0; y < jb->y1; y++)
        for (int x = 0; x < w; x++)
            for (int face = 0; face < 6; face++) {
                float d[3];
                ss_texel_dir(face, x, y, w, d);
                size_t t = (size_t)y * w + x;
                gather_texel(f, lv, t, f->perm[face], d, ss_cubemap_face(out, l, face) + t * 4);
            }
}

void ss_fast_filter_run_job(ss_fast_filter *f, const ss_cubemap *src, ss_cubemap *out, int stage, int j)
{
    if (stage == 0 && j >= 0 && j < 6)
        pyramid_face(f, src, j);
    else if (stage == 1 && j >= 0 && j < f->njobs)
        run_band(f, src, out, &f->jobs[j]);
}

typedef struct run_ctx {
    ss_fast_filter *f;
    const ss_cubemap *src;
    ss_cubemap *out;
    int stage;
} run_ctx;

static void run_one(void *v, int j)
{
    run_ctx *r = v;
    ss_fast_filter_run_job(r->f, r->src, r->out, r->stage, j);
}

ss_status ss_fast_filter_run(ss_fast_filter *f, const ss_cubemap *src, ss_cubemap *out, int threads,
                             const ss_executor *ex, ss_error *err)
{
    ss_status st = ss_fast_filter_check(f, src, out, err);
    if (st != SS_OK)
        return st;
    run_ctx r = {f, src, out, 0};
    ss_parallel_for(ex, threads, 6, run_one, &r);
    r.stage = 1;
    ss_parallel_for(ex, threads, f->njobs, run_one, &r);
    return SS_OK;
}
