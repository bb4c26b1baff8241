/* The seam score (NOTES section 4): a column or row boundary whose mean error step stands out
 * against the boundaries next to it. A frame that flips sign along a great circle (HDRP's
 * signed pixar frame at z = 0) makes the error jump across one boundary while the steps around
 * it stay at the level of the noise, so the ratio finds it; smooth or evenly noisy error keeps
 * every ratio near 1. */
#include <math.h>
#include <stdlib.h>

#include "luminance.h"

const char *ss_face_name(int face)
{
    static const char *const names[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
    return face >= 0 && face < 6 ? names[face] : "?";
}

/* Median of n <= 4 values (mean of the two middle ones for an even count). */
static double median_small(double *v, int n)
{
    for (int i = 1; i < n; i++) /* insertion sort: n is at most 4 */
        for (int j = i; j > 0 && v[j - 1] > v[j]; j--) {
            double t = v[j];
            v[j] = v[j - 1];
            v[j - 1] = t;
        }
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Step profile of one face along one axis: step[b] for boundaries b = 1..w-1. */
static void step_profile(const double *face, int w, int axis, double *step)
{
    for (int b = 1; b < w; b++) {
        double acc = 0.0;
        for (int k = 0; k < w; k++) {
            double cur = axis == SS_SEAM_COLUMNS ? face[(size_t)k * w + b] : face[(size_t)b * w + k];
            double prev = axis == SS_SEAM_COLUMNS ? face[(size_t)k * w + b - 1] : face[(size_t)(b - 1) * w + k];
            acc += fabs(cur - prev);
        }
        step[b] = acc / w;
    }
}

ss_status ss_seam_boundary_scores(const double *e, int w, double scale, double *scores, ss_error *err)
{
    if (!e || !scores || w < 2)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "seam: invalid arguments");
    double *step = malloc(sizeof *step * (size_t)w);
    if (!step)
        return ss_error_set(err, SS_ERR_NOMEM, "seam: out of memory for a %d-texel profile", w);
    double eps = 1e-9 * fabs(scale) + 1e-300;
    for (int f = 0; f < 6; f++)
        for (int a = 0; a < 2; a++) {
            double *sc = scores + ((size_t)f * 2 + a) * w;
            step_profile(e + (size_t)f * w * w, w, a, step);
            sc[0] = NAN;
            for (int b = 1; b < w; b++) {
                double nb[4];
                int n = 0;
                for (int d = -2; d <= 2; d++) {
                    int j = b + d;
                    if (d != 0 && j >= 1 && j <= w - 1)
                        nb[n++] = step[j];
                }
                sc[b] = (step[b] + eps) / (median_small(nb, n) + eps);
            }
        }
    free(step);
    return SS_OK;
}

static void seam_clear(ss_seam_result *res)
{
    res->score = NAN;
    res->face = res->axis = res->index = -1;
    for (int f = 0; f < 6; f++)
        for (int a = 0; a < 2; a++) {
            res->face_score[f] = NAN;
            res->face_axis_score[f][a] = NAN;
            res->face_axis_index[f][a] = -1;
        }
}

/* The largest of 6 x 2 x w boundary scores (ss_seam_boundary_scores' layout), with where it is. */
static void seam_worst(const double *scores, int w, ss_seam_result *res)
{
    for (int f = 0; f < 6; f++)
        for (int a = 0; a < 2; a++) {
            const double *sc = scores + ((size_t)f * 2 + a) * w;
            double best = -1.0;
            int best_b = -1;
            for (int b = 1; b < w; b++)
                if (sc[b] > best) {
                    best = sc[b];
                    best_b = b;
                }
            res->face_axis_score[f][a] = best;
            res->face_axis_index[f][a] = best_b;
            if (!(res->face_score[f] >= best))
                res->face_score[f] = best;
            if (!(res->score >= best)) {
                res->score = best;
                res->face = f;
                res->axis = a;
                res->index = best_b;
            }
        }
}

ss_status ss_seam_score_image(const double *e, int w, double scale, ss_seam_result *res, ss_error *err)
{
    if (!e || !res || w < 1)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "seam: invalid arguments");
    seam_clear(res);
    if (w < SS_SEAM_MIN_WIDTH)
        return SS_OK;
    double *scores = malloc(sizeof *scores * 12 * (size_t)w);
    if (!scores)
        return ss_error_set(err, SS_ERR_NOMEM, "seam: out of memory for %d-texel profiles", w);
    ss_status st = ss_seam_boundary_scores(e, w, scale, scores, err);
    if (st == SS_OK)
        seam_worst(scores, w, res);
    free(scores);
    return st;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

ss_status ss_seam_fixed(const double *scores, int k, int w, ss_seam_result *res, ss_error *err)
{
    if (!scores || !res || k < 1 || w < 1)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "seam: invalid arguments");
    seam_clear(res);
    if (w < SS_SEAM_MIN_WIDTH)
        return SS_OK;
    size_t n = 12 * (size_t)w;
    double *med = malloc(sizeof *med * n), *v = malloc(sizeof *v * (size_t)k);
    if (!med || !v) {
        free(med);
        free(v);
        return ss_error_set(err, SS_ERR_NOMEM, "seam: out of memory for %d score sets", k);
    }
    for (size_t i = 0; i < n; i++) {
        for (int j = 0; j < k; j++)
            v[j] = scores[(size_t)j * n + i];
        qsort(v, (size_t)k, sizeof *v, cmp_double);
        med[i] = k % 2 ? v[k / 2] : 0.5 * (v[k / 2 - 1] + v[k / 2]);
    }
    seam_worst(med, w, res);
    free(med);
    free(v);
    return SS_OK;
}

static int same_shape(const ss_cubemap *a, const ss_cubemap *b, int level)
{
    return a && b && a->data && b->data && a->size == b->size && a->levels == b->levels && level >= 0 &&
           level < a->levels;
}

/* E = Y_out - Y_ref of one level (same shape checked by the caller), or NULL out of memory. */
static double *error_image(const ss_cubemap *out, const ss_cubemap *ref, int level, int w, ss_error *err)
{
    size_t n = (size_t)6 * w * w;
    double *e = malloc(sizeof *e * n);
    if (!e) {
        ss_error_set(err, SS_ERR_NOMEM, "seam: out of memory for a %dx%d error image", w, w);
        return NULL;
    }
    const float *po = out->level[level], *pr = ref->level[level];
    for (size_t i = 0; i < n; i++)
        e[i] = ss_luma(po + 4 * i) - ss_luma(pr + 4 * i);
    return e;
}

ss_status ss_seam_score(const ss_cubemap *out, const ss_cubemap *ref, int level, ss_seam_result *res,
                        ss_error *err)
{
    if (!same_shape(out, ref, level) || !res)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "seam: cubemaps differ in size or levels, or level %d is absent",
                            level);
    int w = ss_level_size(out->size, level);
    if (w < SS_SEAM_MIN_WIDTH)
        return ss_seam_score_image(&(double){0.0}, w, 0.0, res, err);
    double *e = error_image(out, ref, level, w, err);
    if (!e)
        return SS_ERR_NOMEM;
    ss_status st = ss_seam_score_image(e, w, ss_level_mean_luminance(ref, level), res, err);
    free(e);
    return st;
}

ss_status ss_seam_level_scores(const ss_cubemap *out, const ss_cubemap *ref, int level, double *scores,
                               ss_error *err)
{
    int w = same_shape(out, ref, level) ? ss_level_size(out->size, level) : 0;
    if (w < 2 || !scores)
        return ss_error_set(err, SS_ERR_INVALID_ARG,
                            "seam: cubemaps differ in size or levels, level %d is absent or narrower than 2", level);
    double *e = error_image(out, ref, level, w, err);
    if (!e)
        return SS_ERR_NOMEM;
    ss_status st = ss_seam_boundary_scores(e, w, ss_level_mean_luminance(ref, level), scores, err);
    free(e);
    return st;
}
