/* How fast a zonal kernel W(psi) varies: per-bin maxima of |W'| and |W'| / W over psi in
 * [0, pi/2], with sparse tables so that the maximum over any interval costs O(1). The adaptive
 * cuts (method_convolve.c, fast_table.c) use them to decide how coarse a pyramid node may be
 * at a given angle from the lobe axis. Internal header. */
#ifndef SS_FILTER_VARIATION_H
#define SS_FILTER_VARIATION_H

#include "texel_sum.h"

#define SS_VAR_BINS 1024
#define SS_VAR_LOG 11 /* levels of the sparse tables: 2^(SS_VAR_LOG-1) >= SS_VAR_BINS */

typedef struct ss_variation {
    float grel[SS_VAR_LOG][SS_VAR_BINS]; /* [j][b]: max of |W'|/W over the bins b .. b + 2^j - 1 */
    float gabs[SS_VAR_LOG][SS_VAR_BINS]; /* the same for |W'| */
    double mean;                         /* Int W dOmega / 2 pi = Int W sin(psi) dpsi */
} ss_variation;

/* over_nl: tabulate the variation of W / (n.l) instead of W (Charlie, whose weight peaks at the
 * horizon: its node weights integrate the n.l kink over the node, so only the rest must be
 * smooth across a node; method_convolve.c). The mean is always W's. over_nl 2: the same with
 * n.l as the kernel computes it (fast_table.c), smooth up to the horizon; over_nl 1 divides by
 * cos psi, whose rounding against the kernel's 1 - e/2 makes a spike in the last bin, so that
 * method_convolve.c's cut refines the horizon down to the source's texels, as it was measured
 * (tests/test_lobes.c). */
void ss_variation_build(ss_variation *v, const ss_kernel *k, int over_nl);

/* The maximum of a table over psi in [lo, hi] (clamped to [0, pi/2]). */
double ss_variation_max(const float t[SS_VAR_LOG][SS_VAR_BINS], double lo, double hi);

/* W(psi) for the angle psi between n and l. */
double ss_kernel_at_angle(const ss_kernel *k, double psi);

#endif
