/* Bilinear, clamp-to-edge fetch of a w x h grid of 4-channel texels with "endpoints" axes
 * (texel i at x = i / (w - 1)), as a GPU samples the lookup tables at uv = (0.5 + x (w - 1)) / w.
 * Shared by the fitted tables (lookup.c) and the moment table (low_band.c). Internal header. */
#ifndef SS_LOOKUP_GRID_SAMPLE_H
#define SS_LOOKUP_GRID_SAMPLE_H

#include <stddef.h>

static inline void ss_grid_sample(const float *grid, int w, int h, float x01, float y01, float out[4])
{
    float x = (x01 < 0.0f ? 0.0f : x01 > 1.0f ? 1.0f : x01) * (float)(w - 1);
    float y = (y01 < 0.0f ? 0.0f : y01 > 1.0f ? 1.0f : y01) * (float)(h - 1);
    int i0 = (int)x, j0 = (int)y;
    if (i0 > w - 2)
        i0 = w - 2;
    if (j0 > h - 2)
        j0 = h - 2;
    float fx = x - (float)i0, fy = y - (float)j0;
    const float *p00 = grid + ((size_t)j0 * w + i0) * 4, *p10 = p00 + 4;
    const float *p01 = p00 + (size_t)w * 4, *p11 = p01 + 4;
    for (int c = 0; c < 4; c++) {
        float top = p00[c] + fx * (p10[c] - p00[c]), bot = p01[c] + fx * (p11[c] - p01[c]);
        out[c] = top + fy * (bot - top);
    }
}

#endif
