/* splitmix64 (Steele, Lea & Flood 2014): small, seedable, splittable random numbers, so that
 * per-pixel or per-sample streams are independent of the thread schedule. Internal header. */
#ifndef SS_CORE_RNG_H
#define SS_CORE_RNG_H

#include <stdint.h>

typedef struct ss_rng {
    uint64_t s;
} ss_rng;

void ss_rng_seed(ss_rng *r, uint32_t seed, uint64_t a, uint64_t b);
double ss_rng_uniform(ss_rng *r); /* [0, 1), 53 bits */

#endif
