/* splitsum sh: spherical-harmonic irradiance (or radiance) coefficients of an environment. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "commands.h"
#include "splitsum/io.h"
#include "splitsum/sh.h"

static void sh_usage(FILE *out)
{
    fprintf(out,
            "usage: splitsum sh IN [options]\n"
            "  IN                 environment (equirect .hdr/.exr, cross, faces pattern, .ktx2, .dds)\n"
            "  --bands B          SH bands, 1..8 (default 3 = L2, 9 coefficients)\n"
            "  --window W         none (default) | hann | lanczos | auto (largest Hann cutoff that\n"
            "                     keeps the reconstruction non-negative)\n"
            "  --cutoff C         window cutoff for hann / lanczos (default bands + 1)\n"
            "  --irradiance       write irradiance coefficients E_lm = A_l c_lm (default)\n"
            "  --radiance         write the radiance projection c_lm\n"
            "  --format F         json (default) | c | txt\n"
            "  -o FILE            output file (default: standard output)\n"
            "  --rotate DEG       equirect rotation about +Y\n"
            "  --threads T        worker threads (default: all CPUs)\n"
            "Conventions (basis, order, normalisation): docs/sh.md and splitsum/sh.h.\n");
}

int cmd_sh(int argc, char **argv)
{
    const char *in = NULL, *out = NULL, *v;
    int bands = 3, irradiance = 1, threads = 0;
    double cutoff = 0.0, rotate = 0.0;
    ss_sh_window window = SS_SH_WINDOW_NONE;
    ss_sh_format fmt = SS_SH_JSON;
    for (int i = 1; i < argc; i++) {
        int r;
        if (cli_is_help(argv[i])) {
            sh_usage(stdout);
            return CLI_OK;
        }
        if ((r = cli_opt(argc, argv, &i, "-o", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            out = v;
        } else if ((r = cli_opt(argc, argv, &i, "--bands", &v)) != 0) {
            if (r < 0 || !cli_int("--bands", v, 1, SS_SH_MAX_BANDS, &bands))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--window", &v)) != 0) {
            int k = r < 0 ? -1 : ss_parse_sh_window(v);
            if (k < 0) {
                cli_error("--window: expected none, hann, lanczos or auto");
                return CLI_USAGE;
            }
            window = (ss_sh_window)k;
        } else if ((r = cli_opt(argc, argv, &i, "--cutoff", &v)) != 0) {
            if (r < 0 || !cli_float("--cutoff", v, 1e-3, 1e6, &cutoff))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--format", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            if (strcmp(v, "json") == 0)
                fmt = SS_SH_JSON;
            else if (strcmp(v, "c") == 0)
                fmt = SS_SH_C;
            else if (strcmp(v, "txt") == 0)
                fmt = SS_SH_TXT;
            else {
                cli_error("--format: expected json, c or txt");
                return CLI_USAGE;
            }
        } else if ((r = cli_opt(argc, argv, &i, "--rotate", &v)) != 0) {
            if (r < 0 || !cli_float("--rotate", v, -36000.0, 36000.0, &rotate))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--threads", &v)) != 0) {
            if (r < 0 || !cli_int("--threads", v, 0, 1024, &threads))
                return CLI_USAGE;
        } else if (cli_flag(argv, i, "--irradiance")) {
            irradiance = 1;
        } else if (cli_flag(argv, i, "--radiance")) {
            irradiance = 0;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            cli_error("sh: unknown option '%s'", argv[i]);
            sh_usage(stderr);
            return CLI_USAGE;
        } else if (!in) {
            in = argv[i];
        } else {
            cli_error("sh: more than one input ('%s')", argv[i]);
            return CLI_USAGE;
        }
    }
    if (!in) {
        cli_error("sh: an input environment is required");
        sh_usage(stderr);
        return CLI_USAGE;
    }
    ss_error err;
    ss_error_clear(&err);
    ss_load_options lo;
    ss_load_options_default(&lo);
    cli_apply_limits(&lo.limits);
    lo.rotate_deg = rotate;
    ss_cubemap cm;
    if (ss_load_environment(in, &lo, &cm, NULL, &err) != SS_OK)
        return cli_fail(&err);
    ss_sh sh;
    ss_status st = ss_sh_project(&cm, 0, bands, threads, NULL, &sh, &err);
    ss_cubemap_free(&cm);
    if (st != SS_OK)
        return cli_fail(&err);
    if (irradiance)
        ss_sh_to_irradiance(&sh);
    ss_sh_meta meta = {.irradiance = irradiance, .window = window, .cutoff = 0.0, .source = in};
    if (window == SS_SH_WINDOW_HANN || window == SS_SH_WINDOW_LANCZOS) {
        meta.cutoff = cutoff > 0.0 ? cutoff : bands + 1.0;
        ss_sh_apply_window(&sh, window, meta.cutoff);
    } else if (window == SS_SH_WINDOW_AUTO) {
        meta.cutoff = ss_sh_auto_window(&sh); /* Hann at this cutoff; 0: left unwindowed */
    }
    if (out) {
        if (ss_sh_save(out, &sh, &meta, fmt, &err) != SS_OK)
            return cli_fail(&err);
        return CLI_OK;
    }
    int need = ss_sh_format_text(&sh, &meta, fmt, NULL, 0);
    char *text = need >= 0 ? malloc((size_t)need + 1) : NULL;
    if (!text) {
        cli_error("sh: cannot format the coefficients");
        return CLI_FAIL;
    }
    ss_sh_format_text(&sh, &meta, fmt, text, (size_t)need + 1);
    fputs(text, stdout);
    free(text);
    return CLI_OK;
}
