/* Half <-> float for whole rows of texels: the KTX2 and DDS writers and readers spend most of a
 * small file's time here. On x86-64 with F16C (VCVTPS2PH / VCVTPH2PS, chosen at run time)
 * eight values per instruction, else half.c's per-value conversion. Both round to nearest even,
 * so finite values give the same bits either way (test_half_rows checks every half and the
 * float boundaries); a NaN stays a NaN (the hardware sets the quiet bit of a signalling one). */
#include <stdint.h>
#include <string.h>

#include "io/formats.h"
#include "io/pixel.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <cpuid.h>
#include <immintrin.h>
#define F16C __attribute__((target("f16c,avx")))

F16C static void to_halves_f16c(const float *in, unsigned char *out, size_t n)
{
    size_t i = 0;
    for (; i + 8 <= n; i += 8)
        _mm_storeu_si128((__m128i *)(out + 2 * i), _mm256_cvtps_ph(_mm256_loadu_ps(in + i), _MM_FROUND_TO_NEAREST_INT));
    for (; i < n; i++)
        ss_put_u16(out + 2 * i, ss_float_to_half(in[i]));
}

F16C static void to_floats_f16c(const unsigned char *in, float *out, size_t n)
{
    size_t i = 0;
    for (; i + 8 <= n; i += 8)
        _mm256_storeu_ps(out + i, _mm256_cvtph_ps(_mm_loadu_si128((const __m128i *)(in + 2 * i))));
    for (; i < n; i++)
        out[i] = ss_half_to_float((uint16_t)ss_get_u16(in + 2 * i));
}

/* CPUID leaf 1: F16C (ECX bit 29) and AVX (bit 28), with the OS saving the YMM state (OSXSAVE,
 * bit 27, and XCR0 bits 1-2). Read directly: clang's __builtin_cpu_supports has no "f16c". */
int ss_have_f16c(void)
{
    unsigned a, b, c, d;
    if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & (1u << 29)) || !(c & (1u << 28)) || !(c & (1u << 27)))
        return 0;
    unsigned lo, hi;
    __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    (void)hi;
    return (lo & 6u) == 6u;
}
#else
int ss_have_f16c(void)
{
    return 0;
}
#define to_halves_f16c(in, out, n) ((void)0)
#define to_floats_f16c(in, out, n) ((void)0)
#endif

void ss_floats_to_halves(const float *in, unsigned char *out, size_t n, int f16c)
{
    if (f16c) {
        to_halves_f16c(in, out, n);
        return;
    }
    for (size_t i = 0; i < n; i++)
        ss_put_u16(out + 2 * i, ss_float_to_half(in[i]));
}

void ss_halves_to_floats(const unsigned char *in, float *out, size_t n, int f16c)
{
    if (f16c) {
        to_floats_f16c(in, out, n);
        return;
    }
    for (size_t i = 0; i < n; i++)
        out[i] = ss_half_to_float((uint16_t)ss_get_u16(in + 2 * i));
}
