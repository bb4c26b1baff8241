/* splitsum info: what an environment file holds and its radiance statistics. */
#include <float.h>
#include <stdio.h>
#include <string.h>

#include "args.h"
#include "commands.h"
#include "splitsum/cubemap.h"
#include "splitsum/io.h"

static void help(FILE *out)
{
    fprintf(out,
            "usage: splitsum info IN [--layout auto|equirect|faces|hcross|vcross|cube] [--face-size N]\n"
            "                        [--rotate DEG]\n"
            "\n"
            "Loads IN (.hdr, .exr, .png, .ktx2, .dds, or a pattern with {face}) as a cubemap and prints\n"
            "the file, format, layout, source size, face size, level count, stored metadata, and the\n"
            "min / max / solid-angle-weighted mean RGB and luminance (Y = 0.2126 R + 0.7152 G +\n"
            "0.0722 B) of level 0, plus how many channels were sanitised (negative, NaN, Inf -> 0).\n"
            "  --layout     how a 2D image is arranged (default: from the file and its aspect ratio)\n"
            "  --face-size  resample to this face size (default: a cube keeps its size; an equirect of\n"
            "               width W becomes the power of two nearest W/4)\n"
            "  --rotate     turn an equirect about +Y by DEG degrees\n");
}

static int parse_layout(const char *s, ss_layout *out)
{
    static const struct {
        const char *name;
        ss_layout l;
    } t[] = {{"auto", SS_LAYOUT_AUTO},     {"equirect", SS_LAYOUT_EQUIRECT}, {"faces", SS_LAYOUT_FACES},
             {"hcross", SS_LAYOUT_HCROSS}, {"vcross", SS_LAYOUT_VCROSS},     {"cube", SS_LAYOUT_CUBE}};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        if (strcmp(s, t[i].name) == 0) {
            *out = t[i].l;
            return 1;
        }
    return 0;
}

static const char *layout_name(ss_layout l)
{
    switch (l) {
    case SS_LAYOUT_EQUIRECT: return "equirect";
    case SS_LAYOUT_FACES: return "faces";
    case SS_LAYOUT_HCROSS: return "hcross";
    case SS_LAYOUT_VCROSS: return "vcross";
    case SS_LAYOUT_CUBE: return "cube";
    default: return "auto";
    }
}

static double lum(const double c[3])
{
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

int cmd_info(int argc, char **argv)
{
    ss_load_options opt;
    ss_load_options_default(&opt);
    cli_apply_limits(&opt.limits);
    const char *in = NULL, *v = NULL;
    for (int i = 1; i < argc; i++) {
        int r;
        if (cli_is_help(argv[i])) {
            help(stdout);
            return CLI_OK;
        } else if ((r = cli_opt(argc, argv, &i, "--layout", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            if (!parse_layout(v, &opt.layout)) {
                cli_error("info: unknown layout '%s' (auto, equirect, faces, hcross, vcross, cube)", v);
                return CLI_USAGE;
            }
        } else if ((r = cli_opt(argc, argv, &i, "--face-size", &v)) != 0) {
            if (r < 0 || !cli_int("--face-size", v, 1, 32768, &opt.face_size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--rotate", &v)) != 0) {
            if (r < 0 || !cli_float("--rotate", v, -36000.0, 36000.0, &opt.rotate_deg))
                return CLI_USAGE;
        } else if (!cli_positional("info", argv[i], &in, help)) {
            return CLI_USAGE;
        }
    }
    if (!in) {
        cli_error("info: no input file");
        help(stderr);
        return CLI_USAGE;
    }
    opt.all_levels = 1; /* report the levels the file stores */

    ss_cubemap cm;
    ss_load_report rep;
    ss_error err;
    ss_error_clear(&err);
    if (ss_load_environment(in, &opt, &cm, &rep, &err) != SS_OK) {
        cli_error("%s", err.message);
        return CLI_FAIL;
    }

    double mn[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, mx[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX}, mean[3];
    double ymin = DBL_MAX, ymax = -DBL_MAX;
    size_t n = (size_t)cm.size * (size_t)cm.size * 6;
    for (size_t i = 0; i < n; i++) {
        const float *p = cm.level[0] + i * 4;
        double c[3] = {p[0], p[1], p[2]};
        for (int k = 0; k < 3; k++) {
            mn[k] = c[k] < mn[k] ? c[k] : mn[k];
            mx[k] = c[k] > mx[k] ? c[k] : mx[k];
        }
        double y = lum(c);
        ymin = y < ymin ? y : ymin;
        ymax = y > ymax ? y : ymax;
    }
    ss_cubemap_mean(&cm, 0, mean);

    printf("file:        %s\n", in);
    printf("format:      %s\n", rep.format);
    printf("layout:      %s\n", layout_name(rep.layout));
    printf("source size: %dx%d\n", rep.source_width, rep.source_height);
    printf("face size:   %d\n", cm.size);
    printf("levels:      %d\n", cm.levels);
    printf("metadata:    %s\n", rep.levels_json[0] ? rep.levels_json : "(none)");
    printf("min RGB:     %.6g %.6g %.6g   Y %.6g\n", mn[0], mn[1], mn[2], ymin);
    printf("max RGB:     %.6g %.6g %.6g   Y %.6g\n", mx[0], mx[1], mx[2], ymax);
    printf("mean RGB:    %.6g %.6g %.6g   Y %.6g  (solid-angle weighted, level 0)\n", mean[0], mean[1],
           mean[2], lum(mean));
    printf("sanitised:   %lld negative, %lld NaN, %lld Inf channels set to 0\n", rep.negative, rep.nan, rep.inf);
    ss_cubemap_free(&cm);
    return CLI_OK;
}
