#include "lobe.h"

#include <math.h>

double ss_lobe_alpha(double roughness)
{
    return roughness * roughness;
}

double ss_lobe_alpha_for(ss_lobe lobe, double roughness)
{
    double a = roughness * roughness;
    if (lobe == SS_LOBE_CHARLIE && a < SS_LOBE_CHARLIE_MIN_ALPHA)
        a = SS_LOBE_CHARLIE_MIN_ALPHA;
    return a;
}

double ss_lobe_weight(ss_lobe lobe, ss_weight weight, double a, double c)
{
    if (c <= 0.0)
        return 0.0;
    switch (lobe) {
    case SS_LOBE_GGX: {
        double a2 = a * a, nh2 = 0.5 * (1.0 + c);
        double t = nh2 * (a2 - 1.0) + 1.0;
        double w = a2 / (M_PI * t * t) * c;
        if (weight == SS_WEIGHT_HDRP)
            w *= 0.5 / (c + sqrt(c * c * (1.0 - a2) + a2));
        return w;
    }
    case SS_LOBE_CHARLIE: {
        /* D_c (n.l) = (2 + 1/a) / (2 pi) sin^2(theta_h)^(1/(2a)) c with sin^2(theta_h) = (1 - c)/2.
         * Returned up to the constant factor 2 pi 2^(1/(2a)) / (2 + 1/a), which cancels in LD:
         * W = c (1 - c)^(1/(2a)), evaluated as exp(log1p(-c) / (2a)). pow(sin2, 1/(2a)) would
         * underflow to 0 for every c once a < ~1e-3, and the normaliser with it; here the peak
         * (at c = 2a / (1 + 2a)) is ~2a / e, and the exponent is clamped at -80 so that no texel
         * above the horizon gets weight 0 even in float sums (the clamped tail is below 1e-30 of
         * the lobe's mass; only the axis itself, c = 1, stays 0). alpha is floored at
         * SS_LOBE_CHARLIE_MIN_ALPHA (lobe.h). */
        if (c >= 1.0)
            return 0.0; /* sin(theta_h) = 0 on the lobe axis: D_c is exactly 0 there */
        double af = a > SS_LOBE_CHARLIE_MIN_ALPHA ? a : SS_LOBE_CHARLIE_MIN_ALPHA;
        double e = log1p(-c) / (2.0 * af);
        if (e < -80.0)
            e = -80.0;
        return c * exp(e);
    }
    case SS_LOBE_LAMBERT:
        return c;
    }
    return 0.0;
}
