/* Tangent frames about a unit normal for the sampling methods. Internal header.
 * A frame is (t, b, n), orthonormal; a local direction (x, y, z) maps to x t + y b + z n. */
#ifndef SS_FILTER_FRAME_H
#define SS_FILTER_FRAME_H

#include "splitsum/prefilter.h"

/* Builds t and b for unit n:
 *   SS_FRAME_DUFF          Duff et al. 2017 ("Building an Orthonormal Basis, Revisited", JCGT
 *                          6(1)) with the sign fixed to +1 (Frisvad's construction in Duff's
 *                          numerically careful form): continuous over the whole sphere except
 *                          at the single pole n = (0, 0, -1). Duff's branchless copysign
 *                          variant is deliberately not used: it switches construction on the
 *                          z = 0 great circle, which is the very discontinuity of the seam.
 *   SS_FRAME_PIXAR_SIGNED  HDRP's GetLocalFrame ('ortho_basis_pixar_r2', Reynolds 2016) with
 *                          sz = (z >= 0 ? 1 : -1): the frame flips where z changes sign, i.e.
 *                          on the z = 0 great circle (centre columns of X+/X-, centre rows of
 *                          Y+/Y-).
 *   SS_FRAME_NONE          no frame: t and b are left as DUFF's (callers that sample frame-free
 *                          do not use them). */
void ss_frame_build(ss_frame kind, const double n[3], double t[3], double b[3]);

/* Rotates t and b about n by angle (radians): t' = cos t + sin b, b' = cos b - sin t. */
void ss_frame_rotate(double t[3], double b[3], double angle);

#endif
