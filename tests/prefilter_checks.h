/* Property checks shared by test_reference.c, test_convolve.c and test_fast_filter.c: each runs
 * them through ss_reference or ss_prefilter, with the method m (pc_options sets it).
 * Independent of the library's own quadrature: the expected values come from 1D adaptive
 * Simpson and fine midpoint rules written here. */
#ifndef SS_TESTS_PREFILTER_CHECKS_H
#define SS_TESTS_PREFILTER_CHECKS_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "filter/lobe.h"
#include "splitsum/io.h"
#include "splitsum/metrics.h"
#include "splitsum/prefilter.h"
#include "testutil.h"

typedef ss_status (*pc_method)(const ss_cubemap *src, const ss_prefilter_options *opt, ss_cubemap *out,
                               ss_error *err);

static int pc_small(void)
{
    const char *s = getenv("SS_SANITIZED");
    return s && *s && strcmp(s, "0") != 0;
}

static uint32_t pc_hash(uint32_t x)
{
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

/* ---- 1D quadrature of the kernel over c = n.l in [0, 1] ---- */

typedef struct pc_kernel {
    ss_lobe lobe;
    ss_weight weight;
    double alpha;
    int band; /* Legendre P_l factor, -1: none */
} pc_kernel;

static double pc_legendre(int l, double c)
{
    switch (l) {
    case 0: return 1.0;
    case 1: return c;
    case 2: return 0.5 * (3 * c * c - 1);
    default: return 0.5 * (5 * c * c * c - 3 * c);
    }
}

static double pc_f(const pc_kernel *k, double c)
{
    double w = ss_lobe_weight(k->lobe, k->weight, k->alpha, c);
    return k->band >= 0 ? w * pc_legendre(k->band, c) : w;
}

static double pc_simpson(const pc_kernel *k, double a, double b, double fa, double fm, double fb, double whole,
                         double tol, int depth)
{
    double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
    double flm = pc_f(k, lm), frm = pc_f(k, rm);
    double left = (m - a) / 6 * (fa + 4 * flm + fm), right = (b - m) / 6 * (fm + 4 * frm + fb);
    if (depth <= 0 || fabs(left + right - whole) <= 15 * tol)
        return left + right + (left + right - whole) / 15;
    return pc_simpson(k, a, m, fa, flm, fm, left, tol / 2, depth - 1) +
           pc_simpson(k, m, b, fm, frm, fb, right, tol / 2, depth - 1);
}

/* Int_0^1 W(c) [P_l(c)] dc; the narrow GGX peak sits at c = 1, so split there geometrically. */
static double pc_integral(const pc_kernel *k)
{
    double total = 0;
    /* Intervals [1 - 2^-(j-1), 1 - 2^-j] toward c = 1, then [1 - 2^-40, 1]. */
    double a = 0.0;
    for (int j = 1; j <= 41; j++) {
        double b = j == 41 ? 1.0 : 1.0 - ldexp(1.0, -j);
        double fa = pc_f(k, a), fb = pc_f(k, b), fm = pc_f(k, 0.5 * (a + b));
        double whole = (b - a) / 6 * (fa + 4 * fm + fb);
        total += pc_simpson(k, a, b, fa, fm, fb, whole, 1e-14 * (fabs(whole) + 1e-300), 40);
        a = b;
    }
    return total;
}

/* ---- cubes ---- */

typedef double (*pc_field)(const double d[3], void *user);

/* Each texel holds the mean of f over it: an nsub x nsub midpoint rule with the cube Jacobian. */
/* The mean of f over texel (face, x, y) of a face of width w: an nsub x nsub midpoint rule in
 * (s, t) weighted by the exact Jacobian (1 + s^2 + t^2)^(-3/2), f taking unit directions. */
static double pc_texel_mean(int face, int x, int y, int w, int nsub, pc_field f, void *user)
{
    double acc = 0, jw = 0;
    for (int j = 0; j < nsub; j++)
        for (int i = 0; i < nsub; i++) {
            double s = 2.0 * (x + (i + 0.5) / nsub) / w - 1, t = 2.0 * (y + (j + 0.5) / nsub) / w - 1, d[3];
            ss_face_st_to_dir(face, s, t, d);
            double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], inv = 1.0 / sqrt(r2);
            for (int a = 0; a < 3; a++)
                d[a] *= inv;
            double jac = inv * inv * inv;
            acc += jac * f(d, user);
            jw += jac;
        }
    return acc / jw;
}

static void pc_fill(ss_cubemap *cm, int nsub, pc_field f, void *user)
{
    int w = cm->size;
    for (int face = 0; face < 6; face++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                float *p = ss_cubemap_texel(cm, 0, face, x, y);
                p[0] = p[1] = p[2] = (float)pc_texel_mean(face, x, y, w, nsub, f, user);
                p[3] = 1.0f;
            }
}

static void pc_options(ss_prefilter_options *o, int size, int levels, ss_method m)
{
    ss_prefilter_options_default(o);
    o->size = size;
    o->levels = levels;
    o->threads = 2;
    o->method = m;
}

static double pc_const_field(const double d[3], void *u)
{
    (void)d;
    return *(double *)u;
}

/* A constant environment gives that constant on every level. */
static void pc_check_constant(pc_method run, ss_method m, ss_lobe lobe, int src_size, int size, double tol)
{
    ss_cubemap src, out;
    ss_error err;
    double v = 2.5;
    CHECK(ss_cubemap_alloc(&src, src_size, 1, &err) == SS_OK);
    pc_fill(&src, 1, pc_const_field, &v);
    ss_prefilter_options o;
    pc_options(&o, size, 5, m);
    o.lobe = lobe;
    ss_status st = run(&src, &o, &out, &err);
    CHECK_MSG(st == SS_OK, "%s", err.message);
    if (st == SS_OK) {
        double worst = 0;
        for (int k = 0; k < out.levels; k++) {
            int w = ss_level_size(out.size, k);
            for (size_t i = 0; i < (size_t)w * w * 6; i++)
                for (int c = 0; c < 3; c++)
                    worst = fmax(worst, fabs(out.level[k][4 * i + c] / v - 1));
        }
        CHECK_MSG(worst <= tol, "constant env, lobe %s: worst relative deviation %.3g", ss_lobe_name(lobe), worst);
        ss_cubemap_free(&out);
    }
    ss_cubemap_free(&src);
}

typedef struct pc_lobe_at {
    const pc_kernel *k;
    const double *n;
} pc_lobe_at;

static double pc_lobe_field(const double d[3], void *u)
{
    const pc_lobe_at *a = u;
    return ss_lobe_weight(a->k->lobe, a->k->weight, a->k->alpha, a->n[0] * d[0] + a->n[1] * d[1] + a->n[2] * d[2]);
}

/* Exact Int over texel (f, x, y) of W(n.l), by a fine midpoint rule with the exact Jacobian
 * rescaled to the exact solid angle. */
static double pc_texel_integral(const pc_kernel *k, int face, int x, int y, int w, const double n[3], int nsub)
{
    pc_lobe_at a = {k, n};
    return ss_texel_solid_angle(x, y, w) * pc_texel_mean(face, x, y, w, nsub, pc_lobe_field, &a);
}

/* One bright texel: level k must be L Int_texel W / Int W (the analytic lobe, normalised). */
static void pc_check_single_texel(pc_method run, ss_method m, int src_size, int size, double tol)
{
    ss_cubemap src, out;
    ss_error err;
    CHECK(ss_cubemap_alloc(&src, src_size, 1, &err) == SS_OK);
    int bf = SS_FACE_PZ, bx = src_size / 2 - 3, by = src_size / 2 + 1;
    float *p = ss_cubemap_texel(&src, 0, bf, bx, by);
    p[0] = p[1] = p[2] = 1000.0f;
    ss_prefilter_options o;
    pc_options(&o, size, 6, m);
    ss_status st = run(&src, &o, &out, &err);
    CHECK_MSG(st == SS_OK, "%s", err.message);
    if (st == SS_OK) {
        for (int k = 1; k < out.levels; k++) {
            pc_kernel kk = {SS_LOBE_GGX, SS_WEIGHT_KARIS, ss_lobe_alpha(ss_level_roughness(o.mapping, k, out.levels)), -1};
            double total = 2 * M_PI * pc_integral(&kk), worst = 0, peak = 0;
            int w = ss_level_size(out.size, k);
            /* The texels of the bright face and of the face beside it (+X). */
            int faces[2] = {SS_FACE_PZ, SS_FACE_PX};
            for (int pass = 0; pass < 2; pass++)
                for (int fi = 0; fi < 2; fi++)
                    for (int y = 0; y < w; y += (w > 8 ? 3 : 1))
                        for (int x = 0; x < w; x += (w > 8 ? 3 : 1)) {
                            float fd[3];
                            ss_texel_dir(faces[fi], x, y, w, fd);
                            double n[3] = {fd[0], fd[1], fd[2]};
                            double expect = 1000.0 * pc_texel_integral(&kk, bf, bx, by, src_size, n, 64) / total;
                            if (pass == 0) {
                                peak = fmax(peak, expect);
                                continue;
                            }
                            double got = ss_cubemap_texel(&out, k, faces[fi], x, y)[0];
                            worst = fmax(worst, fabs(got - expect) / (expect + 0.01 * peak));
                        }
            CHECK_MSG(worst <= tol, "single texel, level %d (alpha %.4f): worst relative error %.3g", k, kk.alpha,
                      worst);
        }
        ss_cubemap_free(&out);
    }
    ss_cubemap_free(&src);
}

/* L = 1 + 0.5 z + 0.8 x z: bands 0, 1, 2. Filtered exactly: band l times lambda_l (Funk-Hecke). */
static double pc_sh_field(const double d[3], void *u)
{
    (void)u;
    return 1.0 + 0.5 * d[2] + 0.8 * d[0] * d[2];
}

static void pc_check_sh(pc_method run, ss_method m, ss_lobe lobe, int src_size, int size, double tol)
{
    ss_cubemap src, out;
    ss_error err;
    CHECK(ss_cubemap_alloc(&src, src_size, 1, &err) == SS_OK);
    pc_fill(&src, 4, pc_sh_field, NULL);
    ss_prefilter_options o;
    pc_options(&o, size, 5, m);
    o.lobe = lobe;
    ss_status st = run(&src, &o, &out, &err);
    CHECK_MSG(st == SS_OK, "%s", err.message);
    if (st == SS_OK) {
        for (int k = 1; k < out.levels; k++) {
            double alpha = ss_lobe_alpha(ss_level_roughness(o.mapping, k, out.levels));
            pc_kernel kk = {lobe, SS_WEIGHT_KARIS, alpha, 0};
            double w0 = pc_integral(&kk);
            kk.band = 1;
            double l1 = pc_integral(&kk) / w0;
            kk.band = 2;
            double l2 = pc_integral(&kk) / w0;
            int w = ss_level_size(out.size, k);
            double worst = 0;
            for (int f = 0; f < 6; f++)
                for (int y = 0; y < w; y++)
                    for (int x = 0; x < w; x++) {
                        float d[3];
                        ss_texel_dir(f, x, y, w, d);
                        double expect = 1.0 + l1 * 0.5 * d[2] + l2 * 0.8 * d[0] * d[2];
                        double got = ss_cubemap_texel(&out, k, f, x, y)[1];
                        worst = fmax(worst, fabs(got - expect) / expect);
                    }
            CHECK_MSG(worst <= tol, "SH env, lobe %s level %d (alpha %.4f, lambda1 %.5f, lambda2 %.5f): worst %.3g",
                      ss_lobe_name(lobe), k, alpha, l1, l2, worst);
        }
        ss_cubemap_free(&out);
    }
    ss_cubemap_free(&src);
}

/* A varied environment: smooth field plus a few bright hashed texels. */
static void pc_fill_varied(ss_cubemap *cm)
{
    int w = cm->size;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                float d[3];
                ss_texel_dir(f, x, y, w, d);
                uint32_t h = pc_hash((uint32_t)((f * w + y) * w + x) * 2654435761u);
                float *p = ss_cubemap_texel(cm, 0, f, x, y);
                double b = (h & 1023) == 7 ? 500.0 : 0.0;
                p[0] = (float)(0.5 + 0.4 * d[0] + b + 0.2 * (h >> 24) / 255.0);
                p[1] = (float)(1.0 + 0.6 * d[1] * d[2] + b);
                p[2] = (float)(0.8 - 0.3 * d[2] + 0.5 * b);
                p[3] = 1.0f;
            }
}

/* Rotating the input by 90 degrees about +Y (a texel permutation) rotates the output:
 * R (x, y, z) = (z, y, -x). Returns the worst relative difference over levels >= 1 and the
 * luminance-free L1 ratio in *l1. */
static void pc_rotate_cube(const ss_cubemap *in, ss_cubemap *out, int level)
{
    int w = ss_level_size(in->size, level);
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                float d[3], s[3];
                ss_texel_dir(f, x, y, w, d);
                /* out(d) = in(R^-1 d), R^-1 (x, y, z) = (-z, y, x) */
                s[0] = -d[2];
                s[1] = d[1];
                s[2] = d[0];
                double u, v;
                int g = ss_dir_to_texel(s, w, &u, &v);
                int sx = (int)floor(u), sy = (int)floor(v);
                sx = sx < 0 ? 0 : sx >= w ? w - 1 : sx;
                sy = sy < 0 ? 0 : sy >= w ? w - 1 : sy;
                memcpy(ss_cubemap_texel(out, level, f, x, y), ss_cubemap_texel(in, level, g, sx, sy), 4 * sizeof(float));
            }
}

static void pc_check_rotation(pc_method run, ss_method m, int src_size, int size, double tol_max, double tol_l1)
{
    ss_cubemap a, b, oa, ob, rot;
    ss_error err;
    CHECK(ss_cubemap_alloc(&a, src_size, 1, &err) == SS_OK);
    CHECK(ss_cubemap_alloc(&b, src_size, 1, &err) == SS_OK);
    pc_fill_varied(&a);
    pc_rotate_cube(&a, &b, 0);
    ss_prefilter_options o;
    pc_options(&o, size, 5, m);
    CHECK(run(&a, &o, &oa, &err) == SS_OK);
    CHECK(run(&b, &o, &ob, &err) == SS_OK);
    CHECK(ss_cubemap_alloc(&rot, size, 5, &err) == SS_OK);
    for (int k = 1; k < oa.levels; k++) {
        pc_rotate_cube(&oa, &rot, k);
        int w = ss_level_size(size, k);
        double worst = 0, num = 0, den = 0;
        for (size_t i = 0; i < (size_t)w * w * 6 * 4; i++) {
            if ((i & 3) == 3)
                continue;
            double x = rot.level[k][i], y = ob.level[k][i];
            worst = fmax(worst, fabs(x - y) / fabs(y));
            num += fabs(x - y);
            den += fabs(y);
        }
        CHECK_MSG(worst <= tol_max && num / den <= tol_l1,
                  "rotation, level %d: worst relative %.3g (tol %g), L1 %.3g (tol %g)", k, worst, tol_max, num / den,
                  tol_l1);
    }
    ss_cubemap_free(&a);
    ss_cubemap_free(&b);
    ss_cubemap_free(&oa);
    ss_cubemap_free(&ob);
    ss_cubemap_free(&rot);
}

/* Same output, bit for bit, with 1 and 2 threads, and twice in a row. */
static void pc_check_determinism(pc_method run, ss_method m, int src_size, int size)
{
    ss_cubemap a, o1, o2, o3;
    ss_error err;
    CHECK(ss_cubemap_alloc(&a, src_size, 1, &err) == SS_OK);
    pc_fill_varied(&a);
    ss_prefilter_options o;
    pc_options(&o, size, 5, m);
    o.threads = 1;
    CHECK(run(&a, &o, &o1, &err) == SS_OK);
    o.threads = 2;
    CHECK(run(&a, &o, &o2, &err) == SS_OK);
    CHECK(run(&a, &o, &o3, &err) == SS_OK);
    size_t n = ss_cubemap_bytes(o1.size, o1.levels);
    CHECK_MSG(memcmp(o1.data, o2.data, n) == 0, "1 vs 2 threads differ");
    CHECK_MSG(memcmp(o2.data, o3.data, n) == 0, "two runs differ");
    ss_cubemap_free(&a);
    ss_cubemap_free(&o1);
    ss_cubemap_free(&o2);
    ss_cubemap_free(&o3);
}

/* An executor that raises the cancel flag after the first job of a level: the jobs that follow
 * must see it and the run must end with SS_ERR_INTERRUPTED, leaving no output. */
typedef struct pc_cancel_exec {
    volatile int flag;
    int jobs;
} pc_cancel_exec;

static void pc_cancel_run(void *user, int count, ss_job_fn job, void *ctx)
{
    pc_cancel_exec *e = user;
    for (int i = 0; i < count; i++) {
        job(ctx, i);
        e->jobs++;
        e->flag = 1;
    }
}

static void pc_check_cancel(pc_method run, ss_method m, int src_size, int size)
{
    ss_cubemap a, out;
    ss_error err;
    CHECK(ss_cubemap_alloc(&a, src_size, 1, &err) == SS_OK);
    pc_fill_varied(&a);
    ss_prefilter_options o;
    pc_options(&o, size, 5, m);
    pc_cancel_exec e = {0, 0};
    ss_executor ex = {pc_cancel_run, &e};
    o.executor = &ex;
    o.cancel = &e.flag;
    ss_status st = run(&a, &o, &out, &err);
    CHECK_MSG(st == SS_ERR_INTERRUPTED, "cancel: status %d (%s)", (int)st, err.message);
    CHECK(out.data == NULL);
    ss_cubemap_free(&a);
}

/* (inline: test_reference does not use it.) A real map from the shared data (skipped when absent), loaded at face src_size, filtered to
 * size by run and by ss_reference: rel_l1 <= 1 % per level, energy within 0.5 %, seam <= max_seam. */
static inline void pc_check_real_map(pc_method run, ss_method m, const char *rel, int src_size, int size, double max_seam)
{
    char buf[4096];
    const char *path = test_data_path(rel, buf, sizeof buf);
    if (!path)
        return;
    ss_load_options lo;
    ss_load_options_default(&lo);
    lo.face_size = src_size;
    ss_cubemap src, ref, out;
    ss_error err;
    if (ss_load_environment(path, &lo, &src, NULL, &err) != SS_OK) {
        CHECK_MSG(0, "%s", err.message);
        return;
    }
    ss_prefilter_options o;
    pc_options(&o, size, 0, m);
    CHECK(ss_reference(&src, &o, &ref, &err) == SS_OK);
    CHECK(run(&src, &o, &out, &err) == SS_OK);
    for (int k = 1; k < out.levels; k++) {
        ss_level_metrics lm;
        CHECK(ss_compare_level(&out, &ref, k, &lm, &err) == SS_OK);
        printf("real map level %d: rel_l1 %.5f energy %.5f (ref %.5f) seam %.2f\n", k, lm.rel_l1, lm.energy,
               lm.energy_ref, lm.seam.score);
        CHECK_MSG(lm.rel_l1 <= 0.01, "level %d rel_l1 %.4f", k, lm.rel_l1);
        CHECK_MSG(fabs(lm.energy / lm.energy_ref - 1) <= 0.005, "level %d energy %.5f vs %.5f", k, lm.energy,
                  lm.energy_ref);
        if (lm.width >= SS_SEAM_MIN_WIDTH)
            CHECK_MSG(lm.seam.score <= max_seam, "level %d seam %.2f", k, lm.seam.score);
    }
    ss_cubemap_free(&src);
    ss_cubemap_free(&ref);
    ss_cubemap_free(&out);
}

#endif
