/* Per-level error statistics of a cubemap against a reference (NOTES section 4): relative L1,
 * RMSE and max error of luminance, relative L1 per channel, and the energy ratio. Every sum is
 * weighted by the exact texel solid angle, accumulated in doubles in a fixed order. */
#include <math.h>
#include <string.h>

#include "luminance.h"

double ss_level_mean_luminance(const ss_cubemap *cm, int level)
{
    if (!cm || !cm->data || level < 0 || level >= cm->levels)
        return NAN;
    int w = ss_level_size(cm->size, level);
    double sum = 0.0, omega = 0.0;
    for (int y = 0; y < w; y++)
        for (int x = 0; x < w; x++) {
            double o = ss_texel_solid_angle(x, y, w), row = 0.0;
            for (int f = 0; f < 6; f++)
                row += ss_luma(ss_cubemap_texel(cm, level, f, x, y));
            sum += o * row;
            omega += 6.0 * o;
        }
    return sum / omega;
}

/* num / den with the conventions of the header: 0/0 = 0 (both images black), x/0 = Inf. */
static double ratio(double num, double den)
{
    if (den > 0.0)
        return num / den;
    return num > 0.0 ? INFINITY : 0.0;
}

static double energy_of(double mean_k, double mean_0)
{
    return mean_0 > 0.0 ? mean_k / mean_0 : NAN;
}

static ss_status check_pair(const ss_cubemap *out, const ss_cubemap *ref, ss_error *err)
{
    if (!out || !ref || !out->data || !ref->data)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "compare: empty cubemap");
    if (out->size != ref->size)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "compare: face sizes differ (%d vs reference %d)", out->size,
                            ref->size);
    if (out->levels != ref->levels)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "compare: level counts differ (%d vs reference %d)",
                            out->levels, ref->levels);
    return SS_OK;
}

ss_status ss_compare_level(const ss_cubemap *out, const ss_cubemap *ref, int level, ss_level_metrics *m,
                           ss_error *err)
{
    ss_status st = check_pair(out, ref, err);
    if (st != SS_OK)
        return st;
    if (!m || level < 0 || level >= out->levels)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "compare: level %d out of range 0..%d", level, out->levels - 1);
    memset(m, 0, sizeof *m);
    int w = ss_level_size(out->size, level);
    m->level = level;
    m->width = w;

    double num = 0.0, den = 0.0, sq = 0.0, omega = 0.0, sum_out = 0.0, sum_ref = 0.0, maxabs = 0.0;
    double num_c[3] = {0, 0, 0}, den_c[3] = {0, 0, 0};
    for (int y = 0; y < w; y++)
        for (int x = 0; x < w; x++) {
            double o = ss_texel_solid_angle(x, y, w);
            for (int f = 0; f < 6; f++) {
                const float *po = ss_cubemap_texel(out, level, f, x, y);
                const float *pr = ss_cubemap_texel(ref, level, f, x, y);
                double yo = ss_luma(po), yr = ss_luma(pr), d = fabs(yo - yr);
                num += o * d;
                den += o * fabs(yr);
                sq += o * d * d;
                omega += o;
                sum_out += o * yo;
                sum_ref += o * yr;
                if (d > maxabs || d != d)
                    maxabs = d;
                for (int c = 0; c < 3; c++) {
                    num_c[c] += o * fabs((double)po[c] - (double)pr[c]);
                    den_c[c] += o * fabs((double)pr[c]);
                }
            }
        }
    m->rel_l1 = ratio(num, den);
    for (int c = 0; c < 3; c++)
        m->rel_l1_rgb[c] = ratio(num_c[c], den_c[c]);
    m->rmse = sqrt(sq / omega);
    m->max_abs = maxabs;
    m->mean = sum_out / omega;
    m->mean_ref = sum_ref / omega;
    m->energy = energy_of(m->mean, level == 0 ? m->mean : ss_level_mean_luminance(out, 0));
    m->energy_ref = energy_of(m->mean_ref, level == 0 ? m->mean_ref : ss_level_mean_luminance(ref, 0));
    double dark = SS_MAX_REL_FLOOR * fabs(m->mean_ref), maxrel = 0.0;
    for (int y = 0; y < w; y++)
        for (int x = 0; x < w; x++)
            for (int f = 0; f < 6; f++) {
                double yr = ss_luma(ss_cubemap_texel(ref, level, f, x, y));
                double r = fabs(ss_luma(ss_cubemap_texel(out, level, f, x, y)) - yr) / fabs(yr);
                if (fabs(yr) > dark && (r > maxrel || r != r))
                    maxrel = r;
            }
    m->max_rel = maxrel;

    st = ss_seam_score(out, ref, level, &m->seam, err);
    if (st == SS_OK)
        st = ss_edge_continuity(out, level, &m->edge, err);
    if (st == SS_OK)
        st = ss_edge_continuity(ref, level, &m->edge_ref, err);
    return st;
}

ss_status ss_compare_cubemaps(const ss_cubemap *out, const ss_cubemap *ref, ss_level_metrics *m, ss_error *err)
{
    ss_status st = check_pair(out, ref, err);
    if (st != SS_OK)
        return st;
    if (!m)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "compare: no result array");
    for (int k = 0; k < out->levels && st == SS_OK; k++)
        st = ss_compare_level(out, ref, k, &m[k], err);
    return st;
}
