#include "quadrature.h"

#include <math.h>

void ss_gauss_legendre01(int n, double *x, double *w)
{
    if (n < 1)
        return;
    if (n > SS_GL_MAX)
        n = SS_GL_MAX;
    /* Roots of P_n from the Tricomi initial guess, polished by Newton on the three-term
     * recurrence (Golub & Welsch would need an eigen-solver; Newton converges in a few steps). */
    for (int i = 0; i < (n + 1) / 2; i++) {
        double z = cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (int it = 0; it < 100; it++) {
            double p0 = 1.0, p1 = 0.0;
            for (int k = 1; k <= n; k++) {
                double p2 = p1;
                p1 = p0;
                p0 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p2) / k;
            }
            dp = n * (z * p0 - p1) / (z * z - 1.0);
            double dz = p0 / dp;
            z -= dz;
            if (fabs(dz) < 1e-16)
                break;
        }
        double wt = 2.0 / ((1.0 - z * z) * dp * dp);
        /* map [-1, 1] -> [0, 1]: node (1 -+ z) / 2, weight wt / 2 */
        x[i] = 0.5 * (1.0 - z);
        x[n - 1 - i] = 0.5 * (1.0 + z);
        w[i] = w[n - 1 - i] = 0.5 * wt;
    }
    if (n == 1) {
        x[0] = 0.5;
        w[0] = 1.0;
    }
}
