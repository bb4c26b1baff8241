/* Metrics (src/metrics) on synthetic cubes whose answers are known: identical, scaled, smooth
 * error, a sign flip down one face's centre column, hash noise, and face-edge steps. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "splitsum/metrics.h"
#include "testutil.h"

typedef double (*dir_fn)(const float d[3], int face, int x, int y, int w);

/* Fills every level of cm with rgb = fn * (1, 0.8, 0.6). */
static void fill(ss_cubemap *cm, dir_fn fn)
{
    for (int k = 0; k < cm->levels; k++) {
        int w = ss_level_size(cm->size, k);
        for (int f = 0; f < 6; f++)
            for (int y = 0; y < w; y++)
                for (int x = 0; x < w; x++) {
                    float d[3];
                    ss_texel_dir(f, x, y, w, d);
                    double v = fn(d, f, x, y, w);
                    float *p = ss_cubemap_texel(cm, k, f, x, y);
                    p[0] = (float)v;
                    p[1] = (float)(0.8 * v);
                    p[2] = (float)(0.6 * v);
                }
    }
}

static double smooth_sky(const float d[3], int face, int x, int y, int w)
{
    (void)face, (void)x, (void)y, (void)w;
    return 1.0 + 0.5 * d[1] + 0.25 * d[0] * d[2] + 0.1 * d[0];
}

static double smooth_error(const float d[3], int face, int x, int y, int w)
{
    return smooth_sky(d, face, x, y, w) + 0.05 * (d[0] + 0.3 * d[1] * d[1] + 0.2 * d[2] * d[0]);
}

/* Smooth error everywhere, and on +X an error whose sign flips between the two halves. */
static double flip_error(const float d[3], int face, int x, int y, int w)
{
    double e = 0.05 * (1.0 + 0.5 * d[1]);
    if (face == SS_FACE_PX)
        e = x < w / 2 ? e : -e;
    else
        e = 0.05 * (d[0] + 0.3 * d[1] * d[1]);
    return smooth_sky(d, face, x, y, w) + e;
}

static uint32_t hash3(uint32_t a, uint32_t b, uint32_t c)
{
    uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u ^ (c + 0x165667B1u) * 0xC2B2AE3Du;
    h ^= h >> 16;
    h *= 0x7FEB352Du;
    h ^= h >> 15;
    h *= 0x846CA68Bu;
    h ^= h >> 16;
    return h;
}

static double noisy_error(const float d[3], int face, int x, int y, int w)
{
    double u = hash3((uint32_t)face, (uint32_t)x, (uint32_t)y) / 4294967296.0;
    return smooth_sky(d, face, x, y, w) + 0.1 * (u - 0.5);
}

/* Linear in the direction: no extremum at any cube edge, so the step across an edge matches
 * the steps beside it (smooth_sky peaks on the X/Z edges, where the across step is smaller). */
static double linear_sky(const float d[3], int face, int x, int y, int w)
{
    (void)face, (void)x, (void)y, (void)w;
    return 1.0 + 0.3 * d[0] + 0.2 * d[1] + 0.1 * d[2];
}

/* A step at the face boundaries of +X: the whole face is brighter. */
static double step_at_px(const float d[3], int face, int x, int y, int w)
{
    return linear_sky(d, face, x, y, w) + (face == SS_FACE_PX ? 0.5 : 0.0);
}

static void scale(ss_cubemap *cm, float s)
{
    size_t n = ss_cubemap_bytes(cm->size, cm->levels) / sizeof(float);
    for (size_t i = 0; i < n; i++)
        if (i % 4 != 3)
            cm->data[i] *= s;
}

/* The fixed-position seam (ss_seam_fixed) on K error images of 32 x 32 faces: hash noise
 * (a different draw per image) plus either a bright blob that sits somewhere else in each
 * image (content: a light's own error, which moves when the map turns) or a step down one
 * column that every image has (a method's seam). */
static void test_seam_fixed(void)
{
    enum { K = 5, W = 32, N = 6 * W * W };
    static double e[N], scores[K][12 * W];
    ss_seam_result one, fixed;
    ss_error err;
    for (int pass = 0; pass < 2; pass++) {
        double worst_one = 0.0;
        for (int k = 0; k < K; k++) {
            for (int f = 0; f < 6; f++)
                for (int y = 0; y < W; y++)
                    for (int x = 0; x < W; x++) {
                        double u = hash3((uint32_t)(f + 6 * k), (uint32_t)x, (uint32_t)y) / 4294967296.0 - 0.5;
                        double v = 0.1 * u;
                        if (pass == 0 && f == (k % 6) && x >= 3 + 5 * k && x < 7 + 5 * k && y >= 4 * k + 2 && y < 4 * k + 6)
                            v += 2.0; /* the blob */
                        if (pass == 1 && f == 1 && x >= 12)
                            v += 0.5; /* the step, at column 12 of -X */
                        e[(size_t)(f * W + y) * W + x] = v;
                    }
            CHECK(ss_seam_boundary_scores(e, W, 1.0, scores[k], &err) == SS_OK);
            CHECK(ss_seam_score_image(e, W, 1.0, &one, &err) == SS_OK);
            double mx = 0.0;
            for (int i = 0; i < 12 * W; i++)
                if (i % W != 0 && scores[k][i] > mx)
                    mx = scores[k][i];
            CHECK(isnan(scores[k][0]) && mx == one.score); /* the per-boundary scores hold the image's seam */
            worst_one = one.score > worst_one ? one.score : worst_one;
        }
        CHECK(ss_seam_fixed(&scores[0][0], K, W, &fixed, &err) == SS_OK);
        if (pass == 0) {
            CHECK_MSG(worst_one > 5.0 && fixed.score < 2.7, "blob: per image %.2f, fixed %.2f", worst_one, fixed.score);
        } else {
            CHECK_MSG(fixed.score > 10.0 && fixed.face == 1 && fixed.axis == SS_SEAM_COLUMNS && fixed.index == 12,
                      "step: fixed %.2f at %d %d %d", fixed.score, fixed.face, fixed.axis, fixed.index);
        }
        printf("fixed-position seam, %s: worst per image %.2f, fixed %.2f\n", pass ? "a step every image has" : "a blob that moves",
               worst_one, fixed.score);
    }
    CHECK(ss_seam_fixed(&scores[0][0], K, 16, &fixed, &err) == SS_OK && isnan(fixed.score));
    CHECK(ss_seam_fixed(NULL, K, W, &fixed, &err) == SS_ERR_INVALID_ARG);
}

int main(void)
{
    test_seam_fixed();
    ss_error err;
    ss_cubemap ref, out, other;
    const int size = 64, levels = 3; /* widths 64, 32, 16 */
    CHECK(ss_cubemap_alloc(&ref, size, levels, &err) == SS_OK);
    CHECK(ss_cubemap_alloc(&out, size, levels, &err) == SS_OK);
    fill(&ref, smooth_sky);
    ss_level_metrics m[3];

    /* identical: zero error, seam 1 (the eps guard), never Inf or NaN at W >= 32 */
    fill(&out, smooth_sky);
    CHECK(ss_compare_cubemaps(&out, &ref, m, &err) == SS_OK);
    for (int k = 0; k < levels; k++) {
        CHECK(m[k].rel_l1 == 0.0 && m[k].rmse == 0.0 && m[k].max_abs == 0.0 && m[k].max_rel == 0.0);
        CHECK(m[k].rel_l1_rgb[0] == 0.0 && m[k].rel_l1_rgb[1] == 0.0 && m[k].rel_l1_rgb[2] == 0.0);
        CHECK(m[k].energy == m[k].energy_ref);
    }
    CHECK_NEAR(m[0].seam.score, 1.0, 1e-12);
    CHECK_NEAR(m[1].seam.score, 1.0, 1e-12);
    CHECK(isnan(m[2].seam.score)); /* 16 < SS_SEAM_MIN_WIDTH */
    CHECK_NEAR(m[0].energy, 1.0, 1e-15);
    /* the mean of 1 + 0.5 y + 0.25 x z + 0.1 x over the sphere is exactly 1 */
    CHECK_NEAR(m[0].mean_ref, 1.0 * (0.2126 + 0.7152 * 0.8 + 0.0722 * 0.6), 1e-5);

    /* scaled by 1.01: rel_l1 0.01 in luminance and in every channel, means in ratio 1.01 */
    scale(&out, 1.01f);
    CHECK(ss_compare_cubemaps(&out, &ref, m, &err) == SS_OK);
    for (int k = 0; k < levels; k++) {
        CHECK_NEAR(m[k].rel_l1, 0.01, 1e-6);
        for (int c = 0; c < 3; c++)
            CHECK_NEAR(m[k].rel_l1_rgb[c], 0.01, 1e-6);
        CHECK_NEAR(m[k].mean / m[k].mean_ref, 1.01, 1e-6);
        CHECK_NEAR(m[k].energy, m[k].energy_ref, 1e-6);
        CHECK(m[k].rmse > 0.0 && m[k].max_abs >= m[k].rmse);
        CHECK_NEAR(m[k].max_rel, 0.01, 1e-6);
    }
    /* one texel 30 % off: max_rel finds it where rel_l1 barely moves */
    {
        float *t = (float *)ss_cubemap_texel(&out, 1, 3, 5, 7);
        const float *r = ss_cubemap_texel(&ref, 1, 3, 5, 7);
        for (int c = 0; c < 3; c++)
            t[c] = 1.3f * r[c];
        CHECK(ss_compare_cubemaps(&out, &ref, m, &err) == SS_OK);
        CHECK_NEAR(m[1].max_rel, 0.3, 1e-6);
        CHECK(m[1].rel_l1 < 0.0102);
        CHECK_NEAR(m[0].max_rel, 0.01, 1e-6);
    }

    /* smooth error: no boundary stands out */
    fill(&out, smooth_error);
    CHECK(ss_compare_cubemaps(&out, &ref, m, &err) == SS_OK);
    for (int k = 0; k < 2; k++)
        CHECK_MSG(m[k].seam.score <= 2.7, "level %d seam %.3f", k, m[k].seam.score);
    printf("smooth error: seam %.3f (level 0), %.3f (level 1)\n", m[0].seam.score, m[1].seam.score);

    /* a sign flip down the centre column of +X: found, on +X, at column boundary W/2 */
    fill(&out, flip_error);
    CHECK(ss_compare_cubemaps(&out, &ref, m, &err) == SS_OK);
    for (int k = 0; k < 2; k++) {
        CHECK_MSG(m[k].seam.score > 20.0, "level %d seam %.3f", k, m[k].seam.score);
        CHECK(m[k].seam.face == SS_FACE_PX && m[k].seam.axis == SS_SEAM_COLUMNS && m[k].seam.index == m[k].width / 2);
        CHECK(m[k].seam.face_score[SS_FACE_PX] == m[k].seam.score);
        for (int f = 1; f < 6; f++)
            CHECK_MSG(m[k].seam.face_score[f] <= 2.7, "level %d face %s %.3f", k, ss_face_name(f),
                      m[k].seam.face_score[f]);
        CHECK(m[k].seam.face_axis_score[SS_FACE_PX][SS_SEAM_ROWS] <= 2.7);
    }
    printf("sign flip on +X: seam %.1f at %s column %d (level 0)\n", m[0].seam.score, ss_face_name(m[0].seam.face),
           m[0].seam.index);

    /* evenly noisy error at 32x32 (level 1): about 1, at most 2.7 */
    fill(&out, noisy_error);
    CHECK(ss_compare_cubemaps(&out, &ref, m, &err) == SS_OK);
    CHECK_MSG(m[1].seam.score <= 2.7 && m[1].seam.score >= 1.0, "noise seam %.3f", m[1].seam.score);
    CHECK_MSG(m[0].seam.score <= 2.7, "noise seam %.3f", m[0].seam.score);
    printf("hash noise: seam %.3f at 32x32, %.3f at 64x64\n", m[1].seam.score, m[0].seam.score);

    /* face-edge continuity: smooth content about 1 on all 12 edges at every level */
    fill(&ref, linear_sky);
    CHECK(ss_compare_cubemaps(&ref, &ref, m, &err) == SS_OK);
    for (int k = 0; k < levels; k++) {
        int seen[6][6];
        memset(seen, 0, sizeof seen);
        for (int e = 0; e < 12; e++) {
            int a = m[k].edge.edge_faces[e][0], b = m[k].edge.edge_faces[e][1];
            CHECK(a >= 0 && a < b && b < 6 && (a ^ 1) != b); /* adjacent faces only */
            if (a >= 0 && b < 6 && a < b)
                seen[a][b]++;
            CHECK_MSG(m[k].edge.edge_score[e] > 0.5 && m[k].edge.edge_score[e] < 1.25, "level %d edge %s/%s %.3f", k,
                      ss_face_name(a), ss_face_name(b), m[k].edge.edge_score[e]);
        }
        int distinct = 0;
        for (int a = 0; a < 6; a++)
            for (int b = 0; b < 6; b++)
                distinct += seen[a][b] == 1;
        CHECK(distinct == 12);
        /* an edge where the content's gradient across it vanishes scores below 1 (the step
         * across straddles the extremum); the metric is the largest, about 1 */
        CHECK_MSG(m[k].edge.score > 0.85 && m[k].edge.score < 1.2, "level %d edge %.3f", k, m[k].edge.score);
        CHECK(m[k].edge.score == m[k].edge_ref.score);
    }
    printf("smooth content: edge %.3f (64), %.3f (32), %.3f (16)\n", m[0].edge.score, m[1].edge.score,
           m[2].edge.score);

    /* a step at the edges of +X: large, and on an edge of +X */
    fill(&out, step_at_px);
    CHECK(ss_compare_cubemaps(&out, &ref, m, &err) == SS_OK);
    for (int k = 0; k < levels; k++) {
        CHECK_MSG(m[k].edge.score > 10.0, "level %d edge %.3f", k, m[k].edge.score);
        CHECK(m[k].edge.face_a == SS_FACE_PX);
        CHECK(m[k].edge_ref.score < 1.25);
    }
    printf("step on +X: edge %.1f (%s/%s, level 0)\n", m[0].edge.score, ss_face_name(m[0].edge.face_a),
           ss_face_name(m[0].edge.face_b));

    /* mismatched shapes are refused with a message */
    CHECK(ss_cubemap_alloc(&other, 32, levels, &err) == SS_OK);
    CHECK(ss_compare_cubemaps(&out, &other, m, &err) == SS_ERR_INVALID_ARG);
    CHECK(strstr(err.message, "sizes differ") != NULL);
    ss_cubemap_free(&other);
    CHECK(ss_cubemap_alloc(&other, size, 2, &err) == SS_OK);
    CHECK(ss_compare_cubemaps(&out, &other, m, &err) == SS_ERR_INVALID_ARG);
    CHECK(strstr(err.message, "level counts differ") != NULL);
    ss_cubemap_free(&other);

    ss_cubemap_free(&ref);
    ss_cubemap_free(&out);
    return test_finish("test_metrics");
}
