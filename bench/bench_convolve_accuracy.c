/* Accuracy and speed of a prefilter method (default: convolve) against the exact reference on a
 * real map.
 *
 *   bench_convolve_accuracy MAP [--size N] [--threads T] [--tolerance EPS] [--face-size F]
 *                               [--lobe ggx|charlie|lambert] [--mapping M] [--method M]
 *                               [--weight karis|hdrp] [--reps R] [--cache DIR]
 *
 * Loads MAP (any layout ss_load_environment reads), runs ss_reference (cached in DIR, default
 * /tmp, as raw floats keyed by map, sizes, lobe and mapping) and ss_prefilter with the method,
 * and prints per level rel_l1, energy of both, seam and face-edge continuity (src/metrics).
 * With --method fast it also times the filtering alone on a reused context (fastfilter.h),
 * best and median of R runs (default 20): the tables are built once per size. Timing alone,
 * against size and threads: bench_fast_filter. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "splitsum/fastfilter.h"
#include "splitsum/io.h"
#include "splitsum/metrics.h"
#include "splitsum/prefilter.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Best and median wall time of the fast filter's run on a context built once. */
static int time_fast(const ss_cubemap *src, const ss_prefilter_options *opt, int levels, int reps)
{
    ss_error err;
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, opt->size);
    d.source_size = src->size;
    d.levels = levels;
    d.mapping = opt->mapping;
    d.lobe = opt->lobe;
    d.weight = opt->weight;
    d.tolerance = opt->tolerance;
    d.threads = opt->threads;
    ss_fast_filter *f;
    double t0 = now();
    if (ss_fast_filter_create(&d, &f, &err) != SS_OK) {
        fprintf(stderr, "%s\n", err.message);
        return 1;
    }
    double t1 = now();
    ss_cubemap out;
    if (ss_cubemap_alloc(&out, opt->size, levels, &err) != SS_OK) {
        fprintf(stderr, "%s\n", err.message);
        ss_fast_filter_destroy(f);
        return 1;
    }
    double *t = malloc((size_t)reps * sizeof *t);
    for (int r = 0; r < reps && t; r++) {
        double a = now();
        ss_fast_filter_run(f, src, &out, opt->threads, NULL, &err);
        t[r] = now() - a;
    }
    if (t) {
        qsort(t, (size_t)reps, sizeof *t, cmp_double);
        printf("fast context: set-up %.3f s, %zu weights, %.1f MB; filter %d from %d, %d threads: best %.3f ms, "
               "median %.3f ms (%d runs)\n",
               t1 - t0, ss_fast_filter_weights(f), ss_fast_filter_bytes(f) / 1048576.0, opt->size, src->size,
               opt->threads, 1e3 * t[0], 1e3 * t[reps / 2], reps);
    }
    free(t);
    ss_cubemap_free(&out);
    ss_fast_filter_destroy(f);
    return 0;
}

static int load_cache(const char *path, ss_cubemap *cm)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    size_t n = ss_cubemap_bytes(cm->size, cm->levels);
    int ok = fread(cm->data, 1, n, f) == n;
    fclose(f);
    return ok;
}

static void save_cache(const char *path, const ss_cubemap *cm)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return;
    fwrite(cm->data, 1, ss_cubemap_bytes(cm->size, cm->levels), f);
    fclose(f);
}

/* One map (turned by lo->rotate_deg): the reference (cached), the method, the per-level table.
 * scores: per level k >= 1 of width >= SS_SEAM_MIN_WIDTH, its 12 w boundary scores
 * (ss_seam_boundary_scores) at scores[k], when not NULL. */
static int run(const char *map, const ss_load_options *lo, ss_prefilter_options opt, const char *cache_dir, int reps,
               double **scores)
{
    ss_error err;
    ss_cubemap src, ref, out;
    if (ss_load_environment(map, lo, &src, NULL, &err) != SS_OK) {
        fprintf(stderr, "%s\n", err.message);
        return 1;
    }
    if (opt.size > src.size) {
        if (scores) {
            fprintf(stderr, "--rotations: --size %d is larger than the source's face %d\n", opt.size, src.size);
            ss_cubemap_free(&src);
            return 1;
        }
        opt.size = src.size;
    }
    const char *base = strrchr(map, '/');
    base = base ? base + 1 : map;
    char cache[4096], turn[32] = "";
    if (lo->rotate_deg != 0.0)
        snprintf(turn, sizeof turn, "_rot%g", lo->rotate_deg);
    int levels = ss_prefilter_level_count(&opt, opt.size);
    snprintf(cache, sizeof cache, "%s/splitsum_ref_%s%s_%d_%d_%s%s%s%s_%dl.f32", cache_dir, base, turn, src.size,
             opt.size, ss_lobe_name(opt.lobe), opt.mapping == SS_MAPPING_LINEAR ? "" : "_",
             opt.mapping == SS_MAPPING_LINEAR ? "" : ss_mapping_name(opt.mapping),
             opt.weight == SS_WEIGHT_HDRP ? "_hdrp" : "", levels);

    if (ss_cubemap_alloc(&ref, opt.size, levels, &err) != SS_OK) {
        fprintf(stderr, "%s\n", err.message);
        return 1;
    }
    if (load_cache(cache, &ref)) {
        printf("reference: cached %s\n", cache);
    } else {
        ss_cubemap_free(&ref);
        double t0 = now();
        if (ss_reference(&src, &opt, &ref, &err) != SS_OK) {
            fprintf(stderr, "%s\n", err.message);
            return 1;
        }
        printf("reference: %d from %d, %d threads: %.2f s\n", opt.size, src.size, opt.threads, now() - t0);
        save_cache(cache, &ref);
    }
    double t0 = now();
    if (ss_prefilter(&src, &opt, &out, &err) != SS_OK) {
        fprintf(stderr, "%s\n", err.message);
        return 1;
    }
    double t1 = now();
    printf("%s: %d from %d, %d threads, tolerance %g: %.3f s\n", ss_method_name(opt.method), opt.size, src.size,
           opt.threads, opt.tolerance, t1 - t0);
    if (opt.method == SS_METHOD_FAST && reps > 0 && time_fast(&src, &opt, levels, reps) != 0)
        return 1;
    printf("level width  rel_l1    energy    energy_ref  seam   edge   edge_ref  worst_texel  seam at (face axis index)\n");
    double worst = 0, worst_e = 0, worst_t = 0;
    int rc = 0;
    for (int k = 0; k < out.levels && rc == 0; k++) {
        ss_level_metrics m;
        if (ss_compare_level(&out, &ref, k, &m, &err) != SS_OK) {
            fprintf(stderr, "%s\n", err.message);
            rc = 1;
            break;
        }
        printf("%5d %5d  %.5f  %.6f  %.6f   %5.2f  %5.2f  %5.2f    %.5f", k, m.width, m.rel_l1, m.energy,
               m.energy_ref, m.seam.score, m.edge.score, m.edge_ref.score, m.max_rel);
        if (m.width >= SS_SEAM_MIN_WIDTH)
            printf("  %d %s %d", m.seam.face, m.seam.axis == SS_SEAM_COLUMNS ? "col" : "row", m.seam.index);
        printf("\n");
        if (k > 0 && m.rel_l1 > worst)
            worst = m.rel_l1;
        if (k > 0 && fabs(m.energy / m.energy_ref - 1) > worst_e)
            worst_e = fabs(m.energy / m.energy_ref - 1);
        if (k > 0 && m.max_rel > worst_t)
            worst_t = m.max_rel;
        if (scores && k > 0 && m.width >= SS_SEAM_MIN_WIDTH &&
            ss_seam_level_scores(&out, &ref, k, scores[k], &err) != SS_OK) {
            fprintf(stderr, "%s\n", err.message);
            rc = 1;
        }
    }
    printf("worst rel_l1 %.5f, worst energy deviation %.5f, worst texel %.5f (levels >= 1)\n", worst, worst_e, worst_t);
    ss_cubemap_free(&out);
    ss_cubemap_free(&ref);
    ss_cubemap_free(&src);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s MAP [--size N] [--threads T] [--tolerance EPS] [--face-size F] "
                        "[--lobe NAME] [--weight karis|hdrp] [--cache DIR] [--rotate DEG] [--rotations K] [--preset NAME]\n", argv[0]);
        return 2;
    }
    const char *map = argv[1], *cache_dir = "/tmp";
    int reps = 20, rotations = 0;
    ss_prefilter_options opt;
    ss_prefilter_options_default(&opt);
    opt.size = 128;
    opt.threads = 2;
    opt.method = SS_METHOD_CONVOLVE;
    ss_load_options lo;
    ss_load_options_default(&lo);
    /* A preset first, wherever it is, as the command line does. */
    for (int i = 2; i + 1 < argc; i++)
        if (!strcmp(argv[i], "--preset")) {
            ss_error perr;
            if (ss_prefilter_preset(&opt, argv[i + 1], &perr) != SS_OK) {
                fprintf(stderr, "%s\n", perr.message);
                return 2;
            }
        }
    for (int i = 2; i < argc; i += 2) {
        if (i + 1 >= argc) {
            fprintf(stderr, "%s needs a value\n", argv[i]);
            return 2;
        }
        if (!strcmp(argv[i], "--size"))
            opt.size = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--threads"))
            opt.threads = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--tolerance"))
            opt.tolerance = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--face-size"))
            lo.face_size = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--lobe"))
            opt.lobe = (ss_lobe)ss_parse_lobe(argv[i + 1]);
        else if (!strcmp(argv[i], "--mapping"))
            opt.mapping = (ss_mapping)ss_parse_mapping(argv[i + 1]);
        else if (!strcmp(argv[i], "--method"))
            opt.method = (ss_method)ss_parse_method(argv[i + 1]);
        else if (!strcmp(argv[i], "--weight"))
            opt.weight = (ss_weight)ss_parse_weight(argv[i + 1]);
        else if (!strcmp(argv[i], "--reps"))
            reps = atoi(argv[i + 1]) > 0 ? atoi(argv[i + 1]) : 1;
        else if (!strcmp(argv[i], "--cache"))
            cache_dir = argv[i + 1];
        else if (!strcmp(argv[i], "--preset"))
            continue;
        else if (!strcmp(argv[i], "--rotate"))
            lo.rotate_deg = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--rotations"))
            rotations = atoi(argv[i + 1]);
        else {
            fprintf(stderr, "unknown option %s\n", argv[i]);
            return 2;
        }
    }
    if (rotations < 1)
        return run(map, &lo, opt, cache_dir, reps, NULL);
    /* Per level k (w = size >> k wide), the turns' blocks of 12 w scores one after another, as
     * ss_seam_fixed reads them. */
    int size = opt.size, nlev = 0;
    while ((size >> nlev) >= SS_SEAM_MIN_WIDTH)
        nlev++;
    double *per[SS_MAX_LEVELS] = {NULL}, *turn[SS_MAX_LEVELS] = {NULL};
    int rc = 0;
    for (int k = 1; k < nlev && rc == 0; k++)
        if (!(per[k] = malloc(sizeof *per[k] * 12 * (size_t)(size >> k) * rotations)))
            rc = 1;
    for (int i = 0; i < rotations && rc == 0; i++) {
        lo.rotate_deg = 90.0 * i / rotations;
        printf("== turned %g degrees about +Y\n", lo.rotate_deg);
        for (int k = 1; k < nlev; k++)
            turn[k] = per[k] + (size_t)i * 12 * (size >> k);
        rc = run(map, &lo, opt, cache_dir, i == 0 ? reps : 0, turn);
    }
    for (int k = 1; k < nlev && rc == 0; k++) {
        ss_seam_result r;
        ss_error err;
        if (ss_seam_fixed(per[k], rotations, size >> k, &r, &err) != SS_OK)
            rc = 1;
        else
            printf("level %d (%d wide): fixed-position seam over %d turns %.2f at %d %s %d\n", k, size >> k, rotations,
                   r.score, r.face, r.axis == SS_SEAM_COLUMNS ? "col" : "row", r.index);
    }
    for (int k = 0; k < nlev; k++)
        free(per[k]);
    return rc;
}
