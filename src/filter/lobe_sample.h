/* Importance sampling of the LD lobes about n (n = v): the polar angle of l, its solid-angle
 * pdf, and the sample weight W / pdf. Internal header; see method_sampling.c for the math. */
#ifndef SS_FILTER_LOBE_SAMPLE_H
#define SS_FILTER_LOBE_SAMPLE_H

#include "splitsum/prefilter.h"

typedef struct ss_lobe_sampler {
    ss_lobe lobe;
    ss_weight weight;
    double a, a2;    /* alpha, alpha^2 */
    int reject;      /* draw the whole lobe, drop below-horizon samples */
    double xi_max;   /* xi is drawn from [0, xi_max) */
    double log_pdf0; /* Charlie: log of the constant part of the pdf */
} ss_lobe_sampler;

/* Sets up the sampler for a level of perceptual roughness r under opt's lobe, weight and
 * horizon_reject. GGX: xi < 1 / (1 + a^2) unless rejecting; Charlie: CDF inversion in sin^2;
 * Lambert: cosine sampling. */
void ss_lobe_sampler_init(ss_lobe_sampler *ls, const ss_prefilter_options *opt, double roughness);

/* cos(theta_l) of the sample for xi in [0, 1) (scaled into [0, xi_max) inside). */
double ss_lobe_sample_nl(const ss_lobe_sampler *ls, double xi);

/* Solid-angle pdf of l with n.l = nl under this sampler (0 for nl <= 0). Integrates to 1 over
 * n.l > 0 (to the accepted fraction when rejecting). */
double ss_lobe_sample_pdf(const ss_lobe_sampler *ls, double nl);

/* W(l) / pdf(l) up to a constant factor per sampler (it cancels in the self-normalised sum). */
double ss_lobe_sample_ratio(const ss_lobe_sampler *ls, double nl);

/* Direction l of point u in [0, 1)^2 for unit normal n. With a frame (t, b, n): xi = u0 and the
 * azimuth 2 pi u1 + rot. Frame-free (t, b only used when c is parallel to n): c uniform on the
 * sphere in world coordinates from u, its tangential part rotated by rot about n, then the
 * bounded spherical cap construction (GGX) or xi = (1 - c.n) / 2 (other lobes). Returns n.l. */
double ss_lobe_sample_direction(const ss_lobe_sampler *ls, int frame_free, const double n[3], const double t[3],
                                const double b[3], double rot, const double u[2], double l[3]);

#endif
