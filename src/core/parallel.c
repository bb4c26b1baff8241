/* A minimal fork-join pool: jobs are claimed from an atomic counter, so load balances, and
 * every job writes only its own results, so output does not depend on the schedule. */
#include "splitsum/parallel.h"

#include "core/pool.h"

#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

int ss_cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)n : 1;
}

/* Jobs [0, count0) are a first stage and [count0, count) a second: a thread that claims a
 * second-stage job waits until every first-stage one has finished (done0 == count0), at most
 * one job's time. count0 == count: one stage. */
typedef struct pool_run {
    atomic_int next, done0;
    int count0, count;
    ss_job_fn job;
    void *ctx;
} pool_run;

static void run_init(pool_run *r, int count0, int count, ss_job_fn job, void *ctx)
{
    atomic_init(&r->next, 0);
    atomic_init(&r->done0, 0);
    r->count0 = count0;
    r->count = count;
    r->job = job;
    r->ctx = ctx;
}

static void claim_jobs(pool_run *r)
{
    for (;;) {
        int i = atomic_fetch_add(&r->next, 1);
        if (i >= r->count)
            break;
        if (i >= r->count0)
            while (atomic_load(&r->done0) < r->count0)
                sched_yield();
        r->job(r->ctx, i);
        if (i < r->count0)
            atomic_fetch_add(&r->done0, 1);
    }
}

static void *worker(void *arg)
{
    claim_jobs(arg);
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
    run_init(&r, count, count, job, ctx);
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

/* The pool: the caller publishes a run and bumps gen under mu; workers that see a new gen claim
 * jobs, then count themselves in finished, and the caller returns once all have. A run's fields
 * are written only after every worker has finished the previous run, so no worker can read a
 * half-published one. Waiting workers spin (sched_yield) for SPIN_NS, then sleep on cv. */
#define SPIN_NS 200000L

struct ss_pool {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    pthread_t tid[SS_MAX_THREADS];
    int workers;
    atomic_int quit, gen, finished;
    pool_run run;
};

static long elapsed_ns(const struct timespec *t0)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (t.tv_sec - t0->tv_sec) * 1000000000L + (t.tv_nsec - t0->tv_nsec);
}

static void *pool_worker(void *arg)
{
    ss_pool *p = arg;
    int seen = 0;
    for (;;) {
        struct timespec t0;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (int k = 0; atomic_load(&p->gen) == seen && !atomic_load(&p->quit); k++) {
            if ((k & 63) == 63 && elapsed_ns(&t0) > SPIN_NS) {
                pthread_mutex_lock(&p->mu);
                while (atomic_load(&p->gen) == seen && !atomic_load(&p->quit))
                    pthread_cond_wait(&p->cv, &p->mu);
                pthread_mutex_unlock(&p->mu);
                break;
            }
            sched_yield();
        }
        if (atomic_load(&p->quit))
            return NULL;
        seen = atomic_load(&p->gen);
        claim_jobs(&p->run);
        atomic_fetch_add(&p->finished, 1);
    }
}

ss_pool *ss_pool_create(void)
{
    ss_pool *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    if (pthread_mutex_init(&p->mu, NULL) != 0) {
        free(p);
        return NULL;
    }
    if (pthread_cond_init(&p->cv, NULL) != 0) {
        pthread_mutex_destroy(&p->mu);
        free(p);
        return NULL;
    }
    atomic_init(&p->quit, 0);
    atomic_init(&p->gen, 0);
    atomic_init(&p->finished, 0);
    return p;
}

static void pool_stop(ss_pool *p)
{
    pthread_mutex_lock(&p->mu);
    atomic_store(&p->quit, 1);
    pthread_cond_broadcast(&p->cv);
    pthread_mutex_unlock(&p->mu);
    for (int i = 0; i < p->workers; i++)
        pthread_join(p->tid[i], NULL);
    p->workers = 0;
    atomic_store(&p->quit, 0);
}

void ss_pool_destroy(ss_pool *p)
{
    if (!p)
        return;
    pool_stop(p);
    pthread_cond_destroy(&p->cv);
    pthread_mutex_destroy(&p->mu);
    free(p);
}

void ss_pool_run2(ss_pool *p, int threads, int count0, int count1, ss_job_fn job, void *ctx)
{
    if (count0 < 0 || count1 < 0 || count0 + count1 <= 0)
        return;
    if (threads <= 0)
        threads = ss_cpu_count();
    if (threads > SS_MAX_THREADS)
        threads = SS_MAX_THREADS;
    if (p->workers != threads - 1) {
        pool_stop(p);
        atomic_store(&p->gen, 0);
        for (int i = 0; i < threads - 1; i++) {
            if (pthread_create(&p->tid[p->workers], NULL, pool_worker, p) != 0)
                break;
            p->workers++;
        }
    }
    pool_run *r = &p->run;
    run_init(r, count0, count0 + count1, job, ctx);
    if (p->workers > 0) {
        atomic_store(&p->finished, 0);
        pthread_mutex_lock(&p->mu);
        atomic_fetch_add(&p->gen, 1);
        pthread_cond_broadcast(&p->cv);
        pthread_mutex_unlock(&p->mu);
    }
    claim_jobs(r);
    while (atomic_load(&p->finished) < p->workers)
        sched_yield();
}
