/* Texel packing for the GPU formats splitsum writes. Conversions follow the Vulkan spec's
 * "Fixed-Point / Floating-Point Conversions" and EXT_texture_shared_exponent (RGB9E5). */
#include "io/pixel.h"

#include <math.h>
#include <string.h>

#include "io/formats.h"

void ss_put_u16(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v & 0xff);
    p[1] = (unsigned char)((v >> 8) & 0xff);
}

void ss_put_u32(unsigned char *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (unsigned char)((v >> (8 * i)) & 0xff);
}

void ss_put_u64(unsigned char *p, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        p[i] = (unsigned char)((v >> (8 * i)) & 0xff);
}

uint32_t ss_get_u16(const unsigned char *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8);
}

uint32_t ss_get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

uint64_t ss_get_u64(const unsigned char *p)
{
    return (uint64_t)ss_get_u32(p) | ((uint64_t)ss_get_u32(p + 4) << 32);
}

size_t ss_pixel_bytes(ss_pixel_format fmt)
{
    switch (fmt) {
    case SS_PIXEL_RGBA16F: return 8;
    case SS_PIXEL_RGBA32F: return 16;
    case SS_PIXEL_B10G11R11: return 4;
    case SS_PIXEL_E5B9G9R9: return 4;
    case SS_PIXEL_RG16F: return 4;
    case SS_PIXEL_RG32F: return 8;
    }
    return 0;
}

int ss_pixel_components(ss_pixel_format fmt)
{
    switch (fmt) {
    case SS_PIXEL_RGBA16F:
    case SS_PIXEL_RGBA32F: return 4;
    case SS_PIXEL_B10G11R11:
    case SS_PIXEL_E5B9G9R9: return 3;
    case SS_PIXEL_RG16F:
    case SS_PIXEL_RG32F: return 2;
    }
    return 0;
}

/* Unsigned float with a 5-bit exponent (bias 15) and `mbits` mantissa bits (10, 6 or 5),
 * round to nearest even, saturated to the largest finite value; v must be finite, >= 0. */
static uint32_t encode_ufloat(float v, unsigned mbits)
{
    uint32_t x;
    memcpy(&x, &v, sizeof x);
    uint32_t maxfinite = (30u << mbits) | ((1u << mbits) - 1u);
    if (!(v > 0.0f))
        return 0;
    unsigned shift;
    uint32_t m;
    if (x >= 0x38800000u) { /* >= 2^-14: normal; rebias 127 -> 15 */
        m = x - 0x38000000u;
        shift = 23u - mbits;
    } else {
        uint32_t e = x >> 23;
        shift = 136u - mbits - e; /* denormal: value / 2^-(14 + mbits) */
        if (shift > 24u)
            return 0;
        m = (x & 0x7fffffu) | 0x800000u;
    }
    uint32_t r = m >> shift;
    uint32_t rem = m & ((1u << shift) - 1u);
    uint32_t halfway = 1u << (shift - 1u);
    if (rem > halfway || (rem == halfway && (r & 1u)))
        r++;
    return r > maxfinite ? maxfinite : r;
}

static float decode_ufloat(uint32_t bits, unsigned mbits)
{
    uint32_t e = bits >> mbits, m = bits & ((1u << mbits) - 1u);
    if (e == 0)
        return ldexpf((float)m, -14 - (int)mbits);
    if (e == 31)
        return m ? NAN : INFINITY;
    return ldexpf((float)(m | (1u << mbits)), (int)e - 15 - (int)mbits);
}

static float clean(float v, float lo, float hi)
{
    if (isnan(v))
        return 0.0f;
    return v < lo ? lo : (v > hi ? hi : v);
}

/* RGB9E5 per EXT_texture_shared_exponent: N = 9 mantissa bits, bias B = 15, Emax = 31. */
static uint32_t encode_rgb9e5(const float rgb[3])
{
    const float maxv = 65408.0f; /* (2^9 - 1) / 2^9 * 2^(31 - 15) */
    float c[3];
    float mx = 0.0f;
    for (int i = 0; i < 3; i++) {
        c[i] = clean(rgb[i], 0.0f, maxv);
        if (c[i] > mx)
            mx = c[i];
    }
    if (mx == 0.0f)
        return 0;
    int e2;
    (void)frexpf(mx, &e2); /* mx = f * 2^e2, f in [0.5, 1): floor(log2 mx) = e2 - 1 */
    int fl = e2 - 1;
    if (fl < -16)
        fl = -16;
    int es = fl + 1 + 15;
    double maxs = floor((double)mx / ldexp(1.0, es - 15 - 9) + 0.5);
    if (maxs >= 512.0)
        es++;
    uint32_t out = (uint32_t)es << 27;
    for (int i = 0; i < 3; i++) {
        double s = floor((double)c[i] / ldexp(1.0, es - 15 - 9) + 0.5);
        if (s > 511.0)
            s = 511.0;
        out |= (uint32_t)s << (9 * i);
    }
    return out;
}

static void decode_rgb9e5(uint32_t v, float rgb[3])
{
    int e = (int)(v >> 27) - 15 - 9;
    for (int i = 0; i < 3; i++)
        rgb[i] = ldexpf((float)((v >> (9 * i)) & 0x1ffu), e);
}

void ss_pack_texels(ss_pixel_format fmt, const float *src, int channels, size_t n, unsigned char *out)
{
    const float hmax = 65504.0f, fmax = 3.402823466e38f;
    size_t bpp = ss_pixel_bytes(fmt);
    if (fmt == SS_PIXEL_RGBA16F && channels == 4) { /* the common case, in rows */
        enum { ROW = 256 };
        float row[4 * ROW];
        int f16c = ss_have_f16c();
        for (size_t i = 0; i < n; i += ROW) {
            size_t m = n - i < ROW ? n - i : ROW;
            for (size_t k = 0; k < 4 * m; k++)
                row[k] = clean(src[4 * i + k], -hmax, hmax);
            ss_floats_to_halves(row, out + i * bpp, 4 * m, f16c);
        }
        return;
    }
    for (size_t i = 0; i < n; i++) {
        const float *s = src + i * (size_t)channels;
        float c[4] = {s[0], channels > 1 ? s[1] : 0.0f, channels > 2 ? s[2] : 0.0f, channels > 3 ? s[3] : 1.0f};
        unsigned char *o = out + i * bpp;
        switch (fmt) {
        case SS_PIXEL_RGBA16F:
        case SS_PIXEL_RG16F:
            for (int k = 0; k < (fmt == SS_PIXEL_RG16F ? 2 : 4); k++)
                ss_put_u16(o + 2 * k, ss_float_to_half(clean(c[k], -hmax, hmax)));
            break;
        case SS_PIXEL_RGBA32F:
        case SS_PIXEL_RG32F:
            for (int k = 0; k < (fmt == SS_PIXEL_RG32F ? 2 : 4); k++) {
                float v = clean(c[k], -fmax, fmax);
                uint32_t bits;
                memcpy(&bits, &v, sizeof bits);
                ss_put_u32(o + 4 * k, bits);
            }
            break;
        case SS_PIXEL_B10G11R11: {
            /* R in bits 0-10, G in 11-21, B in 22-31 (the name lists the high bits first). */
            uint32_t r = encode_ufloat(clean(c[0], 0.0f, fmax), 6);
            uint32_t g = encode_ufloat(clean(c[1], 0.0f, fmax), 6);
            uint32_t b = encode_ufloat(clean(c[2], 0.0f, fmax), 5);
            ss_put_u32(o, r | (g << 11) | (b << 22));
            break;
        }
        case SS_PIXEL_E5B9G9R9:
            ss_put_u32(o, encode_rgb9e5(c));
            break;
        }
    }
}

void ss_unpack_texels(ss_pixel_format fmt, const unsigned char *src, size_t n, float *rgba)
{
    size_t bpp = ss_pixel_bytes(fmt);
    if (fmt == SS_PIXEL_RGBA16F) {
        ss_halves_to_floats(src, rgba, 4 * n, ss_have_f16c());
        return;
    }
    for (size_t i = 0; i < n; i++) {
        const unsigned char *s = src + i * bpp;
        float *o = rgba + 4 * i;
        o[0] = o[1] = o[2] = 0.0f;
        o[3] = 1.0f;
        switch (fmt) {
        case SS_PIXEL_RGBA16F:
        case SS_PIXEL_RG16F:
            for (int k = 0; k < (fmt == SS_PIXEL_RG16F ? 2 : 4); k++)
                o[k] = ss_half_to_float((uint16_t)ss_get_u16(s + 2 * k));
            break;
        case SS_PIXEL_RGBA32F:
        case SS_PIXEL_RG32F:
            for (int k = 0; k < (fmt == SS_PIXEL_RG32F ? 2 : 4); k++) {
                uint32_t bits = ss_get_u32(s + 4 * k);
                memcpy(&o[k], &bits, sizeof bits);
            }
            break;
        case SS_PIXEL_B10G11R11: {
            uint32_t v = ss_get_u32(s);
            o[0] = decode_ufloat(v & 0x7ffu, 6);
            o[1] = decode_ufloat((v >> 11) & 0x7ffu, 6);
            o[2] = decode_ufloat(v >> 22, 5);
            break;
        }
        case SS_PIXEL_E5B9G9R9:
            decode_rgb9e5(ss_get_u32(s), o);
            break;
        }
    }
}
