/* IEEE 754 binary16 <-> binary32, round to nearest even, Inf / NaN / denormals kept. */
#include <stdint.h>
#include <string.h>

#include "io/formats.h"

/* Rounds v >> shift to nearest, ties to even. */
static uint32_t shift_rne(uint32_t v, unsigned shift)
{
    uint32_t r = v >> shift;
    uint32_t rem = v & ((1u << shift) - 1u);
    uint32_t halfway = 1u << (shift - 1u);
    if (rem > halfway || (rem == halfway && (r & 1u)))
        r++;
    return r;
}

uint16_t ss_float_to_half(float f)
{
    uint32_t x;
    memcpy(&x, &f, sizeof x);
    uint32_t sign = (x >> 16) & 0x8000u;
    uint32_t ax = x & 0x7fffffffu;
    if (ax >= 0x7f800000u) {
        if (ax == 0x7f800000u)
            return (uint16_t)(sign | 0x7c00u);
        /* NaN: keep the top payload bits and force the quiet bit so it cannot become Inf. */
        return (uint16_t)(sign | 0x7e00u | ((ax >> 13) & 0x3ffu));
    }
    /* 65520 = 65504 + half an ulp: from there on round-to-nearest gives Inf. */
    if (ax >= 0x477ff000u)
        return (uint16_t)(sign | 0x7c00u);
    if (ax >= 0x38800000u) /* >= 2^-14: a normal half; rebias the exponent 127 -> 15 */
        return (uint16_t)(sign | shift_rne(ax - 0x38000000u, 13));
    uint32_t e = ax >> 23;
    if (e < 102) /* below 2^-25: rounds to zero (2^-25 itself is a tie that goes to even 0) */
        return (uint16_t)sign;
    /* Denormal half: value / 2^-24 = mantissa * 2^(e - 126). e >= 102 so the shift is <= 24. */
    uint32_t m = (ax & 0x7fffffu) | 0x800000u;
    return (uint16_t)(sign | shift_rne(m, 126u - e));
}

float ss_half_to_float(uint16_t h)
{
    uint32_t sign = (uint32_t)(h & 0x8000u) << 16;
    uint32_t e = (h >> 10) & 0x1fu;
    uint32_t m = h & 0x3ffu;
    uint32_t x;
    if (e == 31) {
        x = sign | 0x7f800000u | (m << 13);
    } else if (e != 0) {
        x = sign | ((e + 112u) << 23) | (m << 13);
    } else if (m == 0) {
        x = sign;
    } else {
        /* Denormal: normalise the mantissa into a float exponent. */
        uint32_t exp = 113;
        while (!(m & 0x400u)) {
            m <<= 1;
            exp--;
        }
        x = sign | (exp << 23) | ((m & 0x3ffu) << 13);
    }
    float f;
    memcpy(&f, &x, sizeof f);
    return f;
}
