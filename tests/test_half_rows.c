/* The row converters (src/io/half_rows.c) against the per-value ones (half.c): every half to
 * float, and for floats every value of the half range at and around each rounding boundary
 * (each half, the midpoints to its neighbours, one float ulp either side), plus a random
 * sample. The F16C path and the portable one must give the same bits; where the CPU has no
 * F16C both calls take the portable code (the test says so). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "io/formats.h"
#include "io/pixel.h"
#include "testutil.h"

static uint32_t bits_of(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static float float_of(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

int main(void)
{
    enum { N = 65536 };
    unsigned char *h = malloc(2 * N), *hv = malloc(2 * (size_t)8 * N), *hp = malloc(2 * (size_t)8 * N);
    float *fv = malloc(sizeof(float) * N), *fp = malloc(sizeof(float) * N), *in = malloc(sizeof(float) * 8 * N);
    for (uint32_t i = 0; i < N; i++)
        ss_put_u16(h + 2 * i, i);
    int hw = ss_have_f16c();
    if (!hw)
        printf("test_half_rows: no F16C on this CPU: the portable code against itself\n");
    ss_halves_to_floats(h, fv, N, hw);
    ss_halves_to_floats(h, fp, N, 0);
    int bad = 0;
    for (uint32_t i = 0; i < N; i++) {
        float ref = ss_half_to_float((uint16_t)i);
        if (isnan(ref) ? !isnan(fv[i]) || !isnan(fp[i]) : bits_of(fv[i]) != bits_of(ref) || bits_of(fp[i]) != bits_of(ref))
            bad++;
    }
    CHECK_MSG(bad == 0, "%d halves convert differently", bad);

    /* Floats: each finite half's value, the midpoint to the next half up and one ulp either
     * side of both, both signs; then random floats of the half range. */
    size_t n = 0;
    for (uint32_t i = 0; i < 0x7c00u; i++) {
        float a = ss_half_to_float((uint16_t)i), b = ss_half_to_float((uint16_t)(i + 1));
        float mid = (float)(((double)a + (double)b) / 2);
        float v[4] = {a, mid, float_of(bits_of(mid) + 1), mid > 0 ? float_of(bits_of(mid) - 1) : mid};
        for (int k = 0; k < 4 && n + 2 <= (size_t)8 * N; k++) {
            float c = v[k] > 65504.0f ? 65504.0f : v[k];
            in[n++] = c;
            in[n++] = -c;
        }
    }
    uint32_t seed = 12345;
    while (n < (size_t)8 * N) {
        seed = seed * 1664525u + 1013904223u;
        float f = float_of(seed & 0x7fffffffu);
        if (!(f <= 65504.0f))
            continue;
        in[n++] = (seed >> 31) ? -f : f;
    }
    ss_floats_to_halves(in, hv, n, hw);
    ss_floats_to_halves(in, hp, n, 0);
    bad = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t ref = ss_float_to_half(in[i]);
        if (ss_get_u16(hv + 2 * i) != ref || ss_get_u16(hp + 2 * i) != ref)
            bad++;
    }
    CHECK_MSG(bad == 0, "%d of %zu floats convert differently", bad, n);
    free(h), free(hv), free(hp), free(fv), free(fp), free(in);
    return test_finish("test_half_rows");
}
