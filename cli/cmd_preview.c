/* splitsum preview: a tonemapped 8-bit sRGB PNG of a cubemap (cross, all levels, or one face). */
#include <stdio.h>
#include <string.h>

#include "args.h"
#include "commands.h"
#include "splitsum/io.h"

static void preview_usage(FILE *out)
{
    fprintf(out,
            "usage: splitsum preview IN -o OUT.png [options]\n"
            "  IN                  a KTX2 / DDS cubemap (every stored level is shown as stored) or any\n"
            "                      environment splitsum reads (its mip chain is rebuilt)\n"
            "  --level K|all       one level as a horizontal cross (default 0), or all levels side by\n"
            "                      side, each scaled to the level-0 cross size\n"
            "  --face F            +x | -x | +y | -y | +z | -z: only this face of the level\n"
            "  --zoom K            nearest-neighbour magnification of --face (default 1)\n"
            "  --exposure EV       exposure in stops (default 0)\n"
            "  --tonemap T         aces (default, Narkowicz 2015 fit) | reinhard | clamp\n"
            "cross layout: row 1 = -X +Z +X -Z, +Y above +Z, -Y below +Z\n");
}

int cmd_preview(int argc, char **argv)
{
    static const char *faces[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
    const char *in = NULL, *out = NULL, *v = NULL;
    ss_preview_options po;
    ss_preview_options_default(&po);
    for (int i = 1; i < argc; i++) {
        int r;
        if (cli_is_help(argv[i])) {
            preview_usage(stdout);
            return CLI_OK;
        }
        if ((r = cli_opt(argc, argv, &i, "-o", &v)) != 0 || (r = cli_opt(argc, argv, &i, "--output", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            out = v;
        } else if ((r = cli_opt(argc, argv, &i, "--level", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            if (strcmp(v, "all") == 0)
                po.level = -1;
            else if (!cli_int("--level", v, 0, SS_MAX_LEVELS - 1, &po.level))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--face", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            po.face = -1;
            for (int f = 0; f < 6; f++)
                if (strcmp(v, faces[f]) == 0)
                    po.face = f;
            if (po.face < 0) {
                cli_error("--face: '%s' is not one of +x -x +y -y +z -z", v);
                return CLI_USAGE;
            }
        } else if ((r = cli_opt(argc, argv, &i, "--zoom", &v)) != 0) {
            if (r < 0 || !cli_int("--zoom", v, 1, 64, &po.zoom))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--exposure", &v)) != 0) {
            double ev;
            if (r < 0 || !cli_float("--exposure", v, -64.0, 64.0, &ev))
                return CLI_USAGE;
            po.exposure = (float)ev;
        } else if ((r = cli_opt(argc, argv, &i, "--tonemap", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            if (strcmp(v, "aces") == 0)
                po.tonemap = SS_TONEMAP_ACES;
            else if (strcmp(v, "reinhard") == 0)
                po.tonemap = SS_TONEMAP_REINHARD;
            else if (strcmp(v, "clamp") == 0)
                po.tonemap = SS_TONEMAP_CLAMP;
            else {
                cli_error("--tonemap: '%s' is not one of aces, reinhard, clamp", v);
                return CLI_USAGE;
            }
        } else if (!cli_positional("preview", argv[i], &in, preview_usage)) {
            return CLI_USAGE;
        }
    }
    if (!in || !out) {
        cli_error("preview: needs an input and -o OUT.png");
        preview_usage(stderr);
        return CLI_USAGE;
    }
    if (po.face >= 0 && po.level < 0) {
        cli_error("preview: --face needs one level, not --level all");
        return CLI_USAGE;
    }
    ss_load_options lo;
    ss_load_options_default(&lo);
    cli_apply_limits(&lo.limits);
    lo.all_levels = 1;
    ss_error err;
    ss_error_clear(&err);
    ss_cubemap cm;
    ss_load_report rep;
    memset(&rep, 0, sizeof rep);
    if (ss_load_environment(in, &lo, &cm, &rep, &err) != SS_OK)
        return cli_fail(&err);
    if (po.level >= cm.levels) {
        cli_error("preview: %s has %d levels; --level %d does not exist", in, cm.levels, po.level);
        ss_cubemap_free(&cm);
        return CLI_USAGE;
    }
    ss_status st = ss_save_preview(out, &cm, &po, &err);
    ss_cubemap_free(&cm);
    if (st != SS_OK)
        return cli_fail(&err);
    printf("%s: preview of %s\n", out, in);
    return CLI_OK;
}
