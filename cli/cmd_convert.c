/* splitsum convert: any readable environment to any cubemap output, full mip chain. */
#include <stdio.h>
#include <string.h>

#include "args.h"
#include "commands.h"
#include "splitsum/io.h"

static void convert_usage(FILE *out)
{
    fprintf(out,
            "usage: splitsum convert IN -o OUT [options]\n"
            "  -o, --output OUT    output file (.ktx2 .dds: one file; .exr .hdr: one file per level and\n"
            "                      face, OUT_L<k>_<px|nx|py|ny|pz|nz>.<ext>; .png: a tonemapped preview)\n"
            "  --size N            output face size (default: a cube keeps its size, an equirect of\n"
            "                      width W becomes the power of two nearest W/4). Without it a KTX2 /\n"
            "                      DDS input keeps its stored levels and splitsum.levels; with it,\n"
            "                      or from one stored level, the full mip chain is rebuilt\n"
            "  --format F          ktx2 | dds | exr | hdr | png (default: from OUT's extension)\n"
            "  --pixel P           rgba16f (default) | rgba32f | b10g11r11 | e5b9g9r9 (KTX2; DDS and\n"
            "                      EXR take rgba16f / rgba32f)\n"
            "  --layout L          auto (default) | equirect | faces | hcross | vcross\n"
            "  --rotate DEG        turn an equirect about +Y (counter-clockwise seen from above)\n"
            "  --quiet             print nothing on success (no summary, no sanitising warning)\n");
}

static int parse_format(const char *v, ss_file_format *out)
{
    static const struct { const char *name; ss_file_format f; } t[] = {
        {"ktx2", SS_FILE_KTX2}, {"dds", SS_FILE_DDS}, {"exr", SS_FILE_EXR}, {"hdr", SS_FILE_HDR}, {"png", SS_FILE_PNG}};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        if (strcmp(v, t[i].name) == 0) {
            *out = t[i].f;
            return 1;
        }
    cli_error("--format: '%s' is not one of ktx2, dds, exr, hdr, png", v);
    return 0;
}

static int parse_pixel(const char *v, ss_pixel_format *out)
{
    static const struct { const char *name; ss_pixel_format p; } t[] = {
        {"rgba16f", SS_PIXEL_RGBA16F}, {"rgba32f", SS_PIXEL_RGBA32F}, {"b10g11r11", SS_PIXEL_B10G11R11},
        {"e5b9g9r9", SS_PIXEL_E5B9G9R9}};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        if (strcmp(v, t[i].name) == 0) {
            *out = t[i].p;
            return 1;
        }
    cli_error("--pixel: '%s' is not one of rgba16f, rgba32f, b10g11r11, e5b9g9r9", v);
    return 0;
}

static int parse_layout(const char *v, ss_layout *out)
{
    static const struct { const char *name; ss_layout l; } t[] = {
        {"auto", SS_LAYOUT_AUTO}, {"equirect", SS_LAYOUT_EQUIRECT}, {"faces", SS_LAYOUT_FACES},
        {"hcross", SS_LAYOUT_HCROSS}, {"vcross", SS_LAYOUT_VCROSS}};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        if (strcmp(v, t[i].name) == 0) {
            *out = t[i].l;
            return 1;
        }
    cli_error("--layout: '%s' is not one of auto, equirect, faces, hcross, vcross", v);
    return 0;
}

int cmd_convert(int argc, char **argv)
{
    const char *in = NULL, *out = NULL, *v = NULL;
    int quiet = 0;
    ss_load_options lo;
    ss_load_options_default(&lo);
    cli_apply_limits(&lo.limits);
    ss_save_options so;
    ss_save_options_default(&so);
    for (int i = 1; i < argc; i++) {
        int r;
        if (cli_is_help(argv[i])) {
            convert_usage(stdout);
            return CLI_OK;
        }
        if ((r = cli_opt(argc, argv, &i, "-o", &v)) != 0 || (r = cli_opt(argc, argv, &i, "--output", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            out = v;
        } else if ((r = cli_opt(argc, argv, &i, "--size", &v)) != 0) {
            if (r < 0 || !cli_int("--size", v, 1, SS_DEFAULT_MAX_FACE_SIZE, &lo.face_size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--format", &v)) != 0) {
            if (r < 0 || !parse_format(v, &so.format))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--pixel", &v)) != 0) {
            if (r < 0 || !parse_pixel(v, &so.pixel))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--layout", &v)) != 0) {
            if (r < 0 || !parse_layout(v, &lo.layout))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--rotate", &v)) != 0) {
            if (r < 0 || !cli_float("--rotate", v, -3600.0, 3600.0, &lo.rotate_deg))
                return CLI_USAGE;
        } else if (cli_flag(argv, i, "--quiet")) {
            quiet = 1;
        } else if (!cli_positional("convert", argv[i], &in, convert_usage)) {
            return CLI_USAGE;
        }
    }
    if (!in || !out) {
        cli_error("convert: needs an input and -o OUT");
        convert_usage(stderr);
        return CLI_USAGE;
    }
    ss_file_format fmt = so.format != SS_FILE_AUTO ? so.format : ss_format_from_path(out);
    if (fmt == SS_FILE_AUTO) {
        cli_error("convert: cannot tell the output format of '%s'; use --format", out);
        return CLI_USAGE;
    }
    if ((fmt == SS_FILE_DDS || fmt == SS_FILE_EXR) && so.pixel != SS_PIXEL_RGBA16F && so.pixel != SS_PIXEL_RGBA32F) {
        cli_error("convert: --pixel for DDS and EXR output must be rgba16f or rgba32f");
        return CLI_USAGE;
    }
    so.format = fmt;

    /* A stored KTX2 / DDS chain (e.g. prefiltered levels) is carried over as it is, with its
     * splitsum.levels; only a single stored level, or a resize, rebuilds the mip chain. */
    lo.all_levels = lo.face_size == 0;
    ss_error err;
    ss_error_clear(&err);
    ss_cubemap cm;
    ss_load_report rep;
    memset(&rep, 0, sizeof rep);
    if (ss_load_environment(in, &lo, &cm, &rep, &err) != SS_OK)
        return cli_fail(&err);
    long long bad = rep.negative + rep.nan + rep.inf;
    if (bad > 0 && !quiet)
        cli_error("warning: %s: %lld negative / NaN / Inf channels set to 0 (%lld negative, %lld NaN, %lld Inf)", in,
                  bad, rep.negative, rep.nan, rep.inf);
    if (cm.levels == 1 && ss_full_chain_levels(cm.size) > 1) {
        ss_cubemap full;
        if (ss_cubemap_alloc(&full, cm.size, 0, &err) != SS_OK) {
            ss_cubemap_free(&cm);
            return cli_fail(&err);
        }
        memcpy(full.level[0], cm.level[0], (size_t)cm.size * (size_t)cm.size * 6 * 4 * sizeof(float));
        ss_cubemap_free(&cm);
        cm = full;
        ss_cubemap_build_mips(&cm, 0);
        rep.levels_json[0] = '\0'; /* a one-level description no longer fits the chain */
    }
    ss_kv kv = {"splitsum.levels", rep.levels_json};
    if (rep.levels_json[0] && lo.face_size == 0) {
        so.kv = &kv;
        so.kv_count = 1;
    }
    ss_status st = ss_save_cubemap(out, &cm, &so, &err);
    int size = cm.size, levels = cm.levels;
    ss_cubemap_free(&cm);
    if (st != SS_OK)
        return cli_fail(&err);
    if (!quiet)
        printf("%s: %d x %d faces, %d levels (from %s, %s)\n", out, size, size, levels, in,
               rep.format[0] ? rep.format : "?");
    return CLI_OK;
}
