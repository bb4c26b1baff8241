/* The lookups a real-time shader makes (docs/shading.md holds the same in GLSL and HLSL). */
#include <math.h>
#include <string.h>

#include "render/render_internal.h"

/* Inverses of ss_level_roughness: the level a shader reads for roughness r.
 *   linear   lod = r (N - 1)
 *   hdrp     lod = r (1.7 - 0.7 r) (N - 1)      (HDRP PerceptualRoughnessToMipmapLevel, 6 = N - 1)
 *   filament lod = r (2 - r) (N - 1)            (Filament's perceptualRoughnessToLod)
 *   ue4      lod = N - 3 + 1.2 log2(r)          (UE4 ComputeReflectionCaptureMipFromRoughness) */
double rd_lod_from_roughness(ss_mapping m, double r, int levels)
{
    double top = levels - 1, lod;
    switch (m) {
    case SS_MAPPING_HDRP: lod = r * (1.7 - 0.7 * r) * top; break;
    case SS_MAPPING_FILAMENT: lod = r * (2.0 - r) * top; break;
    case SS_MAPPING_UE4: lod = r > 0.0 ? levels - 3.0 + 1.2 * log2(r) : 0.0; break;
    case SS_MAPPING_LINEAR:
    default: lod = r * top; break;
    }
    return lod < 0.0 ? 0.0 : lod > top ? top : lod;
}

/* Continuous texel coordinate of axis value q on an N-texel axis, clamped to the texel centres. */
static void axis(double q, int n, int endpoints, int *i0, double *f)
{
    double u = endpoints ? q * (n - 1) : q * n - 0.5;
    if (u < 0.0)
        u = 0.0;
    if (u > n - 1)
        u = n - 1;
    *i0 = (int)floor(u);
    if (*i0 > n - 2)
        *i0 = n - 2 < 0 ? 0 : n - 2;
    *f = u - *i0;
}

void rd_lut_sample(const ss_image *lut, const ss_lut_options *o, double nov, double r, float out[4])
{
    double x = o->x_axis == SS_LUT_X_SQRT_NOV ? sqrt(nov) : nov;
    int i0, j0;
    double fx, fy;
    axis(x, lut->width, o->endpoints, &i0, &fx);
    axis(r, lut->height, o->endpoints, &j0, &fy);
    int i1 = i0 + 1 < lut->width ? i0 + 1 : i0, j1 = j0 + 1 < lut->height ? j0 + 1 : j0;
    int ch = lut->channels;
    const float *p00 = lut->data + ((size_t)j0 * lut->width + i0) * ch, *p10 = lut->data + ((size_t)j0 * lut->width + i1) * ch;
    const float *p01 = lut->data + ((size_t)j1 * lut->width + i0) * ch, *p11 = lut->data + ((size_t)j1 * lut->width + i1) * ch;
    for (int c = 0; c < 4; c++) {
        if (c >= ch) {
            out[c] = 0.0f;
            continue;
        }
        double top = p00[c] + fx * (p10[c] - p00[c]), bot = p01[c] + fx * (p11[c] - p01[c]);
        out[c] = (float)(top + fy * (bot - top));
    }
}

int rd_lut_channel(const ss_lut_options *o, const char *name)
{
    int n = ss_lut_channel_count(o);
    for (int k = 0; k < n; k++) {
        const char *s = ss_lut_channel_name(o, k);
        if (s && strcmp(s, name) == 0)
            return k;
    }
    return -1;
}
