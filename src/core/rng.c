/* Deterministic random numbers for the render's ground truth and the lookup fitter. */
#include "core/rng.h"

/* splitmix64 (Steele, Lea & Flood 2014, "Fast splittable pseudorandom number generators"). */
static uint64_t mix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

void ss_rng_seed(ss_rng *r, uint32_t seed, uint64_t a, uint64_t b)
{
    r->s = mix64(mix64(mix64((uint64_t)seed + 0x9e3779b97f4a7c15ULL) ^ a) ^ (b * 0x9e3779b97f4a7c15ULL));
}

double ss_rng_uniform(ss_rng *r)
{
    r->s += 0x9e3779b97f4a7c15ULL;
    return (double)(mix64(r->s) >> 11) * (1.0 / 9007199254740992.0);
}

