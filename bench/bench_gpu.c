/* The Vulkan fast filter (gpu.h) timed with timestamp queries: stage 0 (per pyramid level) and
 * stage 1 (per output level), the device's name, the bytes a chain reads and writes by the
 * bandwidth model (src/gpu/gpu_layout.h) and the effective GB/s, and the device memory per size.
 *   bench_gpu [SIZE ...]        default 64 128 256; source = output = the built-in sky at SIZE
 *   bench_gpu --runs N SIZE...  timed runs after a warm-up (default 5), the fastest kept
 *   bench_gpu --bytes SIZE...   device memory per buffer and the model's bytes (no device needed)
 *   bench_gpu --check SIZE...   also the worst relative difference to the CPU's portable gather
 * On lavapipe (a CPU) the numbers say nothing about a GPU: docs/gpu.md labels them so. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gpu/gpu_layout.h"
#include "splitsum/splitsum.h"

/* The context's layout: the bench rebuilds the CPU context gpu.h keeps private (same desc). */
static int layout_of(int size, ss_gpu_layout *L, double *t0, double *t1)
{
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, size);
    d.portable = 1;
    ss_fast_filter *f;
    ss_error err;
    if (ss_fast_filter_create(&d, &f, &err) != SS_OK)
        return fprintf(stderr, "bench_gpu: %s\n", err.message), 0;
    ss_gpu_layout_init(L, f);
    ss_gpu_layout_traffic(L, f, t0, t1);
    ss_fast_filter_destroy(f);
    return 1;
}

/* Worst |a - b| / (|b| + 1e-6 x the level's peak) over the chain (test_gpu's measure). */
static double worst_vs_cpu(const ss_cubemap *src, const ss_cubemap *a)
{
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, a->size);
    d.source_size = src->size;
    d.portable = 1;
    ss_fast_filter *f;
    ss_cubemap b;
    ss_error err;
    if (ss_fast_filter_create(&d, &f, &err) != SS_OK || ss_cubemap_alloc(&b, a->size, 0, &err) != SS_OK)
        return fprintf(stderr, "bench_gpu: %s\n", err.message), -1;
    ss_fast_filter_run(f, src, &b, 0, NULL, &err);
    double worst = 0;
    for (int k = 0; k < b.levels; k++) {
        size_t n = (size_t)24 * ss_level_size(b.size, k) * ss_level_size(b.size, k);
        double peak = 0;
        for (size_t i = 0; i < n; i++)
            peak = fmax(peak, fabs(b.level[k][i]));
        for (size_t i = 0; i < n; i++)
            worst = fmax(worst, fabs(a->level[k][i] - b.level[k][i]) / (fabs(b.level[k][i]) + 1e-6 * peak));
    }
    ss_cubemap_free(&b);
    ss_fast_filter_destroy(f);
    return worst;
}

static int check;

static int bench(int size, int runs)
{
    ss_error err;
    ss_cubemap src, out;
    if (ss_builtin_sky(size, &src, &err) != SS_OK)
        return fprintf(stderr, "bench_gpu: %s\n", err.message), 1;
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, size);
    ss_gpu_desc g;
    ss_gpu_desc_default(&g);
    g.timestamps = 1;
    ss_gpu_filter *f = NULL;
    if (ss_gpu_filter_create(&g, &d, &f, &err) != SS_OK) {
        fprintf(stderr, "bench_gpu: %s\n", err.message);
        ss_cubemap_free(&src);
        return err.code == SS_ERR_UNSUPPORTED ? 77 : 1;
    }
    ss_gpu_layout L;
    double b0 = 0, b1 = 0;
    if (!layout_of(size, &L, &b0, &b1) || ss_cubemap_alloc(&out, size, 0, &err) != SS_OK)
        return 1;
    int n = ss_gpu_filter_timing_count(f);
    double best[2 + 2 * SS_MAX_LEVELS], ms[2 + 2 * SS_MAX_LEVELS];
    int ok = n > 0;
    for (int r = 0; r <= runs && ok; r++) { /* run 0 uploads the tables: not counted */
        if (ss_gpu_filter_run(f, &src, &out, &err) != SS_OK)
            return fprintf(stderr, "bench_gpu: %s\n", err.message), 1;
        ss_gpu_filter_timings(f, ms, n);
        for (int i = 0; i < n; i++)
            best[i] = r == 1 || ms[i] < best[i] ? ms[i] : best[i];
        if (runs == 0)
            memcpy(best, ms, sizeof ms);
    }
    printf("size %d on %s: tables %.2f MiB, working %.2f MiB\n", size, ss_gpu_filter_device_name(f),
           ss_gpu_filter_table_bytes(f) / 1048576.0, ss_gpu_filter_work_bytes(f) / 1048576.0);
    if (!ok) {
        printf("  (the device has no compute timestamps)\n");
    } else {
        int np = L.plevels - 1;
        printf("  stage 0 %8.3f ms  %7.2f MB  %6.2f GB/s\n", best[0], b0 / 1e6, b0 / (best[0] * 1e6));
        for (int p = 0; p < np; p++)
            printf("    pyramid level %d (%4d): %8.3f ms\n", p + 1, ss_level_size(size, p + 1), best[2 + p]);
        printf("  stage 1 %8.3f ms  %7.2f MB  %6.2f GB/s\n", best[1], b1 / 1e6, b1 / (best[1] * 1e6));
        for (int l = 0; l < L.levels; l++)
            printf("    output level %d (%4d): %8.3f ms\n", l, ss_level_size(size, l), best[2 + np + l]);
        printf("  chain   %8.3f ms  %7.2f MB  %6.2f GB/s\n", best[0] + best[1], (b0 + b1) / 1e6,
               (b0 + b1) / ((best[0] + best[1]) * 1e6));
    }
    ss_gpu_filter_destroy(f);
    if (check)
        printf("  worst relative difference to the CPU portable gather: %.3g\n", worst_vs_cpu(&src, &out));
    ss_cubemap_free(&out);
    ss_cubemap_free(&src);
    return 0;
}

static const char *const names[SS_GPU_BINDINGS] = {"src", "out", "geom", "run", "rec", "perm", "tab", "idx", "s"};

/* The layout's bytes per buffer (gpu_layout.h): what the context allocates at this size. */
static int bytes(int size)
{
    ss_gpu_layout L;
    double b0, b1;
    if (!layout_of(size, &L, &b0, &b1))
        return 1;
    size_t tables = 0, work = 0, big = 0;
    printf("size %4d:", size);
    for (int b = 0; b < SS_GPU_BINDINGS; b++) {
        size_t n = ss_gpu_layout_bytes(&L, b);
        printf(" %s %.2f", names[b], n / 1048576.0);
        if (b == SS_GPU_RUN || b == SS_GPU_REC)
            work += n;
        else if (b != SS_GPU_SRC && b != SS_GPU_OUT)
            tables += n;
        big = n > big ? n : big;
    }
    printf(" MiB | tables %.2f MiB, working %.2f MiB, largest binding %.2f MiB | model: stage 0 %.2f MB, stage 1 %.2f MB\n",
           tables / 1048576.0, work / 1048576.0, big / 1048576.0, b0 / 1e6, b1 / 1e6);
    return 0;
}

int main(int argc, char **argv)
{
    int runs = 5, any = 0, rc = 0, only_bytes = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--check") == 0) {
            check = 1;
            continue;
        }
        if (strcmp(argv[i], "--bytes") == 0) {
            only_bytes = 1;
            continue;
        }
        if (only_bytes) {
            any = 1;
            rc |= bytes(atoi(argv[i]));
            continue;
        }
        if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc) {
            runs = atoi(argv[++i]);
            continue;
        }
        any = 1;
        rc |= bench(atoi(argv[i]), runs);
    }
    if (!any)
        for (int s = 64; s <= 256; s *= 2)
            rc |= bench(s, runs);
    return rc;
}
