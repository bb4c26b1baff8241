/* Lobe kernels as functions of c = n.l, with n = v (isotropic LD assumption). With h the half
 * vector, (n.h)^2 = (1 + c) / 2 and sin^2(theta_h) = (1 - c) / 2. Internal header. */
#ifndef SS_FILTER_LOBE_H
#define SS_FILTER_LOBE_H

#include "splitsum/prefilter.h"

/* Unnormalised LD weight W(c) for n.l = c (0 for c <= 0). alpha = r^2. For GGX, D is
 * a^2 / (pi ((n.h)^2 (a^2 - 1) + 1)^2); Charlie D_c = (2 + 1/a) sin(theta_h)^(1/a) / (2 pi)
 * (Estevez & Kulla 2017); the hdrp weight multiplies by the height-correlated Smith V with
 * n.v = 1 (Heitz 2014): V = 0.5 / (c + sqrt(c^2 (1 - a^2) + a^2)). */
double ss_lobe_weight(ss_lobe lobe, ss_weight weight, double alpha, double c);

/* alpha used for a level's perceptual roughness: r^2, floored where a lobe needs it to stay
 * finite (GGX at r = 0 is a delta; callers treat alpha == 0 as "copy the source"). */
double ss_lobe_alpha(double roughness);

#endif
