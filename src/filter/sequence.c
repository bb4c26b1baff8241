/* Low-discrepancy 2D point sets (Sobol, Hammersley, golden-ratio Fibonacci) and the
 * per-texel scrambles that decorrelate them. */
#include "blue_noise.h"
#include "sequence.h"

uint32_t ss_hash32(uint32_t x)
{
    /* Chris Wellons' "lowbias32" (hash-prospector): two multiply-xorshift rounds. */
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

uint32_t ss_hash_combine(uint32_t seed, uint32_t v)
{
    return ss_hash32(seed ^ (ss_hash32(v) + 0x9e3779b9u + (seed << 6) + (seed >> 2)));
}

uint32_t ss_reverse_bits32(uint32_t x)
{
    x = (x << 16) | (x >> 16);
    x = ((x & 0x00ff00ffu) << 8) | ((x & 0xff00ff00u) >> 8);
    x = ((x & 0x0f0f0f0fu) << 4) | ((x & 0xf0f0f0f0u) >> 4);
    x = ((x & 0x33333333u) << 2) | ((x & 0xccccccccu) >> 2);
    x = ((x & 0x55555555u) << 1) | ((x & 0xaaaaaaaau) >> 1);
    return x;
}

/* Burley 2020, listing 2 (improved Laine-Karras permutation): every step changes bit j only
 * as a function of bits below j (an add, and xors with products by even constants). */
static uint32_t laine_karras(uint32_t x, uint32_t seed)
{
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

uint32_t ss_owen_scramble(uint32_t x, uint32_t seed)
{
    return ss_reverse_bits32(laine_karras(ss_reverse_bits32(x), seed));
}

uint32_t ss_sobol_dim2(uint32_t i)
{
    uint32_t r = 0, v = 0x80000000u;
    for (; i; i >>= 1, v ^= v >> 1)
        if (i & 1u)
            r ^= v;
    return r;
}

/* (i + 0.5) / n in 32-bit fixed point, for i < n. */
static uint32_t centred_fraction(uint32_t i, uint32_t n)
{
    return (uint32_t)((((uint64_t)i * 2u + 1u) << 31) / n);
}

void ss_seq_point_fixed(ss_sequence kind, uint32_t i, uint32_t n, uint32_t out[2])
{
    switch (kind) {
    case SS_SEQUENCE_HAMMERSLEY:
        out[0] = centred_fraction(i, n);
        out[1] = ss_reverse_bits32(i);
        return;
    case SS_SEQUENCE_FIBONACCI:
        /* frac(i / phi): 2^64 / phi = 0x9e3779b97f4a7c15; the top 32 bits of i times it
         * (mod 2^64) are frac(i / phi) in fixed point, error below i 2^-64. */
        out[0] = centred_fraction(i, n);
        out[1] = (uint32_t)(((uint64_t)i * 0x9e3779b97f4a7c15ull) >> 32);
        return;
    case SS_SEQUENCE_SOBOL:
    default:
        out[0] = ss_reverse_bits32(i);
        out[1] = ss_sobol_dim2(i);
        return;
    }
}

void ss_seq_point(ss_sequence kind, uint32_t i, uint32_t n, const ss_seq_texel *tx, double u[2])
{
    uint32_t p[2];
    if (tx && tx->owen && kind == SS_SEQUENCE_SOBOL)
        i = ss_owen_scramble(i, ss_hash_combine(tx->owen_seed, 0x1d8e4e27u));
    ss_seq_point_fixed(kind, i, n, p);
    if (tx) {
        if (tx->owen) {
            p[0] = ss_owen_scramble(p[0], ss_hash_combine(tx->owen_seed, 1u));
            p[1] = ss_owen_scramble(p[1], ss_hash_combine(tx->owen_seed, 2u));
        }
        p[0] = (p[0] ^ tx->xor_mask[0]) + tx->shift[0];
        p[1] = (p[1] ^ tx->xor_mask[1]) + tx->shift[1];
    }
    u[0] = p[0] * (1.0 / 4294967296.0);
    u[1] = p[1] * (1.0 / 4294967296.0);
}

uint32_t ss_texel_seed(int face, int x, int y, int level, uint32_t seed)
{
    uint32_t h = ss_hash_combine(seed, (uint32_t)face);
    h = ss_hash_combine(h, (uint32_t)x);
    h = ss_hash_combine(h, (uint32_t)y);
    return ss_hash_combine(h, (uint32_t)level);
}

void ss_blue_noise_shift(const uint16_t *ranks, int face, int x, int y, uint32_t seed, uint32_t out[2])
{
    const int n = SS_BLUE_NOISE_SIZE;
    uint32_t off = ss_hash_combine(seed, (uint32_t)face + 0x51ed27u);
    int ox = (int)(off % (uint32_t)n), oy = (int)((off >> 8) % (uint32_t)n);
    /* The first coordinate is the rank (+ 1/2, of n^2), the second the rank times the golden
     * ratio: each texel's 2D shift is a point of a Fibonacci lattice, and neighbours, whose
     * ranks differ by much, get points far apart in both. */
    uint32_t r = ranks[((y + oy) % n) * n + (x + ox) % n];
    uint64_t r2 = (uint64_t)r * 2 + 1;
    out[0] = (uint32_t)((r2 << 32) / (2ull * (uint64_t)n * n));
    out[1] = r * 2654435769u + 0x9e3779b9u;
}

void ss_r2_shift(int face, int x, int y, uint32_t seed, uint32_t out[2])
{
    /* alpha = (1/g, 1/g^2), g the plastic number; in fixed point the products wrap modulo 2^32,
     * which is the fractional part. */
    const uint32_t a1 = 3242174889u, a2 = 2447445414u; /* 0.7548776662, 0.5698402910 * 2^32 */
    uint32_t off = ss_hash_combine(seed, (uint32_t)face + 0x51ed27u);
    out[0] = (uint32_t)x * a1 + (uint32_t)y * a2 + off;
    out[1] = (uint32_t)x * a2 + (uint32_t)y * a1 + off + 0x9e3779b9u;
}
