/* FGD / DFG tables: the analytic value 1 - ln 2, an independent high-precision quadrature (a
 * different parametrisation: NDF half-vector CDF with graded composite Gauss-Legendre rules),
 * direct hemisphere quadratures for Disney and Charlie, the peers' tables (three.js, cmgen) at
 * their own texel coordinates, layouts, metadata, the .h writer and thread determinism. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/formats.h"
#include "lut/quadrature.h"
#include "splitsum/lut.h"
#include "testutil.h"

static double GX[64], GW[64];

/* Composite Gauss-Legendre over [lo, hi] with pieces graded geometrically towards `hi`
 * (where the azimuth range closes and the integrands have their steepest part). */
typedef double (*fn1)(void *ctx, double x);

static double graded(fn1 f, void *ctx, double lo, double hi, int pieces)
{
    double sum = 0.0, a = lo;
    for (int p = 0; p < pieces; p++) {
        double b = p + 1 == pieces ? hi : hi - (hi - lo) * pow(0.5, p + 1);
        for (int i = 0; i < 64; i++)
            sum += GW[i] * (b - a) * f(ctx, a + (b - a) * GX[i]);
        a = b;
    }
    return sum;
}

typedef struct ref_ctx {
    double mu, sv, a2, ch, sh;
    int which; /* 0: A, 1: B */
} ref_ctx;

/* inner: integrand over phi for fixed theta_h, pdf(h) = D (n.h), integrand 4 V (n.l)(v.h)/(n.h) */
static double ref_phi(void *vctx, double phi)
{
    ref_ctx *c = vctx;
    double vh = c->sv * c->sh * cos(phi) + c->mu * c->ch, nl = 2.0 * vh * c->ch - c->mu;
    if (nl <= 0.0 || vh <= 0.0)
        return 0.0;
    double V = 0.5 / (nl * sqrt(c->mu * c->mu * (1 - c->a2) + c->a2) + c->mu * sqrt(nl * nl * (1 - c->a2) + c->a2));
    double fc = pow(1.0 - vh, 5.0);
    return 4.0 * V * nl * vh / c->ch * (c->which ? fc : 1.0 - fc);
}

/* outer: u = GGX CDF, cos^2(theta_h) = (1 - u) / (1 + (a^2 - 1) u) */
static double ref_u(void *vctx, double u)
{
    ref_ctx *c = vctx;
    double ch2 = (1 - u) / (1 + (c->a2 - 1) * u);
    c->ch = sqrt(ch2);
    c->sh = sqrt(fmax(0.0, 1 - ch2));
    double k = c->sv * c->sh > 0 ? (c->mu / (2 * c->ch) - c->mu * c->ch) / (c->sv * c->sh) : -2.0;
    if (c->sv * c->sh <= 0 && 2 * ch2 - 1 <= 0)
        k = 2.0;
    double pm = k <= -1 ? M_PI : k >= 1 ? 0.0 : acos(k);
    if (pm <= 0)
        return 0.0;
    ref_ctx in = *c;
    return graded(ref_phi, &in, 0.0, pm, 8) / M_PI;
}

static double ref_ggx(double mu, double r, int which)
{
    ref_ctx c = {.mu = mu, .sv = sqrt(1 - mu * mu), .a2 = fmax(pow(r, 4.0), 1e-14), .which = which};
    double tv = acos(mu), c1 = cos(0.25 * M_PI - 0.5 * tv), c2 = cos(0.25 * M_PI + 0.5 * tv);
    double u1 = (1 - c1 * c1) / (1 + c1 * c1 * (c.a2 - 1)), u2 = (1 - c2 * c2) / (1 + c2 * c2 * (c.a2 - 1));
    double lo = 0.0;
    double s = 0.0;
    for (int i = 0; i < 64; i++)
        s += GW[i] * (u1 - lo) * ref_u(&c, lo + (u1 - lo) * GX[i]);
    return s + graded(ref_u, &c, u1, u2, 10);
}

/* Direct quadrature over l = (theta, phi) on the hemisphere, for smooth integrands. */
typedef double (*lfn)(double mu, double r, const double l[3], int vis);

static double charlie_direct(double mu, double r, const double l[3], int vis)
{
    double a = r * r, v[3] = {sqrt(1 - mu * mu), 0, mu};
    double h[3] = {l[0] + v[0], l[1] + v[1], l[2] + v[2]};
    double hl = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    double nh = h[2] / hl, sh2 = fmax(0.0, 1 - nh * nh), nl = l[2];
    double d = (2.0 + 1.0 / a) * pow(sh2, 0.5 / a) / (2 * M_PI);
    double V = vis ? 1.0 / ((1 + ss_charlie_lambda(mu, a) + ss_charlie_lambda(nl, a)) * 4 * nl * mu)
                   : 1.0 / (4 * (nl + mu - nl * mu));
    return d * V * nl;
}

static double disney_direct(double mu, double r, const double l[3], int vis)
{
    (void)vis;
    double v[3] = {sqrt(1 - mu * mu), 0, mu};
    double lv = l[0] * v[0] + l[1] * v[1] + l[2] * v[2];
    double lh2 = 0.5 * (1 + lv), nl = l[2];
    double fd90 = 0.5 * r + 2 * lh2 * r;
    double f = (1 + (fd90 - 1) * pow(1 - nl, 5)) * (1 + (fd90 - 1) * pow(1 - mu, 5)) * (1 + r * (1 / 1.51 - 1));
    return f * nl / M_PI;
}

static double direct(lfn f, double mu, double r, int vis)
{
    double s = 0;
    /* theta in [0, pi/2] in 8 pieces graded towards the horizon (the fitted Lambda has an
     * x^0.2 term there) x 64, phi in [0, pi] in 4 pieces x 64 (doubled) */
    for (int pt = 0; pt < 8; pt++)
        for (int i = 0; i < 64; i++) {
            double t0 = 0.5 * M_PI * (1.0 - pow(0.5, pt)), t1 = pt == 7 ? 0.5 * M_PI : 0.5 * M_PI * (1.0 - pow(0.5, pt + 1));
            double th = t0 + (t1 - t0) * GX[i], wt = GW[i] * (t1 - t0);
            for (int pp = 0; pp < 4; pp++)
                for (int k = 0; k < 64; k++) {
                    double ph = M_PI * (pp + GX[k]) / 4, wp = GW[k] * M_PI / 4;
                    double l[3] = {sin(th) * cos(ph), sin(th) * sin(ph), cos(th)};
                    s += 2 * wt * wp * sin(th) * f(mu, r, l, vis);
                }
        }
    return s;
}

static int read_halves(const char *path, uint16_t *out, size_t n)
{
    FILE *fp = fopen(path, "r");
    if (!fp)
        return 0;
    char line[4096];
    size_t k = 0;
    while (k < n && fgets(line, sizeof line, fp)) {
        if (line[0] == '/')
            continue;
        for (char *p = strstr(line, "0x"); p && k < n; p = strstr(p + 2, "0x"))
            out[k++] = (uint16_t)strtoul(p, NULL, 16);
    }
    fclose(fp);
    return k == n;
}

int main(void)
{
    ss_gauss_legendre01(64, GX, GW);
    double a, b;

    /* 1 - ln 2 at n.v = 1, r = 1 (and the reference reproduces it too) */
    ss_fgd_ggx(1.0, 1.0, &a, &b);
    CHECK_NEAR(a + b, 1.0 - log(2.0), 1e-4);
    CHECK_NEAR(ref_ggx(1.0, 1.0, 0) + ref_ggx(1.0, 1.0, 1), 1.0 - log(2.0), 1e-6);
    printf("A+B(1,1) = %.9f (1 - ln 2 = %.9f)\n", a + b, 1.0 - log(2.0));
    /* r = 0: a perfect mirror, A + B = 1 */
    ss_fgd_ggx(0.5, 0.0, &a, &b);
    CHECK_NEAR(a + b, 1.0, 1e-9);

    /* GGX against the independent quadrature on a grid that includes n.v = 1/(2N), N = 128 */
    const double mus[] = {1.0 / 256, 0.01, 0.03, 0.07, 0.15, 0.3, 0.5, 0.7, 0.9, 1.0};
    const double rs[] = {1.0 / 256, 0.03, 0.08, 0.15, 0.25, 0.4, 0.55, 0.7, 0.85, 1.0};
    double worst = 0;
    for (int i = 0; i < 10; i++)
        for (int j = 0; j < 10; j++) {
            ss_fgd_ggx(mus[i], rs[j], &a, &b);
            double ra = ref_ggx(mus[i], rs[j], 0), rb = ref_ggx(mus[i], rs[j], 1);
            double e = fmax(fabs(a - ra), fabs(b - rb));
            CHECK_MSG(e <= 1e-3, "GGX at n.v %g r %g: A %.6f vs %.6f, B %.6f vs %.6f", mus[i], rs[j], a, ra, b, rb);
            worst = fmax(worst, e);
        }
    printf("GGX vs independent quadrature: max |error| %.2e over 100 points\n", worst);

    /* Disney and Charlie against direct hemisphere quadratures (smooth cases: r >= 0.3 for Charlie) */
    const double mus2[] = {0.02, 0.2, 0.5, 0.9, 1.0};
    const double rs2[] = {0.3, 0.5, 0.75, 1.0};
    double wd = 0, wc = 0, wcc = 0;
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 4; j++) {
            double d = ss_fgd_disney(mus2[i], rs2[j]), dr = direct(disney_direct, mus2[i], rs2[j], 0);
            CHECK_MSG(fabs(d - dr) <= 1e-3, "Disney at %g %g: %.6f vs %.6f", mus2[i], rs2[j], d, dr);
            wd = fmax(wd, fabs(d - dr));
            if (rs2[j] >= 0.5 || mus2[i] >= 0.2) {
                double c = ss_fgd_charlie(mus2[i], rs2[j], SS_CHARLIE_V_ASHIKHMIN);
                double cr = direct(charlie_direct, mus2[i], rs2[j], 0);
                CHECK_MSG(fabs(c - cr) <= 1e-3, "Charlie at %g %g: %.6f vs %.6f", mus2[i], rs2[j], c, cr);
                wc = fmax(wc, fabs(c - cr));
                c = ss_fgd_charlie(mus2[i], rs2[j], SS_CHARLIE_V_CHARLIE);
                cr = direct(charlie_direct, mus2[i], rs2[j], 1);
                CHECK_MSG(fabs(c - cr) <= 1e-3, "Charlie (fitted V) at %g %g: %.6f vs %.6f", mus2[i], rs2[j], c, cr);
                wcc = fmax(wcc, fabs(c - cr));
            }
        }
    printf("Disney vs direct: %.2e; Charlie (Ashikhmin) vs direct: %.2e; Charlie (fitted V): %.2e\n", wd, wc, wcc);
    /* Lambda fit is finite and symmetric-extended: Lambda(1) finite, large at grazing */
    CHECK(isfinite(ss_charlie_lambda(1.0, 0.25)) && ss_charlie_lambda(0.01, 0.25) > ss_charlie_lambda(0.9, 0.25));

    /* the table: texels equal the point integrals, layouts, thread determinism */
    ss_lut_options o;
    ss_lut_options_default(&o);
    o.size = 16;
    o.channels = SS_LUT_GGX | SS_LUT_DISNEY | SS_LUT_CHARLIE;
    o.layout = SS_LUT_KARIS;
    ss_image t1, t2;
    o.threads = 1;
    CHECK(ss_lut_compute(&o, &t1, NULL) == SS_OK);
    o.threads = 3;
    CHECK(ss_lut_compute(&o, &t2, NULL) == SS_OK);
    CHECK(t1.channels == 4 && t2.channels == 4);
    CHECK(t1.data && t2.data && memcmp(t1.data, t2.data, sizeof(float) * 16 * 16 * 4) == 0);
    {
        double mu = ss_lut_texel_nov(&o, 3), r = ss_lut_texel_roughness(&o, 5);
        CHECK_NEAR(mu, 3.5 / 16, 1e-12);
        CHECK_NEAR(r, 5.5 / 16, 1e-12);
        ss_fgd_ggx(mu, r, &a, &b);
        const float *px = t1.data + (5 * 16 + 3) * 4;
        CHECK_NEAR(px[0], a, 1e-6);
        CHECK_NEAR(px[1], b, 1e-6);
        CHECK_NEAR(px[2], ss_fgd_disney(mu, r), 1e-6);
        CHECK_NEAR(px[3], ss_fgd_charlie(mu, r, SS_CHARLIE_V_ASHIKHMIN), 1e-6);
        ss_image m;
        o.layout = SS_LUT_MULTISCATTER;
        o.channels = SS_LUT_GGX;
        CHECK(ss_lut_compute(&o, &m, NULL) == SS_OK && m.channels == 2);
        CHECK_NEAR(m.data[(5 * 16 + 3) * 2], b, 1e-6);
        CHECK_NEAR(m.data[(5 * 16 + 3) * 2 + 1], a + b, 1e-6);
        ss_image_free(&m);
        o.layout = SS_LUT_HDRP;
        o.x_axis = SS_LUT_X_SQRT_NOV;
        CHECK(ss_lut_compute(&o, &m, NULL) == SS_OK && m.channels == 3);
        mu = ss_lut_texel_nov(&o, 3);
        CHECK_NEAR(mu, (3.5 / 16) * (3.5 / 16), 1e-12);
        ss_fgd_ggx(mu, r, &a, &b);
        CHECK_NEAR(m.data[(5 * 16 + 3) * 3], b, 1e-6);
        CHECK_NEAR(m.data[(5 * 16 + 3) * 3 + 1], a + b, 1e-6);
        CHECK_NEAR(m.data[(5 * 16 + 3) * 3 + 2], ss_fgd_disney(mu, r) - 0.5, 1e-6);
        char json[1024];
        CHECK(ss_lut_json(&o, json, sizeof json) > 0);
        CHECK(strstr(json, "\"hdrp\"") && strstr(json, "sqrt(n.v)") && strstr(json, "disney-0.5"));
        CHECK(ss_lut_json(&o, json, 20) == -1);
        /* HDRP's endpoint convention: texel 0 at x = 0, texel N-1 at x = 1 */
        o.endpoints = 1;
        CHECK_NEAR(ss_lut_texel_nov(&o, 0), 0.0, 0.0);
        CHECK_NEAR(ss_lut_texel_nov(&o, 15), 1.0, 1e-15);
        CHECK_NEAR(ss_lut_texel_roughness(&o, 5), 5.0 / 15.0, 1e-15);
        CHECK(ss_lut_json(&o, json, sizeof json) > 0 && strstr(json, "i / (N - 1)"));
        o.endpoints = 0;
        /* the .h writer: the halves read back */
        char hp[512];
        test_tmp_path("test_lut_table.h", hp, sizeof hp);
        CHECK(ss_lut_write_header(hp, &m, &o, "dfg", 0, NULL) == SS_OK);
        uint16_t *hv = malloc(sizeof(uint16_t) * 16 * 16 * 3);
        CHECK(hv && read_halves(hp, hv, 16 * 16 * 3));
        if (hv) {
            int bad = 0;
            for (int k = 0; k < 16 * 16 * 3; k++)
                bad += hv[k] != ss_float_to_half(m.data[k]);
            CHECK(bad == 0);
            free(hv);
        }
        ss_image_free(&m);
        CHECK(ss_parse_lut_channels("ggx,charlie") == (SS_LUT_GGX | SS_LUT_CHARLIE));
        CHECK(ss_parse_lut_channels("ggx,bogus") == 0);
        CHECK(ss_parse_lut_layout("multiscatter") == SS_LUT_MULTISCATTER && ss_parse_lut_layout("x") == -1);
        o.size = 0;
        CHECK(ss_lut_compute(&o, &m, NULL) == SS_ERR_INVALID_ARG);
    }
    ss_image_free(&t1);
    ss_image_free(&t2);

    /* three.js r187: 16x16, rows = n.v (row + 0.5)/16, columns = roughness; documented accuracy
     * max 0.014, <= 0.0027 for n.v >= 0.1, B <= 7e-4, figures rounded to two digits (we measure
     * 0.0142 where our two quadratures agree to 1e-6), so the bounds get 5e-4 / 5e-5 margins. */
    char path[1024];
    if (test_data_path("lut/three-0.187.0_DFGLUTData_16x16.csv", path, sizeof path)) {
        FILE *fp = fopen(path, "r");
        CHECK(fp != NULL);
        char line[512];
        int rows = 0;
        double wa = 0, wa01 = 0, wb = 0;
        while (fp && fgets(line, sizeof line, fp)) {
            int ri, ci;
            double nv, pr, sc, bi;
            if (sscanf(line, "%d,%d,%lf,%lf,%lf,%lf", &ri, &ci, &nv, &pr, &sc, &bi) != 6)
                continue;
            rows++;
            ss_fgd_ggx(nv, pr, &a, &b);
            wa = fmax(wa, fabs(a - sc));
            if (nv >= 0.1)
                wa01 = fmax(wa01, fabs(a - sc));
            wb = fmax(wb, fabs(b - bi));
        }
        if (fp)
            fclose(fp);
        CHECK(rows == 256);
        printf("three.js 16x16: max |A| diff %.4f (n.v >= 0.1: %.4f), max |B| diff %.5f\n", wa, wa01, wb);
        CHECK(wa <= 0.0145 && wa01 <= 0.00275 && wb <= 7.5e-4);
    }

    /* cmgen 1.9.25: GL order (first row = bottom), n.v = (i + 0.5)/128, roughness min(1, (j + 1.5)/128).
     * README: max 0.012, <= 0.008 (A) and <= 7e-4 (B) for n.v >= 0.1. We measure A up to 0.0089 at
     * n.v >= 0.1 (n.v 0.121, r 0.504: ours 0.75041, cmgen 0.75928, the independent quadrature above
     * 0.750409), so the A bound here is 0.009: cmgen's 1024-sample noise, not our error. */
    uint16_t *h = malloc(sizeof(uint16_t) * 128 * 128 * 3);
    CHECK(h != NULL);
    if (h && test_data_path("lut/cmgen-1.9.25_dfg_ggx_128.inc", path, sizeof path)) {
        CHECK(read_halves(path, h, 128 * 128 * 2));
        double w_all = 0, wa01 = 0, wb01 = 0;
        for (int j = 0; j < 128; j += 3)
            for (int i = 0; i < 128; i += 3) {
                double nv = (i + 0.5) / 128, pr = fmin(1.0, (j + 1.5) / 128);
                ss_fgd_ggx(nv, pr, &a, &b);
                double ea = fabs(a - ss_half_to_float(h[(j * 128 + i) * 2]));
                double eb = fabs(b - ss_half_to_float(h[(j * 128 + i) * 2 + 1]));
                w_all = fmax(w_all, fmax(ea, eb));
                if (nv >= 0.1) {
                    wa01 = fmax(wa01, ea);
                    wb01 = fmax(wb01, eb);
                }
            }
        printf("cmgen ggx 128: max diff %.4f; n.v >= 0.1: A %.4f, B %.5f\n", w_all, wa01, wb01);
        CHECK(w_all <= 0.0125 && wa01 <= 0.009 && wb01 <= 7.5e-4);
    }
    if (h && test_data_path("lut/cmgen-1.9.25_dfg_multiscatter_cloth_128.inc", path, sizeof path)) {
        CHECK(read_halves(path, h, 128 * 128 * 3));
        /* Low rows are held to looser bounds: rows 0-2 (r <= 3.5/128) to 5 %, rows 3-15 to 1 %.
         * There cmgen differs by up to 3 % (j = 0, n.v 3.5/128: cmgen 1.2471, ours 1.2091, a
         * brute-force 6000 x 12000 midpoint sum over l 1.2091) and 0.7 % (j = 3, n.v 7.5/128:
         * cmgen 1.0273, ours and brute force 1.0201): S is steep there and cmgen's 1024 samples
         * do not resolve the lobe. docs/lut.md has the numbers. */
        double wlow = 0, wmid = 0, wrel = 0, wms = 0, wms01 = 0;
        for (int j = 0; j < 128; j = j < 3 ? j + 1 : j + 3)
            for (int i = 0; i < 128; i += (j < 3 ? 1 : 3)) {
                double nv = (i + 0.5) / 128, pr = fmin(1.0, (j + 1.5) / 128);
                double s = ss_fgd_charlie(nv, pr, SS_CHARLIE_V_ASHIKHMIN);
                /* its R = B, G = A + B channels: A + B carries both channels' grazing errors (worst
                 * at n.v 1/256, r 0.22: A 0.0121 + B 0.0019 = 0.0139; n.v >= 0.1: 0.0093) */
                ss_fgd_ggx(nv, pr, &a, &b);
                double ems = fmax(fabs(b - ss_half_to_float(h[(j * 128 + i) * 3])),
                                  fabs(a + b - ss_half_to_float(h[(j * 128 + i) * 3 + 1])));
                wms = fmax(wms, ems);
                if (nv >= 0.1)
                    wms01 = fmax(wms01, ems);
                double theirs = ss_half_to_float(h[(j * 128 + i) * 3 + 2]);
                /* relative to max(1, S): half floats hold S up to ~18 at 5e-4 relative */
                double e = fabs(s - theirs) / fmax(1.0, fabs(theirs));
                if (j < 3)
                    wlow = fmax(wlow, e);
                else if (j < 16)
                    wmid = fmax(wmid, e);
                else
                    wrel = fmax(wrel, e);
            }
        printf("cmgen cloth 128: max |S| diff / max(1, S): rows >= 16 %.5f, rows 3-15 %.4f, rows 0-2 %.4f\n",
               wrel, wmid, wlow);
        CHECK(wrel <= 1e-3 && wmid <= 0.01 && wlow <= 0.05);
        printf("cmgen multiscatter 128: max |B|, |A+B| diff %.4f (n.v >= 0.1: %.4f)\n", wms, wms01);
        CHECK(wms <= 0.0145 && wms01 <= 0.0095);
    }
    free(h);
    return test_finish("test_lut");
}
