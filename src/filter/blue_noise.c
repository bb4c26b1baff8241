/* Void-and-cluster (blue_noise.h). Following Ulichney 1993: the "energy" of a pixel is the sum of a
 * Gaussian (sigma 1.5 pixels, his value) of its toroidal distance to every set pixel; the
 * tightest cluster is the set pixel of largest energy, the largest void the empty pixel of
 * smallest energy.
 *   0. an initial pattern: a tenth of the pixels set, by a hash, then moved until the tightest
 *      cluster and the largest void coincide (a pixel taken from the first lands in the second);
 *   1. ranks below that count: the prototype's pixels removed tightest cluster first;
 *   2. ranks above it: pixels added at the largest void, one at a time, to the end.
 * (Ulichney's phase 3 counts clusters of the empty pixels past half-full; the largest void of
 * the set pixels is the same pixel up to ties, so phase 2 runs to the end here.) Energies are kept
 * as a field updated by the kernel at each change: O(n^4) for an n x n tile, 17 M kernel adds
 * at 64. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "blue_noise.h"

#define SIGMA 1.5

typedef struct field {
    int n;
    double *e;      /* n^2 energies */
    double *kernel; /* n^2: exp(-d^2 / (2 sigma^2)) for the toroidal offset (dx, dy) */
    unsigned char *on;
} field;

static void splat(field *f, int p, double sign)
{
    int n = f->n, px = p % n, py = p / n;
    for (int y = 0; y < n; y++) {
        int dy = (y - py + n) % n;
        const double *k = f->kernel + (size_t)dy * n;
        double *e = f->e + (size_t)y * n;
        for (int x = 0; x < n; x++)
            e[x] += sign * k[(x - px + n) % n];
    }
}

/* The set pixel of largest energy (want 1) or the empty pixel of smallest (want 0). */
static int extreme(const field *f, int want)
{
    int best = -1;
    for (int p = 0; p < f->n * f->n; p++) {
        if (f->on[p] != want)
            continue;
        if (best < 0 || (want ? f->e[p] > f->e[best] : f->e[p] < f->e[best]))
            best = p;
    }
    return best;
}

int ss_blue_noise_ranks(int n, uint16_t *rank)
{
    if (n < 2 || n > 256)
        return 0;
    size_t N = (size_t)n * n;
    field f = {n, calloc(N, sizeof(double)), malloc(N * sizeof(double)), calloc(N, 1)};
    unsigned char *proto = malloc(N);
    if (!f.e || !f.kernel || !f.on || !proto) {
        free(f.e), free(f.kernel), free(f.on), free(proto);
        return 0;
    }
    for (int dy = 0; dy < n; dy++)
        for (int dx = 0; dx < n; dx++) {
            int ax = dx < n - dx ? dx : n - dx, ay = dy < n - dy ? dy : n - dy;
            f.kernel[(size_t)dy * n + dx] = exp(-(double)(ax * ax + ay * ay) / (2.0 * SIGMA * SIGMA));
        }
    /* 0: a tenth set by a fixed hash (xorshift), then relaxed. */
    size_t ones = N / 10 ? N / 10 : 1;
    uint32_t h = 0x9e3779b9u;
    for (size_t c = 0; c < ones;) {
        h ^= h << 13, h ^= h >> 17, h ^= h << 5;
        size_t p = h % N;
        if (!f.on[p]) {
            f.on[p] = 1, splat(&f, (int)p, 1.0);
            c++;
        }
    }
    for (size_t it = 0; it < 4 * N; it++) {
        int c = extreme(&f, 1);
        f.on[c] = 0, splat(&f, c, -1.0);
        int v = extreme(&f, 0);
        f.on[v] = 1, splat(&f, v, 1.0);
        if (v == c)
            break;
    }
    memcpy(proto, f.on, N);
    double *e0 = malloc(N * sizeof(double));
    if (!e0) {
        free(f.e), free(f.kernel), free(f.on), free(proto);
        return 0;
    }
    memcpy(e0, f.e, N * sizeof(double));
    /* 1: remove the prototype's tightest clusters, ranks ones-1 down to 0. */
    for (size_t r = ones; r-- > 0;) {
        int c = extreme(&f, 1);
        f.on[c] = 0, splat(&f, c, -1.0);
        rank[c] = (uint16_t)r;
    }
    /* 2: from the prototype, fill the largest voids, ranks ones .. N-1. */
    memcpy(f.on, proto, N);
    memcpy(f.e, e0, N * sizeof(double));
    for (size_t r = ones; r < N; r++) {
        int v = extreme(&f, 0);
        f.on[v] = 1, splat(&f, v, 1.0);
        rank[v] = (uint16_t)r;
    }
    free(e0), free(f.e), free(f.kernel), free(f.on), free(proto);
    return 1;
}
