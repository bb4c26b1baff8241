/* The GLSL of the fitted lookups, 1, 2 and 4 taps (src/lookup/shaders/lookup.glsl), compiled as C through a small
 * shim of the GLSL types and built-ins it uses (its vector arithmetic is written as function
 * calls for this), evaluated on many directions and compared with ss_lookup_eval. The same file
 * is compiled as GLSL, and lookup.hlsl as HLSL, by tests/test_shaders.sh. */
#include <math.h>
#include <stdbool.h>

#include "splitsum/lookup.h"
#include "testutil.h"

typedef struct { float x, y; } vec2;
typedef struct { float x, y, z; } vec3;
typedef struct { float x, y, z, w; } vec4;
#define vec2(a, b) ((vec2){(a), (b)})
#define vec4(a, b, c, d) ((vec4){(a), (b), (c), (d)})

static float glsl_clamp(float x, float lo, float hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}
#define clamp(x, lo, hi) glsl_clamp(x, lo, hi)

static vec3 glsl_mix(vec3 a, vec3 b, float t)
{
    return (vec3){a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z)};
}
#define mix(a, b, t) glsl_mix(a, b, t)

static vec3 normalize(vec3 a)
{
    float l = sqrtf(a.x * a.x + a.y * a.y + a.z * a.z);
    return (vec3){a.x / l, a.y / l, a.z / l};
}

/* A GPU's bilinear fetch with clamp-to-edge, at normalised coordinates, of the bound table:
 * sampler 0 the 1-tap table (N x N), sampler 1 the 2-tap table (N x 3N), sampler 2 the 4-tap
 * table (N x 3N). */
static const int splitsumLookup = 0, splitsumLookup2 = 1, splitsumLookup4 = 2;
static vec4 glsl_texture_lod(int sampler, vec2 uv, float lod)
{
    (void)lod;
    const int n = SS_LOOKUP_TABLE_SIZE, h = sampler ? 3 * n : n;
    const float *tab = sampler == 0 ? ss_lookup_fitted_table() : sampler == 1 ? ss_lookup_fitted_table2() : ss_lookup_fitted_table4();
    float x = uv.x * n - 0.5f, y = uv.y * h - 0.5f;
    x = glsl_clamp(x, 0.0f, (float)(n - 1));
    y = glsl_clamp(y, 0.0f, (float)(h - 1));
    int i0 = (int)x, j0 = (int)y, i1 = i0 + 1 < n ? i0 + 1 : i0, j1 = j0 + 1 < h ? j0 + 1 : j0;
    float fx = x - (float)i0, fy = y - (float)j0, o[4];
    for (int c = 0; c < 4; c++) {
        float a = tab[(j0 * n + i0) * 4 + c], b = tab[(j0 * n + i1) * 4 + c];
        float d = tab[(j1 * n + i0) * 4 + c], e = tab[(j1 * n + i1) * 4 + c];
        float top = a + fx * (b - a), bot = d + fx * (e - d);
        o[c] = top + fy * (bot - top);
    }
    return (vec4){o[0], o[1], o[2], o[3]};
}
#define textureLod(s, uv, lod) glsl_texture_lod(s, uv, lod)

vec4 splitsumLookup1(vec3 n, vec3 R, float NdotV, float roughness, int lobe);
vec4 splitsumLookup2Tap(vec3 n, vec3 R, float NdotV, float roughness, int lobe, int k);
float splitsumLookup2Weight(float NdotV, float roughness, int lobe);
vec4 splitsumLookup4Tap(vec3 n, vec3 R, float NdotV, float roughness, int k);
vec4 splitsumLookup4Weights(float NdotV, float roughness);
#include "lookup/shaders/lookup.glsl"

static double diff(vec4 g, const ss_lookup_tap *t)
{
    return fmax(fmax(fabs(g.x - t->dir[0]), fabs(g.y - t->dir[1])), fmax(fabs(g.z - t->dir[2]), fabs(g.w - t->r_lod)));
}

int main(void)
{
    double worst = 0.0;
    for (int k = 0; k < 2000; k++) {
        /* normals over the visible hemisphere of v = +z, roughness over [0, 1] */
        double u1 = (k % 50 + 0.5) / 50.0, u2 = (k / 50 + 0.5) / 40.0, ph = 2.0 * M_PI * u2;
        double st = sqrt(u1 * (2.0 - u1));
        float nf[3] = {(float)(st * cos(ph)), (float)(st * sin(ph)), (float)(1.0 - u1)}, v[3] = {0.0f, 0.0f, 1.0f};
        float r = (float)((k * 7 % 101) / 100.0), nv = nf[2];
        vec3 n = {nf[0], nf[1], nf[2]}, R = {2.0f * nv * nf[0], 2.0f * nv * nf[1], 2.0f * nv * nf[2] - 1.0f};
        for (int lobe = 0; lobe < 2; lobe++) {
            ss_lookup_tap t[SS_LOOKUP_MAX_TAPS];
            CHECK(ss_lookup_eval(SS_LOOKUP_FITTED, (ss_lookup_lobe)lobe, 1, nf, v, r, t) == 1);
            worst = fmax(worst, diff(splitsumLookup1(n, R, nv, r, lobe), &t[0]));
            CHECK(ss_lookup_eval(SS_LOOKUP_FITTED, (ss_lookup_lobe)lobe, 2, nf, v, r, t) == 2);
            for (int q = 0; q < 2; q++)
                worst = fmax(worst, diff(splitsumLookup2Tap(n, R, nv, r, lobe, q), &t[q]));
            worst = fmax(worst, fabs(splitsumLookup2Weight(nv, r, lobe) - t[0].weight));
            CHECK(fabs(t[0].weight + t[1].weight - 1.0) < 1e-6);
        }
        /* 4 taps, GGX */
        ss_lookup_tap t[SS_LOOKUP_MAX_TAPS];
        CHECK(ss_lookup_eval(SS_LOOKUP_FITTED, SS_LOOKUP_GGX, 4, nf, v, r, t) == 4);
        vec4 w = splitsumLookup4Weights(nv, r);
        float gw[4] = {w.x, w.y, w.z, w.w};
        double sum = 0.0;
        for (int q = 0; q < 4; q++) {
            worst = fmax(worst, diff(splitsumLookup4Tap(n, R, nv, r, q), &t[q]));
            worst = fmax(worst, fabs(gw[q] - t[q].weight));
            sum += t[q].weight;
        }
        CHECK_MSG(fabs(sum - 1.0) < 1e-5, "4-tap weights sum to %.7f", sum); /* the furnace stays exact */
        /* the sheen at 4 taps reads its 2 taps */
        CHECK(ss_lookup_eval(SS_LOOKUP_FITTED, SS_LOOKUP_CHARLIE, 4, nf, v, r, t) == 2);
    }
    printf("GLSL lookup (as C) vs ss_lookup_eval, 1, 2 and 4 taps: worst difference %.3g over 2000 directions x 2 lobes\n",
           worst);
    CHECK(worst < 1e-4); /* float rounding of the texel coordinates: the 2-tap table is 96 rows */
    return test_finish("test_shader_lookup");
}
