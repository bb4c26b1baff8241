/* The fast filter's source pyramid (stage 0 of fastfilter.h): per node, the flux and the
 * moments of the luminous flux that the gathers weight it by. Internal header.
 *
 * Each node n (levels >= 1) carries its luminous flux Y = sum Y_k and the first and second
 * moments of that flux about its solid-angle centroid o_n, M1 = sum Y_k (l - o_n) and
 * M2 = sum Y_k (l - o_n)(l - o_n)^T over its texels. About a fixed point they add up, so a
 * parent is the sum of its four children shifted from o_k to o_P by D = o_k - o_P:
 *     M1 += M1_k + Y_k D,   M2 += M2_k + D M1_k^T + M1_k D^T + Y_k D D^T,
 * and about a nearby fixed point they are small numbers, so float keeps their precision (raw
 * moments about the origin would cancel to nothing in the tensor). A level-0 texel is uniform,
 * so its moments are its geometry times Y_k: those shifted terms are tabulated per texel of face
 * 0, and the other faces' are their rotations (a signed permutation of the components). Level 0
 * is not stored: the gathers read the source's texels, and stage 0 reads them two rows at a
 * time and merges each pair into level 1 at once. From
 * the moments, per node: the luminous-flux centroid c = (o + M1 / Y) / |o + M1 / Y|, the tensor
 * T = E[(l - c)(l - c)^T] = M2 / Y - v d^T - d v^T + d d^T (v = M1 / Y, d = c - o) and its
 * trace m = E|l - c|^2, packed into the gather record (fast_table.h). A black node keeps o and
 * its geometric moment. */
#ifndef SS_FILTER_FAST_PYRAMID_H
#define SS_FILTER_FAST_PYRAMID_H

#include <stddef.h>
#include <stdint.h>

#include "fast_table.h"

typedef struct ss_fast_pyramid {
    int w0, levels;
    size_t off[SS_MAX_LEVELS + 1]; /* texel offsets per level (ss_fast_pyramid_index) */
    size_t nu;                     /* texels of the levels >= 1 */
    float *om[SS_MAX_LEVELS];      /* exact solid angle of the texels of one face, per level */
    float *run;                    /* levels >= 1, SoA: PYR_RUN fields of nu floats (fast_pyramid.c) */
    float *geo;                    /* levels >= 1, SoA: o (3), o - o_parent (3), geometric moment */
    float *lev0;                   /* level 0 of face 0, SoA: the shifted moments of a unit flux (9) */
    signed char src9[6][9];        /* per face: the lev0 field of each of its moments (rotated) */
    float sgn9[6][9];              /* and its sign */
    float *rows;                   /* per face, two level-0 rows: flux R G B Y, w0 floats each */
    uint32_t *gpyr;                /* levels >= 1: SS_FAST_GNODE words per texel, from off[1] on */
    size_t ngeo, nlev0;            /* floats in geo and lev0 */
    size_t bytes;
} ss_fast_pyramid;

/* The geometry of tree t (built over a cube of face width w0); rot: the rotations M_f that take
 * face 0's texel (x, y) to face f's (fast_filter.c). */
ss_status ss_fast_pyramid_init(ss_fast_pyramid *p, const ss_tree *t, const signed char rot[6][3][3], ss_error *err);
void ss_fast_pyramid_free(ss_fast_pyramid *p);

/* The two halves of ss_fast_pyramid_init: the memory and the face rotations of a pyramid of
 * `levels` levels from face width w0 (each level halving exactly), then the geometry (om, geo,
 * lev0) from tree t; a cached context (fast_cache.c) reads the geometry instead. */
ss_status ss_fast_pyramid_alloc(ss_fast_pyramid *p, int w0, int levels, const signed char rot[6][3][3],
                                ss_error *err);
void ss_fast_pyramid_geometry(ss_fast_pyramid *p, const ss_tree *t);

/* One face of stage 0 from level 0 of src (face width w0). */
void ss_fast_pyramid_face(ss_fast_pyramid *p, const ss_cubemap *src, int face);

/* The flux (R G B) of pyramid texel i, i >= off[1]. */
void ss_fast_pyramid_flux(const ss_fast_pyramid *p, size_t i, float rgb[3]);

#endif
