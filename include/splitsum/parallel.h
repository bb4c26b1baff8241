/* splitsum/parallel.h - how the library spreads work over threads.
 *
 * Work is split into `count` independent jobs whose results never depend on which thread ran
 * them or in which order, so output is bit-identical for any thread count. An engine can
 * supply its own job system through ss_executor instead of the library's pthreads.
 */
#ifndef SPLITSUM_PARALLEL_H
#define SPLITSUM_PARALLEL_H

#ifdef __cplusplus
extern "C" {
#endif

typedef void (*ss_job_fn)(void *ctx, int index);

/* An engine's job system: run must call job(job_ctx, i) once for every i in [0, count), on
 * any threads, and return only when all have finished. */
typedef struct ss_executor {
    void (*run)(void *user, int count, ss_job_fn job, void *job_ctx);
    void *user;
} ss_executor;

/* Runs job(ctx, i) for i in [0, count). With ex != NULL it uses ex; otherwise `threads`
 * pthreads (threads <= 0: the number of online CPUs). Never fails: if threads cannot be
 * started, the calling thread does the rest. */
void ss_parallel_for(const ss_executor *ex, int threads, int count, ss_job_fn job, void *ctx);

/* The number of online CPUs (at least 1). */
int ss_cpu_count(void);

#ifdef __cplusplus
}
#endif
#endif
