/* The fast filter's context (fastfilter.h), shared by its builder (fast_filter.c) and its disk
 * cache (fast_cache.c). Internal header. */
#ifndef SS_FILTER_FAST_CONTEXT_H
#define SS_FILTER_FAST_CONTEXT_H

#include <stddef.h>
#include <stdint.h>

#include "core/pool.h"
#include "fast_gather.h"
#include "fast_pyramid.h"
#include "fast_table.h"
#include "splitsum/fastfilter.h"

#define BAND 16 /* rows per stage-1 job */

typedef struct job {
    int level, y0, y1; /* rows y0 .. y1-1 of one level, all six faces */
} job;

struct ss_fast_filter {
    ss_fast_filter_desc d;          /* executor and cancel cleared: the set-up's only */
    int levels, plevels, src_shift; /* output levels; pyramid levels; source = size << src_shift
                                       (-1: the source is not the output times a power of two) */
    ss_fast_pyramid pyr;            /* stage 0's pyramid; pyr.off: texel offsets per level */
    uint32_t *perm;                 /* pyramid texel k of a face-0 cut -> its table index for output
                                       face f at perm[8 k + f] (ss_fast_src) */
    ss_fast_level lv[SS_MAX_LEVELS];
    ss_fast_src src;                /* the above, for the gather */
    ss_fast_gather_fn gather;
    job *jobs;
    int njobs;
    ss_pool *pool; /* ss_fast_filter_run's threads, started by its first call with threads > 1 */
    size_t bytes, weights;
    void *map;        /* a context read from a cache (fast_cache.c): the file, mapped; the pyramid's
                         geometry, perm and the tables point into it */
    size_t map_bytes;
};

/* A context with every array allocated but not filled (the pyramid's geometry, perm, the
 * tables), for a pyramid of plevels levels; levels' sizes and roughness set. */
ss_status ss_fast_context_begin(const ss_fast_filter_desc *d, int plevels, ss_fast_filter **out, ss_error *err);

/* Once the arrays are filled: the byte counts, the gather's pointers and its build. */
void ss_fast_context_finish(ss_fast_filter *f);

#endif
