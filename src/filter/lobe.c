#include "lobe.h"

#include <math.h>

double ss_lobe_alpha(double roughness)
{
    return roughness * roughness;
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
        double inv = 1.0 / (a > 1e-7 ? a : 1e-7);
        double sin2 = 0.5 * (1.0 - c);
        return (2.0 + inv) * pow(sin2, 0.5 * inv) / (2.0 * M_PI) * c;
    }
    case SS_LOBE_LAMBERT:
        return c;
    }
    return 0.0;
}
