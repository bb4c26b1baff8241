/* bench_prefilter: time and accuracy of every prefilter method against the exact reference.
 *
 * For each map and output size: the exact reference (ss_reference, cached as RGBA32F KTX2 under
 * --cache, keyed by map, source size, output size, lobe, mapping, weight and levels), then each
 * method with wall time per level (CLOCK_MONOTONIC, --threads threads) and the metrics of
 * docs/metrics.md per level. A sweep of sequence x decorrelation x sample count gives the
 * error-vs-samples table. Prints Markdown. A method that fails (e.g. not built yet) is reported
 * as unavailable and the run goes on.
 *
 *   bench_prefilter [--data DIR] [--maps a.hdr,b.exr,...] [--sizes 128,256] [--source N (0)]
 *                   [--methods default,brdf,env,mis,hdrp] [--sweep seq:decor,...] [--samples 16,64]
 *                   [--sweep-method brdf] [--threads 2] [--cache DIR] [--save DIR] [--no-sweep]
 *                   [--no-levels]
 */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "splitsum/io.h"
#include "splitsum/metrics.h"
#include "splitsum/prefilter.h"

#define MAX_LIST 32

typedef struct bench_cfg {
    char data[1024];
    char cache[1024];
    char save[1024]; /* --save DIR: write every method's output there as KTX2 ("": do not) */
    const char *maps[MAX_LIST];
    int nmaps;
    int sizes[MAX_LIST], nsizes;
    int source;
    const char *methods[MAX_LIST];
    int nmethods;
    const char *sweep[MAX_LIST];
    int nsweep;
    int samples[MAX_LIST], nsamples;
    const char *sweep_method;
    int threads;
    int per_level;
} bench_cfg;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Splits a comma list in place into items[]. */
static int split(char *s, const char **items, int max)
{
    int n = 0;
    for (char *tok = strtok(s, ","); tok && n < max; tok = strtok(NULL, ","))
        items[n++] = tok;
    return n;
}

static int split_ints(char *s, int *out, int max)
{
    const char *items[MAX_LIST];
    int n = split(s, items, max < MAX_LIST ? max : MAX_LIST), k = 0;
    for (int i = 0; i < n; i++) {
        char *end;
        long v = strtol(items[i], &end, 10);
        if (*end || v < 1 || v > 4096) {
            fprintf(stderr, "bench_prefilter: '%s' is not a size or count\n", items[i]);
            return -1;
        }
        out[k++] = (int)v;
    }
    return k;
}

/* The shared data folder: $SS_SHARED_DATA, else ../shared/data beside the source tree. */
static void default_data(char *buf, size_t n)
{
    const char *env = getenv("SS_SHARED_DATA");
    if (env && *env) {
        snprintf(buf, n, "%s", env);
        return;
    }
    char src[900];
    snprintf(src, sizeof src, "%s", __FILE__);
    char *slash = strrchr(src, '/'); /* .../bench/bench_prefilter.c -> .../bench */
    if (slash)
        *slash = '\0';
    slash = strrchr(src, '/');
    if (slash)
        *slash = '\0';
    else
        snprintf(src, sizeof src, ".");
    snprintf(buf, n, "%s/../shared/data", src);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* The default map list: every .hdr file in env/rgbe of the data folder (sorted), then skyfantasy. */
static int default_maps(const char *data, const char **maps, int max)
{
    static char names[MAX_LIST][300];
    char dir[1100];
    snprintf(dir, sizeof dir, "%s/env/rgbe", data);
    int n = 0;
    DIR *d = opendir(dir);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d)) && n < max - 1 && n < MAX_LIST) {
            size_t len = strlen(e->d_name);
            if (len > 4 && len < 200 && strcmp(e->d_name + len - 4, ".hdr") == 0) {
                snprintf(names[n], sizeof names[n], "env/rgbe/%s", e->d_name);
                maps[n] = names[n];
                n++;
            }
        }
        closedir(d);
    }
    qsort(maps, (size_t)n, sizeof *maps, cmp_str);
    if (n < max)
        maps[n++] = "skyfantasy";
    return n;
}

/* The skyfantasy faces (Quake/Cube2 names). Their orientation is undocumented; this order
 * (rt lf up dn bk ft as +X -X +Y -Y +Z -Z) is a plausible one, and the bench only needs a
 * consistent cube. */
static ss_status load_map_at(const bench_cfg *cfg, const char *map, int face_size, ss_cubemap *cm, ss_error *err)
{
    ss_load_options lo;
    ss_load_options_default(&lo);
    lo.face_size = face_size;
    if (strcmp(map, "skyfantasy") == 0) {
        static const char *const names[6] = {"rt", "lf", "up", "dn", "bk", "ft"};
        char buf[6][1100];
        const char *paths[6];
        for (int f = 0; f < 6; f++) {
            snprintf(buf[f], sizeof buf[f], "%s/env/cubemap/skyfantasy_%s_512.hdr", cfg->data, names[f]);
            paths[f] = buf[f];
        }
        return ss_load_faces(paths, &lo, cm, NULL, err);
    }
    char path[2100];
    if (map[0] == '/')
        snprintf(path, sizeof path, "%s", map);
    else
        snprintf(path, sizeof path, "%s/%s", cfg->data, map);
    return ss_load_environment(path, &lo, cm, NULL, err);
}

/* --source N: that face size; 0: the map's own (an equirect of width W gives the power of two
 * nearest W / 4), at most DEFAULT_MAX_SOURCE so that the reference stays affordable. */
#define DEFAULT_MAX_SOURCE 256
static ss_status load_map(const bench_cfg *cfg, const char *map, ss_cubemap *cm, ss_error *err)
{
    ss_status st = load_map_at(cfg, map, cfg->source, cm, err);
    if (st == SS_OK && cfg->source == 0 && cm->size > DEFAULT_MAX_SOURCE) {
        ss_cubemap_free(cm);
        st = load_map_at(cfg, map, DEFAULT_MAX_SOURCE, cm, err);
    }
    return st;
}

static void map_label(const char *map, char *buf, size_t n)
{
    const char *base = strrchr(map, '/');
    snprintf(buf, n, "%s", base ? base + 1 : map);
    char *dot = strrchr(buf, '.');
    if (dot)
        *dot = '\0';
}

/* ---- one run with per-level wall times ---- */

typedef struct timing {
    double start, t[SS_MAX_LEVELS + 1];
    int calls;
} timing;

static void on_progress(void *user, double fraction)
{
    (void)fraction;
    timing *t = user;
    if (t->calls < SS_MAX_LEVELS)
        t->t[t->calls++] = now_s();
}

/* Runs the prefilter (or the reference) and fills level_ms[]; returns the status. */
static ss_status timed_run(const ss_cubemap *src, ss_prefilter_options *o, int reference, ss_cubemap *out,
                           double *level_ms, double *total_ms, ss_error *err)
{
    timing t;
    memset(&t, 0, sizeof t);
    o->progress = on_progress;
    o->progress_user = &t;
    t.start = now_s();
    ss_status st = reference ? ss_reference(src, o, out, err) : ss_prefilter(src, o, out, err);
    double end = now_s();
    o->progress = NULL;
    o->progress_user = NULL;
    *total_ms = 1e3 * (end - t.start);
    for (int k = 0; k < SS_MAX_LEVELS; k++)
        level_ms[k] = k < t.calls ? 1e3 * (t.t[k] - (k ? t.t[k - 1] : t.start)) : NAN;
    return st;
}

/* ---- the reference, cached ---- */

static void cache_path(const bench_cfg *cfg, const char *label, int source, const ss_prefilter_options *o,
                       int levels, char *buf, size_t n)
{
    snprintf(buf, n, "%s/%s_src%d_out%d_%s_%s_%s_L%d.ktx2", cfg->cache, label, source, o->size,
             ss_lobe_name(o->lobe), ss_mapping_name(o->mapping), ss_weight_name(o->weight), levels);
}

static ss_status get_reference(const bench_cfg *cfg, const char *label, const ss_cubemap *src,
                               const ss_prefilter_options *method_opt, ss_cubemap *ref, double *ms, int *cached,
                               ss_error *err)
{
    ss_prefilter_options o;
    ss_prefilter_options_default(&o);
    o.lobe = method_opt->lobe;
    o.mapping = method_opt->mapping;
    o.weight = method_opt->weight;
    o.levels = method_opt->levels;
    o.size = method_opt->size;
    o.threads = cfg->threads;
    int levels = ss_prefilter_level_count(&o, o.size);
    char path[2300];
    cache_path(cfg, label, src->size, &o, levels, path, sizeof path);

    ss_load_options lo;
    ss_load_options_default(&lo);
    lo.all_levels = 1;
    struct stat sb;
    if (stat(path, &sb) == 0 && ss_load_environment(path, &lo, ref, NULL, err) == SS_OK) {
        if (ref->size == o.size && ref->levels == levels) {
            *cached = 1;
            *ms = NAN;
            return SS_OK;
        }
        ss_cubemap_free(ref);
    }
    *cached = 0;
    double level_ms[SS_MAX_LEVELS];
    ss_status st = timed_run(src, &o, 1, ref, level_ms, ms, err);
    if (st != SS_OK)
        return st;
    char json[2048];
    ss_save_options so;
    ss_save_options_default(&so);
    so.format = SS_FILE_KTX2;
    so.pixel = SS_PIXEL_RGBA32F; /* exact: the reference must not carry half-float rounding */
    ss_kv kv = {"splitsum.levels", json};
    if (ss_levels_json(&o, levels, json, sizeof json) > 0) {
        so.kv = &kv;
        so.kv_count = 1;
    }
    ss_error werr;
    if (ss_save_cubemap(path, ref, &so, &werr) != SS_OK)
        fprintf(stderr, "bench_prefilter: note: reference not cached: %s\n", werr.message);
    return SS_OK;
}

/* ---- method configurations ---- */

typedef struct method_cfg {
    char name[160];
    ss_prefilter_options opt;
} method_cfg;

static int method_from_name(const char *name, int size, int threads, method_cfg *mc, ss_error *err)
{
    ss_prefilter_options_default(&mc->opt);
    snprintf(mc->name, sizeof mc->name, "%s", name);
    if (strcmp(name, "hdrp") == 0) {
        if (ss_prefilter_preset(&mc->opt, "hdrp", err) != SS_OK)
            return 0;
    } else {
        int m = ss_parse_method(name);
        if (m < 0 || m == SS_METHOD_REFERENCE) {
            ss_error_set(err, SS_ERR_INVALID_ARG, "unknown method '%s'", name);
            return 0;
        }
        mc->opt.method = (ss_method)m;
    }
    mc->opt.size = size;
    mc->opt.threads = threads;
    return 1;
}

/* "sequence:decorrelation", e.g. "sobol:owen" or "fibonacci:none". */
static int sweep_from_name(const char *item, const char *method, int samples, int size, int threads,
                           method_cfg *mc, ss_error *err)
{
    char seq[32], dec[32];
    const char *colon = strchr(item, ':');
    if (!colon || (size_t)(colon - item) >= sizeof seq || strlen(colon + 1) >= sizeof dec) {
        ss_error_set(err, SS_ERR_INVALID_ARG, "sweep item '%s' is not sequence:decorrelation", item);
        return 0;
    }
    memcpy(seq, item, (size_t)(colon - item));
    seq[colon - item] = '\0';
    snprintf(dec, sizeof dec, "%s", colon + 1);
    int s = ss_parse_sequence(seq), d = ss_parse_decorrelation(dec);
    if (s < 0 || d < 0) {
        ss_error_set(err, SS_ERR_INVALID_ARG, "sweep item '%s': unknown sequence or decorrelation", item);
        return 0;
    }
    if (!method_from_name(method, size, threads, mc, err))
        return 0;
    mc->opt.sequence = (ss_sequence)s;
    mc->opt.decorrelation = (ss_decorrelation)d;
    if (d == SS_DECORRELATE_FRAME_FREE)
        mc->opt.frame = SS_FRAME_NONE;
    mc->opt.samples = samples;
    snprintf(mc->name, sizeof mc->name, "%s %s/%s %d", method, seq, dec, samples);
    return 1;
}

/* ---- one method against its reference ---- */

typedef struct summary {
    int ok;
    double total_ms, mean_rel_l1, max_seam, max_edge;
    int seam_level, seam_face;
} summary;

static const char *seam_cell(const ss_seam_result *s, char *buf, size_t n)
{
    if (isfinite(s->score))
        snprintf(buf, n, "%.2f (%s)", s->score, ss_face_name(s->face));
    else
        snprintf(buf, n, "-");
    return buf;
}

/* A number, or "-" where it is undefined (NaN / Inf). */
static const char *num_cell(const char *fmt, double v, char *buf, size_t n)
{
    if (isfinite(v))
        snprintf(buf, n, fmt, v);
    else
        snprintf(buf, n, "-");
    return buf;
}

/* Writes a method's output (RGBA32F KTX2) as <save>/<map>_<size>_<configuration>.ktx2. */
static void save_output(const char *dir, const char *label, const method_cfg *mc, const ss_cubemap *out)
{
    char name[200], path[1500], json[2048];
    snprintf(name, sizeof name, "%s", mc->name);
    for (char *p = name; *p; p++)
        if (*p == ' ' || *p == '/' || *p == ':')
            *p = '_';
    snprintf(path, sizeof path, "%s/%s_%d_%s.ktx2", dir, label, out->size, name);
    ss_save_options so;
    ss_save_options_default(&so);
    so.format = SS_FILE_KTX2;
    so.pixel = SS_PIXEL_RGBA32F;
    ss_kv kv = {"splitsum.levels", json};
    if (ss_levels_json(&mc->opt, out->levels, json, sizeof json) > 0) {
        so.kv = &kv;
        so.kv_count = 1;
    }
    ss_error err;
    if (ss_save_cubemap(path, out, &so, &err) != SS_OK)
        fprintf(stderr, "bench_prefilter: note: %s not saved: %s\n", path, err.message);
}

static void run_method(const char *label, const ss_cubemap *src, method_cfg *mc, const ss_cubemap *ref,
                       const char *save_dir, int print_levels, summary *sum)
{
    ss_error err;
    ss_cubemap out;
    double level_ms[SS_MAX_LEVELS], total;
    memset(sum, 0, sizeof *sum);
    sum->max_seam = sum->max_edge = NAN;
    sum->seam_level = sum->seam_face = -1;
    ss_status st = timed_run(src, &mc->opt, 0, &out, level_ms, &total, &err);
    if (st != SS_OK) {
        if (print_levels)
            printf("| %s | %s | unavailable: %s (%s) | | | | | | | | | |\n", label, mc->name, err.message,
                   ss_status_name(st));
        return;
    }
    ss_level_metrics m[SS_MAX_LEVELS];
    if (out.levels != ref->levels || out.size != ref->size ||
        (st = ss_compare_cubemaps(&out, ref, m, &err)) != SS_OK) {
        if (print_levels)
            printf("| %s | %s | metrics failed: %s | | | | | | | | | |\n", label, mc->name,
                   st != SS_OK ? err.message : "output and reference differ in shape");
        ss_cubemap_free(&out);
        return;
    }
    sum->ok = 1;
    sum->total_ms = total;
    if (save_dir && save_dir[0])
        save_output(save_dir, label, mc, &out);
    double acc = 0.0;
    int n = 0;
    for (int k = 0; k < out.levels; k++) {
        double r = ss_level_roughness(mc->opt.mapping, k, out.levels);
        char seam[64], px[32], nx[32], edge[32], ms[32];
        if (print_levels)
            printf("| %s | %s | %d | %d | %.3f | %s | %.3e | %s | %s | %s | %s | %.4f | %.4f |\n", label, mc->name, k,
                   m[k].width, r, num_cell("%.1f", level_ms[k], ms, sizeof ms), m[k].rel_l1,
                   seam_cell(&m[k].seam, seam, sizeof seam),
                   num_cell("%.2f", m[k].seam.face_score[SS_FACE_PX], px, sizeof px),
                   num_cell("%.2f", m[k].seam.face_score[SS_FACE_NX], nx, sizeof nx),
                   num_cell("%.2f", m[k].edge.score, edge, sizeof edge), m[k].energy, m[k].energy_ref);
        if (r > 0.0) {
            acc += m[k].rel_l1;
            n++;
        }
        if (r > 0.0 && isfinite(m[k].seam.score) && !(sum->max_seam >= m[k].seam.score)) {
            sum->max_seam = m[k].seam.score;
            sum->seam_level = k;
            sum->seam_face = m[k].seam.face;
        }
        if (r > 0.0 && isfinite(m[k].edge.score) && !(sum->max_edge >= m[k].edge.score))
            sum->max_edge = m[k].edge.score;
    }
    sum->mean_rel_l1 = n ? acc / n : NAN;
    ss_cubemap_free(&out);
}

static void summary_row(const char *label, int size, const char *name, const summary *s)
{
    if (!s->ok) {
        printf("| %s | %d | %s | unavailable | | | |\n", label, size, name);
        return;
    }
    printf("| %s | %d | %s | %.1f | %.3e | ", label, size, name, s->total_ms, s->mean_rel_l1);
    if (isfinite(s->max_seam))
        printf("%.2f (L%d %s) | ", s->max_seam, s->seam_level, ss_face_name(s->seam_face));
    else
        printf("- | ");
    char edge[32];
    printf("%s |\n", num_cell("%.2f", s->max_edge, edge, sizeof edge));
}

/* ---- options ---- */

static void usage(void)
{
    fprintf(stderr, "usage: bench_prefilter [--data DIR] [--maps a.hdr,...|skyfantasy] [--sizes 128,256]\n"
                    "  [--source N] [--methods default,brdf,env,mis,hdrp] [--sweep seq:decor,...]\n"
                    "  [--samples 16,64,256] [--sweep-method brdf] [--no-sweep] [--no-levels]\n"
                    "  [--threads 2] [--cache DIR] [--save DIR]\n");
}

static int parse_args(int argc, char **argv, bench_cfg *c)
{
    static char maps_buf[4096], sizes_buf[256], methods_buf[1024], sweep_buf[2048], samples_buf[256];
    memset(c, 0, sizeof *c);
    default_data(c->data, sizeof c->data);
    snprintf(c->cache, sizeof c->cache, "bench-cache");
    int have_maps = 0;
    c->sizes[0] = 128;
    c->nsizes = 1;
    c->source = 0;
    static const char *const dm[] = {"default", "brdf", "env", "mis", "hdrp"};
    for (size_t i = 0; i < sizeof dm / sizeof dm[0]; i++)
        c->methods[c->nmethods++] = dm[i];
    static const char *const ds[] = {"sobol:owen", "hammersley:none", "fibonacci:none", "fibonacci:rotation",
                                     "hammersley:cranley-patterson", "sobol:frame-free"};
    for (size_t i = 0; i < sizeof ds / sizeof ds[0]; i++)
        c->sweep[c->nsweep++] = ds[i];
    c->samples[0] = 16, c->samples[1] = 64, c->samples[2] = 256;
    c->nsamples = 3;
    c->sweep_method = "brdf";
    c->threads = 2;
    c->per_level = 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
#define TAKE(buf)                                                                                              \
    do {                                                                                                       \
        if (!v) {                                                                                              \
            fprintf(stderr, "bench_prefilter: %s needs a value\n", a);                                        \
            return 0;                                                                                          \
        }                                                                                                      \
        snprintf(buf, sizeof buf, "%s", v);                                                                    \
        i++;                                                                                                   \
    } while (0)
        if (strcmp(a, "--data") == 0) {
            TAKE(c->data);
        } else if (strcmp(a, "--cache") == 0) {
            TAKE(c->cache);
        } else if (strcmp(a, "--save") == 0) {
            TAKE(c->save);
        } else if (strcmp(a, "--maps") == 0) {
            TAKE(maps_buf);
            c->nmaps = split(maps_buf, c->maps, MAX_LIST);
            have_maps = 1;
        } else if (strcmp(a, "--methods") == 0) {
            TAKE(methods_buf);
            c->nmethods = split(methods_buf, c->methods, MAX_LIST);
        } else if (strcmp(a, "--sweep") == 0) {
            TAKE(sweep_buf);
            c->nsweep = split(sweep_buf, c->sweep, MAX_LIST);
        } else if (strcmp(a, "--sizes") == 0) {
            TAKE(sizes_buf);
            if ((c->nsizes = split_ints(sizes_buf, c->sizes, MAX_LIST)) < 0)
                return 0;
        } else if (strcmp(a, "--samples") == 0) {
            TAKE(samples_buf);
            if ((c->nsamples = split_ints(samples_buf, c->samples, MAX_LIST)) < 0)
                return 0;
        } else if (strcmp(a, "--sweep-method") == 0 && v) {
            c->sweep_method = v;
            i++;
        } else if (strcmp(a, "--source") == 0 && v) {
            c->source = atoi(v);
            i++;
        } else if (strcmp(a, "--threads") == 0 && v) {
            c->threads = atoi(v);
            i++;
        } else if (strcmp(a, "--no-sweep") == 0) {
            c->nsweep = 0;
        } else if (strcmp(a, "--no-levels") == 0) {
            c->per_level = 0;
        } else {
            usage();
            return 0;
        }
#undef TAKE
    }
    if (!have_maps)
        c->nmaps = default_maps(c->data, c->maps, MAX_LIST);
    if (c->source < 0 || c->source > 8192) {
        fprintf(stderr, "bench_prefilter: --source must be a face size in 1..8192 (0: the map's own, at most 256)\n");
        return 0;
    }
    return 1;
}

/* ---- main ---- */

int main(int argc, char **argv)
{
    bench_cfg cfg;
    if (!parse_args(argc, argv, &cfg))
        return 2;
    if (mkdir(cfg.cache, 0777) != 0 && errno != EEXIST)
        fprintf(stderr, "bench_prefilter: note: cannot create cache folder %s: %s\n", cfg.cache, strerror(errno));
    if (cfg.save[0] && mkdir(cfg.save, 0777) != 0 && errno != EEXIST)
        fprintf(stderr, "bench_prefilter: note: cannot create %s: %s\n", cfg.save, strerror(errno));

    printf("# bench_prefilter\n\nthreads %d, source face size %d (0: the map's own, at most %d), data %s\n\n",
           cfg.threads, cfg.source, DEFAULT_MAX_SOURCE, cfg.data);
    printf("rel_l1 and seam against ss_reference of the same lobe, mapping, weight and level count; "
           "seam on levels >= %d wide; edge = face-edge continuity of the output; times are wall clock "
           "(level 0 includes building the source pyramid).\n\n",
           SS_SEAM_MIN_WIDTH);

    /* the summary and sweep tables are printed after the per-level tables */
    typedef struct row {
        char label[128];
        int size;
        char name[160];
        summary s;
    } row;
    size_t cap = (size_t)cfg.nmaps * cfg.nsizes * ((size_t)cfg.nmethods + (size_t)cfg.nsweep * cfg.nsamples) + 1;
    row *rows = calloc(cap, sizeof *rows);
    if (!rows) {
        fprintf(stderr, "bench_prefilter: out of memory\n");
        return 1;
    }
    size_t nrows = 0, first_sweep_row = 0;

    for (int pass = 0; pass < 2; pass++) { /* 0: methods, 1: sweep */
        if (pass == 1) {
            first_sweep_row = nrows;
            if (cfg.nsweep == 0 || cfg.nsamples == 0)
                break;
        }
        for (int mi = 0; mi < cfg.nmaps; mi++) {
            char label[128];
            map_label(cfg.maps[mi], label, sizeof label);
            ss_error err;
            ss_cubemap src;
            if (load_map(&cfg, cfg.maps[mi], &src, &err) != SS_OK) {
                printf("%s: cannot load: %s\n\n", label, err.message);
                continue;
            }
            for (int si = 0; si < cfg.nsizes; si++) {
                int size = cfg.sizes[si];
                if (size > src.size) {
                    printf("%s: output size %d is larger than the source face %d, skipped\n\n", label, size,
                           src.size);
                    continue;
                }
                int nconf = pass == 0 ? cfg.nmethods : cfg.nsweep * cfg.nsamples;
                ss_cubemap ref;
                int have_ref = 0;
                char ref_key[160] = "";
                if (cfg.per_level)
                    printf("## %s, output %d, source %d: %s\n\n| map | method | level | width | r | ms | rel_l1 | "
                           "seam (face) | seam +X | seam -X | edge | energy | energy_ref |\n"
                           "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
                           label, size, src.size, pass == 0 ? "methods" : "sweep");
                for (int ci = 0; ci < nconf; ci++) {
                    method_cfg mc;
                    int ok = pass == 0 ? method_from_name(cfg.methods[ci], size, cfg.threads, &mc, &err)
                                       : sweep_from_name(cfg.sweep[ci / cfg.nsamples], cfg.sweep_method,
                                                         cfg.samples[ci % cfg.nsamples], size, cfg.threads, &mc,
                                                         &err);
                    if (!ok) {
                        printf("| %s | %s | invalid: %s | | | | | | | | | |\n", label,
                               pass == 0 ? cfg.methods[ci] : cfg.sweep[ci / cfg.nsamples], err.message);
                        continue;
                    }
                    char key[160];
                    snprintf(key, sizeof key, "%d %d %d %d", mc.opt.lobe, mc.opt.mapping, mc.opt.weight,
                             ss_prefilter_level_count(&mc.opt, size));
                    if (!have_ref || strcmp(key, ref_key) != 0) {
                        if (have_ref)
                            ss_cubemap_free(&ref);
                        have_ref = 0;
                        double ms;
                        int cached;
                        if (get_reference(&cfg, label, &src, &mc.opt, &ref, &ms, &cached, &err) != SS_OK) {
                            printf("| %s | %s | reference unavailable: %s | | | | | | | | | |\n", label, mc.name,
                                   err.message);
                            continue;
                        }
                        have_ref = 1;
                        snprintf(ref_key, sizeof ref_key, "%s", key);
                        if (cfg.per_level)
                            printf("| %s | reference (%s, %s) | all | %d | | %s | | | | | | | |\n", label,
                                   ss_mapping_name(mc.opt.mapping), ss_weight_name(mc.opt.weight), size,
                                   cached ? "cached" : "");
                        if (!cached)
                            fprintf(stderr, "bench_prefilter: %s %d reference (%s/%s): %.1f s\n", label, size,
                                    ss_mapping_name(mc.opt.mapping), ss_weight_name(mc.opt.weight), ms / 1e3);
                    }
                    row *r = &rows[nrows < cap ? nrows : cap - 1];
                    snprintf(r->label, sizeof r->label, "%s", label);
                    r->size = size;
                    snprintf(r->name, sizeof r->name, "%s", mc.name);
                    run_method(label, &src, &mc, &ref, cfg.save, cfg.per_level, &r->s);
                    if (nrows + 1 < cap)
                        nrows++;
                    fflush(stdout);
                }
                if (have_ref)
                    ss_cubemap_free(&ref);
                if (cfg.per_level)
                    printf("\n");
            }
            ss_cubemap_free(&src);
        }
    }

    printf("## Summary: total time; mean rel_l1, max seam and max edge over the levels with r > 0\n\n"
           "| map | size | method | total ms | mean rel_l1 | max seam (level face) | max edge |\n"
           "|---|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < first_sweep_row; i++)
        summary_row(rows[i].label, rows[i].size, rows[i].name, &rows[i].s);
    if (nrows > first_sweep_row) {
        printf("\n## Error vs samples (%s method; method sequence/decorrelation samples)\n\n"
               "| map | size | configuration | total ms | mean rel_l1 | max seam (level face) | max edge |\n"
               "|---|---|---|---|---|---|---|\n",
               cfg.sweep_method);
        for (size_t i = first_sweep_row; i < nrows; i++)
            summary_row(rows[i].label, rows[i].size, rows[i].name, &rows[i].s);
    }
    free(rows);
    return 0;
}
