/* 2D point sets for the sampling methods and their per-texel decorrelation. Internal header.
 *
 * A point set is indexed by i in [0, n). All coordinates are 32-bit fixed point in [0, 1)
 * (converted to double at the end), so scrambling operates on exact bits and every result is
 * bit-reproducible. */
#ifndef SS_FILTER_SEQUENCE_H
#define SS_FILTER_SEQUENCE_H

#include <stdint.h>

#include "splitsum/prefilter.h"

/* A 32-bit integer hash with good avalanche (Wellons' "lowbias32" constants). */
uint32_t ss_hash32(uint32_t x);

/* Combines a seed with one more value (order-dependent). */
uint32_t ss_hash_combine(uint32_t seed, uint32_t v);

/* Bit-reversal of a 32-bit word: the radical inverse in base 2 in fixed point. */
uint32_t ss_reverse_bits32(uint32_t x);

/* Owen scrambling in base 2 of a fixed-point coordinate (Burley 2020, "Practical Hash-based
 * Owen Scrambling": a Laine-Karras style hash permutation on the reversed bits). Each output bit
 * is flipped by a function of the seed and the bits above it, so elementary intervals map to
 * elementary intervals of the same size: nets stay nets. */
uint32_t ss_owen_scramble(uint32_t x, uint32_t seed);

/* Sobol dimension 2 (generator: Pascal matrix mod 2, v_j = v_{j-1} ^ (v_{j-1} >> 1)). */
uint32_t ss_sobol_dim2(uint32_t i);

/* How one texel draws its points. `owen_seed` scrambles (Owen) when `owen` is set; `xor_mask`
 * is XORed into the fixed-point coordinates; `shift` is a toroidal (Cranley-Patterson) shift in
 * fixed point; all zero: the unmodified shared set. */
typedef struct ss_seq_texel {
    int owen;
    uint32_t owen_seed;
    uint32_t xor_mask[2];
    uint32_t shift[2];
} ss_seq_texel;

/* Point i of an n-point set of the given kind, as fixed-point (x, y), unscrambled:
 *   SOBOL       (reverse_bits(i), sobol_dim2(i)), index i (a (0, m, 2)-net for n = 2^m)
 *   HAMMERSLEY  ((i + 0.5) / n, radical_inverse_2(i))
 *   FIBONACCI   (i / n + 0.5 / n, frac(i / phi)): HDRP's Golden2dSeq / Fibonacci2dSeq (for a
 *               Fibonacci n = F_k the second coordinate is within 1/n of frac(i F_{k-1} / F_k)). */
void ss_seq_point_fixed(ss_sequence kind, uint32_t i, uint32_t n, uint32_t out[2]);

/* Point i of an n-point set drawn for one texel: for SOBOL with Owen scrambling the index is
 * shuffled too (Burley 2020, section 4: a nested uniform scramble of the index picks an aligned
 * block of the sequence, so the first 2^m shuffled points are still a (0, m, 2)-net). Returns
 * coordinates in [0, 1). */
void ss_seq_point(ss_sequence kind, uint32_t i, uint32_t n, const ss_seq_texel *tx, double u[2]);

/* A per-texel seed: hash of (face, x, y, level, seed). */
uint32_t ss_texel_seed(int face, int x, int y, int level, uint32_t seed);

/* A per-texel shift in [0, 1)^2 (32-bit fixed point) from a blue-noise mask (blue_noise.h:
 * ranks of a SS_BLUE_NOISE_SIZE^2 tile, read at a toroidal offset per face and level, from the
 * seed): the rank and the rank times the golden ratio, so neighbouring texels, whose ranks
 * differ by much, get shifts far apart in both coordinates. */
void ss_blue_noise_shift(const uint16_t *ranks, int face, int x, int y, uint32_t seed, uint32_t out[2]);

/* The same from Roberts' R2 dither mask (Roberts 2018: the plastic-number lattice, one per
 * coordinate, offset by the golden ratio): a lattice, not an optimised pattern, whose
 * neighbouring 2D shifts are spread jointly; it measured less low-frequency noise than the
 * void-and-cluster tile (docs/prefilter.md). */
void ss_r2_shift(int face, int x, int y, uint32_t seed, uint32_t out[2]);

#endif
