/* Exact-area resampling of cube faces by any ratio (src/core/pyramid.c): each destination texel
 * the solid-angle mean of the source texels it overlaps. Internal header. */
#ifndef SS_CORE_RESAMPLE_AREA_H
#define SS_CORE_RESAMPLE_AREA_H

/* Rows y0 .. y1-1 of one face (face >= 0) or of all six (face < 0) of dst (face width dw) from
 * src (face width sw); RGBA face-major data, A = 1. */
void ss_area_resample_rows(const float *src, int sw, float *dst, int dw, int face, int y0, int y1);

/* The solid angle of [0,s] x [0,t] on the face plane at distance 1 (the corner term of
 * ss_face_rect_solid_angle, which is E(s0,t0) - E(s0,t1) - E(s1,t0) + E(s1,t1)): a row of a
 * level's texel corners evaluated once gives the same bits as the per-texel call. */
double ss_face_area_element(double s, double t);

#endif
