/* splitsum bake: the complete engine-ready set (GGX and Charlie LD, Lambert irradiance cube, SH
 * irradiance, DFG table, previews) into one folder, with a manifest naming every file. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "args.h"
#include "bake_targets.h"
#include "commands.h"
#include "device.h"
#include "splitsum/fastfilter.h"
#include "splitsum/lookup.h"
#include "signals.h"
#include "splitsum/io.h"
#include "splitsum/lut.h"
#include "splitsum/prefilter.h"
#include "splitsum/sh.h"

/* The generic set's phases; each engine target adds one. */
#define BAKE_PHASES 8

static void bake_usage(FILE *out)
{
    fprintf(out,
            "usage: splitsum bake [IN ...] -o DIR [options]\n"
            "  IN                  environment (default: the built-in procedural sky); several\n"
            "                      probes go to DIR/<name>/ each (name: the file's, less its\n"
            "                      extension), sharing the fast method's tables; the first that\n"
            "                      fails stops the run (the ones before it stay complete)\n"
            "  -o DIR              output folder (created if missing)\n"
            "  --size N            GGX cube face size (default: 256 for the built-in sky, else the\n"
            "                      source face size, for an equirect of width W the power of two\n"
            "                      nearest W/4, capped at 256; an equirect is integrated on a cube\n"
            "                      at its own detail, about W/2)\n"
            "  --charlie-size N    Charlie cube face size (default min(size, 128), the fast method's\n"
            "                      default range: its tables take ~640 MB at 128, docs/fast.md)\n"
            "  --lambert-size N    Lambert irradiance cube face size (default min(size, 32))\n"
            "  --lut-size N        DFG table size (default 128)\n"
            "  --lut-texel T       endpoints (default: texel i holds i / (N - 1), sampled at\n"
            "                      (0.5 + x (N - 1)) / N, exact at r = 1) | centres ((i + 0.5) / N)\n"
            "  --rotate DEG        equirect rotation about +Y\n"
            "  --threads T         worker threads (default: all CPUs)\n"
            "  --no-cache          build the fast method's tables, not read from the cache\n"
            "                      (see 'splitsum prefilter --help')\n"
            "  --device D          cpu (default) | vulkan: the GGX cube's device (docs/gpu.md)\n"
            "  --target LIST       generic (default) | filament | babylon | khronos, a comma list or\n"
            "                      repeated; engine sets go to DIR/<target>/ (docs/engines.md)\n"
            "  --quiet             no progress output\n"
            "Writes ggx.ktx2 charlie.ktx2 lambert.ktx2 sh.json dfg.ktx2 dfg.exr lookup.ktx2 lookup2.ktx2 lookup4.ktx2 lookup.h\n"
            "lookup_lb.ktx2 lookup_lb2.ktx2 lookup_lb4.ktx2 low_band.ktx2 low_band.json ggx_high.ktx2 charlie_high.ktx2\n"
            "lambert_high.ktx2 lookup_lb_lambert.ktx2 "
            "preview_ggx.png preview_source.png manifest.json.\n");
}

#define MAX_PROBES 256

/* The options of a call, shared by every probe it bakes. */
typedef struct bake_args {
    int size, charlie_size, lambert_size, lut_size, lut_endpoints, threads, quiet, no_cache, device;
    double rotate;
    unsigned targets;
} bake_args;

/* The fitted lookup's tables, 1, 2 and 4 taps: file names indexed by log2(taps). */
static const char *const lookup_files[3] = {"lookup.ktx2", "lookup2.ktx2", "lookup4.ktx2"};
/* The same tables fitted for the low-band correction. */
static const char *const lookup_lb_files[3] = {"lookup_lb.ktx2", "lookup_lb2.ktx2", "lookup_lb4.ktx2"};

/* ---- progress: a redrawn bar on a terminal, one line per phase otherwise ---- */

typedef struct progress {
    int quiet, tty, phase, phases;
    const char *name;
    struct timespec t0;
} progress;

static double elapsed(const progress *p)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)(t.tv_sec - p->t0.tv_sec) + 1e-9 * (double)(t.tv_nsec - p->t0.tv_nsec);
}

static void progress_draw(progress *p, double fraction)
{
    if (p->quiet || !p->tty)
        return;
    double total = ((double)p->phase + (fraction < 0 ? 0 : fraction > 1 ? 1 : fraction)) / p->phases;
    char bar[31];
    int fill = (int)(total * 30.0 + 0.5);
    for (int i = 0; i < 30; i++)
        bar[i] = i < fill ? '#' : '.';
    bar[30] = '\0';
    fprintf(stderr, "\r[%s] %3.0f%% %-28s %6.1f s", bar, 100.0 * total, p->name, elapsed(p));
    fflush(stderr);
}

static void progress_phase(progress *p, int phase, const char *name)
{
    p->phase = phase;
    p->name = name;
    if (p->quiet)
        return;
    if (p->tty)
        progress_draw(p, 0.0);
    else
        fprintf(stderr, "bake: [%d/%d] %s (%.1f s)\n", phase + 1, p->phases, name, elapsed(p));
}

static void progress_cb(void *user, double fraction)
{
    progress_draw(user, fraction);
}

/* An engine target's phase, numbered after those of the sets before it. */
static void progress_target(void *user, const char *name)
{
    progress *p = user;
    progress_phase(p, p->phase + 1, name);
}

static void progress_end(progress *p)
{
    if (p->quiet)
        return;
    if (p->tty) {
        p->phase = p->phases;
        p->name = "done";
        progress_draw(p, 0.0);
        fputc('\n', stderr);
    } else
        fprintf(stderr, "bake: done in %.1f s\n", elapsed(p));
}

/* ---- helpers ---- */

static int join(char *out, size_t n, const char *dir, const char *name)
{
    int w = snprintf(out, n, "%s/%s", dir, name);
    return w > 0 && (size_t)w < n;
}

/* JSON string contents: escapes quotes, backslashes and control characters. */
static void json_str(FILE *fp, const char *s)
{
    fputc('"', fp);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(fp, "\\%c", c);
        else if (c < 32)
            fprintf(fp, "\\u%04x", c);
        else
            fputc(c, fp);
    }
    fputc('"', fp);
}

typedef struct cube_entry {
    const char *file, *lobe;
    char levels_json[2048];
    char device[300]; /* where it was filtered (cli_prefilter_on) */
    int size, levels;
} cube_entry;

/* A cube as KTX2 with its levels' roughness under splitsum.levels; signals wait until the
 * temporary + rename completes. */
static ss_status save_levels_cube(const char *path, const ss_cubemap *cm, const char *levels_json, ss_error *err)
{
    ss_save_options so;
    ss_save_options_default(&so);
    ss_kv kv = {"splitsum.levels", levels_json};
    so.format = SS_FILE_KTX2;
    so.kv = &kv;
    so.kv_count = 1;
    cli_signals_block();
    ss_status st = ss_save_cubemap(path, cm, &so, err);
    cli_signals_unblock();
    return st;
}

static ss_status bake_cube(const ss_cubemap *src, const ss_prefilter_options *o, int device, const char *dir,
                           cube_entry *ce, ss_cubemap *keep, ss_error *err)
{
    ss_cubemap out;
    ss_status st = cli_prefilter_on(device, src, o, &out, ce->device, sizeof ce->device, err);
    if (st != SS_OK)
        return st;
    ce->lobe = ss_lobe_name(o->lobe);
    ce->size = out.size;
    ce->levels = out.levels;
    if (ss_levels_json(o, out.levels, ce->levels_json, sizeof ce->levels_json) < 0) {
        ss_cubemap_free(&out);
        return ss_error_set(err, SS_ERR_LIMIT, "bake: level metadata does not fit");
    }
    char path[4096];
    if (!join(path, sizeof path, dir, ce->file)) {
        ss_cubemap_free(&out);
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: output path too long", dir);
    }
    st = save_levels_cube(path, &out, ce->levels_json, err);
    if (st == SS_OK && keep)
        *keep = out;
    else
        ss_cubemap_free(&out);
    return st;
}

/* A table as an RGBA32F KTX2 with its description under `key`. */
static ss_status save_table(const char *path, const ss_image *im, const char *key, const char *json, ss_error *err)
{
    ss_save_options so;
    ss_save_options_default(&so);
    ss_kv kv = {key, json};
    so.format = SS_FILE_KTX2;
    so.pixel = SS_PIXEL_RGBA32F;
    so.kv = &kv;
    so.kv_count = 1;
    return ss_save_image(path, im, &so, err);
}

/* One high-pass cube of a baked cube, as DIR/NAME with the same levels: cube 0 (GGX) and 1
 * (Charlie) through ss_low_band_high_pass, cube 2 (Lambert) through ss_low_band_high_pass_lambert;
 * ce is its cube_entry. */
static ss_status write_high_pass(const char *dir, const char *name, const ss_cubemap *cm, int cube,
                                 const ss_prefilter_options *po, const cube_entry *ce, const ss_low_band *lb, ss_error *err)
{
    char path[4096];
    ss_cubemap hp = {0};
    ss_status st = ss_cubemap_copy(&hp, cm, err);
    if (st == SS_OK)
        st = cube == 2 ? ss_low_band_high_pass_lambert(&hp, lb, err)
                       : ss_low_band_high_pass(&hp, cube ? SS_LOOKUP_CHARLIE : SS_LOOKUP_GGX, po->mapping,
                                               po->weight == SS_WEIGHT_HDRP, lb, err);
    if (st == SS_OK && !join(path, sizeof path, dir, name))
        st = ss_error_set(err, SS_ERR_INVALID_ARG, "%s: output path too long", dir);
    if (st == SS_OK)
        st = save_levels_cube(path, &hp, ce->levels_json, err);
    ss_cubemap_free(&hp);
    return st;
}

/* lookup_lb_lambert.ktx2: the fitted low-band lookup's blend weights of lambert_high.ktx2. */
static ss_status write_lambert_weights(const char *dir, ss_error *err)
{
    char path[4096], json[512];
    if (!join(path, sizeof path, dir, "lookup_lb_lambert.ktx2"))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: output path too long", dir);
    ss_image im = {0};
    ss_status st = ss_lookup_lambert_weight_image(&im, err);
    snprintf(json, sizeof json,
             "{\"size\": %d, \"x\": \"n.v\", \"y\": \"perceptual roughness\", \"endpoints\": true, "
             "\"channels\": [\"beta_ggx_1tap\", \"beta_ggx_2tap\", \"beta_ggx_4tap\", \"beta_charlie_1tap\"], "
             "\"use\": \"high-pass taps of the lookup_lb tables: (1 - beta) taps + beta lambert_high(n)\"}",
             SS_LOOKUP_TABLE_SIZE);
    if (st == SS_OK)
        st = save_table(path, &im, "splitsum.lookup", json, err);
    ss_image_free(&im);
    return st;
}

/* low_band.ktx2 (the moment table), low_band.json (the L2 radiance as the shader's quadratic
 * form and its raw SH), the high-pass cubes ggx_high.ktx2, charlie_high.ktx2 and
 * lambert_high.ktx2, and lookup_lb_lambert.ktx2. */
static ss_status write_low_band(const char *dir, const ss_sh *radiance, const ss_prefilter_options *po,
                                const cube_entry *cubes, const ss_cubemap *ggx, const ss_cubemap *charlie,
                                const ss_cubemap *lambert, ss_charlie_visibility vis, int threads, ss_error *err)
{
    char path[4096];
    ss_image im = {0};
    ss_status st = ss_image_alloc(&im, SS_LOOKUP_MOMENT_COLS, 4 * SS_LOOKUP_MOMENT_ROWS, 4, err);
    if (st == SS_OK)
        st = ss_lookup_moments_compute(vis, threads, NULL, im.data, err);
    if (st == SS_OK) {
        char json[512];
        snprintf(json, sizeof json,
                 "{\"size\": [%d, %d], \"x\": \"acos(n.v) / (pi / 2)\", \"y\": \"perceptual roughness\", "
                 "\"endpoints\": true, \"blocks\": [[\"m_n\", \"m_t\", \"s_nn\", \"s_tt\"], \"ggx (F = 1)\", "
                 "\"ggx schlick part\", \"charlie\", [\"s_nt_ggx\", \"s_nt_schlick\", \"s_nt_charlie\", \"0\"]]}",
                 SS_LOOKUP_MOMENT_COLS, 4 * SS_LOOKUP_MOMENT_ROWS);
        if (!join(path, sizeof path, dir, "low_band.ktx2"))
            st = ss_error_set(err, SS_ERR_INVALID_ARG, "%s: output path too long", dir);
        else
            st = save_table(path, &im, "splitsum.low_band", json, err);
    }
    ss_image_free(&im);
    if (st != SS_OK)
        return st;
    char tmp[4200];
    if (!join(path, sizeof path, dir, "low_band.json") || snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: output path too long", dir);
    FILE *fp = fopen(tmp, "w");
    if (!fp)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot create: %s", tmp, strerror(errno));
    ss_low_band lb;
    ss_low_band_from_sh(radiance, &lb);
    fprintf(fp, "{\n  \"content\": \"the low-band correction (docs/shading.md): L2(l) = a + b.l + l^T C l of the "
                "source's raw SH bands 0..2, per RGB channel\",\n  \"a\": [%.9g, %.9g, %.9g],\n  \"b\": [",
            lb.a[0], lb.a[1], lb.a[2]);
    for (int k = 0; k < 3; k++)
        fprintf(fp, "%s[%.9g, %.9g, %.9g]", k ? ", " : "", lb.b[k][0], lb.b[k][1], lb.b[k][2]);
    fprintf(fp, "],\n  \"c\": [");
    for (int k = 0; k < 6; k++)
        fprintf(fp, "%s[%.9g, %.9g, %.9g]", k ? ", " : "", lb.cm[k][0], lb.cm[k][1], lb.cm[k][2]);
    fprintf(fp, "],\n  \"c_order\": \"xx, yy, zz, xy, yz, xz\",\n  \"sh_radiance\": [");
    for (int i = 0; i < 9; i++)
        fprintf(fp, "%s[%.9g, %.9g, %.9g]", i ? ", " : "", radiance->c[i][0], radiance->c[i][1], radiance->c[i][2]);
    fprintf(fp, "]\n}\n");
    int bad = ferror(fp);
    if (fclose(fp) != 0)
        bad = 1;
    if (bad || rename(tmp, path) != 0) {
        remove(tmp);
        return ss_error_set(err, SS_ERR_IO, "%s: write failed", path);
    }
    st = write_high_pass(dir, "ggx_high.ktx2", ggx, 0, po, &cubes[0], &lb, err);
    if (st == SS_OK)
        st = write_high_pass(dir, "charlie_high.ktx2", charlie, 1, po, &cubes[1], &lb, err);
    if (st == SS_OK)
        st = write_high_pass(dir, "lambert_high.ktx2", lambert, 2, po, &cubes[2], &lb, err);
    if (st == SS_OK)
        st = write_lambert_weights(dir, err);
    return st;
}

static ss_status write_manifest(const char *dir, const char *input, int src_size, const cube_entry *cubes, int ncubes,
                                const ss_lut_options *lo, const ss_sh_meta *shm, int bands, ss_error *err)
{
    char path[4096], tmp[4200];
    if (!join(path, sizeof path, dir, "manifest.json") || snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: output path too long", dir);
    FILE *fp = fopen(tmp, "w");
    if (!fp)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot create: %s", tmp, strerror(errno));
    char lut_json[1024];
    ss_lut_json(lo, lut_json, sizeof lut_json);
    fprintf(fp, "{\n  \"generator\": \"splitsum %s\",\n  \"source\": {\"input\": ", SPLITSUM_VERSION);
    json_str(fp, input);
    fprintf(fp, ", \"face_size\": %d},\n", src_size);
    fprintf(fp, "  \"conventions\": {\"face_order\": \"+X,-X,+Y,-Y,+Z,-Z\", \"orientation\": \"rd\", "
                "\"up\": \"+Y\", \"radiance\": \"linear, scene-referred\", "
                "\"ld\": \"LD(n) = Int L(l) W(n,l) dl / Int W(n,l) dl with n = v (Karis 2013)\"},\n");
    fprintf(fp, "  \"files\": [\n");
    for (int i = 0; i < ncubes; i++)
        fprintf(fp,
                "    {\"file\": \"%s\", \"kind\": \"cubemap\", \"format\": \"ktx2\", \"pixel\": \"rgba16f\", "
                "\"size\": %d, \"levels\": %d, \"lobe\": \"%s\", \"face_order\": \"+X,-X,+Y,-Y,+Z,-Z\", "
                "\"orientation\": \"rd\", \"splitsum.levels\": %s},\n",
                cubes[i].file, cubes[i].size, cubes[i].levels, cubes[i].lobe, cubes[i].levels_json);
    fprintf(fp,
            "    {\"file\": \"sh.json\", \"kind\": \"sh\", \"format\": \"json\", \"bands\": %d, "
            "\"order\": \"index l(l+1)+m, m = -l..l\", \"normalisation\": \"real orthonormal SH, no "
            "Condon-Shortley phase, cubemap frame, z polar\", \"quantity\": \"%s\", \"window\": \"%s\", "
            "\"cutoff\": %.6g},\n",
            bands, shm->irradiance ? "irradiance (Lambert diffuse = albedo E / pi)" : "radiance",
            ss_sh_window_name(shm->window), shm->cutoff);
    fprintf(fp, "    {\"file\": \"dfg.ktx2\", \"kind\": \"lut\", \"format\": \"ktx2\", \"pixel\": \"rgba16f\", "
                "\"splitsum.lut\": %s},\n",
            lut_json);
    fprintf(fp, "    {\"file\": \"dfg.exr\", \"kind\": \"lut\", \"format\": \"exr\", \"pixel\": \"half\", "
                "\"row0\": \"top row of the image = first row of dfg.ktx2\", \"splitsum.lut\": %s},\n",
            lut_json);
    for (int taps = 1, f = 0; taps <= 4; taps *= 2, f++) {
        char lookup_json[1024];
        if (ss_lookup_json(taps, lookup_json, sizeof lookup_json) < 0)
            lookup_json[0] = '\0';
        fprintf(fp, "    {\"file\": \"%s\", \"kind\": \"lookup\", \"format\": \"ktx2\", \"pixel\": \"rgba32f\", "
                    "\"content\": \"the fitted LD lookup, %d tap%s (docs/shading.md)\", \"splitsum.lookup\": %s},\n",
                lookup_files[f], taps, taps == 1 ? "" : "s", lookup_json[0] ? lookup_json : "null");
        fprintf(fp, "    {\"file\": \"%s\", \"kind\": \"lookup\", \"format\": \"ktx2\", \"pixel\": \"rgba32f\", "
                    "\"content\": \"the fitted LD lookup, %d tap%s, fitted for the low-band correction\", \"splitsum.lookup\": %s},\n",
                lookup_lb_files[f], taps, taps == 1 ? "" : "s", lookup_json[0] ? lookup_json : "null");
    }
    fprintf(fp, "    {\"file\": \"lookup.h\", \"kind\": \"lookup\", \"format\": \"c\", "
                "\"content\": \"the three tables as C arrays\"},\n");
    fprintf(fp, "    {\"file\": \"low_band.ktx2\", \"kind\": \"lookup\", \"format\": \"ktx2\", \"pixel\": \"rgba32f\", "
                "\"content\": \"the lobes' moments of the low-band correction (docs/shading.md)\"},\n");
    fprintf(fp, "    {\"file\": \"low_band.json\", \"kind\": \"lookup\", \"format\": \"json\", "
                "\"content\": \"the low-band correction's L2 radiance (a, b, C)\"},\n");
    fprintf(fp, "    {\"file\": \"ggx_high.ktx2\", \"kind\": \"cubemap\", \"format\": \"ktx2\", \"pixel\": \"rgba16f\", "
                "\"content\": \"ggx.ktx2 minus the L2 part of its convolution: the low-band correction's taps read it\"},\n");
    fprintf(fp, "    {\"file\": \"charlie_high.ktx2\", \"kind\": \"cubemap\", \"format\": \"ktx2\", \"pixel\": \"rgba16f\", "
                "\"content\": \"charlie.ktx2 minus the L2 part of its convolution\"},\n");
    fprintf(fp, "    {\"file\": \"lambert_high.ktx2\", \"kind\": \"cubemap\", \"format\": \"ktx2\", \"pixel\": \"rgba16f\", "
                "\"content\": \"lambert.ktx2 minus its L2 part: the fitted low-band lookup blends it in at high roughness\"},\n");
    fprintf(fp, "    {\"file\": \"lookup_lb_lambert.ktx2\", \"kind\": \"lookup\", \"format\": \"ktx2\", \"pixel\": \"rgba32f\", "
                "\"content\": \"the fitted low-band lookup's Lambert blend weights (docs/shading.md)\"},\n");
    fprintf(fp, "    {\"file\": \"preview_ggx.png\", \"kind\": \"preview\", \"format\": \"png\", "
                "\"content\": \"ggx.ktx2, all levels side by side, ACES-tonemapped sRGB\"},\n");
    fprintf(fp, "    {\"file\": \"preview_source.png\", \"kind\": \"preview\", \"format\": \"png\", "
                "\"content\": \"the source, horizontal cross, ACES-tonemapped sRGB\"}\n  ]\n}\n");
    int bad = ferror(fp);
    if (fflush(fp) != 0 || fsync(fileno(fp)) != 0)
        bad = 1;
    if (fclose(fp) != 0)
        bad = 1;
    if (bad || rename(tmp, path) != 0) {
        remove(tmp);
        return ss_error_set(err, SS_ERR_IO, "%s: write failed", path);
    }
    return SS_OK;
}

/* One probe into `dir`. ctx: the fast method's contexts of GGX, Charlie and Lambert, kept across
 * the probes of one call (a context is rebuilt only when a probe needs other tables). */
static int bake_one(const bake_args *a, const char *in, const char *dir, ss_fast_filter *ctx[3])
{
    int size = a->size, charlie_size = a->charlie_size, lambert_size = a->lambert_size, lut_size = a->lut_size,
        threads = a->threads, quiet = a->quiet, device = a->device;
    unsigned targets = a->targets;
    const int gen = (targets & BAKE_TARGET_BIT(SS_ENGINE_GENERIC)) != 0;
    progress pg = {.quiet = quiet, .tty = isatty(2), .phases = (gen ? BAKE_PHASES : 1) + bake_target_phases(targets)};
    clock_gettime(CLOCK_MONOTONIC, &pg.t0);
    ss_error err;
    ss_error_clear(&err);
    ss_status st = SS_OK;
    char path[4096];
    ss_cubemap src = {0}, ggx = {0}, charlie = {0}, lambert = {0}, small = {0};
    cube_entry cubes[3] = {{.file = "ggx.ktx2"}, {.file = "charlie.ktx2"}, {.file = "lambert.ktx2"}};
    ss_image lut = {0};
    ss_lut_options lo;
    ss_sh sh, sh_radiance;
    ss_sh_meta shm = {.irradiance = 1, .window = SS_SH_WINDOW_AUTO};

    /* 1. source */
    progress_phase(&pg, 0, in ? "load" : "built-in sky");
    if (in) {
        ss_load_options lopt;
        ss_load_options_default(&lopt);
        cli_apply_limits(&lopt.limits);
        lopt.rotate_deg = a->rotate;
        lopt.face_size = SS_FACE_SIZE_DETAIL; /* an equirect is integrated at its own detail (W/2) */
        ss_load_report rep;
        st = ss_load_environment(in, &lopt, &src, &rep, &err);
        if (st == SS_OK && size <= 0) {
            /* the output as before: an equirect's W/4, a cube's own, capped at 256 */
            size = rep.layout == SS_LAYOUT_EQUIRECT ? ss_equirect_face_size(rep.source_width, 0) : src.size;
            size = size < 256 ? size : 256;
        }
    } else {
        if (size <= 0)
            size = 256;
        st = ss_builtin_sky(size, &src, &err);
    }
    if (st == SS_OK && size > src.size) {
        cli_error("bake: --size %d is larger than the source face size %d", size, src.size);
        ss_cubemap_free(&src);
        return CLI_USAGE;
    }
    if (charlie_size <= 0)
        charlie_size = size < 128 ? size : 128; /* on the fast method (prefilter.c's fast_applies) */
    if (lambert_size <= 0)
        lambert_size = size < 32 ? size : 32;
    if (st == SS_OK && (charlie_size > size || lambert_size > size)) {
        cli_error("bake: --charlie-size and --lambert-size must not exceed --size %d", size);
        ss_cubemap_free(&src);
        return CLI_USAGE;
    }

    const unsigned pow2_targets = BAKE_TARGET_BIT(SS_ENGINE_FILAMENT) | BAKE_TARGET_BIT(SS_ENGINE_BABYLON);
    if (st == SS_OK && (targets & pow2_targets) && (size & (size - 1)) != 0) {
        cli_error("bake: --target filament and babylon need a power-of-two --size (got %d)", size);
        ss_cubemap_free(&src);
        return CLI_USAGE;
    }
    /* The output folder only once the input is known to be good: a bad input leaves nothing. */
    if (st == SS_OK && ss_make_dirs(dir) != 0) {
        cli_error("%s: cannot create the output folder: %s", dir, strerror(errno));
        ss_cubemap_free(&src);
        return CLI_FAIL;
    }

    /* 2. GGX: the source at the output size (a pyramid level when the source is larger) */
    ss_prefilter_options po;
    ss_prefilter_options_default(&po);
    po.threads = threads;
    po.cancel = cli_cancel_flag();
    po.progress = progress_cb;
    po.progress_user = &pg;
    char cache[4096];
    po.cache_dir = a->no_cache ? NULL : cli_cache_dir(cache, sizeof cache);
    po.warning = cli_warning;
    if (gen && st == SS_OK) {
        progress_phase(&pg, 1, device == CLI_DEVICE_VULKAN ? "ggx (vulkan)" : "ggx");
        po.size = size;
        po.fast_context = &ctx[0];
        st = bake_cube(&src, &po, device, dir, &cubes[0], &ggx, &err);
        if (st == SS_OK && !quiet && device == CLI_DEVICE_VULKAN)
            fprintf(stderr, "bake: ggx filtered on %s\n", cubes[0].device);
    }
    /* 3. Charlie: from the pyramid level at its own output size */
    if (gen && st == SS_OK) {
        progress_phase(&pg, 2, "charlie");
        st = ss_cubemap_from_level(&src, charlie_size, &small, &err);
        if (st == SS_OK) {
            po.lobe = SS_LOBE_CHARLIE;
            po.fast_context = &ctx[1];
            po.size = charlie_size < small.size ? charlie_size : small.size;
            st = bake_cube(&small, &po, CLI_DEVICE_CPU, dir, &cubes[1], &charlie, &err);
            ss_cubemap_free(&small);
        }
    }
    /* 4. Lambert: one irradiance level from the pyramid level at twice its size */
    if (gen && st == SS_OK) {
        progress_phase(&pg, 3, "lambert");
        st = ss_cubemap_from_level(&src, 2 * lambert_size, &small, &err);
        if (st == SS_OK) {
            po.lobe = SS_LOBE_LAMBERT;
            po.fast_context = &ctx[2];
            po.size = lambert_size < small.size ? lambert_size : small.size;
            po.levels = 1;
            st = bake_cube(&small, &po, CLI_DEVICE_CPU, dir, &cubes[2], &lambert, &err);
            ss_cubemap_free(&small);
        }
    }
    /* 5. SH irradiance (L2, auto window) from the full source. Steps 5-8 do not poll the flag;
     * a signal stops the bake between them, and the manifest is written only at the end. */
    if (st == SS_OK && cli_interrupted())
        st = ss_error_set(&err, SS_ERR_INTERRUPTED, "%s: interrupted", dir);
    if (st == SS_OK) {
        if (gen)
            progress_phase(&pg, 4, "sh");
        st = ss_sh_project(&src, 0, 3, threads, NULL, &sh, &err);
        if (st == SS_OK) {
            sh_radiance = sh;
            ss_sh_to_irradiance(&sh);
            shm.cutoff = ss_sh_auto_window(&sh);
            shm.source = in ? in : "built-in sky";
            /* the engine targets take the coefficients; sh.json belongs to the generic set */
            if (gen && !join(path, sizeof path, dir, "sh.json"))
                st = ss_error_set(&err, SS_ERR_INVALID_ARG, "%s: output path too long", dir);
            else if (gen)
                st = ss_sh_save(path, &sh, &shm, SS_SH_JSON, &err);
        }
    }
    /* 6. DFG: multiscatter (B, A + B) + Charlie, RGBA16F, as KTX2 and EXR; texels at the end
     * points by default, as the fitted lookup tables: with texel centres the bilinear fetch
     * clamps r = 1 to r = 1 - 1 / (2 N), which lit rough metal 0.9 % too bright at N = 128 */
    ss_lut_options_default(&lo);
    lo.size = lut_size;
    lo.endpoints = a->lut_endpoints;
    lo.layout = SS_LUT_MULTISCATTER;
    lo.channels = SS_LUT_GGX | SS_LUT_CHARLIE;
    lo.threads = threads;
    if (st == SS_OK && cli_interrupted())
        st = ss_error_set(&err, SS_ERR_INTERRUPTED, "%s: interrupted", dir);
    if (gen && st == SS_OK) {
        progress_phase(&pg, 5, "dfg");
        st = ss_lut_compute(&lo, &lut, &err);
        char json[1024];
        if (st == SS_OK && ss_lut_json(&lo, json, sizeof json) < 0)
            st = ss_error_set(&err, SS_ERR_LIMIT, "bake: table metadata does not fit");
        ss_save_options so;
        ss_save_options_default(&so);
        ss_kv kv = {"splitsum.lut", json};
        so.pixel = SS_PIXEL_RGBA16F;
        so.kv = &kv;
        so.kv_count = 1;
        so.format = SS_FILE_KTX2;
        if (st == SS_OK && join(path, sizeof path, dir, "dfg.ktx2"))
            st = ss_save_image(path, &lut, &so, &err);
        so.format = SS_FILE_EXR;
        if (st == SS_OK && join(path, sizeof path, dir, "dfg.exr"))
            st = ss_save_image(path, &lut, &so, &err);
        ss_image_free(&lut);
    }
    /* 6b. the fitted lookup tables (1, 2 and 4 taps; plain and for the low-band correction), as
     * textures and as a C header */
    for (int k = 0; gen && st == SS_OK && k < 6; k++) {
        int taps = 1 << (k % 3), f = k % 3, lb = k >= 3;
        ss_image lk = {0};
        char json[1024];
        st = (lb ? ss_lookup_table_image_low_band : ss_lookup_table_image)(taps, &lk, &err);
        if (st == SS_OK && ss_lookup_json(taps, json, sizeof json) < 0)
            st = ss_error_set(&err, SS_ERR_LIMIT, "bake: lookup metadata does not fit");
        if (st == SS_OK && join(path, sizeof path, dir, (lb ? lookup_lb_files : lookup_files)[f]))
            st = save_table(path, &lk, "splitsum.lookup", json, &err);
        ss_image_free(&lk);
    }
    if (gen && st == SS_OK && join(path, sizeof path, dir, "lookup.h"))
        st = ss_lookup_write_header(path, "splitsum_lookup", &err);
    /* 6c. the low-band correction: the moment table and the source's L2 radiance */
    if (gen && st == SS_OK)
        st = write_low_band(dir, &sh_radiance, &po, cubes, &ggx, &charlie, &lambert, lo.charlie_visibility, threads, &err);
    /* 7. previews */
    if (gen && st == SS_OK) {
        progress_phase(&pg, 6, "previews");
        ss_preview_options pv;
        ss_preview_options_default(&pv);
        pv.level = -1;
        if (join(path, sizeof path, dir, "preview_ggx.png"))
            st = ss_save_preview(path, &ggx, &pv, &err);
        pv.level = 0;
        if (st == SS_OK && join(path, sizeof path, dir, "preview_source.png"))
            st = ss_save_preview(path, &src, &pv, &err);
    }
    /* 7b. the engine targets, from the same source and SH */
    if (st == SS_OK && (targets & ~BAKE_TARGET_BIT(SS_ENGINE_GENERIC))) {
        bake_target_ctx tc = {.src = &src, .sh = &sh, .size = size, .charlie_size = charlie_size,
                              .lambert_size = lambert_size, .lut_size = lut_size, .threads = threads,
                              .phase = progress_target, .phase_user = &pg};
        ss_prefilter_options_default(&tc.po);
        tc.po.threads = threads;
        tc.po.cancel = po.cancel;
        tc.po.progress = progress_cb;
        tc.po.progress_user = &pg;
        if (gen)
            pg.phase = 6;
        st = bake_targets(&tc, targets, dir, &err);
    }
    /* 8. manifest, with signals held so it is never half-written */
    cli_signals_block();
    if (st == SS_OK && cli_interrupted())
        st = ss_error_set(&err, SS_ERR_INTERRUPTED, "%s: interrupted", dir);
    if (gen && st == SS_OK) {
        progress_phase(&pg, pg.phases - 1, "manifest");
        st = write_manifest(dir, in ? in : "built-in sky", src.size, cubes, 3, &lo, &shm, 3, &err);
    }
    cli_signals_unblock();
    ss_cubemap_free(&ggx);
    ss_cubemap_free(&charlie);
    ss_cubemap_free(&lambert);
    ss_cubemap_free(&src);
    if (st != SS_OK) {
        if (!quiet && pg.tty)
            fputc('\n', stderr);
        return cli_fail_or_interrupted(&err);
    }
    if (cli_interrupted())
        return cli_exit_interrupted();
    progress_end(&pg);
    return CLI_OK;
}

int cmd_bake(int argc, char **argv)
{
    const char *dir = NULL, *v, *ins[MAX_PROBES];
    int nin = 0;
    bake_args a = {.lut_size = 128, .lut_endpoints = 1, .device = CLI_DEVICE_CPU};
    for (int i = 1; i < argc; i++) {
        int r;
        if (cli_is_help(argv[i])) {
            bake_usage(stdout);
            return CLI_OK;
        }
        if ((r = cli_opt(argc, argv, &i, "-o", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            dir = v;
        } else if ((r = cli_opt(argc, argv, &i, "--size", &v)) != 0) {
            if (r < 0 || !cli_int("--size", v, 1, 4096, &a.size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--charlie-size", &v)) != 0) {
            if (r < 0 || !cli_int("--charlie-size", v, 1, 4096, &a.charlie_size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--lambert-size", &v)) != 0) {
            if (r < 0 || !cli_int("--lambert-size", v, 1, 4096, &a.lambert_size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--lut-size", &v)) != 0) {
            if (r < 0 || !cli_int("--lut-size", v, 1, 4096, &a.lut_size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--lut-texel", &v)) != 0) {
            if (r < 0 || !cli_texel("--lut-texel", v, &a.lut_endpoints))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--threads", &v)) != 0) {
            if (r < 0 || !cli_int("--threads", v, 0, 1024, &a.threads))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--rotate", &v)) != 0) {
            if (r < 0 || !cli_float("--rotate", v, -36000.0, 36000.0, &a.rotate))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--device", &v)) != 0) {
            if (r < 0 || (a.device = cli_parse_device("--device", v)) < 0)
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--target", &v)) != 0) {
            if (r < 0 || !bake_parse_targets(v, &a.targets))
                return CLI_USAGE;
        } else if (cli_flag(argv, i, "--quiet")) {
            a.quiet = 1;
        } else if (cli_flag(argv, i, "--no-cache")) {
            a.no_cache = 1;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            cli_error("bake: unknown option '%s'", argv[i]);
            bake_usage(stderr);
            return CLI_USAGE;
        } else if (nin < MAX_PROBES) {
            ins[nin++] = argv[i];
        } else {
            cli_error("bake: more than %d inputs", MAX_PROBES);
            return CLI_USAGE;
        }
    }
    if (!dir) {
        cli_error("bake: -o DIR is required");
        bake_usage(stderr);
        return CLI_USAGE;
    }
    if (!a.targets)
        a.targets = BAKE_TARGET_BIT(SS_ENGINE_GENERIC);
    /* Several probes: DIR/<input's name less its extension>/ each, every name checked first;
     * one probe (or the built-in sky): DIR itself. */
    char (*sub)[4096] = nin > 1 ? malloc((size_t)nin * sizeof *sub) : NULL;
    if (nin > 1 && !sub) {
        cli_error("bake: out of memory");
        return CLI_FAIL;
    }
    for (int k = 0; k < nin && sub; k++) {
        int bad = !cli_output_for(dir, ins[k], NULL, sub[k], sizeof sub[k]);
        if (bad)
            cli_error("bake: %s: the output path in %s is too long", ins[k], dir);
        for (int j = 0; j < k && !bad; j++)
            if ((bad = !strcmp(sub[j], sub[k])) != 0)
                cli_error("bake: %s and %s would both be baked into %s", ins[j], ins[k], sub[k]);
        if (bad) {
            free(sub);
            return CLI_USAGE;
        }
    }
    /* From here a SIGINT / SIGTERM cancels (the filters poll it; a load in progress finishes
     * first) instead of killing: installed once for every probe, so that a signal between two
     * probes is not cleared by the next one's set-up. */
    cli_signals_install();
    ss_fast_filter *ctx[3] = {NULL, NULL, NULL};
    int rc = CLI_OK;
    for (int k = 0; k < (nin ? nin : 1) && rc == CLI_OK; k++) {
        if (cli_interrupted()) { /* between two probes: the next is not started */
            rc = cli_exit_interrupted();
            break;
        }
        if (sub && !a.quiet)
            fprintf(stderr, "bake: %s -> %s\n", ins[k], sub[k]);
        rc = bake_one(&a, nin ? ins[k] : NULL, sub ? sub[k] : dir, ctx);
    }
    for (int k = 0; k < 3; k++)
        ss_fast_filter_destroy(ctx[k]);
    free(sub);
    return rc;
}
