/* Read-only access to a fast filter context's internals (fastfilter.h), for the GPU backend
 * (src/gpu), which uploads the same tables and geometry and repeats the same arithmetic. The
 * layouts are those of fast_table.h (per-level tables), fast_filter.c (perm: 8 words per
 * pyramid node) and fast_pyramid.h (geometry). Internal header. */
#ifndef SS_FILTER_FAST_FILTER_INTERNAL_H
#define SS_FILTER_FAST_FILTER_INTERNAL_H

#include <stdint.h>

#include "fast_pyramid.h"
#include "fast_table.h"
#include "splitsum/fastfilter.h"

/* Output levels, pyramid levels, and k with source_size = size << k (-1: no such k, the r = 0
 * levels are an area resample the GPU does not have). */
int ss_fast_filter_levels(const ss_fast_filter *f);
int ss_fast_filter_pyramid_levels(const ss_fast_filter *f);
int ss_fast_filter_source_shift(const ss_fast_filter *f);
const ss_fast_filter_desc *ss_fast_filter_desc_of(const ss_fast_filter *f);

/* Stage 0's pyramid (its geometry: off, nu, om, geo, lev0, src9, sgn9). */
const ss_fast_pyramid *ss_fast_filter_pyramid(const ss_fast_filter *f);
/* off[plevels] * 8 words: pyramid node k's table indices for the six faces at 8 k + face. */
const uint32_t *ss_fast_filter_perm(const ss_fast_filter *f);
/* Output level l's table; start == NULL where the level is a copy (r = 0, copy_band). */
const ss_fast_level *ss_fast_filter_level(const ss_fast_filter *f, int l);

/* fast_pyramid.c's field counts, for buffers that mirror its SoA arrays. */
enum { SS_FAST_PYR_RUN = 13, SS_FAST_PYR_GEO = 7, SS_FAST_PYR_LEV0 = 9 };

#endif
