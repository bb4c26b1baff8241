/* splitsum lut: the pre-integrated FGD / DFG table (splitsum/lut.h) as KTX2, EXR, PNG16 or a C header. */
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "args.h"
#include "commands.h"
#include "splitsum/io.h"
#include "splitsum/lut.h"

static void lut_usage(FILE *out)
{
    fprintf(out,
            "usage: splitsum lut -o FILE [options]\n"
            "  -o FILE                  output (.ktx2, .exr, .png, .h)\n"
            "  --size N                 table size N x N (default 128)\n"
            "  --layout L               karis (A, B) | multiscatter (B, A+B; default) |\n"
            "                           hdrp (B, A+B, disney - 0.5)\n"
            "  --x X                    nov (default) | sqrt-nov (default for --layout hdrp)\n"
            "  --channels LIST          comma list of ggx, disney, charlie (default ggx); disney and\n"
            "                           charlie are appended after the layout's GGX channels\n"
            "  --charlie-visibility V   ashikhmin (default) | charlie (Estevez & Kulla 2017 fit)\n"
            "  --texel T                centres ((i + 0.5)/N; default) | endpoints (i/(N - 1), HDRP's\n"
            "                           Remap01ToHalfTexelCoord; default for --layout hdrp)\n"
            "  --format F               ktx2 | exr | png | h (default: from the extension)\n"
            "  --pixel P                rg16f | rgba16f | rgba32f (KTX2 / EXR; .h: rgba32f = float array)\n"
            "  --name NAME              array name in a .h (default splitsum_dfg)\n"
            "  --threads T              worker threads (default: all CPUs)\n"
            "Axes: column i has x = (i + 0.5)/N, row j (first row = texture v 0) roughness (j + 0.5)/N\n"
            "(or i/(N - 1), j/(N - 1) with --texel endpoints);\n"
            "written into the KTX2 key 'splitsum.lut' and the .h comment. See docs/lut.md.\n");
}

static int ends_with(const char *s, const char *suf)
{
    size_t n = strlen(s), m = strlen(suf);
    return n >= m && strcmp(s + n - m, suf) == 0;
}

int cmd_lut(int argc, char **argv)
{
    ss_lut_options o;
    ss_lut_options_default(&o);
    const char *out = NULL, *format = NULL, *pixel = NULL, *name = "splitsum_dfg", *v;
    int x_given = 0, texel_given = 0;
    for (int i = 1; i < argc; i++) {
        int r;
        if (cli_is_help(argv[i])) {
            lut_usage(stdout);
            return CLI_OK;
        }
        if ((r = cli_opt(argc, argv, &i, "-o", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            out = v;
        } else if ((r = cli_opt(argc, argv, &i, "--size", &v)) != 0) {
            if (r < 0 || !cli_int("--size", v, 1, 4096, &o.size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--layout", &v)) != 0) {
            int k = r < 0 ? -1 : ss_parse_lut_layout(v);
            if (k < 0) {
                cli_error("--layout: expected karis, multiscatter or hdrp");
                return CLI_USAGE;
            }
            o.layout = (ss_lut_layout)k;
        } else if ((r = cli_opt(argc, argv, &i, "--x", &v)) != 0) {
            int k = r < 0 ? -1 : ss_parse_lut_x(v);
            if (k < 0) {
                cli_error("--x: expected nov or sqrt-nov");
                return CLI_USAGE;
            }
            o.x_axis = (ss_lut_x)k;
            x_given = 1;
        } else if ((r = cli_opt(argc, argv, &i, "--channels", &v)) != 0) {
            unsigned bits = r < 0 ? 0 : ss_parse_lut_channels(v);
            if (!bits) {
                cli_error("--channels: expected a comma list of ggx, disney, charlie");
                return CLI_USAGE;
            }
            o.channels = bits;
        } else if ((r = cli_opt(argc, argv, &i, "--charlie-visibility", &v)) != 0) {
            int k = r < 0 ? -1 : ss_parse_charlie_visibility(v);
            if (k < 0) {
                cli_error("--charlie-visibility: expected ashikhmin or charlie");
                return CLI_USAGE;
            }
            o.charlie_visibility = (ss_charlie_visibility)k;
        } else if ((r = cli_opt(argc, argv, &i, "--texel", &v)) != 0) {
            if (r < 0 || !cli_texel("--texel", v, &o.endpoints))
                return CLI_USAGE;
            texel_given = 1;
        } else if ((r = cli_opt(argc, argv, &i, "--format", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            format = v;
        } else if ((r = cli_opt(argc, argv, &i, "--pixel", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            pixel = v;
        } else if ((r = cli_opt(argc, argv, &i, "--name", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            name = v;
        } else if ((r = cli_opt(argc, argv, &i, "--threads", &v)) != 0) {
            if (r < 0 || !cli_int("--threads", v, 0, 1024, &o.threads))
                return CLI_USAGE;
        } else {
            cli_error("lut: unknown option '%s'", argv[i]);
            lut_usage(stderr);
            return CLI_USAGE;
        }
    }
    if (!out) {
        cli_error("lut: -o FILE is required");
        lut_usage(stderr);
        return CLI_USAGE;
    }
    /* HDRP samples its FGD at Remap01ToHalfTexelCoord(float2(sqrt(NdotV), perceptualRoughness)) */
    if (o.layout == SS_LUT_HDRP && !x_given)
        o.x_axis = SS_LUT_X_SQRT_NOV;
    if (o.layout == SS_LUT_HDRP && !texel_given)
        o.endpoints = 1;
    if (!format)
        format = ends_with(out, ".h") || ends_with(out, ".inc") ? "h"
                 : ends_with(out, ".exr")                       ? "exr"
                 : ends_with(out, ".png")                       ? "png"
                                                                : "ktx2";
    int nch = ss_lut_channel_count(&o);
    if (nch < 1 || nch > 4) {
        cli_error("lut: the layout and channels give %d channels (1 to 4 fit a texture)", nch);
        return CLI_USAGE;
    }
    ss_save_options so;
    ss_save_options_default(&so);
    so.pixel = nch <= 2 ? SS_PIXEL_RG16F : SS_PIXEL_RGBA16F;
    int as_float = 0;
    if (pixel) {
        if (strcmp(pixel, "rg16f") == 0)
            so.pixel = SS_PIXEL_RG16F;
        else if (strcmp(pixel, "rgba16f") == 0)
            so.pixel = SS_PIXEL_RGBA16F;
        else if (strcmp(pixel, "rgba32f") == 0) {
            so.pixel = SS_PIXEL_RGBA32F;
            as_float = 1;
        } else {
            cli_error("--pixel: expected rg16f, rgba16f or rgba32f");
            return CLI_USAGE;
        }
        if (so.pixel == SS_PIXEL_RG16F && nch > 2) {
            cli_error("--pixel rg16f holds 2 channels; this table has %d (use rgba16f)", nch);
            return CLI_USAGE;
        }
    }
    if (strcmp(format, "ktx2") == 0)
        so.format = SS_FILE_KTX2;
    else if (strcmp(format, "exr") == 0)
        so.format = SS_FILE_EXR;
    else if (strcmp(format, "png") == 0)
        so.format = SS_FILE_PNG;
    else if (strcmp(format, "h") != 0) {
        cli_error("--format: expected ktx2, exr, png or h");
        return CLI_USAGE;
    }

    char json[1024];
    if (ss_lut_json(&o, json, sizeof json) < 0) {
        cli_error("lut: metadata does not fit");
        return CLI_FAIL;
    }
    ss_error err;
    ss_error_clear(&err);
    ss_image lut;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if (ss_lut_compute(&o, &lut, &err) != SS_OK)
        return cli_fail(&err);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    ss_status st;
    if (strcmp(format, "h") == 0)
        st = ss_lut_write_header(out, &lut, &o, name, as_float, &err);
    else {
        ss_kv kv = {"splitsum.lut", json};
        so.kv = &kv;
        so.kv_count = 1;
        st = ss_save_image(out, &lut, &so, &err);
    }
    ss_image_free(&lut);
    if (st != SS_OK)
        return cli_fail(&err);
    fprintf(stderr, "lut: %s %dx%d, %d channels, %s layout, x = %s, computed in %.2f s\n", out, o.size, o.size, nch,
            ss_lut_layout_name(o.layout), ss_lut_x_name(o.x_axis),
            (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
    return CLI_OK;
}
