/* fit_lookup: fits the fitted lookup's tables (one tap, two taps) on splitsum's own training
 * environments and writes them as C source (src/lookup/lookup_table.c), bit for bit the same on every run.
 *
 *   fit_lookup -o src/lookup/lookup_table.c [--threads T]    the committed tables
 *   fit_lookup --cell ggx|charlie I J                        one cell, with its errors
 *   fit_lookup --row ggx|charlie TAPS J                      one row of the 1- or 2-tap table
 *
 * The training options are the defaults of lk_fit_options_default (src/lookup/fit_env.c);
 * changing them changes the table. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "io/formats.h"
#include "lookup/fit.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void write_array(FILE *fp, const char *name, const char *size, const float *data, int rows, int n)
{
    fprintf(fp, "const float %s[%s] = {\n", name, size);
    for (int j = 0; j < rows; j++) {
        fprintf(fp, "    /* row %d: r = %.4f */\n", j, (double)(j % n) / (n - 1));
        for (int i = 0; i < n; i++) {
            const float *p = data + ((size_t)j * n + i) * 4;
            fprintf(fp, "    %a, %a, %a, %a,\n", (double)p[0], (double)p[1], (double)p[2], (double)p[3]);
        }
    }
    fprintf(fp, "};\n");
}

/* Through the library's atomic writer: a failed run never leaves half a table behind. */
static int write_tables(const char *path, const float *table, const float *table2)
{
    ss_error err;
    ss_error_clear(&err);
    ss_atomic_file f;
    if (ss_atomic_open(&f, path, &err) != SS_OK) {
        fprintf(stderr, "fit_lookup: %s\n", err.message);
        return 0;
    }
    const int n = SS_LOOKUP_TABLE_SIZE;
    fprintf(f.fp, "/* Written by tools/fit_lookup (src/lookup/fit.c): do not edit. The fitted lookup's tables,\n"
                  " * layouts in splitsum/lookup.h; row j at r = (j mod %d) / %d, column i at n.v = i / %d. */\n",
            n, n - 1, n - 1);
    fprintf(f.fp, "#include \"lookup/lookup_table.h\"\n\n");
    write_array(f.fp, "ss_lookup_table_data", "SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4", table, n, n);
    fprintf(f.fp, "\n");
    write_array(f.fp, "ss_lookup_table2_data", "3 * SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4", table2, 3 * n, n);
    if (ferror(f.fp)) {
        ss_atomic_abort(&f);
        fprintf(stderr, "fit_lookup: %s: write failed\n", path);
        return 0;
    }
    if (ss_atomic_commit(&f, &err) != SS_OK) {
        fprintf(stderr, "fit_lookup: %s\n", err.message);
        return 0;
    }
    return 1;
}

int main(int argc, char **argv)
{
    lk_fit_options o;
    lk_fit_options_default(&o);
    const char *out = NULL;
    int cell = 0, row = 0, taps = 1, lobe = 0, ci = 0, cj = 0;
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
        } else if (strcmp(argv[i], "--row") == 0 && i + 3 < argc) {
            row = 1;
            lobe = strcmp(argv[++i], "charlie") == 0;
            taps = atoi(argv[++i]) == 2 ? 2 : 1;
            cj = atoi(argv[++i]);
        } else {
            fprintf(stderr, "usage: fit_lookup -o TABLE.c [--threads T] | --cell ggx|charlie I J | --row ggx|charlie TAPS J\n");
            return 2;
        }
    }
    if (!out && !cell && !row) {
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
               lk_grid_nov(ci), lk_grid_r(cj), c.t[0], c.r_lod[0], c.err, c.err_karis, now() - t1);
        lk_training_free(&tr);
        return 0;
    }
    const int n = SS_LOOKUP_TABLE_SIZE;
    if (row) {
        lk_cell c[SS_LOOKUP_TABLE_SIZE];
        lk_fit_row(&tr, lobe ? SS_LOOKUP_CHARLIE : SS_LOOKUP_GGX, taps, cj, c);
        for (int i = 0; i < n; i++)
            printf("n.v=%.3f t %.4f %.4f r_lod %.4f %.4f w %.3f err %.4f (karis %.4f)\n", lk_grid_nov(i), c[i].t[0], c[i].t[1],
                   c[i].r_lod[0], c[i].r_lod[1], c[i].w, c[i].err, c[i].err_karis);
        fprintf(stderr, "row: %.2f s\n", now() - t1);
        lk_training_free(&tr);
        return 0;
    }
    float *table = calloc((size_t)n * n * 4, sizeof *table), *table2 = calloc((size_t)3 * n * n * 4, sizeof *table2);
    lk_cell *cells = calloc((size_t)4 * n * n, sizeof *cells);
    if (!table || !table2 || !cells) {
        fprintf(stderr, "fit_lookup: out of memory\n");
        return 1;
    }
    lk_fit_table(&tr, table, table2, cells);
    double t2 = now();
    for (int set = 0; set < 4; set++) {
        double e = 0.0, ek = 0.0;
        for (int k = 0; k < n * n; k++) {
            e += cells[set * n * n + k].err;
            ek += cells[set * n * n + k].err_karis;
        }
        fprintf(stderr, "%s, %d tap%s: mean relative L1 error %.5f (karis %.5f)\n", set / 2 ? "charlie" : "ggx",
                set % 2 + 1, set % 2 ? "s" : "", e / (n * n), ek / (n * n));
    }
    fprintf(stderr, "fit: %.1f s\n", t2 - t1);
    int ok = write_tables(out, table, table2);
    free(table);
    free(table2);
    free(cells);
    lk_training_free(&tr);
    return ok ? 0 : 1;
}
