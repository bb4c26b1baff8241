/* splitsum reference: the exact prefiltered radiance (every source texel, exact solid angles,
 * sub-texel quadrature near narrow lobes), written unquantised for comparisons. */
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "args.h"
#include "commands.h"
#include "signals.h"
#include "splitsum/io.h"
#include "splitsum/prefilter.h"

static void reference_usage(FILE *out)
{
    fprintf(out,
            "usage: splitsum reference IN -o REF.ktx2 [options]\n"
            "\n"
            "The exact LD integral of IN (ss_reference): every source texel with its exact solid\n"
            "angle, the GGX tail untruncated, sub-texel quadrature where the lobe is narrow. Slow\n"
            "(about 15-20 s at 128 from a 256 source on 2 cores); the ground truth for `compare`.\n"
            "\n"
            "options:\n"
            "  -o, --output PATH   output cubemap (.ktx2 by default; .dds, .exr, .hdr also)\n"
            "  --size N            output face size (default: a cube's own; an equirect of width W:\n"
            "                      the power of two nearest W/4)\n"
            "  --face-size N       face size the input is resampled to (default: its own detail,\n"
            "                      an equirect of width W the smallest power of two >= W/pi: W/2)\n"
            "  --lobe L            ggx (default) | charlie | lambert\n"
            "  --mapping M         linear (default) | hdrp | filament | ue4\n"
            "  --levels K          number of levels (default: down to 1x1; hdrp: 7)\n"
            "  --weight W          karis (default, D n.l) | hdrp (D V n.l)\n"
            "  --threads T         worker threads (default: all CPUs)\n"
            "  --layout L          auto (default) | equirect | faces | hcross | vcross | cube\n"
            "  --rotate DEG        turn an equirect about +Y (counter-clockwise seen from above)\n"
            "  --pixel P           rgba32f (default: a reference is not quantised) | rgba16f\n"
            "  --quiet             no progress lines\n");
}

static int parse_layout(const char *v, ss_layout *out)
{
    static const struct { const char *name; ss_layout l; } t[] = {
        {"auto", SS_LAYOUT_AUTO},     {"equirect", SS_LAYOUT_EQUIRECT}, {"faces", SS_LAYOUT_FACES},
        {"hcross", SS_LAYOUT_HCROSS}, {"vcross", SS_LAYOUT_VCROSS},     {"cube", SS_LAYOUT_CUBE}};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        if (strcmp(v, t[i].name) == 0) {
            *out = t[i].l;
            return 1;
        }
    cli_error("--layout: '%s' is not one of auto, equirect, faces, hcross, vcross, cube", v);
    return 0;
}

typedef struct progress_state {
    int levels;
    struct timespec start;
} progress_state;

static void progress_line(void *user, double fraction)
{
    progress_state *p = user;
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    double t = (double)(now.tv_sec - p->start.tv_sec) + 1e-9 * (double)(now.tv_nsec - p->start.tv_nsec);
    int k = (int)(fraction * p->levels + 0.5);
    fprintf(stderr, "reference: level %d/%d done, %.1f s\n", k, p->levels, t);
}

int cmd_reference(int argc, char **argv)
{
    const char *in = NULL, *out = NULL, *v = NULL;
    int quiet = 0, r;
    ss_load_options lo;
    ss_load_options_default(&lo);
    lo.face_size = SS_FACE_SIZE_DETAIL; /* an equirect is integrated at its own detail */
    cli_apply_limits(&lo.limits);
    ss_save_options so;
    ss_save_options_default(&so);
    so.pixel = SS_PIXEL_RGBA32F;
    ss_prefilter_options opt;
    ss_prefilter_options_default(&opt);
    opt.method = SS_METHOD_REFERENCE;
    for (int i = 1; i < argc; i++) {
        if (cli_is_help(argv[i])) {
            reference_usage(stdout);
            return CLI_OK;
        }
        if ((r = cli_opt(argc, argv, &i, "-o", &v)) != 0 || (r = cli_opt(argc, argv, &i, "--output", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            out = v;
        } else if ((r = cli_opt(argc, argv, &i, "--size", &v)) != 0) {
            if (r < 0 || !cli_int("--size", v, 1, SS_DEFAULT_MAX_FACE_SIZE, &opt.size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--face-size", &v)) != 0) {
            if (r < 0 || !cli_int("--face-size", v, 1, SS_DEFAULT_MAX_FACE_SIZE, &lo.face_size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--lobe", &v)) != 0) {
            int x = r < 0 ? -1 : ss_parse_lobe(v);
            if (x < 0) {
                if (r > 0)
                    cli_error("--lobe: '%s' is not one of ggx, charlie, lambert", v);
                return CLI_USAGE;
            }
            opt.lobe = (ss_lobe)x;
        } else if ((r = cli_opt(argc, argv, &i, "--mapping", &v)) != 0) {
            int x = r < 0 ? -1 : ss_parse_mapping(v);
            if (x < 0) {
                if (r > 0)
                    cli_error("--mapping: '%s' is not one of linear, hdrp, filament, ue4", v);
                return CLI_USAGE;
            }
            opt.mapping = (ss_mapping)x;
        } else if ((r = cli_opt(argc, argv, &i, "--weight", &v)) != 0) {
            int x = r < 0 ? -1 : ss_parse_weight(v);
            if (x < 0) {
                if (r > 0)
                    cli_error("--weight: '%s' is not one of karis, hdrp", v);
                return CLI_USAGE;
            }
            opt.weight = (ss_weight)x;
        } else if ((r = cli_opt(argc, argv, &i, "--levels", &v)) != 0) {
            if (r < 0 || !cli_int("--levels", v, 1, SS_MAX_LEVELS, &opt.levels))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--threads", &v)) != 0) {
            if (r < 0 || !cli_int("--threads", v, 1, 256, &opt.threads))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--layout", &v)) != 0) {
            if (r < 0 || !parse_layout(v, &lo.layout))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--rotate", &v)) != 0) {
            if (r < 0 || !cli_float("--rotate", v, -36000.0, 36000.0, &lo.rotate_deg))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--pixel", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            if (strcmp(v, "rgba32f") == 0)
                so.pixel = SS_PIXEL_RGBA32F;
            else if (strcmp(v, "rgba16f") == 0)
                so.pixel = SS_PIXEL_RGBA16F;
            else {
                cli_error("--pixel: '%s' is not one of rgba32f, rgba16f", v);
                return CLI_USAGE;
            }
        } else if (cli_flag(argv, i, "--quiet")) {
            quiet = 1;
        } else if (!cli_positional("reference", argv[i], &in, reference_usage)) {
            return CLI_USAGE;
        }
    }
    if (!in || !out) {
        cli_error("reference: needs an input and -o OUT");
        reference_usage(stderr);
        return CLI_USAGE;
    }
    ss_file_format fmt = ss_format_from_path(out);
    if (fmt == SS_FILE_AUTO || fmt == SS_FILE_PNG) {
        cli_error("reference: '%s' is not a .ktx2, .dds, .exr or .hdr path", out);
        return CLI_USAGE;
    }

    ss_error err;
    ss_error_clear(&err);
    ss_cubemap src, ref;
    ss_load_report rep;
    memset(&rep, 0, sizeof rep);
    /* From here a SIGINT / SIGTERM cancels (polled by ss_reference) instead of killing. */
    cli_signals_install();
    opt.cancel = cli_cancel_flag();
    if (ss_load_environment(in, &lo, &src, &rep, &err) != SS_OK)
        return cli_fail(&err);
    long long bad = rep.negative + rep.nan + rep.inf;
    if (bad > 0 && !quiet)
        cli_error("warning: %s: %lld negative / NaN / Inf channels set to 0", in, bad);
    if (opt.size > src.size) {
        cli_error("reference: --size %d is larger than the source face size %d", opt.size, src.size);
        ss_cubemap_free(&src);
        return CLI_USAGE;
    }
    if (opt.size <= 0 && rep.layout == SS_LAYOUT_EQUIRECT)
        opt.size = ss_equirect_face_size(rep.source_width, 0);
    int size = opt.size > 0 ? opt.size : src.size;
    progress_state ps = {ss_prefilter_level_count(&opt, size), {0, 0}};
    clock_gettime(CLOCK_MONOTONIC, &ps.start);
    if (!quiet) {
        opt.progress = progress_line;
        opt.progress_user = &ps;
        fprintf(stderr, "reference: %s, %d levels of %d from a %d source, lobe %s, mapping %s, weight %s\n", in,
                ps.levels, size, src.size, ss_lobe_name(opt.lobe), ss_mapping_name(opt.mapping),
                ss_weight_name(opt.weight));
    }
    ss_status st = ss_reference(&src, &opt, &ref, &err);
    ss_cubemap_free(&src);
    if (st != SS_OK)
        return cli_fail_or_interrupted(&err);

    char json[2048];
    if (ss_levels_json(&opt, ref.levels, json, sizeof json) < 0) {
        ss_cubemap_free(&ref);
        cli_error("reference: level metadata does not fit");
        return CLI_FAIL;
    }
    ss_kv kv[1] = {{"splitsum.levels", json}};
    so.kv = kv;
    so.kv_count = 1;
    so.format = fmt;
    /* Signals wait while the temporary is written and renamed: never a partial file. */
    cli_signals_block();
    st = cli_interrupted() ? ss_error_set(&err, SS_ERR_INTERRUPTED, "%s: interrupted", out)
                           : ss_save_cubemap(out, &ref, &so, &err);
    cli_signals_unblock();
    ss_cubemap_free(&ref);
    if (st != SS_OK)
        return cli_fail_or_interrupted(&err);
    if (cli_interrupted())
        return cli_exit_interrupted();
    if (!quiet)
        fprintf(stderr, "reference: wrote %s\n", out);
    return CLI_OK;
}
