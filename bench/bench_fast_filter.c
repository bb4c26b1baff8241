/* bench_fast_filter: in-process wall time of one ss_prefilter call, against cube size and threads.
 *
 *   bench_fast_filter [--map PATH] [--data DIR] [--sizes 64,128,256,512,1024] [--threads 1,2]
 *                     [--method NAME] [--mapping NAME] [--levels K|cmgen|full] [--reps N]
 *                     [--budget S] [--source N]
 *
 * For each size N the map is loaded as an N cube (--source 0, the default: the source face size
 * equals the output size, "a 128 cube from a 128 source"), then ss_prefilter runs once untimed
 * (warm-up: page faults, caches) and --reps times timed (CLOCK_MONOTONIC around the call only:
 * loading and saving are not counted). Prints the best and the median. --method takes any name
 * ss_parse_method knows, so a method added to the library is measured without changes here.
 * --levels cmgen gives Filament cmgen's level count (its minimum LOD size is 16:
 * log2(N / 16) + 1), full the chain down to 1x1. A size whose predicted single-run time (the
 * previous size's best times the texel ratio) is over --budget seconds is skipped and says so.
 * For --method fast the timed call is ss_fast_filter_run on a context built once per size and
 * thread count (what an engine does per probe update); the set-up (the context's tables) is
 * timed once and printed in its own column.
 * No accuracy here: bench/side_by_side.sh compares the output with `splitsum reference`.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "splitsum/fastfilter.h"
#include "splitsum/io.h"
#include "splitsum/prefilter.h"

#define MAX_LIST 16
#define MAX_REPS 1000

typedef struct cfg {
    char map[2048];
    int sizes[MAX_LIST], nsizes;
    int threads[MAX_LIST], nthreads;
    const char *method, *mapping, *levels;
    int reps, source;
    double budget_s;
} cfg;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int parse_ints(char *s, int *out, int lo, int hi)
{
    int n = 0;
    for (char *tok = strtok(s, ","); tok && n < MAX_LIST; tok = strtok(NULL, ",")) {
        char *end;
        long v = strtol(tok, &end, 10);
        if (*end || v < lo || v > hi) {
            fprintf(stderr, "bench_fast_filter: '%s' is not in %d..%d\n", tok, lo, hi);
            return -1;
        }
        out[n++] = (int)v;
    }
    return n;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* cmgen writes levels size .. 16 (all of them when size <= 16). */
static int cmgen_levels(int size)
{
    int e = 0;
    while ((1 << (e + 1)) <= size)
        e++;
    return e > 4 ? e - 4 + 1 : e + 1;
}

static void usage(void)
{
    fprintf(stderr, "usage: bench_fast_filter [--map PATH] [--data DIR] [--sizes 64,128,...] [--threads 1,2]\n"
                    "  [--method NAME] [--mapping NAME] [--levels K|cmgen|full] [--reps N] [--budget S]\n"
                    "  [--source N]\n");
}

static int parse_args(int argc, char **argv, cfg *c)
{
    static char sizes_buf[256], threads_buf[256];
    const char *data = getenv("SS_SHARED_DATA");
    char data_buf[1024];
    snprintf(data_buf, sizeof data_buf, "%s", data && *data ? data : "/work/shared/data");
    const char *map = NULL;
    memset(c, 0, sizeof *c);
    static const int dsizes[] = {64, 128, 256, 512, 1024};
    c->nsizes = 5;
    memcpy(c->sizes, dsizes, sizeof dsizes);
    c->threads[0] = 1, c->threads[1] = 2, c->nthreads = 2;
    c->method = "default";
    c->mapping = "filament";
    c->levels = "cmgen";
    c->reps = 5;
    c->source = 0;
    c->budget_s = 20.0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!v) {
            usage();
            return 0;
        }
        i++;
        if (strcmp(a, "--map") == 0)
            map = v;
        else if (strcmp(a, "--data") == 0)
            snprintf(data_buf, sizeof data_buf, "%s", v);
        else if (strcmp(a, "--sizes") == 0) {
            snprintf(sizes_buf, sizeof sizes_buf, "%s", v);
            if ((c->nsizes = parse_ints(sizes_buf, c->sizes, 1, 8192)) <= 0)
                return 0;
        } else if (strcmp(a, "--threads") == 0) {
            snprintf(threads_buf, sizeof threads_buf, "%s", v);
            if ((c->nthreads = parse_ints(threads_buf, c->threads, 1, 1024)) <= 0)
                return 0;
        } else if (strcmp(a, "--method") == 0)
            c->method = v;
        else if (strcmp(a, "--mapping") == 0)
            c->mapping = v;
        else if (strcmp(a, "--levels") == 0)
            c->levels = v;
        else if (strcmp(a, "--reps") == 0)
            c->reps = atoi(v);
        else if (strcmp(a, "--source") == 0)
            c->source = atoi(v);
        else if (strcmp(a, "--budget") == 0)
            c->budget_s = atof(v);
        else {
            usage();
            return 0;
        }
    }
    if (c->reps < 1 || c->reps > MAX_REPS || c->source < 0 || c->source > 8192 || !(c->budget_s > 0.0)) {
        fprintf(stderr, "bench_fast_filter: --reps in 1..%d, --source in 0..8192, --budget > 0\n", MAX_REPS);
        return 0;
    }
    if (map)
        snprintf(c->map, sizeof c->map, "%s", map);
    else
        snprintf(c->map, sizeof c->map, "%s/env/rgbe/blender_sunrise_1k.hdr", data_buf);
    return 1;
}

/* Level count for size N from --levels (0 = full chain, ss_prefilter's convention). */
static int levels_for(const cfg *c, int size)
{
    if (strcmp(c->levels, "cmgen") == 0)
        return cmgen_levels(size);
    if (strcmp(c->levels, "full") == 0)
        return 0;
    return atoi(c->levels);
}

int main(int argc, char **argv)
{
    cfg c;
    if (!parse_args(argc, argv, &c))
        return 2;
    int method = ss_parse_method(c.method), mapping = ss_parse_mapping(c.mapping);
    if (method < 0 || mapping < 0) {
        fprintf(stderr, "bench_fast_filter: unknown %s '%s'\n", method < 0 ? "method" : "mapping",
                method < 0 ? c.method : c.mapping);
        return 2;
    }

    printf("bench_fast_filter: map %s, method %s, mapping %s, levels %s, %d timed runs after one warm-up\n\n",
           c.map, c.method, c.mapping, c.levels, c.reps);
    printf("| size | source | levels | threads | best ms | median ms | ns / output texel | x previous size | set-up s |"
           " context MB |\n"
           "|---|---|---|---|---|---|---|---|---|---|\n");
    int failed = 0;
    for (int ti = 0; ti < c.nthreads; ti++) {
        double prev_best = NAN;
        int prev_size = 0;
        for (int si = 0; si < c.nsizes; si++) {
            int size = c.sizes[si], source = c.source ? c.source : size;
            if (isfinite(prev_best) && prev_size > 0) {
                double predicted = prev_best * ((double)size / prev_size) * ((double)size / prev_size);
                if (predicted > c.budget_s) {
                    printf("| %d | %d | | %d | skipped: predicted %.1f s > --budget %.0f s | | | | |\n", size, source,
                           c.threads[ti], predicted, c.budget_s);
                    continue;
                }
            }
            ss_error err;
            ss_cubemap src;
            ss_load_options lo;
            ss_load_options_default(&lo);
            lo.face_size = source;
            if (ss_load_environment(c.map, &lo, &src, NULL, &err) != SS_OK) {
                fprintf(stderr, "bench_fast_filter: %s\n", err.message);
                return 1;
            }
            ss_prefilter_options o;
            ss_prefilter_options_default(&o);
            o.method = (ss_method)method;
            o.mapping = (ss_mapping)mapping;
            o.size = size;
            o.levels = levels_for(&c, size);
            o.threads = c.threads[ti];
            double t[MAX_REPS], setup = NAN, mbytes = NAN;
            int n = 0, levels = 0, failed_here = 0;
            ss_fast_filter *ctx = NULL;
            ss_cubemap cout = {0};
            if (method == SS_METHOD_FAST) {
                ss_fast_filter_desc d;
                ss_fast_filter_desc_default(&d, size);
                d.source_size = src.size;
                d.levels = ss_prefilter_level_count(&o, size);
                d.mapping = o.mapping;
                d.threads = o.threads;
                double t0 = now_s();
                if (ss_fast_filter_create(&d, &ctx, &err) != SS_OK ||
                    ss_cubemap_alloc(&cout, size, d.levels, &err) != SS_OK) {
                    printf("| %d | %d | | %d | failed: %s | | | | | |\n", size, source, c.threads[ti], err.message);
                    ss_fast_filter_destroy(ctx);
                    ss_cubemap_free(&src);
                    failed = 1;
                    continue;
                }
                setup = now_s() - t0;
                mbytes = ss_fast_filter_bytes(ctx) / 1048576.0;
            }
            /* run -1 is the warm-up; when it alone is over the budget it is the one sample */
            for (int r = -1; r < c.reps; r++) {
                ss_cubemap out;
                double t0 = now_s();
                ss_status st = ctx ? ss_fast_filter_run(ctx, &src, &cout, o.threads, NULL, &err)
                                   : ss_prefilter(&src, &o, &out, &err);
                double dt = now_s() - t0;
                if (st != SS_OK) {
                    printf("| %d | %d | | %d | failed: %s (%s) | | | | | |\n", size, source, c.threads[ti], err.message,
                           ss_status_name(st));
                    failed = failed_here = 1;
                    break;
                }
                if (ctx) {
                    levels = cout.levels;
                } else {
                    levels = out.levels;
                    ss_cubemap_free(&out);
                }
                if (r >= 0)
                    t[n++] = dt;
                else if (dt > c.budget_s) {
                    t[n++] = dt;
                    break;
                }
            }
            ss_cubemap_free(&src);
            ss_cubemap_free(&cout);
            ss_fast_filter_destroy(ctx);
            if (failed_here)
                continue;
            qsort(t, (size_t)n, sizeof t[0], cmp_double);
            double best = t[0], median = n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
            double texels = 0.0;
            for (int k = 0; k < levels; k++) {
                double w = ss_level_size(size, k);
                texels += 6.0 * w * w;
            }
            char growth[32] = "";
            if (isfinite(prev_best) && prev_best > 0.0)
                snprintf(growth, sizeof growth, "%.2f", best / prev_best);
            char su[32] = "", mb[32] = "";
            if (isfinite(setup))
                snprintf(su, sizeof su, "%.3f", setup);
            if (isfinite(mbytes))
                snprintf(mb, sizeof mb, "%.1f", mbytes);
            printf("| %d | %d | %d | %d | %.3f%s | %.3f | %.1f | %s | %s | %s |\n", size, source, levels, c.threads[ti],
                   1e3 * best, n == 1 && c.reps > 1 ? " (1 run)" : "", 1e3 * median, 1e9 * best / texels, growth, su, mb);
            fflush(stdout);
            prev_best = best;
            prev_size = size;
        }
    }
    return failed;
}
