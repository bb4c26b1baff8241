/* How far can a 1-tap lookup go? The floor under every one-fetch table (splitsum/render.h's
 * ss_render_oracle_fit), beside the peers' lookups and the fitted one, on several bakes:
 *
 *   bench_lookup_floor BAKE_DIR... [--bins N] [--bias W] [--samples N] [--size W] [--threads T]
 *
 * Each bake is rendered (metal and sheen, every lookup, and the sheen read at n) with one seed, so
 * every column below is scored against the same truth. Then the floor is fitted three ways:
 *   own     to that render alone: loose, a bin near n.v = 1 sees a small patch of the map
 *   joint   to all of them at once: no single table can do better on these maps
 *   others  to all the others (leave one out): a table fitted to other real maps, on this one
 *   joint, bias-weighted  as joint, each bin's |signed error| per map weighing BIAS (default 4)
 *           times beside its L1 error: the floor of tables that keep the mean as well
 * Printed per map and sphere: rel_l1 / rel_mean, and each as a multiple of the best peer's rel_l1
 * (metal: the best of karis, filament, frostbite, hdrp; sheen: the better of R and n). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "splitsum/render.h"

#define MAX_MAPS 16

typedef struct map_run {
    const char *dir;
    ss_render_set set;
    ss_render_result res, at_n;
    ss_render_oracle own, joint, others, unbiased;
} map_run;

static int render_map(map_run *m, const ss_render_options *base, ss_error *err)
{
    if (ss_render_set_load_bake(m->dir, NULL, &m->set, err) != SS_OK)
        return 0;
    ss_render_options ro = *base;
    ro.lookups = SS_LOOKUP_COUNT;
    for (int k = 0; k < SS_LOOKUP_COUNT; k++)
        ro.lookup[k] = (ss_lookup)k;
    if (ss_render(&m->set, &ro, &m->res, err) != SS_OK)
        return 0;
    ss_render_options rn = *base;
    rn.materials = SS_RENDER_SHEEN;
    rn.sheen_at_normal = 1;
    rn.oracle_bins = 0;
    return ss_render(&m->set, &rn, &m->at_n, err) == SS_OK;
}

static const ss_render_sphere *sheen_at_n(const map_run *m, double r)
{
    for (int k = 0; k < m->at_n.spheres; k++)
        if (m->at_n.sphere[0][k].roughness == r)
            return &m->at_n.sphere[0][k];
    return NULL;
}

static double best_peer(const map_run *m, int s)
{
    const ss_render_sphere *sp = &m->res.sphere[0][s];
    double best = sp->rel_l1;
    if (sp->material == SS_RENDER_SHEEN) {
        const ss_render_sphere *n = sheen_at_n(m, sp->roughness);
        return n && n->rel_l1 < best ? n->rel_l1 : best;
    }
    for (int k = 1; k < m->res.lookups; k++)
        if (m->res.lookup[k] != SS_LOOKUP_FITTED && m->res.sphere[k][s].rel_l1 < best)
            best = m->res.sphere[k][s].rel_l1;
    return best;
}

static void print_map(const map_run *m)
{
    printf("\n### %s (%d n.v bins)\n\n", m->dir, m->own.bins);
    printf("| material | r | best peer | fitted, 1 tap | floor: own | floor: joint | floor: others | floor: joint, "
           "bias-weighted |\n");
    printf("|---|---|---|---|---|---|---|---|\n");
    for (int s = 0; s < m->res.spheres; s++) {
        const ss_render_sphere *sp = &m->res.sphere[0][s];
        if (sp->roughness < 0.1)
            continue;
        double b = best_peer(m, s);
        const ss_render_sphere *col[5] = {&m->res.sphere[SS_LOOKUP_FITTED][s], &m->own.sphere[s], &m->joint.sphere[s],
                                          &m->others.sphere[s], &m->unbiased.sphere[s]};
        printf("| %s | %.1f | %.3f |", ss_render_material_name(sp->material), sp->roughness, b);
        for (int c = 0; c < 5; c++)
            printf(" %.3f / %+.3f (%.2f x) |", col[c]->rel_l1, col[c]->rel_mean, b > 0 ? col[c]->rel_l1 / b : 0.0);
        printf("\n");
    }
}

int main(int argc, char **argv)
{
    ss_render_options ro;
    ss_render_options_default(&ro);
    ro.size = 384;
    ro.samples = 1024;
    ro.materials = SS_RENDER_METAL | SS_RENDER_SHEEN;
    ro.oracle_bins = 64;
    double bias = 4.0;
    static map_run maps[MAX_MAPS];
    int count = 0;
    for (int i = 1; i < argc; i++) {
        if (i + 1 < argc && strcmp(argv[i], "--bins") == 0)
            ro.oracle_bins = atoi(argv[++i]);
        else if (i + 1 < argc && strcmp(argv[i], "--samples") == 0)
            ro.samples = atoi(argv[++i]);
        else if (i + 1 < argc && strcmp(argv[i], "--size") == 0)
            ro.size = atoi(argv[++i]);
        else if (i + 1 < argc && strcmp(argv[i], "--bias") == 0)
            bias = atof(argv[++i]);
        else if (i + 1 < argc && strcmp(argv[i], "--threads") == 0)
            ro.threads = atoi(argv[++i]);
        else if (argv[i][0] == '-' || count == MAX_MAPS) {
            fprintf(stderr, "usage: bench_lookup_floor BAKE_DIR... (at most %d) [--bins N] [--bias W] [--samples N] "
                            "[--size W] [--threads T]\n", MAX_MAPS);
            return 2;
        } else
            maps[count++].dir = argv[i];
    }
    if (count < 2) {
        fprintf(stderr, "bench_lookup_floor: give at least two bakes (the joint and leave-one-out fits need them)\n");
        return 2;
    }
    ss_error err;
    ss_error_clear(&err);
    for (int m = 0; m < count; m++) {
        if (!render_map(&maps[m], &ro, &err)) {
            fprintf(stderr, "bench_lookup_floor: %s: %s\n", maps[m].dir, err.message);
            return 1;
        }
        maps[m].own = maps[m].res.oracle;
        memset(&maps[m].res.oracle, 0, sizeof maps[m].res.oracle);
        fprintf(stderr, "rendered %s\n", maps[m].dir);
    }
    const ss_render_set *sets[MAX_MAPS];
    const ss_render_result *res[MAX_MAPS];
    for (int m = 0; m < count; m++) {
        sets[m] = &maps[m].set;
        res[m] = &maps[m].res;
    }
    static ss_render_oracle out[MAX_MAPS];
    unsigned all = (1u << count) - 1u;
    for (int pass = 0; pass < 2; pass++) {
        if (ss_render_oracle_fit(sets, res, count, all, ro.oracle_bins, pass ? bias : 0.0, ro.threads, NULL, out, &err) !=
            SS_OK) {
            fprintf(stderr, "bench_lookup_floor: %s\n", err.message);
            return 1;
        }
        for (int m = 0; m < count; m++)
            *(pass ? &maps[m].unbiased : &maps[m].joint) = out[m];
    }
    for (int m = 0; m < count; m++) {
        if (ss_render_oracle_fit(sets, res, count, all & ~(1u << m), ro.oracle_bins, 0.0, ro.threads, NULL, out, &err) !=
            SS_OK) {
            fprintf(stderr, "bench_lookup_floor: %s\n", err.message);
            return 1;
        }
        maps[m].others = out[m];
        for (int q = 0; q < count; q++)
            if (q != m)
                ss_render_oracle_free(&out[q]);
        fprintf(stderr, "left out %s\n", maps[m].dir);
    }
    printf("1-tap floor: %d + %d samples, panel %d, bias weight %g, rel_l1 / rel_mean (x the best peer's rel_l1)\n",
           ro.samples, ro.samples, ro.size, bias);
    for (int m = 0; m < count; m++) {
        print_map(&maps[m]);
        ss_render_oracle_free(&maps[m].own);
        ss_render_oracle_free(&maps[m].joint);
        ss_render_oracle_free(&maps[m].others);
        ss_render_oracle_free(&maps[m].unbiased);
        ss_render_result_free(&maps[m].res);
        ss_render_result_free(&maps[m].at_n);
        ss_render_set_free(&maps[m].set);
    }
    return 0;
}
