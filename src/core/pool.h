/* A pool of worker threads owned by a context, for work that repeats (a probe filtered every
 * frame): the threads start once and wait between calls, spinning briefly and then sleeping,
 * so a call costs no thread creation and no wake-up from sleep when calls follow each other.
 * Internal header; the public contract is splitsum/parallel.h's (results never depend on the
 * schedule). One call at a time per pool. */
#ifndef SS_CORE_POOL_H
#define SS_CORE_POOL_H

#include "splitsum/parallel.h"

typedef struct ss_pool ss_pool;

/* A pool without threads yet; NULL when out of memory. */
ss_pool *ss_pool_create(void);
/* Stops and joins the threads. NULL is ignored. */
void ss_pool_destroy(ss_pool *p);

/* job(ctx, i) for i in [0, count0), then for i in [count0, count0 + count1): every job of the
 * first stage finishes before any of the second starts. Runs on the calling thread and
 * threads - 1 workers (threads <= 0: all CPUs), started on the first call that needs them and
 * kept (a call with another thread count restarts them). p: from ss_pool_create. Never
 * fails: workers that cannot be started leave their jobs to the calling thread. */
void ss_pool_run2(ss_pool *p, int threads, int count0, int count1, ss_job_fn job, void *ctx);

#endif
