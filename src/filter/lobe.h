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

/* Charlie's alpha floor. With n = v the Charlie lobe at r -> 0 does not become a mirror: it
 * concentrates on the horizon band n.l in (0, ~2 alpha), and its limit is the mean radiance on
 * the great circle perpendicular to n. alpha = 2e-3 puts that band within 1/250 rad (0.23 deg)
 * of the horizon - below one texel of any source up to 256 per face - while keeping the kernel
 * a smooth function the exact sums can resolve. Level 0 (r = 0) of a Charlie chain uses it. */
#define SS_LOBE_CHARLIE_MIN_ALPHA 2e-3

/* ss_lobe_alpha with the lobe's floor (Charlie: SS_LOBE_CHARLIE_MIN_ALPHA). */
double ss_lobe_alpha_for(ss_lobe lobe, double roughness);

/* Charlie's weight (ss_lobe_weight) is returned up to a constant factor of its alpha: only
 * ratios of weights at the same alpha are meaningful. */

#endif
