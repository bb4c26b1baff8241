/* fit_lookup: fits the fitted lookup's table on splitsum's own training environments and writes
 * it as C source (src/lookup/lookup_table.c), bit for bit the same on every run.
 *
 *   fit_lookup -o src/lookup/lookup_table.c [--threads T]    the committed table
 *   fit_lookup --cell ggx|charlie I J                        one cell, with its errors
 *
 * The training options are the defaults of lk_fit_options_default (src/lookup/fit_env.c);
 * changing them changes the table. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lookup/fit.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int write_table(const char *path, const float *table)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp)
        return 0;
    FILE *fp = fopen(tmp, "w");
    if (!fp) {
        fprintf(stderr, "fit_lookup: %s: %s\n", tmp, strerror(errno));
        return 0;
    }
    const int n = SS_LOOKUP_TABLE_SIZE;
    fprintf(fp, "/* Written by tools/fit_lookup (src/lookup/fit.c): do not edit. The fitted lookup's table,\n"
                " * layout in splitsum/lookup.h: per texel (t_ggx, r_lod_ggx, t_charlie, r_lod_charlie), row j at\n"
                " * r = j / %d, column i at n.v = i / %d. */\n", n - 1, n - 1);
    fprintf(fp, "#include \"lookup/lookup_table.h\"\n\n");
    fprintf(fp, "const float ss_lookup_table_data[SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4] = {\n");
    for (int j = 0; j < n; j++) {
        fprintf(fp, "    /* r = %.4f */\n", (double)j / (n - 1));
        for (int i = 0; i < n; i++) {
            const float *p = table + ((size_t)j * n + i) * 4;
            fprintf(fp, "    %a, %a, %a, %a,\n", (double)p[0], (double)p[1], (double)p[2], (double)p[3]);
        }
    }
    fprintf(fp, "};\n");
    int bad = ferror(fp);
    if (fclose(fp) != 0 || bad || rename(tmp, path) != 0) {
        remove(tmp);
        fprintf(stderr, "fit_lookup: %s: write failed\n", path);
        return 0;
    }
    return 1;
}

int main(int argc, char **argv)
{
    lk_fit_options o;
    lk_fit_options_default(&o);
    const char *out = NULL;
    int cell = 0, lobe = 0, ci = 0, cj = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-o") == 0 && i + 1 < argc)
            out = argv[++i];
        else if (strcmp(argv[i], "--threads") == 0 && i + 1 < argc)
            o.threads = atoi(argv[++i]);
        else if (strcmp(argv[i], "--cell") == 0 && i + 3 < argc) {
            cell = 1;
            lobe = strcmp(argv[++i], "charlie") == 0;
            ci = atoi(argv[++i]);
            cj = atoi(argv[++i]);
        } else {
            fprintf(stderr, "usage: fit_lookup -o TABLE.c [--threads T] | --cell ggx|charlie I J\n");
            return 2;
        }
    }
    if (!out && !cell) {
        fprintf(stderr, "usage: fit_lookup -o TABLE.c [--threads T] | --cell ggx|charlie I J\n");
        return 2;
    }
    double t0 = now();
    lk_training tr;
    ss_error err;
    ss_error_clear(&err);
    if (lk_training_build(&o, &tr, &err) != SS_OK) {
        fprintf(stderr, "fit_lookup: %s\n", err.message);
        return 1;
    }
    double t1 = now();
    fprintf(stderr, "training set: %d environments x %d orientations, %.2f s\n", o.envs, o.rotations, t1 - t0);
    if (cell) {
        lk_cell c;
        lk_fit_cell(&tr, lobe ? SS_LOOKUP_CHARLIE : SS_LOOKUP_GGX, lk_grid_nov(ci), lk_grid_r(cj), &c);
        printf("%s n.v=%.4f r=%.4f: t=%.4f r_lod=%.4f mean rel L1 err %.4f (karis %.4f), %.3f s\n", lobe ? "charlie" : "ggx",
               lk_grid_nov(ci), lk_grid_r(cj), c.t, c.r_lod, c.err, c.err_karis, now() - t1);
        lk_training_free(&tr);
        return 0;
    }
    const int n = SS_LOOKUP_TABLE_SIZE;
    float *table = calloc((size_t)n * n * 4, sizeof *table);
    lk_cell *cells = calloc((size_t)2 * n * n, sizeof *cells);
    if (!table || !cells) {
        fprintf(stderr, "fit_lookup: out of memory\n");
        return 1;
    }
    lk_fit_table(&tr, table, cells);
    double t2 = now();
    for (int lb = 0; lb < 2; lb++) {
        double e = 0.0, ek = 0.0;
        for (int k = 0; k < n * n; k++) {
            e += cells[lb * n * n + k].err;
            ek += cells[lb * n * n + k].err_karis;
        }
        fprintf(stderr, "%s: mean relative L1 error %.5f (karis %.5f)\n", lb ? "charlie" : "ggx", e / (n * n),
                ek / (n * n));
    }
    fprintf(stderr, "fit: %.1f s\n", t2 - t1);
    int ok = write_table(out, table);
    free(table);
    free(cells);
    lk_training_free(&tr);
    return ok ? 0 : 1;
}
