/* bench_decorrelation: the seed's per-texel decorrelations side by side on one map, one
 * sampling method and sample count: error, seam, and where the error's power lies.
 *
 *   bench_decorrelation MAP [--size N (64)] [--method brdf|env|mis] [--samples S (64)]
 *                           [--decorrelations owen,rotation,cranley-patterson,blue-noise,none]
 *                           [--threads T (2)]
 *
 * Per decorrelation: the mean rel_l1 over the filtered levels against ss_reference, the worst
 * seam (levels >= 32 wide, docs/metrics.md), and the share of the noise's power at low
 * frequencies: the noise is the first seed's level 1 minus the mean of SEEDS runs with other
 * seeds (the estimator's expectation, its bias included, cancels), in luminance over the mean
 * luminance, per face; of its 2D power spectrum, the share below a radius of W/8 (white noise:
 * its share by area, pi/64 = 4.9 %; blue noise, which pushes the error to high frequencies
 * where the eye and a downstream filter see less of it: less). */
#define SEEDS 8
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "splitsum/io.h"
#include "splitsum/metrics.h"
#include "splitsum/prefilter.h"

static double lum(const float *p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

/* Low-frequency share of level `level`'s luminance error, averaged over the faces. */
static double low_share(const ss_cubemap *out, const ss_cubemap *ref, int level)
{
    int w = ss_level_size(out->size, level);
    size_t t = (size_t)w * w;
    double *e = malloc(t * sizeof *e), share = 0, mref = 0;
    if (!e)
        return NAN;
    for (int f = 0; f < 6; f++)
        for (size_t i = 0; i < t; i++)
            mref += lum(ss_cubemap_face(ref, level, f) + 4 * i) / (6.0 * t);
    for (int f = 0; f < 6; f++) {
        const float *o = ss_cubemap_face(out, level, f), *r = ss_cubemap_face(ref, level, f);
        double mean = 0;
        for (size_t i = 0; i < t; i++)
            mean += (e[i] = (lum(o + 4 * i) - lum(r + 4 * i)) / mref) / t;
        for (size_t i = 0; i < t; i++)
            e[i] -= mean;
        double low = 0, all = 0;
        for (int ky = 0; ky < w; ky++)
            for (int kx = 0; kx < w; kx++) {
                if (!kx && !ky)
                    continue;
                double re = 0, im = 0;
                for (int y = 0; y < w; y++) {
                    double ay = 2.0 * M_PI * ky * y / w;
                    for (int x = 0; x < w; x++) {
                        double a = ay + 2.0 * M_PI * kx * x / w;
                        re += e[y * w + x] * cos(a), im -= e[y * w + x] * sin(a);
                    }
                }
                int fx = kx < w - kx ? kx : w - kx, fy = ky < w - ky ? ky : w - ky;
                double p = re * re + im * im;
                all += p;
                if (fx * fx + fy * fy < (w / 8) * (w / 8))
                    low += p;
            }
        share += all > 0 ? low / all / 6.0 : 0.0;
    }
    free(e);
    return share;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_decorrelation MAP [--size N] [--method M] [--samples S] "
                        "[--decorrelations a,b,...] [--threads T]\n");
        return 2;
    }
    const char *map = argv[1], *method = "brdf";
    char decor[512] = "owen,rotation,cranley-patterson,blue-noise,none";
    int size = 64, samples = 64, threads = 2;
    for (int i = 2; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--size"))
            size = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--method"))
            method = argv[i + 1];
        else if (!strcmp(argv[i], "--samples"))
            samples = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--decorrelations"))
            snprintf(decor, sizeof decor, "%s", argv[i + 1]);
        else if (!strcmp(argv[i], "--threads"))
            threads = atoi(argv[i + 1]);
        else {
            fprintf(stderr, "bench_decorrelation: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    ss_error err;
    ss_load_options lo;
    ss_load_options_default(&lo);
    lo.face_size = size;
    ss_cubemap src, ref;
    if (ss_load_environment(map, &lo, &src, NULL, &err) != SS_OK) {
        fprintf(stderr, "bench_decorrelation: %s\n", err.message);
        return 1;
    }
    ss_prefilter_options o;
    ss_prefilter_options_default(&o);
    o.size = size;
    o.threads = threads;
    if (ss_reference(&src, &o, &ref, &err) != SS_OK) {
        fprintf(stderr, "bench_decorrelation: %s\n", err.message);
        return 1;
    }
    int m = ss_parse_method(method);
    if (m < 0) {
        fprintf(stderr, "bench_decorrelation: unknown method %s\n", method);
        return 2;
    }
    printf("bench_decorrelation: %s, %d from %d, method %s, %d samples per texel, Sobol\n\n", map, size, src.size,
           method, samples);
    printf("| decorrelation | mean rel_l1 (levels 1-%d) | worst seam (>= 32 wide) | noise power below W/8, level 1 |\n"
           "|---|---|---|---|\n",
           ref.levels - 1);
    for (char *tok = strtok(decor, ","); tok; tok = strtok(NULL, ",")) {
        int d = ss_parse_decorrelation(tok);
        if (d < 0) {
            printf("| %s | unknown | | |\n", tok);
            continue;
        }
        o.method = (ss_method)m;
        o.samples = samples;
        o.decorrelation = (ss_decorrelation)d;
        ss_cubemap out;
        if (ss_prefilter(&src, &o, &out, &err) != SS_OK) {
            printf("| %s | failed: %s | | |\n", tok, err.message);
            continue;
        }
        double mean = 0, seam = 0;
        int n = 0;
        for (int k = 1; k < out.levels; k++) {
            ss_level_metrics lm;
            if (ss_compare_level(&out, &ref, k, &lm, &err) != SS_OK)
                continue;
            mean += lm.rel_l1, n++;
            if (isfinite(lm.seam.score) && ss_level_size(size, k) >= 32 && lm.seam.score > seam)
                seam = lm.seam.score;
        }
        /* The expectation: the mean of SEEDS - 1 runs with other seeds. */
        ss_cubemap avg;
        double share = NAN;
        if (ss_cubemap_alloc(&avg, size, out.levels, &err) == SS_OK) {
            size_t nf = ss_cubemap_bytes(size, out.levels) / sizeof(float);
            memset(avg.data, 0, nf * sizeof(float));
            int ok = 1;
            for (int sd = 1; sd < SEEDS && ok; sd++) {
                ss_cubemap other;
                o.seed = 1000u + (uint32_t)sd;
                if (!(ok = ss_prefilter(&src, &o, &other, &err) == SS_OK))
                    break;
                for (size_t i = 0; i < nf; i++)
                    avg.data[i] += other.data[i] / (SEEDS - 1);
                ss_cubemap_free(&other);
            }
            o.seed = 0;
            if (ok)
                share = low_share(&out, &avg, 1);
            ss_cubemap_free(&avg);
        }
        printf("| %s | %.4f | %.2f | %.2f %% |\n", tok, n ? mean / n : NAN, seam, 100.0 * share);
        fflush(stdout);
        ss_cubemap_free(&out);
    }
    ss_cubemap_free(&ref);
    ss_cubemap_free(&src);
    return 0;
}
