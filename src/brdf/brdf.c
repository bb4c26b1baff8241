/* The full BRDFs of the ground truth and their sampling densities, in the frame of the normal.
 *
 * GGX D and the height-correlated Smith visibility V = G2 / (4 n.l n.v) follow Heitz 2014
 * ("Understanding the Masking-Shadowing Function"); visible-normal sampling follows Heitz 2018
 * ("Sampling the GGX Distribution of Visible Normals", JCGT 7(4)), whose reflected-direction
 * density is G1(v) D(h) / (4 n.v). Charlie's D_c = (2 + 1/a) sin^(1/a)(theta_h) / (2 pi) and its
 * visibilities follow Estevez & Kulla 2017; its half vectors are drawn with density D_c(h) n.h by
 * inverting the CDF sin^(2 + 1/a) of sin(theta_h). */
#include <math.h>

#include "brdf/brdf.h"
#include "splitsum/render.h"

/* The floors keep the densities finite: GGX at alpha 1e-4 is a mirror far below any texel, and
 * Charlie is floored where the FGD table floors it (src/lut/fgd.c): the table is the BRDF the
 * split-sum side integrates. */
#define RD_GGX_MIN_ALPHA 1e-4
#define RD_CHARLIE_MIN_ALPHA 1e-7

static const double metal_f0[3] = {1.00, 0.78, 0.34};
static const double plastic_albedo[3] = {0.75, 0.25, 0.20};
static const double sheen_colour[3] = {0.9, 0.9, 0.9};

void rd_material_init(rd_material *m, int kind, double roughness, ss_charlie_visibility vis)
{
    double a = roughness * roughness;
    m->kind = kind;
    m->vis = vis;
    m->f90 = 1.0;
    for (int c = 0; c < 3; c++) {
        m->f0[c] = kind == SS_RENDER_METAL ? metal_f0[c] : 0.04;
        m->albedo[c] = kind == SS_RENDER_DIELECTRIC ? plastic_albedo[c] : 0.0;
        m->sheen[c] = kind == SS_RENDER_SHEEN ? sheen_colour[c] : 0.0;
    }
    if (kind == SS_RENDER_SHEEN)
        m->alpha = a < RD_CHARLIE_MIN_ALPHA ? RD_CHARLIE_MIN_ALPHA : a;
    else
        m->alpha = a < RD_GGX_MIN_ALPHA ? RD_GGX_MIN_ALPHA : a;
}

static double ggx_d(double nh, double a2)
{
    double k = nh * nh * (a2 - 1.0) + 1.0;
    return a2 / (M_PI * k * k);
}

static double ggx_g1(double nv, double a2)
{
    return 2.0 * nv / (nv + sqrt(a2 + (1.0 - a2) * nv * nv));
}

static double ggx_v(double nl, double nv, double a2)
{
    return 0.5 / (nl * sqrt(nv * nv * (1.0 - a2) + a2) + nv * sqrt(nl * nl * (1.0 - a2) + a2));
}

static double charlie_d(double nh, double a)
{
    double s2 = 1.0 - nh * nh;
    if (s2 <= 0.0)
        return 0.0;
    return (2.0 + 1.0 / a) * pow(s2, 0.5 / a) / (2.0 * M_PI);
}

static double charlie_v(double nl, double nv, double a, ss_charlie_visibility vis)
{
    if (vis == SS_CHARLIE_V_CHARLIE)
        return 1.0 / ((1.0 + ss_charlie_lambda(nv, a) + ss_charlie_lambda(nl, a)) * 4.0 * nl * nv);
    return 1.0 / (4.0 * (nl + nv - nl * nv));
}

/* Half vector of v and l, and n.h, v.h; returns 0 when degenerate. */
static int half_vector(const double v[3], const double l[3], double h[3], double *nh, double *vh)
{
    double x = v[0] + l[0], y = v[1] + l[1], z = v[2] + l[2];
    double len = sqrt(x * x + y * y + z * z);
    if (!(len > 1e-12))
        return 0;
    h[0] = x / len;
    h[1] = y / len;
    h[2] = z / len;
    *nh = h[2];
    *vh = v[0] * h[0] + v[1] * h[1] + v[2] * h[2];
    return *vh > 0.0;
}

void rd_brdf_cos(const rd_material *m, const double v[3], const double l[3], double out[3])
{
    out[0] = out[1] = out[2] = 0.0;
    double nl = l[2], nv = v[2];
    if (!(nl > 0.0) || !(nv > 0.0))
        return;
    double h[3], nh, vh;
    int ok = half_vector(v, l, h, &nh, &vh);
    if (m->kind == SS_RENDER_SHEEN) {
        if (!ok)
            return;
        double s = charlie_d(nh, m->alpha) * charlie_v(nl, nv, m->alpha, m->vis) * nl;
        for (int c = 0; c < 3; c++)
            out[c] = m->sheen[c] * s;
        return;
    }
    if (ok) {
        double a2 = m->alpha * m->alpha;
        double spec = ggx_d(nh, a2) * ggx_v(nl, nv, a2) * nl;
        double fc = pow(1.0 - vh, 5.0);
        for (int c = 0; c < 3; c++)
            out[c] = (m->f0[c] + (m->f90 - m->f0[c]) * fc) * spec;
    }
    for (int c = 0; c < 3; c++)
        out[c] += m->albedo[c] * nl / M_PI;
}

int rd_strategy_count(const rd_material *m)
{
    return m->kind == SS_RENDER_METAL ? 1 : 2;
}

static void reflect(const double v[3], const double h[3], double l[3])
{
    double d = 2.0 * (v[0] * h[0] + v[1] * h[1] + v[2] * h[2]);
    for (int c = 0; c < 3; c++)
        l[c] = d * h[c] - v[c];
}

/* Heitz 2018, listing 1: a visible normal for view v of the GGX surface with roughness a. */
static void ggx_vndf(const double v[3], double a, double u1, double u2, double h[3])
{
    double vh[3] = {a * v[0], a * v[1], v[2]};
    double len = sqrt(vh[0] * vh[0] + vh[1] * vh[1] + vh[2] * vh[2]);
    for (int c = 0; c < 3; c++)
        vh[c] /= len;
    double lensq = vh[0] * vh[0] + vh[1] * vh[1];
    double t1[3] = {1.0, 0.0, 0.0};
    if (lensq > 0.0) {
        double il = 1.0 / sqrt(lensq);
        t1[0] = -vh[1] * il;
        t1[1] = vh[0] * il;
    }
    double t2[3] = {vh[1] * t1[2] - vh[2] * t1[1], vh[2] * t1[0] - vh[0] * t1[2], vh[0] * t1[1] - vh[1] * t1[0]};
    double r = sqrt(u1), phi = 2.0 * M_PI * u2;
    double p1 = r * cos(phi), p2 = r * sin(phi);
    double s = 0.5 * (1.0 + vh[2]);
    p2 = (1.0 - s) * sqrt(fmax(0.0, 1.0 - p1 * p1)) + s * p2;
    double pz = sqrt(fmax(0.0, 1.0 - p1 * p1 - p2 * p2));
    double nh[3];
    for (int c = 0; c < 3; c++)
        nh[c] = p1 * t1[c] + p2 * t2[c] + pz * vh[c];
    h[0] = a * nh[0];
    h[1] = a * nh[1];
    h[2] = fmax(0.0, nh[2]);
    len = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    for (int c = 0; c < 3; c++)
        h[c] /= len;
}

int rd_brdf_sample(const rd_material *m, int s, const double v[3], double u1, double u2, double l[3])
{
    if (s == 1) {
        double r = sqrt(u1), phi = 2.0 * M_PI * u2;
        l[0] = r * cos(phi);
        l[1] = r * sin(phi);
        l[2] = sqrt(fmax(0.0, 1.0 - u1));
        return l[2] > 0.0;
    }
    double h[3];
    if (m->kind == SS_RENDER_SHEEN) {
        double sn = pow(u1, 1.0 / (2.0 + 1.0 / m->alpha)), phi = 2.0 * M_PI * u2;
        double cn = sqrt(fmax(0.0, 1.0 - sn * sn));
        h[0] = sn * cos(phi);
        h[1] = sn * sin(phi);
        h[2] = cn;
    } else {
        ggx_vndf(v, m->alpha, u1, u2, h);
    }
    reflect(v, h, l);
    return l[2] > 0.0;
}

double rd_brdf_pdf(const rd_material *m, int s, const double v[3], const double l[3])
{
    if (!(l[2] > 0.0))
        return 0.0;
    if (s == 1)
        return l[2] / M_PI;
    double h[3], nh, vh;
    if (!half_vector(v, l, h, &nh, &vh))
        return 0.0;
    if (m->kind == SS_RENDER_SHEEN)
        return charlie_d(nh, m->alpha) * nh / (4.0 * vh);
    double a2 = m->alpha * m->alpha;
    return ggx_g1(v[2], a2) * ggx_d(nh, a2) / (4.0 * v[2]);
}
