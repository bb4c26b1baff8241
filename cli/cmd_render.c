/* splitsum render: split-sum shaded spheres beside a Monte Carlo ground truth and their
 * difference, with the error of every sphere (src/render, docs/render.md). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "args.h"
#include "commands.h"
#include "splitsum/render.h"

static void render_usage(FILE *out)
{
    fprintf(out,
            "usage: splitsum render BAKE_DIR|IN -o OUT.png [options]\n"
            "  BAKE_DIR            a folder written by `splitsum bake` (manifest.json, ggx.ktx2,\n"
            "                      charlie.ktx2, sh.json, dfg.exr); its source is reloaded for the truth\n"
            "  IN                  or an environment: the set is computed in memory as bake does\n"
            "  -o OUT.png          split-sum | ground truth | difference, side by side\n"
            "  --size W            width of one panel in pixels (default 288)\n"
            "  --cols N            roughness columns 0..1 (default 6)\n"
            "  --env-size N        IN only: face size of the source level used (default min(64, source))\n"
            "  --lut-size N        IN only: FGD table size (default 128)\n"
            "  --samples N         ground truth: BRDF samples and as many environment samples per\n"
            "                      pixel (default 256)\n"
            "  --materials LIST    comma list of metal, dielectric, sheen (default all)\n"
            "  --lookup LIST       comma list of karis (default), filament, frostbite, hdrp, fitted:\n"
            "                      where the shader reads the LD cubes (splitsum/lookup.h); one strip\n"
            "                      and one error table per lookup, against the same ground truth\n"
            "  --taps K            the fitted lookup's variant: 1 (default), 2 or 4 LD fetches per lobe\n"
            "                      (4: GGX; the sheen then reads its 2 taps)\n"
            "  --dominant-direction  the same as --lookup filament (not with --lookup)\n"
            "  --oracle-bins N     also the 1-tap floor: per metal and sheen sphere and per n.v bin (N\n"
            "                      bins, at most 128), the one fetch in the plane of incidence that fits\n"
            "                      this truth best; no 1-tap table can do better (a measurement, not\n"
            "                      a lookup)\n"
            "  --low-band          every lookup with the low-band correction: exact on the source's\n"
            "                      L2 SH bands (docs/render.md)\n"
            "  --sheen-at-normal   the peers' Charlie fetch at n instead of R (the Khronos viewer's)\n"
            "  --diffuse sh|cube   dielectric diffuse from the L2 SH (default) or the Lambert cube\n"
            "  --exposure EV       exposure in stops (default 0)\n"
            "  --tonemap T         aces (default, Narkowicz 2015 fit) | reinhard | clamp\n"
            "  --seed S            ground-truth seed (default 1)\n"
            "  --json OUT.json     per-sphere errors as JSON\n"
            "  --threads T         worker threads (default: all CPUs)\n"
            "rows: the materials in the order metal, dielectric, sheen; difference: red = split-sum\n"
            "brighter, blue = darker, full colour at 25 %% relative luminance error.\n");
}

static int parse_materials(const char *s, unsigned *out)
{
    unsigned m = 0;
    char buf[256];
    if (strlen(s) >= sizeof buf)
        return 0;
    strcpy(buf, s);
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        if (strcmp(tok, "metal") == 0)
            m |= SS_RENDER_METAL;
        else if (strcmp(tok, "dielectric") == 0)
            m |= SS_RENDER_DIELECTRIC;
        else if (strcmp(tok, "sheen") == 0)
            m |= SS_RENDER_SHEEN;
        else
            return 0;
    }
    *out = m;
    return m != 0;
}

static int parse_lookups(const char *s, ss_render_options *ro)
{
    char buf[256];
    if (strlen(s) >= sizeof buf)
        return 0;
    strcpy(buf, s);
    ro->lookups = 0;
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        int k = ss_parse_lookup(tok);
        if (k < 0 || ro->lookups == SS_RENDER_MAX_LOOKUPS)
            return 0;
        for (int q = 0; q < ro->lookups; q++)
            if (ro->lookup[q] == (ss_lookup)k)
                return 0;
        ro->lookup[ro->lookups++] = (ss_lookup)k;
    }
    return ro->lookups > 0;
}

static int is_bake_dir(const char *path)
{
    struct stat st;
    char mf[4200];
    if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode))
        return 0;
    return snprintf(mf, sizeof mf, "%s/manifest.json", path) < (int)sizeof mf && stat(mf, &st) == 0;
}

/* One sphere's errors as JSON, from the opening brace to its last field (the caller closes it). */
static void write_sphere(FILE *fp, const ss_render_sphere *s)
{
    fprintf(fp, "{\"material\": \"%s\", \"roughness\": %.4f, \"pixels\": %lld, \"rel_l1\": %.6f, \"rel_mean\": %.6f, "
                "\"truth_noise\": %.6f",
            ss_render_material_name(s->material), s->roughness, s->pixels, s->rel_l1, s->rel_mean, s->truth_noise);
}

static int write_json(const char *path, const char *in, const ss_render_set *set, const ss_render_options *ro,
                      const ss_render_result *res, double seconds)
{
    char tmp[4200];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp)
        return 0;
    FILE *fp = fopen(tmp, "w");
    if (!fp) {
        cli_error("%s: cannot create: %s", tmp, strerror(errno));
        return 0;
    }
    fprintf(fp, "{\n  \"input\": \"");
    for (const char *c = in; *c; c++)
        if (*c == '"' || *c == '\\')
            fprintf(fp, "\\%c", *c);
        else if ((unsigned char)*c < 32)
            fprintf(fp, "\\u%04x", (unsigned char)*c);
        else
            fputc(*c, fp);
    fprintf(fp, "\",\n  \"truth_source\": \"%s\",\n  \"source_face_size\": %d,\n  \"ggx\": {\"size\": %d, \"levels\": %d, "
                "\"mapping\": \"%s\"},\n",
            set->source_is_ggx_level0 ? "ggx level 0" : "source", set->source.size, set->ggx.size, set->ggx.levels,
            ss_mapping_name(set->ggx_mapping));
    fprintf(fp, "  \"lookup\": \"%s\",\n", ss_lookup_name(res->lookup[0]));
    fprintf(fp, "  \"ggx_direction\": \"%s\",\n", res->lookup[0] == SS_LOOKUP_KARIS      ? "R"
                                                   : res->lookup[0] == SS_LOOKUP_FILAMENT ? "mix(R, n, alpha^2)"
                                                                                          : ss_lookup_name(res->lookup[0]));
    fprintf(fp, "  \"taps\": %d,\n", ro->taps > 1 ? ro->taps : 1);
    fprintf(fp, "  \"sheen_direction\": \"%s\",\n", ro->sheen_at_normal ? "n" : "R");
    fprintf(fp, "  \"diffuse\": \"%s\",\n", ro->diffuse == SS_RENDER_DIFFUSE_CUBE ? "lambert cube" : "sh");
    fprintf(fp, "  \"low_band\": %s,\n", ro->low_band ? "true" : "false");
    fprintf(fp, "  \"samples\": %d,\n  \"seed\": %u,\n  \"panel\": [%d, %d],\n  \"seconds\": %.3f,\n", ro->samples,
            (unsigned)ro->seed, res->truth.width, res->truth.height, seconds);
    fprintf(fp, "  \"metric\": \"rel_l1 = sum |Y_split - Y_truth| / sum Y_truth over the sphere's pixels; rel_mean = "
                "(sum Y_split - sum Y_truth) / sum Y_truth; truth_noise = sum |Y_half1 - Y_half2| / 2 / sum Y_truth "
                "(the ground truth's own mean absolute deviation); Y = luminance\",\n");
    /* "spheres" is the first lookup's, as a single-lookup run writes it; "lookups" has them all */
    for (int l = 0; l < res->lookups; l++) {
        if (l == 0)
            fprintf(fp, "  \"spheres\": [\n");
        else
            fprintf(fp, "%s    {\"name\": \"%s\", \"spheres\": [\n", l == 1 ? "  \"lookups\": [\n" : "",
                    ss_lookup_name(res->lookup[l]));
        for (int k = 0; k < res->spheres; k++) {
            const ss_render_sphere *s = &res->sphere[l][k];
            fprintf(fp, "%s    ", l ? "    " : "");
            write_sphere(fp, s);
            fprintf(fp, "}%s\n", k + 1 < res->spheres ? "," : "");
        }
        const char *more = res->oracle.bins > 0 ? "," : "";
        if (l == 0)
            fprintf(fp, "  ]%s\n", res->lookups > 1 ? "," : more);
        else if (l + 1 < res->lookups)
            fprintf(fp, "    ]},\n");
        else
            fprintf(fp, "    ]}\n  ]%s\n", more);
    }
    if (res->oracle.bins > 0) {
        /* the floor's errors and, per sphere, its fetch per n.v bin (s: fraction of the angle from
         * n to R, negative towards the view; lod: level of the cube the material reads) */
        fprintf(fp, "  \"oracle\": {\"bins\": %d, \"spheres\": [\n", res->oracle.bins);
        int first = 1;
        for (int k = 0; k < res->spheres; k++) {
            const ss_render_sphere *s = &res->oracle.sphere[k];
            const ss_render_oracle_sphere *o = &res->oracle.fit[k];
            if (s->material == SS_RENDER_DIELECTRIC)
                continue;
            fprintf(fp, "%s    ", first ? "" : ",\n");
            write_sphere(fp, s);
            fprintf(fp, ",\n      \"s\": [");
            for (int b = 0; b < res->oracle.bins; b++)
                fprintf(fp, isnan(o->s[b]) ? "%snull" : "%s%.4f", b ? ", " : "", o->s[b]);
            fprintf(fp, "],\n      \"lod\": [");
            for (int b = 0; b < res->oracle.bins; b++)
                fprintf(fp, isnan(o->lod[b]) ? "%snull" : "%s%.4f", b ? ", " : "", o->lod[b]);
            fprintf(fp, "]}");
            first = 0;
        }
        fprintf(fp, "\n  ]}\n");
    }
    fprintf(fp, "}\n");
    int bad = ferror(fp);
    if (fclose(fp) != 0)
        bad = 1;
    if (bad || rename(tmp, path) != 0) {
        remove(tmp);
        cli_error("%s: write failed", path);
        return 0;
    }
    return 1;
}

int cmd_render(int argc, char **argv)
{
    const char *in = NULL, *out = NULL, *json = NULL, *v;
    ss_render_options ro;
    ss_render_options_default(&ro);
    int env_size = 0, lut_size = 128;
    double exposure = 0.0;
    ss_tonemap tm = SS_TONEMAP_ACES;
    for (int i = 1; i < argc; i++) {
        int r;
        if (cli_is_help(argv[i])) {
            render_usage(stdout);
            return CLI_OK;
        }
        if ((r = cli_opt(argc, argv, &i, "-o", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            out = v;
        } else if ((r = cli_opt(argc, argv, &i, "--json", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            json = v;
        } else if ((r = cli_opt(argc, argv, &i, "--size", &v)) != 0) {
            if (r < 0 || !cli_int("--size", v, 16, 4096, &ro.size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--cols", &v)) != 0) {
            if (r < 0 || !cli_int("--cols", v, 2, SS_RENDER_MAX_COLS, &ro.cols))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--env-size", &v)) != 0) {
            if (r < 0 || !cli_int("--env-size", v, 1, 4096, &env_size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--lut-size", &v)) != 0) {
            if (r < 0 || !cli_int("--lut-size", v, 2, 4096, &lut_size))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--samples", &v)) != 0) {
            if (r < 0 || !cli_int("--samples", v, 1, 1 << 20, &ro.samples))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--seed", &v)) != 0) {
            int seed;
            if (r < 0 || !cli_int("--seed", v, 0, 2147483647, &seed))
                return CLI_USAGE;
            ro.seed = (uint32_t)seed;
        } else if ((r = cli_opt(argc, argv, &i, "--threads", &v)) != 0) {
            if (r < 0 || !cli_int("--threads", v, 0, 1024, &ro.threads))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--materials", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            if (!parse_materials(v, &ro.materials)) {
                cli_error("--materials: '%s' is not a comma list of metal, dielectric, sheen", v);
                return CLI_USAGE;
            }
        } else if ((r = cli_opt(argc, argv, &i, "--lookup", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            if (!parse_lookups(v, &ro)) {
                cli_error("--lookup: '%s' is not a comma list of distinct karis, filament, frostbite, hdrp, fitted", v);
                return CLI_USAGE;
            }
        } else if ((r = cli_opt(argc, argv, &i, "--oracle-bins", &v)) != 0) {
            if (r < 0 || !cli_int("--oracle-bins", v, 1, SS_RENDER_ORACLE_MAX_BINS, &ro.oracle_bins))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--taps", &v)) != 0) {
            if (r < 0 || !cli_int("--taps", v, 1, SS_LOOKUP_MAX_TAPS, &ro.taps))
                return CLI_USAGE;
            if (!ss_lookup_taps_valid(ro.taps)) {
                cli_error("--taps: %d (the fitted lookup has 1, 2 or 4 taps)", ro.taps);
                return CLI_USAGE;
            }
        } else if ((r = cli_opt(argc, argv, &i, "--diffuse", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            if (strcmp(v, "sh") == 0)
                ro.diffuse = SS_RENDER_DIFFUSE_SH;
            else if (strcmp(v, "cube") == 0)
                ro.diffuse = SS_RENDER_DIFFUSE_CUBE;
            else {
                cli_error("--diffuse: '%s' is not sh or cube", v);
                return CLI_USAGE;
            }
        } else if (cli_flag(argv, i, "--low-band")) {
            ro.low_band = 1;
        } else if (cli_flag(argv, i, "--sheen-at-normal")) {
            ro.sheen_at_normal = 1;
        } else if (cli_flag(argv, i, "--dominant-direction")) {
            ro.dominant_direction = 1;
        } else if ((r = cli_opt(argc, argv, &i, "--exposure", &v)) != 0) {
            if (r < 0 || !cli_float("--exposure", v, -64.0, 64.0, &exposure))
                return CLI_USAGE;
        } else if ((r = cli_opt(argc, argv, &i, "--tonemap", &v)) != 0) {
            if (r < 0)
                return CLI_USAGE;
            if (strcmp(v, "aces") == 0)
                tm = SS_TONEMAP_ACES;
            else if (strcmp(v, "reinhard") == 0)
                tm = SS_TONEMAP_REINHARD;
            else if (strcmp(v, "clamp") == 0)
                tm = SS_TONEMAP_CLAMP;
            else {
                cli_error("--tonemap: '%s' is not one of aces, reinhard, clamp", v);
                return CLI_USAGE;
            }
        } else if (!cli_positional("render", argv[i], &in, render_usage)) {
            return CLI_USAGE;
        }
    }
    if (!in || !out) {
        cli_error("render: needs a bake folder or an environment and -o OUT.png");
        render_usage(stderr);
        return CLI_USAGE;
    }
    if (ro.dominant_direction && ro.lookups > 0) {
        cli_error("render: --dominant-direction is --lookup filament; give one or the other");
        return CLI_USAGE;
    }
    if (ro.size < 8 * ro.cols) {
        cli_error("render: --size %d is too small for %d columns (at least %d)", ro.size, ro.cols, 8 * ro.cols);
        return CLI_USAGE;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    ss_error err;
    ss_error_clear(&err);
    ss_render_set set;
    ss_status st;
    ss_limits lim = {0};
    cli_apply_limits(&lim);
    if (is_bake_dir(in)) {
        if (env_size > 0) {
            cli_error("render: --env-size applies to an environment, not to a bake folder");
            return CLI_USAGE;
        }
        st = ss_render_set_load_bake(in, &lim, &set, &err);
    } else {
        ss_load_options lo;
        ss_load_options_default(&lo);
        lo.limits = lim;
        ss_cubemap env;
        st = ss_load_environment(in, &lo, &env, NULL, &err);
        if (st == SS_OK) {
            st = ss_render_set_from_environment(&env, env_size, lut_size, ro.threads, NULL, &set, &err);
            ss_cubemap_free(&env);
        }
    }
    if (st != SS_OK)
        return cli_fail(&err);
    ss_render_result res;
    st = ss_render(&set, &ro, &res, &err);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    if (st == SS_OK)
        st = ss_render_save_png(out, &res, (float)exposure, tm, &err);
    if (st != SS_OK) {
        ss_render_result_free(&res);
        ss_render_set_free(&set);
        return cli_fail(&err);
    }
    int ok = !json || write_json(json, in, &set, &ro, &res, secs);
    printf("%s: split-sum | ground truth (%d + %d samples) | difference, truth source: %s (face %d)\n", out,
           ro.samples, ro.samples, set.source_is_ggx_level0 ? "ggx level 0" : "source", set.source.size);
    for (int l = 0; l < res.lookups; l++) {
        if (res.lookups > 1 || res.lookup[0] != SS_LOOKUP_KARIS)
            printf("lookup: %s%s\n", ss_lookup_name(res.lookup[l]),
                   res.lookup[l] != SS_LOOKUP_FITTED || ro.taps < 2 ? "" : ro.taps == 2 ? ", 2 taps" : ", 4 taps");
        for (int q = 0; q < 3; q++) {
            printf("%-11s", q == 0 ? "rel_l1" : q == 1 ? "rel_mean" : "truth_noise");
            if (q == 0)
                for (int c = 0; c < res.cols; c++)
                    printf(" r=%-6.3f", (double)c / (res.cols - 1));
            printf("\n");
            for (int r = 0; r < res.rows; r++) {
                printf("%-11s", ss_render_material_name(res.sphere[l][r * res.cols].material));
                for (int c = 0; c < res.cols; c++) {
                    const ss_render_sphere *sp = &res.sphere[l][r * res.cols + c];
                    printf(q == 1 ? " %+-8.4f" : " %-8.4f", q == 0 ? sp->rel_l1 : q == 1 ? sp->rel_mean : sp->truth_noise);
                }
                printf("\n");
            }
        }
    }
    if (res.oracle.bins > 0) {
        printf("1-tap floor (oracle, %d n.v bins): rel_l1 / rel_mean\n", res.oracle.bins);
        for (int r = 0; r < res.rows; r++) {
            if (res.oracle.sphere[r * res.cols].material == SS_RENDER_DIELECTRIC)
                continue;
            printf("%-11s", ss_render_material_name(res.oracle.sphere[r * res.cols].material));
            for (int c = 0; c < res.cols; c++) {
                const ss_render_sphere *sp = &res.oracle.sphere[r * res.cols + c];
                printf(" %.4f/%+.4f", sp->rel_l1, sp->rel_mean);
            }
            printf("\n");
        }
    }
    printf("time: %.2f s\n", secs);
    ss_render_result_free(&res);
    ss_render_set_free(&set);
    return ok ? CLI_OK : CLI_FAIL;
}
