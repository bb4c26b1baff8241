/* The void-and-cluster mask (src/filter/blue_noise.c): a permutation of the ranks, the same on
 * every call, and blue: its power spectrum has little energy at low frequencies, where white
 * noise has its share by area, and every threshold of it is a pattern whose set pixels keep
 * their distance. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "filter/blue_noise.h"
#include "testutil.h"

/* Fraction of the (mean-free) mask's power at radial frequencies below n / 8. */
static double low_power(const double *v, int n)
{
    double low = 0, all = 0;
    for (int ky = 0; ky < n; ky++)
        for (int kx = 0; kx < n; kx++) {
            if (!kx && !ky)
                continue;
            double re = 0, im = 0;
            for (int y = 0; y < n; y++)
                for (int x = 0; x < n; x++) {
                    double a = -2.0 * M_PI * ((double)kx * x + (double)ky * y) / n;
                    re += v[y * n + x] * cos(a), im += v[y * n + x] * sin(a);
                }
            double p = re * re + im * im;
            int fx = kx < n - kx ? kx : n - kx, fy = ky < n - ky ? ky : n - ky;
            all += p;
            if (fx * fx + fy * fy < (n / 8) * (n / 8))
                low += p;
        }
    return low / all;
}

int main(void)
{
    const int n = 32; /* the DFT below is O(n^4); the library's tile is SS_BLUE_NOISE_SIZE */
    uint16_t a[32 * 32], b[32 * 32];
    CHECK(ss_blue_noise_ranks(n, a) && ss_blue_noise_ranks(n, b));
    CHECK(memcmp(a, b, sizeof a) == 0);
    unsigned char seen[32 * 32] = {0};
    int dup = 0;
    for (int i = 0; i < n * n; i++)
        dup += a[i] >= n * n || seen[a[i]]++;
    CHECK_MSG(dup == 0, "%d ranks out of range or repeated", dup);
    double v[32 * 32], w[32 * 32];
    uint32_t h = 12345u;
    for (int i = 0; i < n * n; i++) {
        v[i] = (a[i] + 0.5) / (n * n) - 0.5;
        h ^= h << 13, h ^= h >> 17, h ^= h << 5;
        w[i] = (h >> 8) / 16777216.0 - 0.5;
    }
    double lb = low_power(v, n), lw = low_power(w, n);
    printf("power below n/8: blue-noise mask %.4f, white noise %.4f (area share %.4f)\n", lb, lw,
           M_PI / 64.0);
    CHECK_MSG(lb < 0.25 * lw, "the mask is not blue: %g of its power at low frequencies (white: %g)", lb, lw);
    /* The darkest tenth: no two of its pixels touch (8-neighbours, on the torus). */
    int touching = 0;
    for (int p = 0; p < n * n; p++) {
        if (a[p] >= n * n / 10)
            continue;
        int x = p % n, y = p / n;
        for (int dy = -1; dy <= 1; dy++)
            for (int dx = -1; dx <= 1; dx++)
                if ((dx || dy) && a[((y + dy + n) % n) * n + (x + dx + n) % n] < n * n / 10)
                    touching++;
    }
    CHECK_MSG(touching == 0, "%d touching pairs in the darkest tenth", touching / 2);
    CHECK(!ss_blue_noise_ranks(1, a) && !ss_blue_noise_ranks(300, a));
    return test_finish("test_blue_noise");
}
