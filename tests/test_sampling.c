/* The sampling system: point sets, frames, lobe sampling and pdfs, and the sampling methods'
 * estimators (constant environment, accuracy against the exact sum, thread independence). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "filter/frame.h"
#include "filter/lobe_sample.h"
#include "filter/sequence.h"
#include "splitsum/io.h"
#include "splitsum/metrics.h"
#include "splitsum/prefilter.h"
#include "testutil.h"

/* Every elementary interval of area 1/n (2^k by 2^(m-k) cells) holds exactly one point. */
static int is_02_net(ss_sequence kind, int m, const ss_seq_texel *tx)
{
    uint32_t n = 1u << m;
    int *cnt = calloc(n, sizeof *cnt);
    int ok = cnt != NULL;
    for (int k = 0; k <= m && ok; k++) {
        memset(cnt, 0, n * sizeof *cnt);
        for (uint32_t i = 0; i < n; i++) {
            double u[2];
            ss_seq_point(kind, i, n, tx, u);
            uint32_t cx = (uint32_t)(u[0] * (double)(1u << k)), cy = (uint32_t)(u[1] * (double)(1u << (m - k)));
            cnt[(cy << k) | cx]++;
        }
        for (uint32_t c = 0; c < n; c++)
            if (cnt[c] != 1)
                ok = 0;
    }
    free(cnt);
    return ok;
}

static void test_sequences(void)
{
    for (int m = 1; m <= 9; m++) {
        CHECK_MSG(is_02_net(SS_SEQUENCE_SOBOL, m, NULL), "sobol m=%d", m);
        CHECK_MSG(is_02_net(SS_SEQUENCE_HAMMERSLEY, m, NULL), "hammersley m=%d", m);
        for (uint32_t s = 0; s < 6; s++) {
            ss_seq_texel tx = {.owen = 1, .owen_seed = ss_hash32(s * 7919u + 1u)};
            CHECK_MSG(is_02_net(SS_SEQUENCE_SOBOL, m, &tx), "owen sobol m=%d seed %u", m, s);
            CHECK_MSG(is_02_net(SS_SEQUENCE_HAMMERSLEY, m, &tx), "owen hammersley m=%d seed %u", m, s);
        }
    }
    /* A plain XOR of the fixed-point bits is also a digital scramble: nets stay nets. */
    ss_seq_texel xr = {.xor_mask = {0x9e3779b9u, 0x7f4a7c15u}};
    CHECK(is_02_net(SS_SEQUENCE_SOBOL, 7, &xr));

    /* Owen scrambling changes the points (decorrelation) but not the set's quality. */
    ss_seq_texel a = {.owen = 1, .owen_seed = 1}, b = {.owen = 1, .owen_seed = 2};
    double ua[2], ub[2];
    int differ = 0;
    for (uint32_t i = 0; i < 16; i++) {
        ss_seq_point(SS_SEQUENCE_SOBOL, i, 16, &a, ua);
        ss_seq_point(SS_SEQUENCE_SOBOL, i, 16, &b, ub);
        differ += ua[0] != ub[0];
    }
    CHECK(differ >= 14);

    /* Golden-ratio set as HDRP (Golden2dSeq): x = (i + 0.5) / n, y = frac(i / phi). */
    static const int counts[] = {21, 34, 55, 89};
    for (int ci = 0; ci < 4; ci++) {
        int n = counts[ci];
        int *strata = calloc((size_t)n, sizeof *strata);
        double worst = 0.0;
        for (int i = 0; i < n; i++) {
            double u[2];
            ss_seq_point(SS_SEQUENCE_FIBONACCI, (uint32_t)i, (uint32_t)n, NULL, u);
            CHECK_NEAR(u[0], (i + 0.5) / n, 1e-9);
            double y = fmod(i * 0.6180339887498949, 1.0);
            CHECK_NEAR(u[1], y, 1e-8);
            strata[(int)(u[0] * n)]++;
        }
        for (int i = 0; i < n; i++)
            CHECK(strata[i] == 1);
        /* local discrepancy of anchored boxes [0, x) x [0, y) */
        for (int bx = 1; bx <= 10; bx++)
            for (int by = 1; by <= 10; by++) {
                int c = 0;
                for (int i = 0; i < n; i++) {
                    double u[2];
                    ss_seq_point(SS_SEQUENCE_FIBONACCI, (uint32_t)i, (uint32_t)n, NULL, u);
                    c += u[0] < bx / 10.0 && u[1] < by / 10.0;
                }
                double d = fabs(c - n * (bx / 10.0) * (by / 10.0));
                worst = d > worst ? d : worst;
            }
        CHECK_MSG(worst <= 3.0, "fibonacci n=%d discrepancy count %g", n, worst);
        free(strata);
    }
}

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void unit(double v[3])
{
    double l = sqrt(dot3(v, v));
    v[0] /= l, v[1] /= l, v[2] /= l;
}

static void check_orthonormal(ss_frame kind, const double n[3])
{
    double t[3], b[3];
    ss_frame_build(kind, n, t, b);
    CHECK_NEAR(dot3(t, t), 1.0, 1e-12);
    CHECK_NEAR(dot3(b, b), 1.0, 1e-12);
    CHECK_NEAR(dot3(t, b), 0.0, 1e-12);
    CHECK_NEAR(dot3(t, n), 0.0, 1e-12);
    CHECK_NEAR(dot3(b, n), 0.0, 1e-12);
    double c[3] = {t[1] * b[2] - t[2] * b[1], t[2] * b[0] - t[0] * b[2], t[0] * b[1] - t[1] * b[0]};
    CHECK_NEAR(dot3(c, n), 1.0, 1e-12); /* right-handed */
}

static double frame_jump(ss_frame kind, const double n0[3], const double n1[3])
{
    double t0[3], b0[3], t1[3], b1[3];
    ss_frame_build(kind, n0, t0, b0);
    ss_frame_build(kind, n1, t1, b1);
    double d = 0;
    for (int i = 0; i < 3; i++)
        d = fmax(d, fmax(fabs(t0[i] - t1[i]), fabs(b0[i] - b1[i])));
    return d;
}

static void test_frames(void)
{
    uint32_t h = 12345;
    double worst_duff = 0, worst_pixar_same_side = 0, min_pixar_cross = 1e9;
    for (int i = 0; i < 20000; i++) {
        double n[3];
        for (int k = 0; k < 3; k++) {
            h = ss_hash32(h + 1u);
            n[k] = 2.0 * (h * (1.0 / 4294967296.0)) - 1.0;
        }
        if (dot3(n, n) < 1e-6)
            continue;
        if (i % 4 == 0)
            n[2] *= 1e-3; /* many near the z = 0 circle */
        unit(n);
        check_orthonormal(SS_FRAME_DUFF, n);
        check_orthonormal(SS_FRAME_PIXAR_SIGNED, n);
        /* a neighbour 1e-6 away; DUFF is continuous away from its pole at -z */
        double m[3] = {n[0] + 1e-6, n[1] - 1e-6, n[2] + 1e-6};
        unit(m);
        if (n[2] > -0.5)
            worst_duff = fmax(worst_duff, frame_jump(SS_FRAME_DUFF, n, m));
        if (fabs(n[2]) > 1e-5 && (n[2] > 0) == (m[2] > 0) && fabs(n[2]) < 0.9)
            worst_pixar_same_side = fmax(worst_pixar_same_side, frame_jump(SS_FRAME_PIXAR_SIGNED, n, m));
        /* the same n mirrored just across z = 0 */
        if (fabs(n[2]) < 1e-3 && fabs(n[0]) > 0.5) { /* the two constructions agree only at +-Y */
            double p[3] = {n[0], n[1], 1e-9}, q[3] = {n[0], n[1], -1e-9};
            unit(p), unit(q);
            min_pixar_cross = fmin(min_pixar_cross, frame_jump(SS_FRAME_PIXAR_SIGNED, p, q));
            CHECK(frame_jump(SS_FRAME_DUFF, p, q) < 1e-6);
        }
    }
    CHECK_MSG(worst_duff < 1e-4, "duff jump %g", worst_duff);
    CHECK_MSG(worst_pixar_same_side < 1e-3, "pixar jump on one side %g", worst_pixar_same_side);
    CHECK_MSG(min_pixar_cross > 0.9, "pixar flip across z = 0 only %g", min_pixar_cross);
    /* the flip happens exactly at z = 0: +0 and the smallest positive z agree, -tiny differs */
    double a[3] = {1, 0, 0}, b[3] = {1, 0, 1e-300}, c[3] = {1, 0, -1e-300};
    CHECK(frame_jump(SS_FRAME_PIXAR_SIGNED, a, b) < 1e-12);
    CHECK(frame_jump(SS_FRAME_PIXAR_SIGNED, a, c) > 1.0);
    /* the pole itself and its neighbourhood stay orthonormal */
    double pole[3] = {0, 0, -1}, near[3] = {1e-9, 0, -1};
    unit(near);
    check_orthonormal(SS_FRAME_DUFF, pole);
    check_orthonormal(SS_FRAME_DUFF, near);
}

/* Integral of pdf(l) over n.l > 0: 2 pi Int_0^1 pdf(c) dc, midpoint rule in c. */
static double pdf_integral(const ss_lobe_sampler *ls)
{
    const int n = 2000000;
    double s = 0;
    for (int i = 0; i < n; i++)
        s += ss_lobe_sample_pdf(ls, (i + 0.5) / n);
    return 2.0 * M_PI * s / n;
}

static void test_lobes(void)
{
    const double rough[] = {0.2, 0.55, 1.0};
    for (int lobe = SS_LOBE_GGX; lobe <= SS_LOBE_LAMBERT; lobe++)
        for (int ri = 0; ri < 3; ri++)
            for (int reject = 0; reject < 2; reject++) {
                ss_prefilter_options o;
                ss_prefilter_options_default(&o);
                o.lobe = (ss_lobe)lobe;
                o.horizon_reject = reject;
                ss_lobe_sampler ls;
                ss_lobe_sampler_init(&ls, &o, rough[ri]);
                double want = 1.0;
                if (reject && lobe == SS_LOBE_GGX)
                    want = 1.0 / (1.0 + ls.a2); /* the part of the lobe above the horizon */
                if (reject && lobe == SS_LOBE_CHARLIE)
                    want = pow(0.5, 1.0 + 0.5 / ls.a);
                double got = pdf_integral(&ls);
                CHECK_MSG(fabs(got - want) < 2e-3 * want, "lobe %d r %.2f reject %d: pdf integral %.6f, want %.6f", lobe,
                          rough[ri], reject, got, want);

                /* Sampling matches the pdf: histogram of cos(theta_h) over 24 bins, framed and
                 * frame-free, for a normal in general position. */
                for (int ff = 0; ff < 2; ff++) {
                    enum { BINS = 24, N = 1 << 16 };
                    double hist[BINS] = {0}, expect[BINS] = {0};
                    double n[3] = {0.3, -0.5, 0.8}, t[3], b[3];
                    unit(n);
                    ss_frame_build(SS_FRAME_DUFF, n, t, b);
                    ss_seq_texel tx = {.owen = 1, .owen_seed = 99u + (uint32_t)ri};
                    int below = 0, bad = 0;
                    for (int i = 0; i < N; i++) {
                        double u[2], l[3];
                        ss_seq_point(SS_SEQUENCE_SOBOL, (uint32_t)i, N, &tx, u);
                        double nl = ss_lobe_sample_direction(&ls, ff, n, t, b, 0.0, u, l);
                        bad += fabs(dot3(l, l) - 1.0) > 1e-9 || fabs(dot3(l, n) - nl) > 1e-9;
                        if (nl <= 0.0) {
                            below++;
                            continue;
                        }
                        double ch = sqrt(0.5 * (1.0 + nl));
                        int bin = (int)((ch - sqrt(0.5)) / (1.0 - sqrt(0.5)) * BINS);
                        hist[bin < 0 ? 0 : bin >= BINS ? BINS - 1 : bin] += 1.0;
                    }
                    CHECK(bad == 0);
                    if (!reject || lobe == SS_LOBE_LAMBERT)
                        CHECK_MSG(below == 0, "lobe %d: %d below-horizon samples", lobe, below);
                    /* expected counts: N Int pdf(l) dl over the bin (in c = n.l) */
                    const int sub = 4000;
                    for (int k = 0; k < BINS; k++) {
                        double h0 = sqrt(0.5) + (1.0 - sqrt(0.5)) * k / BINS, h1 = h0 + (1.0 - sqrt(0.5)) / BINS;
                        double c0 = 2 * h0 * h0 - 1, c1 = 2 * h1 * h1 - 1, s = 0;
                        for (int j = 0; j < sub; j++)
                            s += ss_lobe_sample_pdf(&ls, c0 + (c1 - c0) * (j + 0.5) / sub);
                        expect[k] = N * 2.0 * M_PI * s * (c1 - c0) / sub;
                    }
                    for (int k = 0; k < BINS; k++)
                        CHECK_MSG(fabs(hist[k] - expect[k]) <= 5.0 * sqrt(expect[k]) + 3.0,
                                  "lobe %d r %.2f reject %d ff %d bin %d: %g vs %g", lobe, rough[ri], reject, ff, k,
                                  hist[k], expect[k]);
                }
            }
}

/* A smooth synthetic environment (and a constant one when c >= 0). */
static void fill_env(ss_cubemap *cm, int w, double c)
{
    ss_cubemap_alloc(cm, w, 0, NULL);
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                float d[3];
                ss_texel_dir(f, x, y, w, d);
                float *t = ss_cubemap_texel(cm, 0, f, x, y);
                if (c >= 0) {
                    t[0] = t[1] = t[2] = (float)c;
                } else {
                    t[0] = 1.5f + d[0] + 2.0f * d[1] * d[1];
                    t[1] = 1.2f + 0.5f * d[2];
                    t[2] = 0.2f + (d[1] > 0 ? d[1] : 0.0f);
                }
            }
    ss_cubemap_build_mips(cm, 0);
}

static void test_constant_env(void)
{
    ss_cubemap src;
    fill_env(&src, 16, 0.75);
    const ss_method methods[] = {SS_METHOD_BRDF, SS_METHOD_ENV, SS_METHOD_MIS};
    for (int mi = 0; mi < 3; mi++)
        for (int lobe = SS_LOBE_GGX; lobe <= SS_LOBE_LAMBERT; lobe++)
            for (int dec = SS_DECORRELATE_OWEN; dec <= SS_DECORRELATE_FRAME_FREE; dec++) {
                ss_prefilter_options o;
                ss_prefilter_options_default(&o);
                o.method = methods[mi];
                o.lobe = (ss_lobe)lobe;
                o.decorrelation = (ss_decorrelation)dec;
                o.samples = 24;
                o.threads = 1;
                ss_cubemap out;
                ss_error err;
                CHECK(ss_prefilter(&src, &o, &out, &err) == SS_OK);
                double worst = 0;
                for (int k = 0; k < out.levels; k++) {
                    int w = ss_level_size(out.size, k);
                    const float *p = out.level[k];
                    for (size_t i = 0; i < (size_t)6 * w * w; i++)
                        for (int c = 0; c < 3; c++)
                            worst = fmax(worst, fabs(p[i * 4 + c] - 0.75));
                }
                CHECK_MSG(worst <= 0.75e-5, "method %d lobe %d decorrelation %d: off by %g", (int)methods[mi], lobe,
                          dec, worst);
                ss_cubemap_free(&out);
            }
    /* the hdrp preset too */
    ss_prefilter_options o;
    ss_prefilter_options_default(&o);
    CHECK(ss_prefilter_preset(&o, "hdrp", NULL) == SS_OK);
    ss_cubemap out;
    CHECK(ss_prefilter(&src, &o, &out, NULL) == SS_OK);
    for (int k = 0; k < out.levels; k++)
        CHECK_NEAR(ss_cubemap_texel(&out, k, 0, 0, 0)[1], 0.75, 1e-5);
    ss_cubemap_free(&out);
    ss_cubemap_free(&src);
}

static double mean_rel_err(const ss_cubemap *a, const ss_cubemap *ref, int level)
{
    int w = ss_level_size(a->size, level);
    double num = 0, den = 0;
    for (size_t i = 0; i < (size_t)6 * w * w; i++)
        for (int c = 0; c < 3; c++) {
            num += fabs(a->level[level][i * 4 + c] - ref->level[level][i * 4 + c]);
            den += fabs(ref->level[level][i * 4 + c]);
        }
    return num / den;
}

static void test_accuracy_and_threads(void)
{
    int sanitized = getenv("SS_SANITIZED") != NULL;
    ss_cubemap src, ref;
    fill_env(&src, 16, -1);
    ss_prefilter_options o;
    ss_prefilter_options_default(&o);
    o.levels = 5;
    ss_error err;
    CHECK(ss_reference(&src, &o, &ref, &err) == SS_OK);
    const ss_method methods[] = {SS_METHOD_BRDF, SS_METHOD_ENV, SS_METHOD_MIS};
    const double tol[] = {0.01, 0.03, 0.01};
    for (int mi = 0; mi < 3; mi++) {
        ss_prefilter_options s = o;
        s.method = methods[mi];
        s.samples = sanitized ? 256 : 1024;
        s.threads = 1;
        ss_cubemap out1, out2;
        CHECK(ss_prefilter(&src, &s, &out1, &err) == SS_OK);
        for (int k = 1; k < out1.levels; k++) {
            double e = mean_rel_err(&out1, &ref, k);
            CHECK_MSG(e < (sanitized ? 2.0 : 1.0) * tol[mi], "method %d level %d: mean relative error %.4f",
                      (int)methods[mi], k, e);
        }
        s.threads = 2;
        CHECK(ss_prefilter(&src, &s, &out2, &err) == SS_OK);
        CHECK(memcmp(out1.data, out2.data, ss_cubemap_bytes(out1.size, out1.levels)) == 0);
        ss_cubemap_free(&out1);
        ss_cubemap_free(&out2);
    }
    /* rotation and frame-free decorrelation, Charlie: still thread-independent */
    ss_prefilter_options s = o;
    s.method = SS_METHOD_BRDF;
    s.lobe = SS_LOBE_CHARLIE;
    s.decorrelation = SS_DECORRELATE_ROTATION;
    s.samples = 32;
    ss_cubemap a, b;
    s.threads = 1;
    CHECK(ss_prefilter(&src, &s, &a, &err) == SS_OK);
    s.threads = 2;
    CHECK(ss_prefilter(&src, &s, &b, &err) == SS_OK);
    CHECK(memcmp(a.data, b.data, ss_cubemap_bytes(a.size, a.levels)) == 0);
    ss_cubemap_free(&a);
    ss_cubemap_free(&b);
    ss_cubemap_free(&ref);
    ss_cubemap_free(&src);
}

/* --target-error: a smaller target buys more samples and a smaller error (built-in sky, MIS,
 * against the exact reference). */
static void test_target_error(void)
{
    ss_error err;
    ss_cubemap src, ref, a, b;
    int size = getenv("SS_SANITIZED") || getenv("SS_VALGRIND") ? 16 : 32;
    if (ss_builtin_sky(size, &src, &err) != SS_OK) {
        CHECK(0);
        return;
    }
    ss_prefilter_options o;
    ss_prefilter_options_default(&o);
    o.threads = 2;
    o.levels = 4;
    CHECK(ss_reference(&src, &o, &ref, &err) == SS_OK);
    o.method = SS_METHOD_MIS;
    o.target_error = 0.1;
    CHECK(ss_prefilter(&src, &o, &a, &err) == SS_OK);
    o.target_error = 0.02;
    CHECK(ss_prefilter(&src, &o, &b, &err) == SS_OK);
    double ea = 0, eb = 0;
    for (int k = 1; k < 4; k++) {
        ss_level_metrics ma, mb;
        CHECK(ss_compare_level(&a, &ref, k, &ma, &err) == SS_OK && ss_compare_level(&b, &ref, k, &mb, &err) == SS_OK);
        ea += ma.rel_l1 / 3, eb += mb.rel_l1 / 3;
    }
    printf("target error 0.1: mean rel_l1 %.4f; 0.02: %.4f\n", ea, eb);
    CHECK_MSG(eb < 0.6 * ea && eb < 0.1, "target 0.02 gave %g, target 0.1 %g", eb, ea);
    ss_cubemap_free(&a);
    ss_cubemap_free(&b);
    ss_cubemap_free(&ref);
    ss_cubemap_free(&src);
}

int main(void)
{
    test_target_error();
    test_sequences();
    test_frames();
    test_lobes();
    test_constant_env();
    test_accuracy_and_threads();
    return test_finish("test_sampling");
}
