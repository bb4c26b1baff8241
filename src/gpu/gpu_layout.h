/* Where the fast filter's tables and geometry sit in the GPU buffers (src/gpu/shaders: pyramid.comp, gather.comp),
 * and their byte counts (docs/gpu.md's memory figures come from here). Pure CPU code: it reads a
 * CPU context (fast_filter_internal.h) and needs no device. Internal header.
 *
 * Buffers (the bindings of the shaders):
 *   0 src    the probe's level 0, RGBA32F face-major                      (per run, the caller's)
 *   1 out    every output level, RGBA32F face-major, level after level     (per run, the caller's)
 *   2 geom   floats: src9[6][9] (as floats) | sgn9[6][9] | lev0 (9 fields of w0^2, face 0) |
 *            geo (7 fields of nu) | om per pyramid level (w^2, one face) | directions per output
 *            level (3 per texel, face-major) | inv_den per output level (w^2, face 0)
 *   3 run    stage 0's sums, 13 fields of nu floats (fast_pyramid.c's run)  (working)
 *   4 rec    stage 0's gather records, 8 words per node of levels >= 1      (working)
 *   5 perm   8 words per pyramid node (fast_filter.c)
 *   6 tab    per output level with a table: start (w^2 + 1), then split (w^2), as in fast_table.h
 *   7 idx    per level: its entries' table indices (fast_table.h), level after level
 *   8 s      per level: its entries' weights */
#ifndef SS_GPU_LAYOUT_H
#define SS_GPU_LAYOUT_H

#include <stddef.h>
#include <stdint.h>

#include "filter/fast_filter_internal.h"

enum { SS_GPU_SRC, SS_GPU_OUT, SS_GPU_GEOM, SS_GPU_RUN, SS_GPU_REC, SS_GPU_PERM, SS_GPU_TAB, SS_GPU_IDX,
       SS_GPU_S, SS_GPU_BINDINGS };

typedef struct ss_gpu_layout {
    int levels, plevels, shift, w0, size;
    size_t nu, nodes;                                 /* pyramid nodes of levels >= 1, all */
    size_t words[SS_GPU_BINDINGS];                    /* 32-bit words of each buffer */
    size_t lev0, geo, om[SS_MAX_LEVELS];              /* geom offsets (floats) */
    size_t dir[SS_MAX_LEVELS], inv[SS_MAX_LEVELS];    /* geom offsets per output level */
    size_t tab[SS_MAX_LEVELS], ent[SS_MAX_LEVELS];    /* tab / idx + s offsets per output level */
    size_t node[SS_MAX_LEVELS];                       /* pyramid level p's first node minus off[1] */
    size_t out[SS_MAX_LEVELS];                        /* out offsets per output level (floats) */
    size_t perm1;                                     /* perm: 8 off[1] */
} ss_gpu_layout;

void ss_gpu_layout_init(ss_gpu_layout *L, const ss_fast_filter *f);

/* Bytes of a buffer (at least 4: Vulkan has no empty buffers). */
static inline size_t ss_gpu_layout_bytes(const ss_gpu_layout *L, int b)
{
    return (L->words[b] ? L->words[b] : 1) * 4;
}

/* Writes the uploaded buffers' contents (geom, perm, tab, idx, s) into mem[b], each of
 * ss_gpu_layout_bytes(L, b) bytes; mem[b] of other buffers is not touched. */
void ss_gpu_layout_fill(const ss_gpu_layout *L, const ss_fast_filter *f, void *const mem[SS_GPU_BINDINGS]);

#endif

/* The bandwidth model (docs/gpu.md): bytes one filtering reads and writes, per stage, counting
 * each load the shaders issue (no cache reuse): stage 0, per level-0 texel its radiance (16),
 * solid angle (4) and unit moments (36), per node of levels >= 2 its four children's sums and
 * shifts (4 x 64) and its geometry (28), per node written its sums (52) and record (32);
 * stage 1, per output texel its offsets (12), direction (12), normalisation (4) and result (16),
 * per fixed entry index, weight, permutation and texel (4 + 4 + 4 + 16), per kernel entry
 * index, weight, permutation and record (4 + 4 + 4 + 32). Copy levels: 16 read + 16 written per
 * texel. */
void ss_gpu_layout_traffic(const ss_gpu_layout *L, const ss_fast_filter *f, double *stage0, double *stage1);
