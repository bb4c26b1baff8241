/* Exact-area resampling of cube faces by any ratio (src/core/pyramid.c): each destination texel
 * the solid-angle mean of the source texels it overlaps. Internal header. */
#ifndef SS_CORE_RESAMPLE_AREA_H
#define SS_CORE_RESAMPLE_AREA_H

/* Rows y0 .. y1-1 of one face (face >= 0) or of all six (face < 0) of dst (face width dw) from
 * src (face width sw); RGBA face-major data, A = 1. */
void ss_area_resample_rows(const float *src, int sw, float *dst, int dw, int face, int y0, int y1);

#endif
