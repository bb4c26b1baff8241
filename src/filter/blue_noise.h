/* A blue-noise mask made in the library: Ulichney's void-and-cluster method (Ulichney 1993,
 * "The void-and-cluster method for dither array generation"), deterministic, on a torus so that
 * it tiles. The seed's `--decorrelation blue-noise` shifts each texel's sample sequence by the
 * mask (Heitz & Belcour 2019 use such a mask to push the per-pixel error to high frequencies).
 * Internal header. */
#ifndef SS_FILTER_BLUE_NOISE_H
#define SS_FILTER_BLUE_NOISE_H

#include <stdint.h>

#define SS_BLUE_NOISE_SIZE 64 /* the tile: 64 x 64 ranks */

/* rank[y * n + x] in 0 .. n*n - 1, every rank once; 2 <= n <= 256. Returns 0 when out of memory
 * or n is out of range. Deterministic: ties go to the first pixel in scan order. */
int ss_blue_noise_ranks(int n, uint16_t *rank);

#endif
