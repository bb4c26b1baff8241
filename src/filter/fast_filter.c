/* The fast filter context (fastfilter.h): tables, the cube rotations that map face 0's table
 * onto the other faces, the in-context source pyramid, and the jobs. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#include "core/resample_area.h"
#include "fast_context.h"
#include "fast_filter_internal.h"
#include "lobe.h"
#include "splitsum/fastfilter.h"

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
 * texel (x, y); a signed permutation. */
static void face_rotation(int face, signed char m[3][3])
{
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            int s = 0;
            for (int k = 0; k < 3; k++)
                s += basis[face][k][r] * basis[0][k][c];
            m[r][c] = (signed char)s;
        }
}

/* M_f maps pyramid texels onto pyramid texels exactly. Entries are table indices
 * (fast_table.h): level 0 in [0, off[1]), the rest from off[1] on. */
static void build_perm(ss_fast_filter *f, int face)
{
    signed char m[3][3];
    face_rotation(face, m);
    uint32_t *p = f->perm;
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
                    size_t to = ss_fast_pyramid_index(f->pyr.off, lvl, w, h, xi, yi) - (lvl ? f->pyr.off[1] : 0);
                    p[(size_t)8 * ss_fast_pyramid_index(f->pyr.off, lvl, w, g, x, y) + face] = (uint32_t)(4 * to);
                }
    }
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

/* The checks of a description; *shift: source = size << shift. */
static ss_status check_desc(const ss_fast_filter_desc *d, int *shift, ss_error *err)
{
    if (d->size < 1 || d->source_size < d->size || d->size > 65536)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "fast filter: invalid sizes (source %d, output %d)",
                            d->source_size, d->size);
    int k = 0;
    while ((d->size << k) < d->source_size)
        k++;
    int top = ss_fast_filter_pyramid_top(d->source_size);
    if ((d->size << k) != d->source_size && top > SS_FAST_FILTER_MAX_TOP)
        return ss_error_set(err, SS_ERR_INVALID_ARG,
                            "fast filter: a source of face width %d halves down to %d only (at most %d; resample it "
                            "to a power of two times the output)",
                            d->source_size, top, SS_FAST_FILTER_MAX_TOP);
    /* A pyramid has at most 8 w^2 texels (6 faces, 4/3 for the levels): table indices, 4 times
     * a texel's, are 32-bit. */
    if ((unsigned long long)d->source_size * (unsigned long long)d->source_size * 32ULL > UINT32_MAX)
        return ss_error_set(err, SS_ERR_LIMIT, "fast filter: a source of face width %d is too large (at most 8192)",
                            d->source_size);
    if ((int)d->lobe < SS_LOBE_GGX || (int)d->lobe > SS_LOBE_LAMBERT || (int)d->weight < SS_WEIGHT_KARIS ||
        (int)d->weight > SS_WEIGHT_HDRP)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "fast filter: invalid lobe or weight");
    int full = ss_full_chain_levels(d->size);
    if (d->levels < 0 || d->levels > full)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "fast filter: %d levels (a %d cube has at most %d)", d->levels,
                            d->size, full);
    *shift = (d->size << k) == d->source_size ? k : -1;
    return SS_OK;
}

int ss_fast_filter_pyramid_top(int source_size)
{
    int w = source_size, levels = 1;
    while (w >= 2 && !(w & 1) && levels < SS_MAX_LEVELS)
        w /= 2, levels++;
    return w;
}

ss_status ss_fast_context_begin(const ss_fast_filter_desc *d, int plevels, ss_fast_filter **out, ss_error *err)
{
    *out = NULL;
    int shift;
    ss_status st = check_desc(d, &shift, err);
    if (st != SS_OK)
        return st;
    if (shift >= plevels || plevels < 1 || plevels > SS_MAX_LEVELS)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "fast filter: source size %d does not halve down to %d",
                            d->source_size, d->size);
    ss_fast_filter *f = calloc(1, sizeof *f);
    if (!f)
        return ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the context");
    f->d = *d;
    f->d.executor = NULL; /* the set-up's: not kept */
    f->d.cancel = NULL;
    f->levels = d->levels ? d->levels : ss_full_chain_levels(d->size);
    f->src_shift = shift;
    f->plevels = plevels;
    for (int face = 0; face < 6; face++)
        face_rotation(face, f->src.rot[face]);
    if ((st = ss_fast_pyramid_alloc(&f->pyr, d->source_size, plevels, (const signed char(*)[3][3])f->src.rot, err)) !=
        SS_OK)
        goto fail;
    size_t nodes = f->pyr.off[f->plevels];
    if (!(f->perm = aligned_alloc(64, (nodes * 8 * sizeof(uint32_t) + 63) / 64 * 64))) {
        st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the face rotations");
        goto fail;
    }
    for (int l = 0; l < f->levels; l++) {
        ss_fast_level *lv = &f->lv[l];
        lv->w = ss_level_size(d->size, l);
        lv->roughness = ss_level_roughness(d->mapping, l, f->levels);
        /* alpha 0: the level is a copy (GGX's mirror). Lambert ignores alpha: 1 marks its
         * level as filtered. */
        lv->alpha = d->lobe == SS_LOBE_LAMBERT ? 1.0
                    : d->lobe == SS_LOBE_CHARLIE ? ss_lobe_alpha_for(SS_LOBE_CHARLIE, lv->roughness)
                    : l > 0                      ? ss_lobe_alpha(lv->roughness)
                                                 : 0.0;
        ss_kernel k;
        ss_kernel_init(&k, d->lobe, d->weight, lv->alpha);
        lv->kind = k.kind;
        lv->k1 = k.kind == 2 ? 0.0f : k.k1; /* Lambert: the ramp kernel with p = 0 */
        if (d->lobe == SS_LOBE_GGX && d->weight == SS_WEIGHT_HDRP && lv->alpha > 0) {
            /* ss_kernel's generic kind (its exact sums call ss_lobe_weight); here the karis
             * node weight times Smith's V */
            ss_kernel karis;
            ss_kernel_init(&karis, SS_LOBE_GGX, SS_WEIGHT_KARIS, lv->alpha);
            lv->kind = 4;
            lv->k1 = karis.k1;
            lv->k2 = (float)(lv->alpha * lv->alpha);
        }
    }
    if ((st = build_jobs(f, err)) != SS_OK)
        goto fail;
    if (!(f->pool = ss_pool_create())) {
        st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the thread pool");
        goto fail;
    }
    *out = f;
    return SS_OK;
fail:
    ss_fast_filter_destroy(f);
    return st;
}

void ss_fast_context_finish(ss_fast_filter *f)
{
    size_t nodes = f->pyr.off[f->plevels];
    f->bytes = f->pyr.bytes + nodes * 8 * sizeof(uint32_t);
    f->weights = 0;
    for (int l = 0; l < f->levels; l++) {
        const ss_fast_level *lv = &f->lv[l];
        if (!lv->start)
            continue;
        size_t n = lv->start[(size_t)lv->w * lv->w];
        f->weights += n;
        f->bytes += n * (sizeof(uint32_t) + sizeof(float)) + ((size_t)lv->w * lv->w) * 3 * sizeof(uint32_t);
    }
    f->src.pyr = f->pyr.gpyr;
    f->src.perm0 = f->perm;
    f->src.permu = f->perm + 8 * f->pyr.off[1];
    f->gather = f->d.portable ? NULL : ss_fast_gather_avx512();
    if (!f->gather && !f->d.portable)
        f->gather = ss_fast_gather_avx2();
    if (!f->gather)
        f->gather = ss_fast_gather_row;
}

ss_status ss_fast_filter_create(const ss_fast_filter_desc *d, ss_fast_filter **out, ss_error *err)
{
    *out = NULL;
    int shift;
    ss_status st = check_desc(d, &shift, err);
    if (st != SS_OK)
        return st;
    ss_fast_filter *f = NULL;
    ss_cubemap geo = {0}, one = {0};
    uint32_t *gnode = NULL;
    ss_tree tree = {0};
    if ((st = ss_cubemap_alloc(&geo, d->source_size, 0, err)) != SS_OK)
        goto fail;
    if ((st = ss_tree_build(&tree, &geo, err)) != SS_OK)
        goto fail;
    if ((st = ss_fast_context_begin(d, tree.levels, &f, err)) != SS_OK)
        goto fail;
    ss_fast_pyramid_geometry(&f->pyr, &tree);
    /* The pyramid of a constant source: the tables' normalisation uses its nodes, so a constant
     * probe filters to itself up to rounding. */
    size_t upper = f->pyr.nu;
    if ((st = ss_cubemap_alloc(&one, d->source_size, 1, err)) != SS_OK)
        goto fail;
    for (size_t i = 0; i < (size_t)6 * d->source_size * d->source_size * 4; i++)
        one.data[i] = 1.0f;
    for (int face = 0; face < 6; face++)
        ss_fast_pyramid_face(&f->pyr, &one, face);
    if (!(gnode = malloc((upper ? upper : 1) * SS_FAST_GNODE * sizeof(uint32_t)))) {
        st = ss_error_set(err, SS_ERR_NOMEM, "fast filter: cannot allocate the pyramid");
        goto fail;
    }
    memcpy(gnode, f->pyr.gpyr, upper * SS_FAST_GNODE * sizeof(uint32_t));
    size_t nodes = f->pyr.off[f->plevels];
    for (size_t k = 0; k < nodes; k++)
        f->perm[8 * k + 6] = f->perm[8 * k + 7] = 0;
    for (int face = 0; face < 6; face++)
        build_perm(f, face);
    double scale = d->tolerance > 0 ? d->tolerance : SS_FAST_FILTER_TOLERANCE;
    for (int l = 0; l < f->levels; l++) {
        ss_fast_level *lv = &f->lv[l];
        if (lv->alpha <= 0)
            continue; /* a mirror: the pyramid's area average (copy_band) */
        st = ss_fast_table_build(lv, d->lobe, d->weight, &tree, f->pyr.off, gnode, scale, d->threads, d->executor, d->cancel, err);
        if (st != SS_OK)
            goto fail;
    }
    ss_fast_context_finish(f);
    ss_tree_free(&tree);
    ss_cubemap_free(&geo);
    ss_cubemap_free(&one);
    free(gnode);
    *out = f;
    return SS_OK;
fail:
    ss_tree_free(&tree);
    ss_cubemap_free(&geo);
    ss_cubemap_free(&one);
    free(gnode);
    ss_fast_filter_destroy(f);
    return st;
}

/* Clears *p when it points into f's mapped cache. */
static void unmapped(const ss_fast_filter *f, void **p)
{
    const char *c = *p, *m = f->map;
    if (c && c >= m && c < m + f->map_bytes)
        *p = NULL;
}

void ss_fast_filter_destroy(ss_fast_filter *f)
{
    if (!f)
        return;
    if (f->map) {
        /* Mapped arrays are not the heap's. */
        for (int l = 0; l < SS_MAX_LEVELS; l++) {
            ss_fast_level *lv = &f->lv[l];
            unmapped(f, (void **)&lv->start), unmapped(f, (void **)&lv->split), unmapped(f, (void **)&lv->idx);
            unmapped(f, (void **)&lv->s), unmapped(f, (void **)&lv->inv_den), unmapped(f, (void **)&f->pyr.om[l]);
        }
        unmapped(f, (void **)&f->pyr.geo), unmapped(f, (void **)&f->pyr.lev0), unmapped(f, (void **)&f->perm);
        munmap(f->map, f->map_bytes);
    }
    for (int l = 0; l < SS_MAX_LEVELS; l++)
        ss_fast_table_free(&f->lv[l]);
    ss_fast_pyramid_free(&f->pyr);
    free(f->perm);
    free(f->jobs);
    ss_pool_destroy(f->pool);
    free(f);
}

int ss_fast_filter_matches(const ss_fast_filter *f, const ss_fast_filter_desc *d)
{
    double ta = f->d.tolerance > 0 ? f->d.tolerance : SS_FAST_FILTER_TOLERANCE;
    double tb = d->tolerance > 0 ? d->tolerance : SS_FAST_FILTER_TOLERANCE;
    int levels = d->levels ? d->levels : ss_full_chain_levels(d->size);
    return f->d.source_size == d->source_size && f->d.size == d->size && f->levels == levels &&
           f->d.mapping == d->mapping && ta == tb && f->d.lobe == d->lobe && f->d.weight == d->weight;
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

/* A level with r = 0: the source itself, or its exact area average (a pyramid level, or for a
 * source that is not the output times a power of two, the overlap integral). */
static void copy_band(const ss_fast_filter *f, const ss_cubemap *src, ss_cubemap *out, const job *jb, int face)
{
    int l = jb->level, w = ss_level_size(f->d.size, l), p = l + f->src_shift;
    float *dst = ss_cubemap_face(out, l, face);
    if (f->src_shift < 0 || p >= f->plevels || ss_level_size(f->d.source_size, p) != w) {
        ss_area_resample_rows(src->level[0], f->d.source_size, out->level[l], w, face, jb->y0, jb->y1);
        return;
    }
    if (p == 0) {
        size_t row = (size_t)w * 4;
        memcpy(dst + jb->y0 * row, ss_cubemap_face(src, 0, face) + jb->y0 * row,
               (size_t)(jb->y1 - jb->y0) * row * sizeof(float));
        return;
    }
    size_t base = ss_fast_pyramid_index(f->pyr.off, p, w, face, 0, 0);
    for (size_t i = (size_t)jb->y0 * w; i < (size_t)jb->y1 * w; i++) {
        float n[3], inv = 1.0f / f->pyr.om[p][i], *o = dst + i * 4;
        ss_fast_pyramid_flux(&f->pyr, base + i, n);
        o[0] = n[0] * inv, o[1] = n[1] * inv, o[2] = n[2] * inv, o[3] = 1.0f;
    }
}

static void run_band(const ss_fast_filter *f, const ss_cubemap *src, ss_cubemap *out, const job *jb)
{
    int l = jb->level;
    const ss_fast_level *lv = &f->lv[l];
    if (!lv->start) {
        for (int face = 0; face < 6; face++)
            copy_band(f, src, out, jb, face);
        return;
    }
    float *faces[6];
    for (int face = 0; face < 6; face++)
        faces[face] = ss_cubemap_face(out, l, face);
    /* Level-0 entries read the probe itself: stage 0 need not copy it (-4-5 % at 128). */
    ss_fast_src s = f->src;
    s.lev0 = src->level[0];
    /* The SIMD gathers are GGX's; the other kernels take the portable one (a per-level choice). */
    ss_fast_gather_fn gather = lv->kind == 1 ? f->gather : ss_fast_gather_row;
    for (int y = jb->y0; y < jb->y1; y++)
        gather(&s, lv, y, faces);
}

void ss_fast_filter_run_job(ss_fast_filter *f, const ss_cubemap *src, ss_cubemap *out, int stage, int j)
{
    if (stage == 0 && j >= 0 && j < 6)
        ss_fast_pyramid_face(&f->pyr, src, j);
    else if (stage == 1 && j >= 0 && j < f->njobs)
        run_band(f, src, out, &f->jobs[j]);
}

typedef struct run_ctx {
    ss_fast_filter *f;
    const ss_cubemap *src;
    ss_cubemap *out;
    int stage; /* -1: both, jobs 0-5 being stage 0 (ss_pool_run2) */
} run_ctx;

static void run_one(void *v, int j)
{
    run_ctx *r = v;
    if (r->stage >= 0)
        ss_fast_filter_run_job(r->f, r->src, r->out, r->stage, j);
    else
        ss_fast_filter_run_job(r->f, r->src, r->out, j >= 6, j >= 6 ? j - 6 : j);
}

ss_status ss_fast_filter_run(ss_fast_filter *f, const ss_cubemap *src, ss_cubemap *out, int threads,
                             const ss_executor *ex, ss_error *err)
{
    ss_status st = ss_fast_filter_check(f, src, out, err);
    if (st != SS_OK)
        return st;
    run_ctx r = {f, src, out, -1};
    if (ex && ex->run) {
        r.stage = 0;
        ss_parallel_for(ex, threads, 6, run_one, &r);
        r.stage = 1;
        ss_parallel_for(ex, threads, f->njobs, run_one, &r);
    } else {
        /* The context's threads: measured against starting two sets per call (ss_parallel_for),
         * 128 cube 5.2 -> 4.7 ms, 256 cube 18.8 -> 17.9 ms on 2 threads. */
        ss_pool_run2(f->pool, threads, 6, f->njobs, run_one, &r);
    }
    return SS_OK;
}

/* fast_filter_internal.h: read-only views for the GPU backend. */
int ss_fast_filter_levels(const ss_fast_filter *f) { return f->levels; }
int ss_fast_filter_pyramid_levels(const ss_fast_filter *f) { return f->plevels; }
int ss_fast_filter_source_shift(const ss_fast_filter *f) { return f->src_shift; }
const ss_fast_filter_desc *ss_fast_filter_desc_of(const ss_fast_filter *f) { return &f->d; }
const ss_fast_pyramid *ss_fast_filter_pyramid(const ss_fast_filter *f) { return &f->pyr; }
const uint32_t *ss_fast_filter_perm(const ss_fast_filter *f) { return f->perm; }
const ss_fast_level *ss_fast_filter_level(const ss_fast_filter *f, int l) { return &f->lv[l]; }
