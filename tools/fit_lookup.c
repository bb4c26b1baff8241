/* fit_lookup: fits the fitted lookup's tables (one, two and four taps) on splitsum's own training
 * environments and writes them as C source (src/lookup/lookup_table.c), bit for bit the same on every run.
 *
 *   fit_lookup -o src/lookup/lookup_table.c [--threads T]    the committed tables
 *   fit_lookup --low-band -o src/lookup/lookup_table_lb.c    the tables fitted for the low-band correction
 *                                                            (every mode takes --low-band)
 *   fit_lookup --lambert-weight -o src/lookup/lookup_lambert_lb.c
 *                                                            the Lambert blend weights of the committed
 *                                                            low-band tables (lk_fit_lambert_table)
 *   fit_lookup --cell ggx|charlie I J                        one cell, with its errors
 *   fit_lookup --row ggx|charlie TAPS J [--from J0]          one row of the 1-, 2- or 4-tap table (4: ggx;
 *                                                            it continues from the committed row J - 1, or
 *                                                            with --from the rows J0 .. J in sequence from
 *                                                            the committed row J0 - 1)
 *   fit_lookup --blend TAPS R                                the committed GGX TAPS-tap table between rows:
 *                                                            the training-set error at r = R of each column
 *                                                            with the two rows' cells interpolated; R = all:
 *                                                            the mean over every half-row r = (j + 1/2) / 31
 *   fit_lookup --sheen-mix [--threads T]                     the sheen kernel experiment on a 9 x 9 grid
 *                                                            of Charlie cells (lk_fit_sheen_mix)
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
#include "lookup/lookup_table.h"
#include "splitsum/lookup.h"

#define USAGE                                                                                                          \
    "usage: fit_lookup [--low-band | --lambert-weight] -o TABLE.c [--threads T] | --cell ggx|charlie I J | --row ggx|charlie TAPS J [--from J0] | "       \
    "--blend TAPS R|all | --sheen-mix\n"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The sheen kernel experiment's cells: n.v columns and r rows (r >= 0.2, the targets' range). */
#define MIX_SIDE 9
static const int mix_col[MIX_SIDE] = {1, 5, 9, 13, 17, 21, 25, 29, 31};
static const int mix_row[MIX_SIDE] = {7, 10, 13, 16, 19, 22, 25, 28, 31};

typedef struct mix_job {
    const lk_training *tr;
    lk_sheen_mix *out;
} mix_job;

static void mix_cell(void *ctx, int index)
{
    const mix_job *j = ctx;
    lk_fit_sheen_mix(j->tr, lk_grid_nov(mix_col[index % MIX_SIDE]), lk_grid_r(mix_row[index / MIX_SIDE]), &j->out[index]);
}

static int sheen_mix(const lk_training *tr)
{
    lk_sheen_mix out[MIX_SIDE * MIX_SIDE];
    mix_job j = {tr, out};
    ss_parallel_for(tr->opt.executor, tr->opt.threads, MIX_SIDE * MIX_SIDE, mix_cell, &j);
    double sum[4] = {0};
    printf("| n.v | r | karis | 1 Charlie tap | + Lambert (a) | + GGX tap (a) |\n|---|---|---|---|---|---|\n");
    for (int k = 0; k < MIX_SIDE * MIX_SIDE; k++) {
        const lk_sheen_mix *m = &out[k];
        printf("| %.3f | %.3f | %.4f | %.4f | %.4f (%.2f) | %.4f (%.2f) |\n", lk_grid_nov(mix_col[k % MIX_SIDE]),
               lk_grid_r(mix_row[k / MIX_SIDE]), m->err_karis, m->err_one, m->err_lambert, m->a_lambert, m->err_ggx, m->a_ggx);
        sum[0] += m->err_karis;
        sum[1] += m->err_one;
        sum[2] += m->err_lambert;
        sum[3] += m->err_ggx;
    }
    printf("| mean | | %.4f | %.4f | %.4f | %.4f |\n", sum[0] / (MIX_SIDE * MIX_SIDE), sum[1] / (MIX_SIDE * MIX_SIDE),
           sum[2] / (MIX_SIDE * MIX_SIDE), sum[3] / (MIX_SIDE * MIX_SIDE));
    return 0;
}

/* The cross-row consistency measure at r (lk_blend_error) of a GGX table's rows `rows`
 * (SS_LOOKUP_TABLE_SIZE x SS_LOOKUP_TABLE_SIZE cells): the mean over the columns; per column
 * into col_err when not NULL. */
static double blend_at(const lk_training *tr, int taps, const lk_cell *rows, double r, double *col_err, double *bias)
{
    const int n = SS_LOOKUP_TABLE_SIZE;
    double y = r * (n - 1), sum = 0.0, bsum = 0.0;
    int j0 = (int)y < n - 2 ? (int)y : n - 2;
    for (int i = 0; i < n; i++) {
        double b, e = lk_blend_error(tr, taps, i, r, y - j0, &rows[j0 * n + i], &rows[(j0 + 1) * n + i], &b);
        if (col_err) {
            col_err[2 * i] = e;
            col_err[2 * i + 1] = b;
        }
        sum += e;
        bsum += b;
    }
    if (bias)
        *bias = bsum / n;
    return sum / n;
}

/* The committed tables: lookup_table.c, or lookup_table_lb.c with --low-band. */
static const float *committed(const lk_fit_options *o, int taps)
{
    return ss_lookup_table_of(taps, o->low_band);
}

/* --blend: the committed GGX table's error between its rows. */
static int blend(const lk_training *tr, int taps, const char *where)
{
    const int n = SS_LOOKUP_TABLE_SIZE;
    static lk_cell rows[SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE];
    for (int j = 0; j < n; j++)
        lk_table_row(committed(&tr->opt, 1), committed(&tr->opt, 2), committed(&tr->opt, 4), taps, j, &rows[j * n]);
    if (strcmp(where, "all") == 0) {
        double sum = 0.0;
        int count = 0;
        for (int j = 3; j + 1 < n; j++) {
            double b, e = blend_at(tr, taps, rows, (j + 0.5) / (n - 1), NULL, &b);
            printf("r = %.4f (rows %d, %d): %.5f (bias %+.5f)\n", (j + 0.5) / (n - 1), j, j + 1, e, b);
            sum += e;
            count++;
        }
        printf("ggx %d taps, mean over the half-rows r >= 3.5/31: %.5f\n", taps, sum / count);
        return 0;
    }
    double r = atof(where), col[2 * SS_LOOKUP_TABLE_SIZE], b, e = blend_at(tr, taps, rows, r, col, &b);
    for (int i = 0; i < n; i++)
        printf("n.v=%.3f err %.5f bias %+.5f\n", lk_grid_nov(i), col[2 * i], col[2 * i + 1]);
    printf("ggx %d taps at r = %.4f, rows blended: mean %.5f (bias %+.5f)\n", taps, r, e, b);
    return 0;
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
static int out_open(const char *path, ss_atomic_file *f)
{
    ss_error err;
    ss_error_clear(&err);
    if (ss_atomic_open(f, path, &err) == SS_OK)
        return 1;
    fprintf(stderr, "fit_lookup: %s\n", err.message);
    return 0;
}

static int out_commit(const char *path, ss_atomic_file *f)
{
    ss_error err;
    ss_error_clear(&err);
    if (ferror(f->fp)) {
        ss_atomic_abort(f);
        fprintf(stderr, "fit_lookup: %s: write failed\n", path);
        return 0;
    }
    if (ss_atomic_commit(f, &err) != SS_OK) {
        fprintf(stderr, "fit_lookup: %s\n", err.message);
        return 0;
    }
    return 1;
}

static int write_tables(const char *path, int low_band, const float *table, const float *table2, const float *table4)
{
    const char *sfx = low_band ? "_lb" : "";
    char name[3][64];
    snprintf(name[0], sizeof name[0], "ss_lookup_table%s_data", sfx);
    snprintf(name[1], sizeof name[1], "ss_lookup_table2%s_data", sfx);
    snprintf(name[2], sizeof name[2], "ss_lookup_table4%s_data", sfx);
    ss_atomic_file f;
    if (!out_open(path, &f))
        return 0;
    const int n = SS_LOOKUP_TABLE_SIZE;
    fprintf(f.fp, "/* Written by tools/fit_lookup%s (src/lookup/fit.c): do not edit. The fitted lookup's tables%s,\n"
                  " * layouts in splitsum/lookup.h; row j at r = (j mod %d) / %d, column i at n.v = i / %d. */\n",
            low_band ? " --low-band" : "", low_band ? " for the low-band correction" : "", n, n - 1, n - 1);
    fprintf(f.fp, "#include \"lookup/lookup_table.h\"\n\n");
    write_array(f.fp, name[0], "SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4", table, n, n);
    fprintf(f.fp, "\n");
    write_array(f.fp, name[1], "3 * SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4", table2, 3 * n, n);
    fprintf(f.fp, "\n");
    write_array(f.fp, name[2], "3 * SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4", table4, 3 * n, n);
    return out_commit(path, &f);
}

/* --lambert-weight: the beta table of the committed low-band tables, with its training-set errors. */
static int lambert_weight(const lk_training *tr, const char *path)
{
    const int n = SS_LOOKUP_TABLE_SIZE;
    float *beta = calloc((size_t)n * n * 4, sizeof *beta);
    double *err = calloc((size_t)4 * n * n * 2, sizeof *err);
    if (!beta || !err) {
        free(beta);
        free(err);
        fprintf(stderr, "fit_lookup: out of memory\n");
        return 1;
    }
    lk_fit_lambert_table(tr, ss_lookup_table_of(1, 1), ss_lookup_table_of(2, 1), ss_lookup_table_of(4, 1), beta, err);
    static const char *const name[4] = {"ggx, 1 tap", "ggx, 2 taps", "ggx, 4 taps", "charlie, 1 tap"};
    for (int v = 0; v < 4; v++) {
        double e = 0.0, e0 = 0.0, eh = 0.0, e0h = 0.0;
        int count = 0, ch = 0;
        for (int k = 0; k < n * n; k++) {
            const double *q = &err[((size_t)v * n * n + k) * 2];
            if (!isfinite(q[0]))
                continue;
            e += q[0];
            e0 += q[1];
            count++;
            if (lk_grid_r(k / n) >= 0.7) {
                eh += q[0];
                e0h += q[1];
                ch++;
            }
        }
        fprintf(stderr, "%s: mean relative L1 error %.5f with the Lambert blend (taps alone %.5f); r >= 0.7: %.5f (%.5f)\n",
                name[v], e / count, e0 / count, eh / ch, e0h / ch);
    }
    for (int j = 3; j < n; j += 4)
        fprintf(stderr, "row %2d (r = %.3f): beta at n.v = 0.01 / 0.5 / 1: ggx1 %.2f %.2f %.2f  ggx4 %.2f %.2f %.2f  charlie %.2f %.2f %.2f\n",
                j, lk_grid_r(j), (double)beta[((size_t)j * n) * 4], (double)beta[((size_t)j * n + n / 2) * 4],
                (double)beta[((size_t)j * n + n - 1) * 4], (double)beta[((size_t)j * n) * 4 + 2],
                (double)beta[((size_t)j * n + n / 2) * 4 + 2], (double)beta[((size_t)j * n + n - 1) * 4 + 2],
                (double)beta[((size_t)j * n) * 4 + 3], (double)beta[((size_t)j * n + n / 2) * 4 + 3],
                (double)beta[((size_t)j * n + n - 1) * 4 + 3]);
    free(err);
    ss_atomic_file f;
    if (!out_open(path, &f)) {
        free(beta);
        return 1;
    }
    fprintf(f.fp, "/* Written by tools/fit_lookup --lambert-weight (src/lookup/fit.c): do not edit. The Lambert blend\n"
                  " * weights of the low-band tables (splitsum/lookup.h, ss_lookup_lambert_weight): channels GGX 1 tap, 2 taps,\n"
                  " * 4 taps, Charlie 1 tap; row j at r = j / %d, column i at n.v = i / %d. */\n",
            n - 1, n - 1);
    fprintf(f.fp, "#include \"lookup/lookup_table.h\"\n\n");
    write_array(f.fp, "ss_lookup_lambert_lb_data", "SS_LOOKUP_TABLE_SIZE * SS_LOOKUP_TABLE_SIZE * 4", beta, n, n);
    free(beta);
    return out_commit(path, &f) ? 0 : 1;
}

int main(int argc, char **argv)
{
    lk_fit_options o;
    lk_fit_options_default(&o);
    const char *out = NULL;
    int cell = 0, row = 0, taps = 1, lobe = 0, ci = 0, cj = 0, mix = 0, from = -1, lw = 0;
    const char *blend_r = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-o") == 0 && i + 1 < argc)
            out = argv[++i];
        else if (strcmp(argv[i], "--low-band") == 0)
            o.low_band = 1;
        else if (strcmp(argv[i], "--sheen-mix") == 0)
            mix = o.lambert = 1;
        else if (strcmp(argv[i], "--lambert-weight") == 0)
            lw = o.low_band = o.lambert = 1;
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
            taps = atoi(argv[++i]);
            taps = taps == 2 || (taps == 4 && !lobe) ? taps : 1;
            cj = atoi(argv[++i]);
        } else if (strcmp(argv[i], "--from") == 0 && i + 1 < argc) {
            from = atoi(argv[++i]);
        } else if (strcmp(argv[i], "--blend") == 0 && i + 2 < argc) {
            taps = atoi(argv[++i]);
            taps = taps == 2 || taps == 4 ? taps : 1;
            blend_r = argv[++i];
        } else {
            fputs(USAGE, stderr);
            return 2;
        }
    }
    if (!out && !cell && !row && !mix && !blend_r) {
        fputs(USAGE, stderr);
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
    if (lw) {
        int rc = out ? lambert_weight(&tr, out) : 2;
        fprintf(stderr, "Lambert blend weights: %.1f s\n", now() - t1);
        lk_training_free(&tr);
        return rc;
    }
    if (mix) {
        int rc = sheen_mix(&tr);
        fprintf(stderr, "sheen kernel experiment: %.1f s\n", now() - t1);
        lk_training_free(&tr);
        return rc;
    }
    if (cell) {
        lk_cell c;
        lk_fit_cell(&tr, lobe ? SS_LOOKUP_CHARLIE : SS_LOOKUP_GGX, lk_grid_nov(ci), lk_grid_r(cj), &c);
        printf("%s n.v=%.4f r=%.4f: t=%.4f r_lod=%.4f mean rel L1 err %.4f (karis %.4f), %.3f s\n", lobe ? "charlie" : "ggx",
               lk_grid_nov(ci), lk_grid_r(cj), c.t[0], c.r_lod[0], c.err, c.err_karis, now() - t1);
        lk_training_free(&tr);
        return 0;
    }
    const int n = SS_LOOKUP_TABLE_SIZE;
    if (blend_r) {
        int rc = blend(&tr, taps, blend_r);
        fprintf(stderr, "blend: %.1f s\n", now() - t1);
        lk_training_free(&tr);
        return rc;
    }
    if (row) {
        ss_lookup_lobe lb = lobe ? SS_LOOKUP_CHARLIE : SS_LOOKUP_GGX;
        lk_cell c[SS_LOOKUP_TABLE_SIZE], prev[SS_LOOKUP_TABLE_SIZE];
        int j0 = from >= 0 && from <= cj ? from : cj;
        for (int j = j0; j <= cj; j++) { /* a 4-tap chain continues from the committed row before j0 */
            if (j == j0 && j > 0)
                lk_table_row(committed(&o, 1), committed(&o, 2), committed(&o, 4), taps, j - 1, prev);
            else if (j > j0)
                memcpy(prev, c, sizeof prev);
            lk_fit_row(&tr, lb, taps, j, prev, c);
            if (j > j0 && lb == SS_LOOKUP_GGX) {
                double sum = 0.0, y = 0.5;
                for (int i = 0; i < n; i++)
                    sum += lk_blend_error(&tr, taps, i, lk_grid_r(j - 1) + y / (n - 1), y, &prev[i], &c[i], NULL);
                fprintf(stderr, "rows %d, %d blended at r = %.4f: mean err %.5f\n", j - 1, j, lk_grid_r(j - 1) + y / (n - 1),
                        sum / n);
            }
        }
        for (int i = 0; i < n; i++)
            if (taps == 4)
                printf("n.v=%.3f t %.4f %.4f %.4f %.4f r_lod %.4f %.4f %.4f %.4f w %.3f %.3f %.3f %.3f err %.4f (karis %.4f)\n",
                       lk_grid_nov(i), c[i].t[0], c[i].t[1], c[i].t[2], c[i].t[3], c[i].r_lod[0], c[i].r_lod[1], c[i].r_lod[2],
                       c[i].r_lod[3], c[i].w[0], c[i].w[1], c[i].w[2], c[i].w[3], c[i].err, c[i].err_karis);
            else
                printf("n.v=%.3f t %.4f %.4f r_lod %.4f %.4f w %.3f err %.4f (karis %.4f)\n", lk_grid_nov(i), c[i].t[0],
                       c[i].t[1], c[i].r_lod[0], c[i].r_lod[1], c[i].w[0], c[i].err, c[i].err_karis);
        fprintf(stderr, "row: %.2f s\n", now() - t1);
        lk_training_free(&tr);
        return 0;
    }
    float *table = calloc((size_t)n * n * 4, sizeof *table), *table2 = calloc((size_t)3 * n * n * 4, sizeof *table2);
    float *table4 = calloc((size_t)3 * n * n * 4, sizeof *table4);
    lk_cell *cells = calloc((size_t)5 * n * n, sizeof *cells);
    if (!table || !table2 || !table4 || !cells) {
        fprintf(stderr, "fit_lookup: out of memory\n");
        return 1;
    }
    lk_fit_table(&tr, table, table2, table4, cells);
    double t2 = now();
    /* the cross-row consistency where the first 4-tap table failed: r = 0.4, between rows 12 and 13 */
    for (int set = 1; set <= 4; set += 3) {
        double b, e = blend_at(&tr, set == 1 ? 2 : 4, &cells[(size_t)set * n * n], 0.4, NULL, &b);
        fprintf(stderr, "ggx, %d taps at r = 0.4, rows 12 and 13 blended: mean relative L1 error %.5f, bias %+.5f\n",
                set == 1 ? 2 : 4, e, b);
    }
    /* the training-set error of every table, over the whole grid and over r >= 0.2 (the targets' range) */
    static const char *const set_name[5] = {"ggx, 1 tap", "ggx, 2 taps", "charlie, 1 tap", "charlie, 2 taps", "ggx, 4 taps"};
    for (int set = 0; set < 5; set++) {
        double e = 0.0, ek = 0.0, er = 0.0, ekr = 0.0;
        int nr = 0;
        for (int k = 0; k < n * n; k++) {
            const lk_cell *c = &cells[set * n * n + k];
            e += c->err;
            ek += c->err_karis;
            if (lk_grid_r(k / n) >= 0.2) {
                er += c->err;
                ekr += c->err_karis;
                nr++;
            }
        }
        fprintf(stderr, "%s: mean relative L1 error %.5f (karis %.5f); r >= 0.2: %.5f (karis %.5f)\n", set_name[set],
                e / (n * n), ek / (n * n), er / nr, ekr / nr);
    }
    fprintf(stderr, "fit: %.1f s\n", t2 - t1);
    int ok = write_tables(out, o.low_band, table, table2, table4);
    free(table);
    free(table2);
    free(table4);
    free(cells);
    lk_training_free(&tr);
    return ok ? 0 : 1;
}
