/* Luminance of a stored RGBA texel, shared by the metric files and src/render. Internal header. */
#ifndef SS_METRICS_LUMINANCE_H
#define SS_METRICS_LUMINANCE_H

#include "splitsum/metrics.h"

static inline double ss_luma(const float *p)
{
    return SS_LUMA_R * (double)p[0] + SS_LUMA_G * (double)p[1] + SS_LUMA_B * (double)p[2];
}

#endif
