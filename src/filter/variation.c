#include <math.h>

#include "variation.h"

#define HALF_PI 1.5707963267948966

static void sparse_table(float t[SS_VAR_LOG][SS_VAR_BINS])
{
    for (int j = 1; j < SS_VAR_LOG; j++)
        for (int b = 0; b < SS_VAR_BINS; b++) {
            int o = b + (1 << (j - 1));
            float a = t[j - 1][b], bb = o < SS_VAR_BINS ? t[j - 1][o] : 0.0f;
            t[j][b] = a > bb ? a : bb;
        }
}

double ss_kernel_at_angle(const ss_kernel *k, double psi)
{
    double s = sin(0.5 * psi);
    return ss_kernel_eval(k, 4.0 * s * s);
}

/* SUB finite differences per bin bound |W'| within it; the mean by the trapezoid rule. */
void ss_variation_build(ss_variation *v, const ss_kernel *k, int over_nl)
{
    enum { SUB = 4, N = SS_VAR_BINS * SUB };
    const double dpsi = HALF_PI / N;
    double mean = 0, w0 = ss_kernel_at_angle(k, 0.0), v0 = w0;
    for (int b = 0; b < SS_VAR_BINS; b++) {
        double ga = 0, gr = 0;
        for (int s = 0; s < SUB; s++) {
            int i = b * SUB + s;
            double w1 = ss_kernel_at_angle(k, (i + 1) * dpsi), v1 = w1;
            if (over_nl) {
                /* over_nl 2: n.l as the kernel computes it (1 - e/2, ss_kernel_at_angle), so
                 * that the ratio is W's other factor to rounding even where both end at the
                 * horizon, and past it the last value (the limit). cos(psi) (over_nl 1) differs
                 * from 1 - e/2 there by its rounding, 1e-16, which makes a spike of W / cos in
                 * the last bin that refines every node on the horizon down to the source's
                 * texels: convolve was measured with that (variation.h). */
                double sh = sin(0.5 * (i + 1) * dpsi), cs = over_nl == 2 ? 1.0 - 2.0 * sh * sh : cos((i + 1) * dpsi);
                v1 = over_nl == 2 ? (cs > 1e-300 && w1 > 0 ? w1 / cs : v0) : cs > 1e-300 ? w1 / cs : v0;
            }
            mean += 0.5 * (w0 * sin(i * dpsi) + w1 * sin((i + 1) * dpsi)) * dpsi;
            double d = fabs(v1 - v0) / dpsi, lo = fmin(v0, v1);
            if (d > ga)
                ga = d;
            double r = lo > 0 ? d / lo : INFINITY;
            if (r > gr)
                gr = r;
            w0 = w1;
            v0 = v1;
        }
        v->gabs[0][b] = (float)ga;
        v->grel[0][b] = (float)gr;
    }
    sparse_table(v->gabs);
    sparse_table(v->grel);
    v->mean = mean;
}

double ss_variation_max(const float t[SS_VAR_LOG][SS_VAR_BINS], double lo, double hi)
{
    const double scale = SS_VAR_BINS / HALF_PI;
    int b0 = lo <= 0 ? 0 : (int)(lo * scale), b1 = hi >= HALF_PI ? SS_VAR_BINS - 1 : (int)(hi * scale);
    if (b0 > SS_VAR_BINS - 1)
        b0 = SS_VAR_BINS - 1;
    if (b1 < b0)
        b1 = b0;
    int n = b1 - b0 + 1, j = 0; /* j = floor(log2 n) */
#if defined(__GNUC__)
    j = 31 - __builtin_clz((unsigned)n);
#else
    while ((2 << j) <= n)
        j++;
#endif
    float a = t[j][b0], b = t[j][b1 - (1 << j) + 1];
    return a > b ? a : b;
}
