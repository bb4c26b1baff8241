/* splitsum/fastfilter.h - real-time GGX / Charlie / Lambert prefiltering of a probe into caller-provided memory.
 *
 * A context is built once per (source size, output size, levels, mapping): it precomputes, for
 * every output texel of every level, a sparse set of weights over the source pyramid (an
 * adaptive cut whose coarse nodes stand for many source texels far from the lobe axis, exact
 * texel integrals near it). Filtering a probe is then two stages of independent jobs:
 *   stage 0  build the source pyramid inside the context   (6 jobs, one per face)
 *   stage 1  every output level in bands of rows, all faces  (ss_fast_filter_jobs(f, 1) jobs)
 * Every job of stage 0 must finish before any job of stage 1 starts. Jobs within a stage may
 * run in any order, on any threads, spread over frames: the output is bit-identical however the
 * work is sliced. ss_fast_filter_run does both stages on the library's threads or an engine's
 * ss_executor. No allocation happens after ss_fast_filter_create (but for the start of the
 * context's threads, below).
 *
 * Conventions are those of cubemap.h (faces, orientation) and prefilter.h (mappings, Karis
 * weighting D(h) (n.l) with n = v = r): the result approximates ss_reference's. Level 0 is the
 * source itself (or its exact area average when the source is larger) for GGX; Charlie (whose
 * level 0 is its alpha floor's horizon band) and Lambert filter every level.
 *
 * Thread safety: a context holds the pyramid of the probe being filtered, so one filtering is
 * in flight per context at a time; use one context per concurrent probe. Contexts share no
 * state. */
#ifndef SPLITSUM_FASTFILTER_H
#define SPLITSUM_FASTFILTER_H

#include <stddef.h>

#include "splitsum/cubemap.h"
#include "splitsum/error.h"
#include "splitsum/parallel.h"
#include "splitsum/prefilter.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ss_fast_filter ss_fast_filter;

typedef struct ss_fast_filter_desc {
    int source_size;   /* face width of the source's level 0, >= size: size << k, or any width whose
                          exact halvings reach SS_FAST_FILTER_MAX_TOP or less (96, 384, 640, ...;
                          not 1000: ss_fast_filter_pyramid_top) */
    int size;          /* face width of the output's level 0 */
    int levels;        /* output levels, 0 = the full chain to 1x1 */
    ss_mapping mapping;
    double tolerance;  /* scales the cut's tolerances: larger is faster and less accurate;
                          0 = the default (SS_FAST_FILTER_TOLERANCE) */
    int threads;       /* for building the tables: <= 0 all CPUs */
    const ss_executor *executor; /* or an engine's job system for the set-up */
    volatile const int *cancel;  /* polled during the set-up: nonzero stops it (SS_ERR_INTERRUPTED) */
    ss_lobe lobe;      /* GGX (0, the default), Charlie or Lambert (the irradiance cube: every level
                          filtered, not only those of r > 0) */
    ss_weight weight;  /* karis (0, the default); hdrp for Charlie and Lambert, whose kernels it
                          leaves as they are (texel_sum.c); GGX with hdrp is not supported */
    int portable;      /* 1: the portable gather even where the CPU has AVX2 + FMA (x86-64), which
                          is picked otherwise; the two differ by float rounding (~1e-7) */
} ss_fast_filter_desc;

/* The cut starts from every node of the source pyramid's top level: its width is bounded for a
 * source that is not the output times a power of two. */
#define SS_FAST_FILTER_MAX_TOP 16

/* The width where halving a source of face width source_size stops (odd, or 1). */
int ss_fast_filter_pyramid_top(int source_size);

/* Measured with bench/bench_convolve_accuracy --method fast: see docs/fast.md. */
#define SS_FAST_FILTER_TOLERANCE 1.0

void ss_fast_filter_desc_default(ss_fast_filter_desc *d, int size);

ss_status ss_fast_filter_create(const ss_fast_filter_desc *d, ss_fast_filter **out, ss_error *err);
void ss_fast_filter_destroy(ss_fast_filter *f);

/* 1 when f was built for d's sizes, levels, mapping, tolerance, lobe and weight (what its tables
 * depend on). */
int ss_fast_filter_matches(const ss_fast_filter *f, const ss_fast_filter_desc *d);

/* Bytes the context holds (tables + pyramid), and the weights it stores. */
size_t ss_fast_filter_bytes(const ss_fast_filter *f);
size_t ss_fast_filter_weights(const ss_fast_filter *f);

/* The roughness of output level `level` (the mapping's). */
double ss_fast_filter_roughness(const ss_fast_filter *f, int level);

/* Jobs of a stage (0 or 1) and what a stage-1 job covers (rows y0 .. y1-1 of all six faces of one
 * level). */
int ss_fast_filter_jobs(const ss_fast_filter *f, int stage);
void ss_fast_filter_job_info(const ss_fast_filter *f, int job, int *level, int *y0, int *y1);

/* Checks that src (level 0 of face width source_size) and out (face width size, at least the
 * context's levels, level pointers set: the caller's memory) fit the context. */
ss_status ss_fast_filter_check(const ss_fast_filter *f, const ss_cubemap *src, const ss_cubemap *out,
                               ss_error *err);

/* One job. Arguments must have passed ss_fast_filter_check; never fails. */
void ss_fast_filter_run_job(ss_fast_filter *f, const ss_cubemap *src, ss_cubemap *out, int stage, int job);

/* Both stages, on `threads` library threads (<= 0: all CPUs) or on ex when not NULL. The
 * library threads belong to the context: the first call with threads > 1 starts threads - 1 of
 * them, and they wait for the next call (spinning for 0.2 ms, then asleep) until
 * ss_fast_filter_destroy; a call with another count restarts them. */
ss_status ss_fast_filter_run(ss_fast_filter *f, const ss_cubemap *src, ss_cubemap *out, int threads,
                             const ss_executor *ex, ss_error *err);

/* ---- the tables on disk ----
 * A context depends only on its description (sizes, levels, mapping, tolerance), so its tables
 * can be kept between processes: a command line that filters one probe reads them (a 128
 * context: ~18 MB, a few ms) instead of building them (~150 ms). Files are in native byte order
 * and tied to the build of the library that wrote them; nothing read is trusted: header,
 * checksum and every index are checked, and any mismatch is an error (SS_ERR_FORMAT), never a
 * wrong filter. */

/* The file name (no folder) of a description's cache: its parameters and the build's key, e.g.
 * "ggx-128-from-128-8l-linear-t1-0123456789abcdef.sstables". Returns its length, or -1 when it
 * does not fit in n. */
int ss_fast_filter_cache_name(const ss_fast_filter_desc *d, char *buf, size_t n);

/* Writes f's tables to path (atomically: a temporary beside it, then a rename). */
ss_status ss_fast_filter_save(const ss_fast_filter *f, const char *path, ss_error *err);

/* A context for d from path: SS_ERR_IO when it cannot be opened, SS_ERR_FORMAT when it is not a
 * cache, is damaged, or was written for other parameters or by another build. d's threads,
 * executor and cancel are not used (nothing is built). */
ss_status ss_fast_filter_load(const ss_fast_filter_desc *d, const char *path, ss_fast_filter **out, ss_error *err);

typedef enum ss_fast_cache_result {
    SS_FAST_CACHE_OFF = 0, /* no folder: built */
    SS_FAST_CACHE_HIT,     /* read from the folder */
    SS_FAST_CACHE_BUILT,   /* none there: built and written */
    SS_FAST_CACHE_REBUILT  /* one there was damaged or stale: built and written again (warning says why) */
} ss_fast_cache_result;

/* ss_fast_filter_create through a cache folder dir (NULL or "": no cache; created when missing).
 * A cache that cannot be read or written is never an error: the context is built, and warning
 * (wn bytes, may be NULL) says what happened to the cache, or is "" when nothing is worth
 * saying. */
ss_status ss_fast_filter_create_cached(const ss_fast_filter_desc *d, const char *dir, ss_fast_filter **out,
                                       ss_fast_cache_result *result, char *warning, size_t wn, ss_error *err);

#ifdef __cplusplus
}
#endif

#endif
