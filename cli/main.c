/* splitsum command-line tool: a thin dispatcher over one file per command. */
#include <stdio.h>
#include <string.h>

#include "args.h"
#include "commands.h"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"convert", cmd_convert, "convert an environment between layouts and formats"},
    {"info", cmd_info, "print size, levels, format, metadata and radiance statistics"},
    {"preview", cmd_preview, "write a tonemapped PNG preview of a cubemap"},
    {"prefilter", cmd_prefilter, "prefilter radiance for a BRDF lobe (GGX, Charlie, Lambert)"},
    {"reference", cmd_reference, "exact prefiltered radiance (every source texel)"},
    {"compare", cmd_compare, "per-level error metrics between two cubemaps"},
    {"lut", cmd_lut, "pre-integrated FGD / DFG lookup table"},
    {"sh", cmd_sh, "spherical-harmonic diffuse irradiance"},
    {"bake", cmd_bake, "the complete engine-ready set into a folder"},
    {"render", cmd_render, "material preview spheres against a ground truth"},
};

static void usage(FILE *out)
{
    fprintf(out, "usage: splitsum <command> [options]\n       splitsum --version\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(out, "  %-10s %s\n", commands[i].name, commands[i].summary);
    fprintf(out, "\noptions of every command that reads an environment:\n"
                 "  --max-face-size N     refuse inputs whose cube faces would exceed N (default %d)\n"
                 "  --memory-budget SIZE  refuse inputs that need more memory, e.g. 512M (default 4G)\n",
            SS_DEFAULT_MAX_FACE_SIZE);
    fprintf(out, "\n'splitsum <command> --help' describes a command.\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
    if (strcmp(argv[1], "--version") == 0 || strcmp(argv[1], "version") == 0) {
        printf("splitsum %s\n", SPLITSUM_VERSION);
        return CLI_OK;
    }
    if (cli_is_help(argv[1]) || strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return CLI_OK;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0) {
            int n = argc - 1;
            if (!cli_take_limit_options(&n, argv + 1))
                return CLI_USAGE;
            return commands[i].run(n, argv + 1);
        }
    cli_error("unknown command '%s'", argv[1]);
    usage(stderr);
    return CLI_USAGE;
}
