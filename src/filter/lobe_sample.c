/* Lobe importance sampling for the sampling methods (the formulas are derived in
 * method_sampling.c's header comment). */
#include "lobe_sample.h"

#include <math.h>

#include "lobe.h"

void ss_lobe_sampler_init(ss_lobe_sampler *ls, const ss_prefilter_options *opt, double roughness)
{
    ls->lobe = opt->lobe;
    ls->weight = opt->weight;
    ls->a = ss_lobe_alpha(roughness);
    if (ls->lobe == SS_LOBE_CHARLIE && ls->a < 1e-7)
        ls->a = 1e-7; /* lobe.c's floor: D_c is finite for any a > 0 */
    ls->a2 = ls->a * ls->a;
    ls->reject = opt->horizon_reject != 0;
    ls->xi_max = 1.0;
    ls->log_pdf0 = 0.0;
    if (ls->lobe == SS_LOBE_GGX && !ls->reject)
        ls->xi_max = 1.0 / (1.0 + ls->a2);
    if (ls->lobe == SS_LOBE_CHARLIE) {
        /* p(h) = D_c cos(theta_h) integrates to 1 (Estevez & Kulla 2017); with s = sin(theta_h)
         * its CDF is s^(2 + 1/a), so s^2 = (F xi)^(2 / (2 + 1/a)), F = 1 for the whole lobe and
         * F = 2^-(1 + 1/(2a)) to stay at s^2 < 1/2 (above the horizon). pdf(l) = D_c / (4 F). */
        double inv = 1.0 / ls->a;
        ls->log_pdf0 = log((2.0 + inv) / (8.0 * M_PI));
        if (!ls->reject)
            ls->log_pdf0 += (1.0 + 0.5 * inv) * M_LN2;
    }
}

/* cos(theta_l) for xi in [0, 1) (scaled into [0, xi_max) here). */
double ss_lobe_sample_nl(const ss_lobe_sampler *ls, double xi)
{
    xi *= ls->xi_max;
    switch (ls->lobe) {
    case SS_LOBE_GGX: {
        double nh2 = (1.0 - xi) / (1.0 + (ls->a2 - 1.0) * xi);
        return 2.0 * nh2 - 1.0;
    }
    case SS_LOBE_CHARLIE: {
        double e = 2.0 / (2.0 + 1.0 / ls->a);
        double s2 = xi > 0.0 ? exp(e * log(xi)) : 0.0;
        if (!ls->reject)
            s2 *= 0.5;
        return 1.0 - 2.0 * s2;
    }
    case SS_LOBE_LAMBERT:
    default:
        return sqrt(1.0 - xi);
    }
}

/* GGX D as a function of c = n.l (n = v). */
static double ggx_d(double a2, double nl)
{
    double nh2 = 0.5 * (1.0 + nl), t = nh2 * (a2 - 1.0) + 1.0;
    return a2 / (M_PI * t * t);
}

/* Solid-angle pdf of l with cos(theta_l) = nl under this sampler (0 outside its support). */
double ss_lobe_sample_pdf(const ss_lobe_sampler *ls, double nl)
{
    if (nl <= 0.0)
        return 0.0;
    switch (ls->lobe) {
    case SS_LOBE_GGX:
        return ggx_d(ls->a2, nl) / (4.0 * ls->xi_max);
    case SS_LOBE_CHARLIE: {
        double s2 = 0.5 * (1.0 - nl);
        return s2 > 0.0 ? exp(ls->log_pdf0 + 0.5 / ls->a * log(s2)) : 0.0;
    }
    case SS_LOBE_LAMBERT:
    default:
        return nl > 0.0 ? nl / M_PI : 0.0;
    }
}

/* W(l) / pdf(l) up to a factor that is the same for every sample of this lobe and level (it
 * cancels in the self-normalised ratio); avoids Charlie's under/overflowing powers. */
double ss_lobe_sample_ratio(const ss_lobe_sampler *ls, double nl)
{
    if (nl <= 0.0)
        return 0.0;
    switch (ls->lobe) {
    case SS_LOBE_GGX:
        if (ls->weight == SS_WEIGHT_HDRP)
            return nl * 0.5 / (nl + sqrt(nl * nl * (1.0 - ls->a2) + ls->a2));
        return nl;
    case SS_LOBE_CHARLIE:
        return nl < 1.0 ? nl : 0.0; /* s = 0: D_c = 0 */
    case SS_LOBE_LAMBERT:
    default:
        return 1.0;
    }
}

double ss_lobe_sample_direction(const ss_lobe_sampler *ls, int frame_free, const double n[3], const double t[3],
                                const double b[3], double rot, const double u[2], double l[3])
{
    if (!frame_free) {
        double nl = ss_lobe_sample_nl(ls, u[0]);
        double sl = sqrt(fmax(0.0, 1.0 - nl * nl)), phi = 2.0 * M_PI * u[1] + rot;
        double cx = sl * cos(phi), cy = sl * sin(phi);
        for (int i = 0; i < 3; i++)
            l[i] = cx * t[i] + cy * b[i] + nl * n[i];
        return nl;
    }
    /* c uniform on the sphere in world coordinates. */
    double z = 1.0 - 2.0 * u[0], phi = 2.0 * M_PI * u[1], r = sqrt(fmax(0.0, 1.0 - z * z));
    double c[3] = {r * cos(phi), r * sin(phi), z};
    double cn = c[0] * n[0] + c[1] * n[1] + c[2] * n[2];
    double ct[3] = {c[0] - cn * n[0], c[1] - cn * n[1], c[2] - cn * n[2]};
    double ctl = sqrt(ct[0] * ct[0] + ct[1] * ct[1] + ct[2] * ct[2]);
    if (ctl < 1e-12) { /* c parallel to n: its azimuth is undefined; any tangent will do */
        for (int i = 0; i < 3; i++)
            ct[i] = t[i];
        ctl = 1.0;
    }
    for (int i = 0; i < 3; i++)
        ct[i] /= ctl;
    if (rot != 0.0) { /* Rodrigues about n, for the rotation decorrelation */
        double cr = cos(rot), sr = sin(rot);
        double x[3] = {n[1] * ct[2] - n[2] * ct[1], n[2] * ct[0] - n[0] * ct[2], n[0] * ct[1] - n[1] * ct[0]};
        for (int i = 0; i < 3; i++)
            ct[i] = cr * ct[i] + sr * x[i];
    }
    /* xi = (1 - c.n) / 2 is uniform in [0, 1]; restrict to [0, xi_max) = the bounded cap. */
    double xi = 0.5 * (1.0 - cn);
    if (xi >= 1.0)
        xi = 0.99999999999999989;
    if (ls->lobe == SS_LOBE_GGX) {
        double zc = 1.0 - 2.0 * xi * ls->xi_max, rc = sqrt(fmax(0.0, 1.0 - zc * zc));
        /* m = n + c' with c' = zc n + rc ct; h = normalize(a m_t + m_n n). */
        double mt = rc, mn = 1.0 + zc;
        double hx = ls->a * mt, hz = mn, hl = sqrt(hx * hx + hz * hz);
        double ht = hl > 0.0 ? hx / hl : 0.0, hn = hl > 0.0 ? hz / hl : 1.0;
        /* l = 2 (n.h) h - n */
        double lt = 2.0 * hn * ht, ln = 2.0 * hn * hn - 1.0;
        for (int i = 0; i < 3; i++)
            l[i] = lt * ct[i] + ln * n[i];
        return ln;
    }
    double nl = ss_lobe_sample_nl(ls, xi), sl = sqrt(fmax(0.0, 1.0 - nl * nl));
    for (int i = 0; i < 3; i++)
        l[i] = sl * ct[i] + nl * n[i];
    return nl;
}

