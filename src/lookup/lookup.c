/* The LD fetch of every lookup (formulas and their sources in splitsum/lookup.h). */
#include <math.h>
#include <string.h>

#include "lookup/grid_sample.h"
#include "lookup/lookup_table.h"
#include "splitsum/lookup.h"

static const char *const lookup_names[SS_LOOKUP_COUNT] = {"karis", "filament", "frostbite", "hdrp", "fitted"};

const char *ss_lookup_name(ss_lookup kind)
{
    return (unsigned)kind < SS_LOOKUP_COUNT ? lookup_names[kind] : "unknown";
}

int ss_parse_lookup(const char *s)
{
    for (int k = 0; k < SS_LOOKUP_COUNT; k++)
        if (strcmp(s, lookup_names[k]) == 0)
            return k;
    return -1;
}

int ss_lookup_taps_valid(int taps)
{
    return taps == 1 || taps == 2 || taps == 4;
}

const float *ss_lookup_fitted_table(void)
{
    return ss_lookup_table_data;
}

const float *ss_lookup_fitted_table2(void)
{
    return ss_lookup_table2_data;
}

const float *ss_lookup_fitted_table4(void)
{
    return ss_lookup_table4_data;
}

const float *ss_lookup_table_of(int taps, int low_band)
{
    if (low_band)
        return taps == 4 ? ss_lookup_table4_lb_data : taps == 2 ? ss_lookup_table2_lb_data : ss_lookup_table_lb_data;
    return taps == 4 ? ss_lookup_table4_data : taps == 2 ? ss_lookup_table2_data : ss_lookup_table_data;
}

const float *ss_lookup_fitted_table_low_band(int taps)
{
    return ss_lookup_table_of(taps, 1);
}

/* Bilinear, clamped fetch of an N x N block (grid_sample.h). */
static void block_sample(const float *block, float nov, float r, float out[4])
{
    ss_grid_sample(block, SS_LOOKUP_TABLE_SIZE, SS_LOOKUP_TABLE_SIZE, nov, r, out);
}

const float *ss_lookup_lambert_weight_table(void)
{
    return ss_lookup_lambert_lb_data;
}

float ss_lookup_lambert_weight(ss_lookup_lobe lobe, int taps, float nov, float r)
{
    int channel = lobe == SS_LOOKUP_CHARLIE ? (taps <= 1 ? 3 : -1) : taps >= 4 ? 2 : taps == 2 ? 1 : 0;
    if (channel < 0)
        return 0.0f;
    float b[4];
    block_sample(ss_lookup_lambert_lb_data, nov, r, b);
    return b[channel];
}

/* The N x N block `block` of a 3-block table. */
static const float *block_of(const float *table, int block)
{
    const size_t n = SS_LOOKUP_TABLE_SIZE;
    return table + (size_t)block * n * n * 4;
}

void ss_lookup_fitted_sample(float nov, float r, float out[4])
{
    block_sample(ss_lookup_table_data, nov, r, out);
}

void ss_lookup_fitted_sample2(int block, float nov, float r, float out[4])
{
    block_sample(block_of(ss_lookup_table2_data, block < 0 ? 0 : block > 2 ? 2 : block), nov, r, out);
}

void ss_lookup_fitted_sample4(int block, float nov, float r, float out[4])
{
    block_sample(block_of(ss_lookup_table4_data, block < 0 ? 0 : block > 2 ? 2 : block), nov, r, out);
}

/* normalize((1 - t) a + t b) */
static void mix_dir(const float a[3], const float b[3], float t, float out[3])
{
    float d[3], len = 0.0f;
    for (int c = 0; c < 3; c++) {
        d[c] = a[c] + t * (b[c] - a[c]);
        len += d[c] * d[c];
    }
    len = len > 0.0f ? 1.0f / sqrtf(len) : 0.0f;
    for (int c = 0; c < 3; c++)
        out[c] = d[c] * len;
}

static float saturate(float x)
{
    return x < 0.0f ? 0.0f : x > 1.0f ? 1.0f : x;
}

static int eval(ss_lookup kind, ss_lookup_lobe lobe, int taps, const float n[3], const float v[3], float r,
                ss_lookup_tap *tap, const float *table, const float *table2, const float *table4);

int ss_lookup_eval(ss_lookup kind, ss_lookup_lobe lobe, int taps, const float n[3], const float v[3], float r,
                   ss_lookup_tap *tap)
{
    return eval(kind, lobe, taps, n, v, r, tap, ss_lookup_table_data, ss_lookup_table2_data, ss_lookup_table4_data);
}

int ss_lookup_eval_low_band(ss_lookup kind, ss_lookup_lobe lobe, int taps, const float n[3], const float v[3], float r,
                            ss_lookup_tap *tap)
{
    return eval(kind, lobe, taps, n, v, r, tap, ss_lookup_table_lb_data, ss_lookup_table2_lb_data,
                ss_lookup_table4_lb_data);
}

static int eval(ss_lookup kind, ss_lookup_lobe lobe, int taps, const float n[3], const float v[3], float r,
                ss_lookup_tap *tap, const float *table, const float *table2, const float *table4)
{
    float nv = n[0] * v[0] + n[1] * v[1] + n[2] * v[2];
    float refl[3];
    for (int c = 0; c < 3; c++)
        refl[c] = 2.0f * nv * n[c] - v[c];
    float alpha = r * r;
    tap->r_lod = r;
    tap->weight = 1.0f;
    tap->cube = lobe;
    if (lobe == SS_LOOKUP_CHARLIE && kind != SS_LOOKUP_FITTED)
        kind = SS_LOOKUP_KARIS;
    switch (kind) {
    case SS_LOOKUP_FILAMENT:
        mix_dir(refl, n, alpha * alpha, tap->dir);
        break;
    case SS_LOOKUP_FROSTBITE: {
        float s = 1.0f - alpha;
        mix_dir(n, refl, s * (sqrtf(s) + alpha), tap->dir);
        break;
    }
    case SS_LOOKUP_HDRP: {
        float a = 1.0f - alpha;
        mix_dir(n, refl, (sqrtf(a) + alpha) * saturate(a * a + a * nv * nv), tap->dir);
        break;
    }
    case SS_LOOKUP_FITTED: {
        float t[4];
        if (taps == 4 && lobe == SS_LOOKUP_GGX) {
            /* blocks 0 and 1: taps (0, 1) and (2, 3); block 2: the four weights, which sum to 1
             * in every texel and so in every bilinear blend of texels */
            float w[4];
            block_sample(block_of(table4, 2), nv, r, w);
            for (int b = 0; b < 2; b++) {
                block_sample(block_of(table4, b), nv, r, t);
                for (int h = 0; h < 2; h++) {
                    int k = 2 * b + h;
                    mix_dir(n, refl, t[2 * h], tap[k].dir);
                    tap[k].r_lod = saturate(t[2 * h + 1]);
                    tap[k].weight = saturate(w[k]);
                    tap[k].cube = SS_LOOKUP_GGX;
                }
            }
            return 4;
        }
        if (taps >= 2) { /* Charlie at 4 taps: its 2-tap table (no 4-tap sheen table) */
            float w[4];
            block_sample(block_of(table2, lobe == SS_LOOKUP_CHARLIE ? 1 : 0), nv, r, t);
            block_sample(block_of(table2, 2), nv, r, w);
            float w0 = saturate(w[lobe == SS_LOOKUP_CHARLIE ? 1 : 0]);
            for (int k = 0; k < 2; k++) {
                mix_dir(n, refl, t[2 * k], tap[k].dir);
                tap[k].r_lod = saturate(t[2 * k + 1]);
                tap[k].weight = k == 0 ? w0 : 1.0f - w0;
                /* the sheen's second tap is a second kernel: it reads the GGX cube */
                tap[k].cube = lobe == SS_LOOKUP_CHARLIE && k == 1 ? SS_LOOKUP_GGX : lobe;
            }
            return 2;
        }
        block_sample(table, nv, r, t);
        int k = lobe == SS_LOOKUP_CHARLIE ? 2 : 0;
        mix_dir(n, refl, t[k], tap->dir);
        tap->r_lod = saturate(t[k + 1]);
        break;
    }
    case SS_LOOKUP_KARIS:
    default:
        mix_dir(refl, refl, 0.0f, tap->dir);
        break;
    }
    return 1;
}
