/* The point integrals of the split-sum tables: GGX A / B, Disney diffuse, Charlie sheen.
 * Frame: n = +z, v = (sqrt(1 - mu^2), 0, mu). Every integrand is even in the azimuth about
 * the v-n plane, so each rule integrates phi over [0, pi] and doubles. */
#include "splitsum/lut.h"

#include <math.h>

#include "quadrature.h"
#include "fgd_internal.h"

/* Node counts (fgd_internal.h sizes the arrays to match). GGX: 32 x 24 per piece agrees with
 * 128 x 96 to 2e-5 (measured; docs/lut.md). */
#define GGX_NU 32   /* Gauss-Legendre nodes over each piece of the cap height u */
#define GGX_NPHI 24 /* Gauss-Legendre nodes over the valid azimuth range */
#define DIS_NU 24
#define DIS_NPHI 16
#define CH_NT 32   /* Gauss-Legendre nodes over the full-azimuth band */
#define CH_NW 16   /* Gauss-Legendre nodes over each graded piece of the partial band */
#define CH_NPHI 24 /* Gauss-Legendre nodes over the valid azimuth range */

static double clamp01(double x)
{
    return x < 0.0 ? 0.0 : x > 1.0 ? 1.0 : x;
}

static double pow5(double x)
{
    double x2 = x * x;
    return x2 * x2 * x;
}

void ss_fgd_rules_init(ss_fgd_rules *q)
{
    ss_gauss_legendre01(GGX_NU, q->ggx_u, q->ggx_w);
    ss_gauss_legendre01(DIS_NU, q->dis_u, q->dis_w);
    ss_gauss_legendre01(CH_NT, q->ch_t, q->ch_tw);
    ss_gauss_legendre01(CH_NW, q->ch_w, q->ch_ww);
    ss_gauss_legendre01(CH_NPHI, q->ch_p, q->ch_pw);
    ss_gauss_legendre01(GGX_NPHI, q->ggx_p, q->ggx_pw);
    for (int k = 0; k < DIS_NPHI; k++) {
        double phi = M_PI * (k + 0.5) / DIS_NPHI;
        q->dis_cos[k] = cos(phi);
    }
}

/* GGX A and B by visible-normal sampling with spherical caps (Dupuy & Benyoub 2023, "Sampling
 * Visible GGX Normals with Spherical Caps"): in the stretched configuration h_s = c + v_s with c
 * uniform on the cap z >= -v_s.z of the unit sphere, z = 1 - u (1 + v_s.z). Under that
 * distribution of h (the VNDF, Heitz 2018) the integrand D V (n.l) / pdf(l) equals
 * G2(v, l) / G1(v) (Heitz 2014), for the height-correlated G2 n.l (mu + S_v) / (S_v n.l + S_l mu):
 * bounded by 1 and zero at the horizon. The horizon n.l = 0 is the only kink, and it is solved
 * exactly: with h~ the unnormalised half vector, 2 (v.h~)(n.h~) - mu |h~|^2 is linear in cos(phi),
 * so each row integrates only its valid azimuth range, and the rows are split where that range
 * starts to shrink (u_full) and where it vanishes (u_end). */
typedef struct ggx_row {
    double z, sz, zz, alpha, beta; /* nl > 0  <=>  alpha cos(phi) + beta > 0 */
} ggx_row;

static void ggx_row_at(double u, const double vs[2], double a, double sv, double mu, ggx_row *w)
{
    w->z = 1.0 - u * (1.0 + vs[1]);
    w->sz = sqrt(fmax(0.0, 1.0 - w->z * w->z));
    w->zz = w->z + vs[1];
    double a2 = a * a, sz = w->sz, zz = w->zz, vx = vs[0];
    w->alpha = 2.0 * zz * sv * a * sz - 2.0 * mu * a2 * sz * vx;
    w->beta = 2.0 * zz * sv * a * vx + 2.0 * mu * zz * zz - mu * a2 * (sz * sz + vx * vx) - mu * zz * zz;
}

/* Largest u in [0, 1] where sel(row) > 0, by bisection (the sign changes once along u). */
static double ggx_split(int full, const double vs[2], double a, double sv, double mu)
{
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 60; it++) {
        double mid = 0.5 * (lo + hi);
        ggx_row w;
        ggx_row_at(mid, vs, a, sv, mu, &w);
        double m = full ? w.beta - fabs(w.alpha) : w.beta + fabs(w.alpha);
        if (m > 0.0)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

void ss_fgd_ggx_q(const ss_fgd_rules *q, double mu, double r, double *out_a, double *out_b)
{
    mu = mu < 1e-6 ? 1e-6 : mu > 1.0 ? 1.0 : mu;
    double a = r * r, a2 = a * a;
    double sv = sqrt(fmax(0.0, 1.0 - mu * mu));
    double len = sqrt(a * a * sv * sv + mu * mu);
    double vs[2] = {a * sv / len, mu / len}; /* stretched view (x, z) */
    double s_v = sqrt(mu * mu * (1.0 - a2) + a2);
    double u_full = ggx_split(1, vs, a, sv, mu), u_end = ggx_split(0, vs, a, sv, mu);
    if (u_full > u_end)
        u_full = u_end;
    double sum_a = 0.0, sum_b = 0.0;
    for (int piece = 0; piece < 2; piece++) {
        double lo = piece ? u_full : 0.0, hi = piece ? u_end : u_full;
        if (hi <= lo)
            continue;
        for (int i = 0; i < GGX_NU; i++) {
            ggx_row w;
            ggx_row_at(lo + (hi - lo) * q->ggx_u[i], vs, a, sv, mu, &w);
            double p0 = 0.0, p1 = M_PI;
            if (w.alpha > 0.0 && -w.beta / w.alpha > -1.0)
                p1 = -w.beta / w.alpha >= 1.0 ? 0.0 : acos(-w.beta / w.alpha);
            else if (w.alpha < 0.0 && -w.beta / w.alpha < 1.0)
                p0 = -w.beta / w.alpha <= -1.0 ? M_PI : acos(-w.beta / w.alpha);
            else if (w.alpha == 0.0 && w.beta <= 0.0)
                p1 = 0.0;
            if (p1 <= p0)
                continue;
            double row_a = 0.0, row_b = 0.0;
            for (int k = 0; k < GGX_NPHI; k++) {
                double phi = p0 + (p1 - p0) * q->ggx_p[k];
                double hx = a * (w.sz * cos(phi) + vs[0]);
                double hy = a * (w.sz * sin(phi));
                double hz = w.zz;
                double hl = sqrt(hx * hx + hy * hy + hz * hz);
                if (!(hl > 0.0))
                    continue;
                hx /= hl;
                hz /= hl;
                double vh = sv * hx + mu * hz;
                double nl = 2.0 * vh * hz - mu;
                if (nl <= 0.0)
                    continue;
                double s_l = sqrt(nl * nl * (1.0 - a2) + a2);
                double g = nl * (mu + s_v) / (s_v * nl + s_l * mu);
                double fc = pow5(1.0 - clamp01(vh));
                row_a += q->ggx_pw[k] * (1.0 - fc) * g;
                row_b += q->ggx_pw[k] * fc * g;
            }
            double wgt = q->ggx_w[i] * (hi - lo) * (p1 - p0) / M_PI;
            sum_a += wgt * row_a;
            sum_b += wgt * row_b;
        }
    }
    *out_a = sum_a;
    *out_b = sum_b;
}

/* Frostbite's renormalised Burley diffuse (Lagarde & de Rousiers 2014, "Moving Frostbite to
 * PBR", listing 18), r = perceptual roughness. */
static double disney_fd(double nv, double nl, double lh, double r)
{
    double bias = 0.5 * r, factor = 1.0 + r * (1.0 / 1.51 - 1.0);
    double fd90 = bias + 2.0 * lh * lh * r;
    double ls = 1.0 + (fd90 - 1.0) * pow5(1.0 - nl);
    double vs = 1.0 + (fd90 - 1.0) * pow5(1.0 - nv);
    return ls * vs * factor;
}

/* Int Fd (n.l) / pi dl over the cosine-weighted hemisphere: sin^2(theta_l) = u. */
double ss_fgd_disney_q(const ss_fgd_rules *q, double mu, double r)
{
    mu = mu < 1e-6 ? 1e-6 : mu > 1.0 ? 1.0 : mu;
    double sv = sqrt(fmax(0.0, 1.0 - mu * mu));
    double sum = 0.0;
    for (int i = 0; i < DIS_NU; i++) {
        double st = sqrt(q->dis_u[i]), nl = sqrt(1.0 - q->dis_u[i]);
        double row = 0.0;
        for (int k = 0; k < DIS_NPHI; k++) {
            /* l.h = cos of half the angle between l and v: sqrt((1 + l.v) / 2) */
            double lv = st * q->dis_cos[k] * sv + nl * mu;
            double lh = sqrt(fmax(0.0, 0.5 * (1.0 + lv)));
            row += disney_fd(mu, nl, lh, r);
        }
        sum += q->dis_w[i] * row;
    }
    return sum / DIS_NPHI;
}

/* Estevez & Kulla 2017, section 3 ("Production Friendly Microfacet Sheen BRDF"): the fitted
 * L(x) = a / (1 + b x^c) + d x + e, coefficients interpolated between their r = 0 and r = 1 fits
 * with weight (1 - alpha)^2, and Lambda(cos) = exp(L(cos)) for cos < 0.5, else
 * exp(2 L(0.5) - L(1 - cos)) (symmetric extension that keeps Lambda(1) finite). */
static double charlie_l(double x, double alpha)
{
    double t = (1.0 - alpha) * (1.0 - alpha);
    double a = 21.5473 + (25.3245 - 21.5473) * t;
    double b = 3.82987 + (3.32435 - 3.82987) * t;
    double c = 0.19823 + (0.16801 - 0.19823) * t;
    double d = -1.97760 + (-1.27393 + 1.97760) * t;
    double e = -4.32054 + (-4.85967 + 4.32054) * t;
    return a / (1.0 + b * pow(x, c)) + d * x + e;
}

double ss_charlie_lambda(double cos_theta, double alpha)
{
    double x = fabs(cos_theta);
    alpha = clamp01(alpha);
    if (x < 0.5)
        return exp(charlie_l(x, alpha));
    return exp(2.0 * charlie_l(0.5, alpha) - charlie_l(1.0 - x, alpha));
}

/* 4 V (n.l) (v.h) / (n.h): the Charlie integrand under pdf(h) = D_c (n.h) (dl = 4 (v.h) dh);
 * lambda_v = Lambda(mu), the same for every sample of a texel. */
static double charlie_f(double mu, double lambda_v, double nl, double vh, double nh, double alpha,
                        ss_charlie_visibility vis)
{
    if (vis == SS_CHARLIE_V_CHARLIE) {
        double g = 1.0 / (1.0 + lambda_v + ss_charlie_lambda(nl, alpha));
        return g * vh / (mu * nh);
    }
    return nl * vh / ((nl + mu - nl * mu) * nh);
}

/* Charlie S over the half vector. The CDF of D_c (n.h) in theta_h is sin^p(theta_h),
 * p = 2 + 1/alpha, so u = sin^p(theta_h) makes the weight uniform; with u = t u_max the rule runs
 * over t in [0, 1], sin(theta_h) = sin(theta_max) t^(1/p), which stays resolved for any p.
 * n.l = 2 (v.h)(n.h) - mu > 0 holds for every azimuth while 2 theta_h <= pi/2 - theta_v and for
 * none once 2 theta_h >= pi/2 + theta_v (2 cos(theta_h) cos(theta_h -+ theta_v) - mu =
 * cos(2 theta_h -+ theta_v)); in between, for cos(phi) > K with
 * K = (mu / (2 n.h) - cos(theta_v) cos(theta_h)) / (sin(theta_v) sin(theta_h)).
 * In that partial band the azimuth range closes like sqrt(1 - t) at t = 1 and, at small alpha,
 * the weight piles up at t -> 1 logarithmically; t = exp(-w^2) turns both into smooth functions
 * of w, integrated on pieces graded in w. */
typedef struct charlie_ctx {
    const ss_fgd_rules *q;
    double mu, sv, smax, p, alpha, lambda_v;
    ss_charlie_visibility vis;
} charlie_ctx;

/* Int over the valid azimuths (phi in [0, pi]) at t; `partial` selects the K test. */
static double charlie_row(const charlie_ctx *c, double t, int partial)
{
    double sh = c->smax * pow(t, 1.0 / c->p);
    if (sh > 1.0)
        sh = 1.0;
    double ch = sqrt(fmax(0.0, 1.0 - sh * sh));
    double phimax = M_PI;
    if (partial) {
        if (c->sv * sh <= 0.0)
            return 0.0;
        double k = (c->mu / (2.0 * ch) - c->mu * ch) / (c->sv * sh);
        phimax = k <= -1.0 ? M_PI : k >= 1.0 ? 0.0 : acos(k);
    }
    if (phimax <= 0.0 || ch <= 0.0)
        return 0.0;
    double row = 0.0;
    for (int k = 0; k < CH_NPHI; k++) {
        double phi = phimax * c->q->ch_p[k];
        double vh = c->sv * sh * cos(phi) + c->mu * ch;
        double nl = 2.0 * vh * ch - c->mu;
        if (nl <= 0.0 || vh <= 0.0)
            continue;
        row += c->q->ch_pw[k] * charlie_f(c->mu, c->lambda_v, nl, vh, ch, c->alpha, c->vis);
    }
    return row * phimax;
}

double ss_fgd_charlie_q(const ss_fgd_rules *q, double mu, double r, ss_charlie_visibility vis)
{
    mu = mu < 1e-6 ? 1e-6 : mu > 1.0 ? 1.0 : mu;
    double alpha = r * r;
    if (alpha < 1e-7)
        alpha = 1e-7; /* D_c at alpha -> 0 is a delta at the horizon: the limit is continuous */
    charlie_ctx c = {.q = q, .mu = mu, .alpha = alpha, .vis = vis, .p = 2.0 + 1.0 / alpha};
    if (vis == SS_CHARLIE_V_CHARLIE)
        c.lambda_v = ss_charlie_lambda(mu, alpha);
    double tv = acos(mu);
    c.sv = sin(tv);
    double t_full = 0.25 * M_PI - 0.5 * tv, t_max = 0.25 * M_PI + 0.5 * tv;
    c.smax = sin(t_max);
    double log_umax = c.p * log(c.smax);
    if (log_umax < -700.0)
        return 0.0;
    double u_max = exp(log_umax);
    /* t where theta_h = t_full: (sin(t_full) / sin(t_max))^p, as w = sqrt(-ln t) */
    double lt1 = t_full > 0.0 ? c.p * (log(sin(t_full)) - log(c.smax)) : -1e300;
    double t1 = lt1 > -700.0 ? exp(lt1) : 0.0;
    double w1 = sqrt(fmin(-lt1, 700.0));
    double total = 0.0;
    if (t1 > 0.0) {
        double sum = 0.0;
        for (int i = 0; i < CH_NT; i++)
            sum += q->ch_tw[i] * charlie_row(&c, t1 * q->ch_t[i], 0);
        total += t1 * sum;
    }
    /* partial band: t = exp(-w^2), dt = 2 w exp(-w^2) dw, w in [0, w1], pieces [0, 0.5], [0.5, 1],
     * [1, 2], [2, 4], ... */
    double lo = 0.0;
    for (double hi = 0.5; lo < w1; lo = hi, hi *= 2.0) {
        double top = hi < w1 ? hi : w1, sum = 0.0;
        for (int i = 0; i < CH_NW; i++) {
            double w = lo + (top - lo) * q->ch_w[i];
            double t = exp(-w * w);
            sum += q->ch_ww[i] * 2.0 * w * t * charlie_row(&c, t, 1);
        }
        total += (top - lo) * sum;
        if (hi >= 64.0)
            break;
    }
    /* dP = du dphi / (2 pi), phi over [0, pi] doubled */
    return u_max * total / M_PI;
}

void ss_fgd_ggx(double nov, double roughness, double *a, double *b)
{
    ss_fgd_rules q;
    ss_fgd_rules_init(&q);
    ss_fgd_ggx_q(&q, nov, roughness, a, b);
}

double ss_fgd_disney(double nov, double roughness)
{
    ss_fgd_rules q;
    ss_fgd_rules_init(&q);
    return ss_fgd_disney_q(&q, nov, roughness);
}

double ss_fgd_charlie(double nov, double roughness, ss_charlie_visibility vis)
{
    ss_fgd_rules q;
    ss_fgd_rules_init(&q);
    return ss_fgd_charlie_q(&q, nov, roughness, vis);
}
