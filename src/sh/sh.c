/* Real spherical harmonics: basis, cubemap projection, cosine convolution, windowing. */
#include "splitsum/sh.h"

#include <math.h>
#include <string.h>

#define FIB_POINTS 8192

/* Associated Legendre polynomials without the Condon-Shortley phase, divided by sin^m, by the
 * standard recurrences (Press et al., Numerical Recipes 6.7); the sin^m cos / sin (m phi)
 * factors come from (x + i y)^m, so no trigonometry and no division by sin(theta). */
void ss_sh_basis(int bands, const double dir[3], double *y)
{
    if (bands < 1)
        return;
    if (bands > SS_SH_MAX_BANDS)
        bands = SS_SH_MAX_BANDS;
    double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    double x = dir[0] / len, yy = dir[1] / len, z = dir[2] / len;
    double cm = 1.0, sm = 0.0; /* Re, Im of (x + i y)^m */
    double pmm = 1.0;          /* (2m - 1)!! */
    for (int m = 0; m < bands; m++) {
        if (m > 0) {
            double c2 = cm * x - sm * yy, s2 = cm * yy + sm * x;
            cm = c2;
            sm = s2;
            pmm *= 2.0 * m - 1.0;
        }
        double q0 = pmm, q1 = 0.0; /* Q_m^m, then Q_l^m */
        for (int l = m; l < bands; l++) {
            double q;
            if (l == m)
                q = q0;
            else if (l == m + 1)
                q = q1 = z * (2.0 * m + 1.0) * q0;
            else {
                q = ((2.0 * l - 1.0) * z * q1 - (l + m - 1.0) * q0) / (l - m);
                q0 = q1;
                q1 = q;
            }
            /* K_lm = sqrt((2l + 1) / (4 pi) (l - m)! / (l + m)!) */
            double ratio = 1.0;
            for (int k = l - m + 1; k <= l + m; k++)
                ratio /= k;
            double k_lm = sqrt((2.0 * l + 1.0) / (4.0 * M_PI) * ratio);
            if (m == 0)
                y[l * (l + 1)] = k_lm * q;
            else {
                y[l * (l + 1) + m] = M_SQRT2 * k_lm * q * cm;
                y[l * (l + 1) - m] = M_SQRT2 * k_lm * q * sm;
            }
        }
    }
}

typedef struct proj_job {
    const ss_cubemap *cm;
    int level, bands, w;
    double face_sum[6][SS_SH_MAX_COEFFS][3];
} proj_job;

static void project_face(void *ctx, int f)
{
    proj_job *job = ctx;
    int w = job->w, n = job->bands * job->bands;
    double y[SS_SH_MAX_COEFFS];
    memset(job->face_sum[f], 0, sizeof job->face_sum[f]);
    const float *face = ss_cubemap_face(job->cm, job->level, f);
    for (int ty = 0; ty < w; ty++) {
        double row[SS_SH_MAX_COEFFS][3];
        memset(row, 0, sizeof row);
        for (int tx = 0; tx < w; tx++) {
            double d[3];
            ss_face_st_to_dir(f, 2.0 * (tx + 0.5) / w - 1.0, 2.0 * (ty + 0.5) / w - 1.0, d);
            ss_sh_basis(job->bands, d, y);
            double om = ss_texel_solid_angle(tx, ty, w);
            const float *p = face + ((size_t)ty * w + tx) * 4;
            for (int i = 0; i < n; i++) {
                double k = y[i] * om;
                row[i][0] += k * p[0];
                row[i][1] += k * p[1];
                row[i][2] += k * p[2];
            }
        }
        for (int i = 0; i < n; i++)
            for (int c = 0; c < 3; c++)
                job->face_sum[f][i][c] += row[i][c];
    }
}

ss_status ss_sh_project(const ss_cubemap *cm, int level, int bands, int threads, const ss_executor *ex, ss_sh *out,
                        ss_error *err)
{
    memset(out, 0, sizeof *out);
    if (!cm || !cm->data || level < 0 || level >= cm->levels)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "sh: no such cubemap level %d", level);
    if (bands < 1 || bands > SS_SH_MAX_BANDS)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "sh: bands %d out of range [1, %d]", bands, SS_SH_MAX_BANDS);
    proj_job job;
    memset(&job, 0, sizeof job);
    job.cm = cm;
    job.level = level;
    job.bands = bands;
    job.w = ss_level_size(cm->size, level);
    ss_parallel_for(ex, threads, 6, project_face, &job);
    out->bands = bands;
    for (int f = 0; f < 6; f++)
        for (int i = 0; i < bands * bands; i++)
            for (int c = 0; c < 3; c++)
                out->c[i][c] += job.face_sum[f][i][c];
    return SS_OK;
}

double ss_sh_cosine_factor(int l)
{
    if (l == 0)
        return M_PI;
    if (l == 1)
        return 2.0 * M_PI / 3.0;
    if (l % 2)
        return 0.0;
    /* 2 pi (-1)^(l/2 - 1) / ((l + 2)(l - 1)) * l! / (2^l ((l/2)!)^2) */
    double r = 1.0;
    for (int k = 1; k <= l / 2; k++)
        r *= (double)(l / 2 + k) / (4.0 * k); /* l! / ((l/2)!)^2 / 2^l, built without overflow */
    double sign = ((l / 2 - 1) % 2) ? -1.0 : 1.0;
    return 2.0 * M_PI * sign / ((l + 2.0) * (l - 1.0)) * r;
}

void ss_sh_to_irradiance(ss_sh *sh)
{
    for (int l = 0; l < sh->bands; l++) {
        double a = ss_sh_cosine_factor(l);
        for (int m = -l; m <= l; m++)
            for (int c = 0; c < 3; c++)
                sh->c[l * (l + 1) + m][c] *= a;
    }
}

void ss_sh_eval(const ss_sh *sh, const double dir[3], double rgb[3])
{
    double y[SS_SH_MAX_COEFFS];
    ss_sh_basis(sh->bands, dir, y);
    rgb[0] = rgb[1] = rgb[2] = 0.0;
    for (int i = 0; i < sh->bands * sh->bands; i++)
        for (int c = 0; c < 3; c++)
            rgb[c] += sh->c[i][c] * y[i];
}

double ss_sh_window_factor(ss_sh_window kind, int l, double cutoff)
{
    if (kind != SS_SH_WINDOW_HANN && kind != SS_SH_WINDOW_LANCZOS)
        return 1.0;
    if (!(cutoff > 0.0) || l >= cutoff)
        return l == 0 ? 1.0 : 0.0;
    double t = M_PI * l / cutoff;
    if (kind == SS_SH_WINDOW_HANN)
        return 0.5 * (1.0 + cos(t));
    return l == 0 ? 1.0 : sin(t) / t;
}

void ss_sh_apply_window(ss_sh *sh, ss_sh_window kind, double cutoff)
{
    for (int l = 0; l < sh->bands; l++) {
        double w = ss_sh_window_factor(kind, l, cutoff);
        for (int m = -l; m <= l; m++)
            for (int c = 0; c < 3; c++)
                sh->c[l * (l + 1) + m][c] *= w;
    }
}

/* Fibonacci sphere: z uniform in (-1, 1), golden-angle azimuths. */
static void fib_dir(int i, double d[3])
{
    double z = 1.0 - (2.0 * i + 1.0) / FIB_POINTS, s = sqrt(fmax(0.0, 1.0 - z * z));
    double phi = i * M_PI * (3.0 - sqrt(5.0));
    d[0] = s * cos(phi);
    d[1] = s * sin(phi);
    d[2] = z;
}

double ss_sh_min_value(const ss_sh *sh)
{
    double mn = INFINITY;
    for (int i = 0; i < FIB_POINTS; i++) {
        double d[3], v[3];
        fib_dir(i, d);
        ss_sh_eval(sh, d, v);
        for (int c = 0; c < 3; c++)
            mn = fmin(mn, v[c]);
    }
    return mn;
}

static int window_ok(const ss_sh *sh, double cutoff)
{
    ss_sh t = *sh;
    ss_sh_apply_window(&t, SS_SH_WINDOW_HANN, cutoff);
    return ss_sh_min_value(&t) >= 0.0;
}

double ss_sh_auto_window(ss_sh *sh)
{
    if (ss_sh_min_value(sh) >= 0.0)
        return 0.0;
    double lo = 1.0, hi = 64.0 * sh->bands;
    if (window_ok(sh, hi))
        lo = hi;
    else
        for (int it = 0; it < 40; it++) {
            double mid = 0.5 * (lo + hi);
            if (window_ok(sh, mid))
                lo = mid;
            else
                hi = mid;
        }
    ss_sh_apply_window(sh, SS_SH_WINDOW_HANN, lo);
    return lo;
}

static const char *const window_names[] = {"none", "hann", "lanczos", "auto"};

const char *ss_sh_window_name(ss_sh_window v)
{
    return (unsigned)v < 4 ? window_names[v] : "unknown";
}

int ss_parse_sh_window(const char *s)
{
    for (int i = 0; i < 4; i++)
        if (strcmp(window_names[i], s) == 0)
            return i;
    return -1;
}
