/* The weight tables of the fast filter (fastfilter.h): for one output level, the adaptive cut of
 * the source pyramid for every texel of face 0. Other faces reuse face 0's cuts through the
 * cube's rotations (the kernel is zonal, so the rotated cut of a texel is the cut of the rotated
 * texel). Internal header.
 *
 * A texel's entries come in two runs. Fixed entries [start, split) are level-0 texels, whose
 * weight does not depend on the radiance: s is the texel's integral of W times its share of the
 * cut, divided by its solid angle, and it multiplies the texel's flux L Omega. Kernel entries
 * [split, next start) are coarser nodes: s is the node's share of the cut, and the run time
 * evaluates W at the node's luminous-flux centroid with its flux second moment, so a bright
 * texel inside a coarse node is weighted where it is (the default method's treatment, made
 * into a gather). inv_den is 1 / sum of the weights at the solid-angle centroids: the
 * normalisation does not depend on the radiance either. */
#ifndef SS_FILTER_FAST_TABLE_H
#define SS_FILTER_FAST_TABLE_H

#include <stdint.h>

#include "texel_sum.h"

typedef struct ss_fast_level {
    int w;           /* face width of the output level */
    double roughness, alpha;
    float k1;        /* GGX karis: W = c / (1 + k1 e)^2 (texel_sum.h) */
    uint32_t *start; /* w * w + 1 offsets; texel (x, y) of face 0 at y * w + x */
    uint32_t *split; /* w * w: first kernel entry of each texel */
    uint32_t *idx;   /* pyramid texel (ss_fast_pyramid_index) */
    float *s;
    float *inv_den;  /* w * w */
} ss_fast_level;

/* Index of texel (face, x, y) of pyramid level p: off[p] + (face * w + y) * w + x. */
static inline uint32_t ss_fast_pyramid_index(const size_t *off, int p, int w, int face, int x, int y)
{
    return (uint32_t)(off[p] + ((size_t)face * w + y) * w + x);
}

/* Builds lv's table (lv->w, lv->alpha set) over the geometry of tree t, whose level offsets
 * are off. scale multiplies the cut's tolerances (1 = the measured default). Jobs go through
 * ex / threads; a nonzero *cancel stops the build with SS_ERR_INTERRUPTED. */
ss_status ss_fast_table_build(ss_fast_level *lv, const ss_tree *t, const size_t *off, double scale, int threads,
                              const ss_executor *ex, volatile const int *cancel, ss_error *err);
void ss_fast_table_free(ss_fast_level *lv);

#endif
