/* The exact reference (NOTES 1.2): LD(n) = sum_j L_j W(n, l_j) Omega_j / sum_j W(n, l_j) Omega_j
 * over every texel j of source level 0 with exact solid angles, no truncation of the tail. Each
 * texel's Int W is W at the texel's solid-angle centroid plus the second-moment term (fourth
 * order in the texel size, texel_sum.h), and near the axis of a narrow lobe the texel is
 * subdivided (sub-texel Gauss quadrature). One job per run of up to CHUNK output texels of one row; the
 * source is swept in blocks that stay in cache while every texel of the run uses them. */
#include <stdatomic.h>
#include <stdlib.h>

#include "cancel.h"
#include "lobe.h"
#include "methods.h"
#include "texel_sum.h"

#define CHUNK 64
#define SRC_BLOCK 4096

typedef struct ref_ctx {
    const ss_run *run;
    int level, w, chunks;
    ss_kernel k;
    const ss_tree *tree;
    double q, radius;
    atomic_int stop;
} ref_ctx;

static void ref_job(void *vctx, int index)
{
    ref_ctx *c = vctx;
    if (atomic_load(&c->stop))
        return;
    int w = c->w, chunk = index % c->chunks, row = index / c->chunks;
    int face = row / w, y = row % w, x0 = chunk * CHUNK, x1 = x0 + CHUNK < w ? x0 + CHUNK : w;
    double acc[CHUNK][4] = {{0}};
    float dir[CHUNK][3];
    for (int x = x0; x < x1; x++)
        ss_texel_dir(face, x, y, w, dir[x - x0]);
    const ss_tree_level *L = &c->tree->lv[0];
    for (size_t b = 0; b < L->n; b += SRC_BLOCK) {
        if (ss_run_cancelled(c->run)) {
            atomic_store(&c->stop, 1);
            return;
        }
        size_t n = L->n - b < SRC_BLOCK ? L->n - b : SRC_BLOCK;
        for (int x = x0; x < x1; x++)
            ss_kernel_accumulate(&c->k, L->ox + b, L->oy + b, L->oz + b, L->om + b, L->mo + b, L->lr + b, L->lg + b,
                                 L->lb + b, n, dir[x - x0], acc[x - x0]);
    }
    for (int x = x0; x < x1; x++) {
        double *a = acc[x - x0];
        const float *fd = dir[x - x0];
        double d[3] = {fd[0], fd[1], fd[2]};
        ss_subtexel_correct(&c->k, c->tree, c->q, c->radius, d, a);
        float *o = ss_cubemap_texel(c->run->out, c->level, face, x, y);
        for (int ch = 0; ch < 3; ch++)
            o[ch] = a[0] > 0 ? (float)(a[ch + 1] / a[0]) : 0.0f;
        o[3] = 1.0f;
    }
}

ss_status ss_method_reference(const ss_run *run, int level, ss_error *err)
{
    ss_tree tree;
    ss_status st = ss_tree_build(&tree, run->src, err);
    if (st != SS_OK)
        return st;
    ref_ctx c;
    c.run = run;
    c.level = level;
    c.w = ss_level_size(run->out->size, level);
    c.chunks = (c.w + CHUNK - 1) / CHUNK;
    ss_kernel_init(&c.k, run->opt->lobe, run->opt->weight, ss_lobe_alpha(run->roughness[level]));
    c.tree = &tree;
    c.q = SS_SUBTEXEL_Q;
    c.radius = ss_subtexel_radius(&c.k, &tree, c.q);
    atomic_init(&c.stop, 0);
    ss_parallel_for(run->opt->executor, run->opt->threads, 6 * c.w * c.chunks, ref_job, &c);
    ss_tree_free(&tree);
    if (atomic_load(&c.stop))
        return ss_error_set(err, SS_ERR_INTERRUPTED, "reference: interrupted at level %d", level);
    return SS_OK;
}
