/* splitsum compare A B [--json] [--channels]: per-level error metrics of A against the
 * reference B (docs/metrics.md). Both are loaded with every stored level. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "commands.h"
#include "splitsum/io.h"
#include "splitsum/metrics.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: splitsum compare TEST REFERENCE [--json] [--channels]\n"
            "  Per-level metrics of TEST against REFERENCE (same face size and level count):\n"
            "  rel_l1, RMSE, max abs and max relative error (luminance; the worst texel), energy\n"
            "  of both, seam score of the error\n"
            "  (levels >= 32 wide; with the face it came from and the +X / -X faces' scores) and\n"
            "  the face-edge continuity of TEST. Definitions and the JSON schema: docs/metrics.md.\n"
            "  --json      print one JSON object instead of the table\n"
            "  --channels  also print rel_l1 per channel R, G, B\n");
}

/* Roughness per level from a splitsum.levels value such as {"roughness": [0.0, 0.5, 1.0]}.
 * Returns 1 when it holds exactly `levels` numbers. */
static int parse_roughness(const char *json, int levels, double *r)
{
    const char *p = json ? strstr(json, "\"roughness\"") : NULL;
    if (!p || !(p = strchr(p, '[')))
        return 0;
    p++;
    int n = 0;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')
            p++;
        if (*p == ']')
            break;
        char *end;
        double v = strtod(p, &end);
        if (end == p || n >= levels || !isfinite(v))
            return 0;
        r[n++] = v;
        p = end;
        while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')
            p++;
        if (*p == ',')
            p++;
        else if (*p != ']')
            return 0;
    }
    return n == levels;
}

/* JSON number, or null for NaN / Inf (JSON has neither). */
static void json_num(double v)
{
    if (isfinite(v))
        printf("%.9g", v);
    else
        printf("null");
}

static void json_str(const char *s)
{
    putchar('"');
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            printf("\\%c", c);
        else if (c < 0x20)
            printf("\\u%04x", c);
        else
            putchar(c);
    }
    putchar('"');
}

static void json_edge(const ss_edge_result *e)
{
    if (!isfinite(e->score)) {
        printf("null");
        return;
    }
    printf("{\"score\": ");
    json_num(e->score);
    printf(", \"faces\": [\"%s\", \"%s\"], \"across\": ", ss_face_name(e->face_a), ss_face_name(e->face_b));
    json_num(e->across);
    printf(", \"inside\": ");
    json_num(e->inside);
    printf("}");
}

static void print_json(const char *a, const char *b, const ss_cubemap *cm, const char *meta, const double *rough,
                       int have_rough, const ss_level_metrics *m)
{
    printf("{\"test\": ");
    json_str(a);
    printf(", \"reference\": ");
    json_str(b);
    printf(", \"size\": %d, \"levels\": %d, \"levels_metadata\": ", cm->size, cm->levels);
    if (meta[0])
        json_str(meta);
    else
        printf("null");
    printf(",\n \"results\": [");
    for (int k = 0; k < cm->levels; k++) {
        const ss_level_metrics *l = &m[k];
        printf("%s\n  {\"level\": %d, \"width\": %d, \"roughness\": ", k ? "," : "", l->level, l->width);
        json_num(have_rough ? rough[k] : NAN);
        printf(", \"rel_l1\": ");
        json_num(l->rel_l1);
        printf(", \"rel_l1_rgb\": [");
        for (int c = 0; c < 3; c++) {
            fputs(c ? ", " : "", stdout);
            json_num(l->rel_l1_rgb[c]);
        }
        printf("], \"rmse\": ");
        json_num(l->rmse);
        printf(", \"max_abs\": ");
        json_num(l->max_abs);
        printf(", \"max_rel\": ");
        json_num(l->max_rel);
        printf(", \"mean\": ");
        json_num(l->mean);
        printf(", \"mean_ref\": ");
        json_num(l->mean_ref);
        printf(", \"energy\": ");
        json_num(l->energy);
        printf(", \"energy_ref\": ");
        json_num(l->energy_ref);
        printf(",\n   \"seam\": ");
        if (isfinite(l->seam.score)) {
            printf("{\"score\": ");
            json_num(l->seam.score);
            printf(", \"face\": \"%s\", \"axis\": \"%s\", \"index\": %d, \"faces\": {", ss_face_name(l->seam.face),
                   l->seam.axis == SS_SEAM_ROWS ? "rows" : "columns", l->seam.index);
            for (int f = 0; f < 6; f++) {
                printf("%s\"%s\": ", f ? ", " : "", ss_face_name(f));
                json_num(l->seam.face_score[f]);
            }
            printf("}}");
        } else {
            printf("null");
        }
        printf(",\n   \"edge\": ");
        json_edge(&l->edge);
        printf(", \"edge_ref\": ");
        json_edge(&l->edge_ref);
        printf("}");
    }
    printf("\n ]}\n");
}

/* A table cell: the number, or "-" where it is undefined. */
static void cell(const char *fmt, int width, double v)
{
    if (isfinite(v))
        printf(fmt, v);
    else
        printf("%*s", width, "-");
}

static void print_table(const char *a, const char *b, const ss_cubemap *cm, const double *rough, int have_rough,
                        const ss_level_metrics *m, int channels)
{
    printf("test %s against reference %s: %d faces of %d, %d levels\n", a, b, 6, cm->size, cm->levels);
    printf("level width rough    rel_l1      rmse   max_abs   max_rel  energy energy_ref");
    if (channels)
        printf("  rel_l1_R  rel_l1_G  rel_l1_B");
    printf(" %12s %6s %6s %s\n", "seam(face)", "+X", "-X", "edge(faces)");
    for (int k = 0; k < cm->levels; k++) {
        const ss_level_metrics *l = &m[k];
        printf("%5d %5d ", l->level, l->width);
        cell("%5.3f", 5, have_rough ? rough[k] : NAN);
        cell(" %9.3e", 10, l->rel_l1);
        cell(" %9.3e", 10, l->rmse);
        cell(" %9.3e", 10, l->max_abs);
        cell(" %9.3e", 10, l->max_rel);
        cell(" %7.4f", 8, l->energy);
        cell(" %10.4f", 11, l->energy_ref);
        if (channels)
            for (int c = 0; c < 3; c++)
                cell(" %9.3e", 10, l->rel_l1_rgb[c]);
        if (isfinite(l->seam.score))
            printf(" %7.2f (%s)", l->seam.score, ss_face_name(l->seam.face));
        else
            printf(" %12s", "-");
        cell(" %6.2f", 7, l->seam.face_score[SS_FACE_PX]);
        cell(" %6.2f", 7, l->seam.face_score[SS_FACE_NX]);
        if (isfinite(l->edge.score))
            printf(" %6.2f (%s/%s)", l->edge.score, ss_face_name(l->edge.face_a), ss_face_name(l->edge.face_b));
        else
            printf(" %6s", "-");
        printf("\n");
    }
}

int cmd_compare(int argc, char **argv)
{
    const char *paths[2] = {NULL, NULL};
    int json = 0, channels = 0, npaths = 0;
    for (int i = 1; i < argc; i++) {
        if (cli_is_help(argv[i])) {
            usage(stdout);
            return CLI_OK;
        } else if (cli_flag(argv, i, "--json")) {
            json = 1;
        } else if (cli_flag(argv, i, "--channels")) {
            channels = 1;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            cli_error("compare: unknown option '%s'", argv[i]);
            usage(stderr);
            return CLI_USAGE;
        } else if (npaths < 2) {
            paths[npaths++] = argv[i];
        } else {
            cli_error("compare: too many inputs ('%s'); expected TEST REFERENCE", argv[i]);
            return CLI_USAGE;
        }
    }
    if (npaths != 2) {
        cli_error("compare: expected two cubemaps, TEST and REFERENCE");
        usage(stderr);
        return CLI_USAGE;
    }

    ss_load_options lo;
    ss_load_options_default(&lo);
    cli_apply_limits(&lo.limits);
    lo.all_levels = 1;
    ss_cubemap cm[2];
    ss_load_report rep[2];
    ss_error err;
    memset(cm, 0, sizeof cm);
    memset(rep, 0, sizeof rep);
    for (int i = 0; i < 2; i++)
        if (ss_load_environment(paths[i], &lo, &cm[i], &rep[i], &err) != SS_OK) {
            int rc = cli_fail(&err);
            if (i)
                ss_cubemap_free(&cm[0]);
            return rc == CLI_USAGE ? CLI_FAIL : rc;
        }
    int rc = CLI_OK;
    ss_level_metrics *m = NULL;
    if (cm[0].size != cm[1].size || cm[0].levels != cm[1].levels) {
        cli_error("compare: %s has faces of %d with %d levels but the reference %s has faces of %d with %d levels; "
                  "compare cubemaps of the same size and level count",
                  paths[0], cm[0].size, cm[0].levels, paths[1], cm[1].size, cm[1].levels);
        rc = CLI_FAIL;
        goto done;
    }
    m = calloc((size_t)cm[0].levels, sizeof *m);
    if (!m) {
        cli_error("compare: out of memory");
        rc = CLI_FAIL;
        goto done;
    }
    if (ss_compare_cubemaps(&cm[0], &cm[1], m, &err) != SS_OK) {
        cli_fail(&err);
        rc = CLI_FAIL;
        goto done;
    }
    double rough[SS_MAX_LEVELS];
    const char *meta = rep[0].levels_json[0] ? rep[0].levels_json : rep[1].levels_json;
    int have_rough = parse_roughness(meta, cm[0].levels, rough);
    if (json)
        print_json(paths[0], paths[1], &cm[0], meta, rough, have_rough, m);
    else
        print_table(paths[0], paths[1], &cm[0], rough, have_rough, m, channels);
done:
    free(m);
    ss_cubemap_free(&cm[0]);
    ss_cubemap_free(&cm[1]);
    return rc;
}
