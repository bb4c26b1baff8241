/* A minimal fork-join pool: jobs are claimed from an atomic counter, so load balances, and
 * every job writes only its own results, so output does not depend on the schedule. */
#include "splitsum/parallel.h"

#include <pthread.h>
#include <stdatomic.h>
#include <unistd.h>

int ss_cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)n : 1;
}

typedef struct pool_run {
    atomic_int next;
    int count;
    ss_job_fn job;
    void *ctx;
} pool_run;

static void *worker(void *arg)
{
    pool_run *r = arg;
    for (;;) {
        int i = atomic_fetch_add(&r->next, 1);
        if (i >= r->count)
            break;
        r->job(r->ctx, i);
    }
    return NULL;
}

#define SS_MAX_THREADS 256

void ss_parallel_for(const ss_executor *ex, int threads, int count, ss_job_fn job, void *ctx)
{
    if (count <= 0)
        return;
    if (ex && ex->run) {
        ex->run(ex->user, count, job, ctx);
        return;
    }
    if (threads <= 0)
        threads = ss_cpu_count();
    if (threads > count)
        threads = count;
    if (threads > SS_MAX_THREADS)
        threads = SS_MAX_THREADS;
    pool_run r;
    atomic_init(&r.next, 0);
    r.count = count;
    r.job = job;
    r.ctx = ctx;
    pthread_t tid[SS_MAX_THREADS];
    int started = 0;
    for (int i = 1; i < threads; i++) {
        if (pthread_create(&tid[started], NULL, worker, &r) != 0)
            break;
        started++;
    }
    worker(&r);
    for (int i = 0; i < started; i++)
        pthread_join(tid[i], NULL);
}
