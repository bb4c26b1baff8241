/* splitsum prefilter: load an environment, prefilter it for a lobe, write the mip chain. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "args.h"
#include "commands.h"
#include "device.h"
#include "signals.h"
#include "splitsum/fastfilter.h"
#include "splitsum/io.h"
#include "splitsum/prefilter.h"

static void usage(FILE *out)
{
    fputs("usage: splitsum prefilter IN -o OUT [options]\n"
          "       splitsum prefilter IN1 IN2 ... -o DIR/ [options]\n"
          "  IN                  .hdr/.exr equirect or cross, a {face} pattern, a KTX2/DDS cube\n"
          "                      (several: each to DIR/NAME.EXT, NAME its file name less the\n"
          "                      extension, EXT the --format's, ktx2 by default; one set-up)\n"
          "  -o, --output OUT    .ktx2 (default), .dds, .exr or .hdr (one file per level and face)\n"
          "  --preset NAME       default | hdrp (applied first, whatever its position)\n"
          "  --size N            output face size (default: a cube's own; an equirect of width W:\n"
          "                      the power of two nearest W/4). The source is always integrated\n"
          "                      at its own detail (an equirect on a cube of about W/2)\n"
          "  --lobe L            ggx | charlie | lambert\n"
          "  --mapping M         linear | hdrp | filament | ue4 (roughness per level)\n"
          "  --levels K          number of levels (default: down to 1x1; hdrp: 7)\n"
          "  --weight W          karis (D n.l) | hdrp (D V n.l)\n"
          "  --method M          default | convolve | brdf | env | mis | reference | fast\n"
          "                      (default: fast for GGX and Lambert outputs <= 512 and\n"
          "                      Charlie up to 128 from 128, else convolve)\n"
          "                      (fast: precomputed sparse weights, GGX (karis, hdrp), Charlie, Lambert,\n"
          "                      ~0.1-0.2 % rel_l1;\n"
          "                      a source that is not the output face x 2^k is resampled up\n"
          "                      to the next one by exact area; see docs/fast.md)\n"
          "  --samples N|auto    samples per texel for brdf/env/mis (auto: per level)\n"
          "  --target-error E    brdf/env/mis: per level, the samples for an expected noise\n"
          "                      rel_l1 <= E (two pilot runs measure it; overrides --samples)\n"
          "  --sequence S        sobol | hammersley | fibonacci\n"
          "  --decorrelation D   owen | none | cranley-patterson | xor | rotation | blue-noise |\n"
          "                      frame-free | r2\n"
          "  --frame F           duff | pixar-signed | none (frame-free)\n"
          "  --lod-bias B        filtered importance sampling lod bias\n"
          "  --threads T         worker threads (default: all CPUs)\n"
          "  --format F          ktx2 | dds | exr | hdr (default: from OUT's extension)\n"
          "  --pixel P           rgba16f | rgba32f | b10g11r11 | e5b9g9r9\n"
          "  --layout L          auto | equirect | faces | hcross | vcross | cube\n"
          "  --rotate DEG        rotate an equirect input about +Y\n"
          "  --device D          cpu (default) | vulkan (the fast method as Vulkan compute, GGX karis;\n"
          "                      docs/gpu.md)\n"
          "  --no-cache          build the fast method's tables instead of reading them from\n"
          "                      the cache folder ($SPLITSUM_CACHE_DIR, else\n"
          "                      $XDG_CACHE_HOME/splitsum or ~/.cache/splitsum; docs/fast.md)\n"
          "  --quiet             print nothing on success\n"
          "Options apply in order, after the preset.\n",
          out);
}

static int parse_choice(const char *opt, const char *value, const char *const *names, int n)
{
    for (int i = 0; i < n; i++)
        if (strcmp(value, names[i]) == 0)
            return i;
    cli_error("%s: unknown value '%s'", opt, value);
    return -1;
}

#define CHOICE(opt, value, names) parse_choice(opt, value, names, (int)(sizeof names / sizeof names[0]))

static int parse_named(const char *opt, const char *value, int (*parse)(const char *))
{
    int v = parse(value);
    if (v < 0)
        cli_error("%s: unknown value '%s'", opt, value);
    return v;
}

#define MAX_INPUTS 4096

static double seconds_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* DIR/NAME.EXT for input `in`, EXT the output format's. */
static int output_in(const char *dir, const char *in, const ss_save_options *so, char *buf, size_t n)
{
    static const char *const ext[] = {"ktx2", "ktx2", "dds", "exr", "hdr"};
    int f = so->format >= SS_FILE_AUTO && so->format <= SS_FILE_HDR ? (int)so->format : 0;
    return cli_output_for(dir, in, ext[f], buf, n);
}

/* One input to one output file. */
static int prefilter_one(const char *in, const char *out, const ss_prefilter_options *opt, const ss_load_options *lo,
                         ss_save_options *so, int device, int quiet)
{
    ss_prefilter_options o = *opt, *po = &o;
    ss_error err;
    ss_error_clear(&err);
    double t0 = seconds_now();
    ss_cubemap src, res;
    ss_load_report rep;
    if (ss_load_environment(in, lo, &src, &rep, &err) != SS_OK)
        return cli_fail(&err);
    double t1 = seconds_now();
    int src_size = src.size;
    /* An equirect's cube is at its detail (W/2); the output keeps the usual size (W/4). */
    if (po->size <= 0 && rep.layout == SS_LAYOUT_EQUIRECT)
        po->size = ss_equirect_face_size(rep.source_width, 0);
    char devname[300];
    ss_status st = cli_prefilter_on(device, &src, po, &res, devname, sizeof devname, &err);
    ss_cubemap_free(&src);
    if (st != SS_OK)
        return cli_fail_or_interrupted(&err);
    double t2 = seconds_now();

    char json[4096];
    if (ss_levels_json(po, res.levels, json, sizeof json) < 0) {
        ss_cubemap_free(&res);
        cli_error("prefilter: level metadata does not fit");
        return CLI_FAIL;
    }
    ss_kv kv = {"splitsum.levels", json};
    so->kv = &kv;
    so->kv_count = 1;
    /* Signals wait while the temporary is written and renamed: never a partial file. */
    cli_signals_block();
    st = cli_interrupted() ? ss_error_set(&err, SS_ERR_INTERRUPTED, "%s: interrupted", out)
                           : ss_save_cubemap(out, &res, so, &err);
    cli_signals_unblock();
    so->kv = NULL;
    so->kv_count = 0;
    if (st != SS_OK || cli_interrupted()) {
        ss_cubemap_free(&res);
        return st != SS_OK ? cli_fail_or_interrupted(&err) : cli_exit_interrupted();
    }
    if (!quiet)
        printf("prefilter: %s -> %s: %d levels of %d (source face %d, %s), %s lobe, %s method; "
               "load %.2f s, filter %.2f s (%s)\n",
               in, out, res.levels, res.size, src_size, rep.format, ss_lobe_name(po->lobe),
               ss_method_name(device == CLI_DEVICE_VULKAN ? SS_METHOD_FAST : po->method), t1 - t0, t2 - t1, devname);
    ss_cubemap_free(&res);
    return CLI_OK;
}

int cmd_prefilter(int argc, char **argv)
{
    static const char *const frames[] = {"duff", "pixar-signed", "none"};
    static const char *const formats[] = {"auto", "ktx2", "dds", "exr", "hdr"};
    static const ss_file_format format_values[] = {SS_FILE_AUTO, SS_FILE_KTX2, SS_FILE_DDS, SS_FILE_EXR, SS_FILE_HDR};
    static const char *const pixels[] = {"rgba16f", "rgba32f", "b10g11r11", "e5b9g9r9"};
    static const ss_pixel_format pixel_values[] = {SS_PIXEL_RGBA16F, SS_PIXEL_RGBA32F, SS_PIXEL_B10G11R11,
                                                   SS_PIXEL_E5B9G9R9};
    static const char *const layouts[] = {"auto", "equirect", "faces", "hcross", "vcross", "cube"};
    static const ss_layout layout_values[] = {SS_LAYOUT_AUTO, SS_LAYOUT_EQUIRECT, SS_LAYOUT_FACES,
                                              SS_LAYOUT_HCROSS, SS_LAYOUT_VCROSS, SS_LAYOUT_CUBE};

    ss_prefilter_options po;
    ss_prefilter_options_default(&po);
    ss_load_options lo;
    ss_load_options_default(&lo);
    lo.level0_only = 1; /* every filter reads the source's level 0 and builds what it needs itself */
    cli_apply_limits(&lo.limits);
    ss_save_options so;
    ss_save_options_default(&so);
    const char *ins[MAX_INPUTS], *out = NULL, *value = NULL;
    int nin = 0, quiet = 0, no_cache = 0, r, device = CLI_DEVICE_CPU;
    ss_error err;
    ss_error_clear(&err);

    /* The preset first, wherever it appears, so that later options refine it. */
    for (int i = 1; i < argc; i++) {
        if (cli_is_help(argv[i])) {
            usage(stdout);
            return CLI_OK;
        }
        if ((r = cli_opt(argc, argv, &i, "--preset", &value)) < 0)
            return CLI_USAGE;
        if (r > 0 && ss_prefilter_preset(&po, value, &err) != SS_OK)
            return cli_fail(&err);
    }

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if ((r = cli_opt(argc, argv, &i, "--preset", &value)) != 0) {
            if (r < 0)
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "-o", &value)) != 0 ||
                   (r = cli_opt(argc, argv, &i, "--output", &value)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            out = value;
        } else if ((r = cli_opt(argc, argv, &i, "--size", &value)) != 0) {
            if (r < 0 || !cli_int("--size", value, 1, 32768, &po.size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--lobe", &value)) != 0) {
            int v = r < 0 ? -1 : parse_named("--lobe", value, ss_parse_lobe);
            if (v < 0)
                return CLI_USAGE;
            po.lobe = (ss_lobe)v;
        } else if ((r = cli_opt(argc, argv, &i, "--mapping", &value)) != 0) {
            int v = r < 0 ? -1 : parse_named("--mapping", value, ss_parse_mapping);
            if (v < 0)
                return CLI_USAGE;
            po.mapping = (ss_mapping)v;
        } else if ((r = cli_opt(argc, argv, &i, "--levels", &value)) != 0) {
            if (r < 0 || !cli_int("--levels", value, 1, SS_MAX_LEVELS, &po.levels))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--weight", &value)) != 0) {
            int v = r < 0 ? -1 : parse_named("--weight", value, ss_parse_weight);
            if (v < 0)
                return CLI_USAGE;
            po.weight = (ss_weight)v;
        } else if ((r = cli_opt(argc, argv, &i, "--method", &value)) != 0) {
            int v = r < 0 ? -1 : parse_named("--method", value, ss_parse_method);
            if (v < 0)
                return CLI_USAGE;
            po.method = (ss_method)v;
        } else if ((r = cli_opt(argc, argv, &i, "--target-error", &value)) != 0) {
            if (r < 0 || !cli_float("--target-error", value, 1e-6, 1.0, &po.target_error))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--samples", &value)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            /* an explicit count replaces any per-level counts (e.g. the hdrp preset's) */
            memset(po.level_samples, 0, sizeof po.level_samples);
            if (strcmp(value, "auto") == 0)
                po.samples = 0;
            else if (!cli_int("--samples", value, 1, 1 << 20, &po.samples))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--sequence", &value)) != 0) {
            int v = r < 0 ? -1 : parse_named("--sequence", value, ss_parse_sequence);
            if (v < 0)
                return CLI_USAGE;
            po.sequence = (ss_sequence)v;
        } else if ((r = cli_opt(argc, argv, &i, "--decorrelation", &value)) != 0) {
            int v = r < 0 ? -1 : parse_named("--decorrelation", value, ss_parse_decorrelation);
            if (v < 0)
                return CLI_USAGE;
            po.decorrelation = (ss_decorrelation)v;
        } else if ((r = cli_opt(argc, argv, &i, "--frame", &value)) != 0) {
            int v = r < 0 ? -1 : CHOICE("--frame", value, frames);
            if (v < 0)
                return CLI_USAGE;
            po.frame = (ss_frame)v;
        } else if ((r = cli_opt(argc, argv, &i, "--lod-bias", &value)) != 0) {
            if (r < 0 || !cli_float("--lod-bias", value, -16.0, 16.0, &po.lod_bias))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--threads", &value)) != 0) {
            if (r < 0 || !cli_int("--threads", value, 0, 1024, &po.threads))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--format", &value)) != 0) {
            int v = r < 0 ? -1 : CHOICE("--format", value, formats);
            if (v < 0)
                return CLI_USAGE;
            so.format = format_values[v];
        } else if ((r = cli_opt(argc, argv, &i, "--pixel", &value)) != 0) {
            int v = r < 0 ? -1 : CHOICE("--pixel", value, pixels);
            if (v < 0)
                return CLI_USAGE;
            so.pixel = pixel_values[v];
        } else if ((r = cli_opt(argc, argv, &i, "--layout", &value)) != 0) {
            int v = r < 0 ? -1 : CHOICE("--layout", value, layouts);
            if (v < 0)
                return CLI_USAGE;
            lo.layout = layout_values[v];
        } else if ((r = cli_opt(argc, argv, &i, "--rotate", &value)) != 0) {
            if (r < 0 || !cli_float("--rotate", value, -3600.0, 3600.0, &lo.rotate_deg))
                return CLI_USAGE;
        } else if (cli_flag(argv, i, "--quiet")) {
            quiet = 1;
        } else if (cli_flag(argv, i, "--no-cache")) {
            no_cache = 1;
        } else if ((r = cli_opt(argc, argv, &i, "--device", &value)) != 0) {
            if (r < 0 || (device = cli_parse_device("--device", value)) < 0)
                return CLI_USAGE;
        } else if (a[0] == '-' && a[1] != '\0') {
            cli_error("prefilter: unknown option '%s' (see 'splitsum prefilter --help')", a);
            return CLI_USAGE;
        } else if (nin < MAX_INPUTS) {
            ins[nin++] = a;
        } else {
            cli_error("prefilter: more than %d inputs", MAX_INPUTS);
            return CLI_USAGE;
        }
    }
    if (po.target_error > 0 && po.method != SS_METHOD_BRDF && po.method != SS_METHOD_ENV && po.method != SS_METHOD_MIS) {
        cli_error("prefilter: --target-error applies to the sampling methods (--method brdf, env or mis)");
        return CLI_USAGE;
    }
    if (!nin || !out) {
        cli_error("prefilter: %s", !nin ? "no input given" : "no output given (-o OUT)");
        usage(stderr);
        return CLI_USAGE;
    }
    size_t olen = strlen(out);
    struct stat sb;
    int to_dir = nin > 1 || (olen && out[olen - 1] == '/') || (stat(out, &sb) == 0 && S_ISDIR(sb.st_mode));
    if (to_dir && ss_make_dirs(out) != 0) {
        cli_error("prefilter: %s: cannot use as the output folder of %d inputs", out, nin);
        return CLI_FAIL;
    }

    /* An equirect is integrated at its own detail for GGX, whose narrow lobes see it; Charlie's
     * and Lambert's wide lobes keep the W/4 cube (their cost grows with the source: Charlie's
     * fast tables past 128 x 128 x 128, docs/fast.md). */
    if (po.lobe == SS_LOBE_GGX)
        lo.face_size = SS_FACE_SIZE_DETAIL;
    char cache[4096];
    po.cache_dir = no_cache ? NULL : cli_cache_dir(cache, sizeof cache);
    po.warning = cli_warning;
    /* One fast-method context for every input of the same size (ss_prefilter_options). */
    ss_fast_filter *ctx = NULL;
    po.fast_context = &ctx;
    /* From here a SIGINT / SIGTERM cancels (polled by ss_prefilter) instead of killing. */
    cli_signals_install();
    po.cancel = cli_cancel_flag();
    int rc = CLI_OK;
    for (int k = 0; k < nin && rc == CLI_OK; k++) {
        char path[4096];
        const char *dst = out;
        if (to_dir) {
            if (!output_in(out, ins[k], &so, path, sizeof path)) {
                cli_error("prefilter: %s: the output path in %s is too long", ins[k], out);
                rc = CLI_FAIL;
                break;
            }
            dst = path;
        }
        rc = prefilter_one(ins[k], dst, &po, &lo, &so, device, quiet);
    }
    ss_fast_filter_destroy(ctx);
    return rc;
}
