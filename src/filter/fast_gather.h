/* The run-time gather of the fast filter (fastfilter.h): one row of one output level, all six
 * faces, from the in-context pyramid through a level's table (fast_table.h). Three builds of the
 * same sums: a portable one (GCC / clang vector extensions, SSE2 on x86-64), an x86-64 AVX2 +
 * FMA one and an AVX-512 one (fast_gather_x86.h), picked once per context. Each is
 * deterministic (a fixed summation order per table), so the output does not depend on threads
 * or slicing; they differ by float rounding (FMA, lane order), about 1e-6 relative. Internal
 * header. */
#ifndef SS_FILTER_FAST_GATHER_H
#define SS_FILTER_FAST_GATHER_H

#include <stddef.h>
#include <stdint.h>

#include "fast_table.h"

typedef struct ss_fast_src {
    const float *lev0;       /* pyramid level 0: the source's level 0 (RGBA radiance, face-major),
                                set per run (fast_filter.c); the fourth channel is never used */
    const uint32_t *pyr;     /* levels >= 1: SS_FAST_GNODE words per texel (fast_table.h), from
                                pyramid index off1 on */
    /* Table index of a face-0 node (fast_table.h) -> the table indices of its rotations for the
     * six faces: 8 words per node (6 used), so one cache line serves all the faces of an entry
     * (separate tables per face measured 4-5 % slower), and byte offset 8 i addresses node i's
     * words. perm0: level 0; permu: levels >= 1. */
    const uint32_t *perm0, *permu;
    signed char rot[6][3][3]; /* M_f (fast_filter.c): face 0's texel (x, y) to face f's */
} ss_fast_src;

/* Table index i (fast_table.h) -> its rotation for one face (perm: perm0 or permu + face; NULL:
 * face 0, the identity), its level-0 texel, its gather record. */
static inline uint32_t ss_fast_rot(const uint32_t *perm, uint32_t i)
{
    return perm ? *(const uint32_t *)(const void *)((const char *)perm + (size_t)i * 8) : i;
}
static inline const float *ss_fast_texel(const ss_fast_src *s, uint32_t i)
{
    return (const float *)(const void *)((const char *)s->lev0 + (size_t)i * 4);
}
static inline const uint32_t *ss_fast_node(const ss_fast_src *s, uint32_t i)
{
    return (const uint32_t *)(const void *)((const char *)s->pyr + (size_t)i * 8);
}

/* Output face f's texel (x, y) from face 0's (x, y), d0 = its direction: d = M_f d0. */
static inline void ss_fast_face_dir(const ss_fast_src *s, int face, const float d0[3], float d[3])
{
    const signed char(*m)[3] = s->rot[face];
    for (int a = 0; a < 3; a++)
        d[a] = m[a][0] * d0[0] + m[a][1] * d0[1] + m[a][2] * d0[2];
}

/* Row y of level lv for every face: out[f] is face f's level memory (RGBA float). */
typedef void (*ss_fast_gather_fn)(const ss_fast_src *s, const ss_fast_level *lv, int y, float *const out[6]);

void ss_fast_gather_row(const ss_fast_src *s, const ss_fast_level *lv, int y, float *const out[6]);

/* NULL where the build or the CPU lacks AVX2 + FMA (and AVX-512VL for the second). */
ss_fast_gather_fn ss_fast_gather_avx2(void);
ss_fast_gather_fn ss_fast_gather_avx512(void);

#endif
