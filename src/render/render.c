/* The sphere grid: each pixel row is one job that writes only its own pixels of both images,
 * and the per-sphere errors are summed afterwards in pixel order, so the result is
 * bit-identical for any thread count. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/render_internal.h"

#define RD_SPHERE_RADIUS 0.9 /* of the half cell */

void ss_render_options_default(ss_render_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->size = 288;
    opt->cols = 6;
    opt->materials = SS_RENDER_METAL | SS_RENDER_DIELECTRIC | SS_RENDER_SHEEN;
    opt->samples = 256;
    opt->seed = 1;
}

const char *ss_render_material_name(int material)
{
    switch (material) {
    case SS_RENDER_METAL: return "metal";
    case SS_RENDER_DIELECTRIC: return "dielectric";
    case SS_RENDER_SHEEN: return "sheen";
    }
    return "unknown";
}

typedef struct render_job {
    const ss_render_set *set;
    const ss_render_options *opt;
    ss_render_result *res;
    const rd_env *env;
    int row_kind[3];
    int width, height;
    rd_fgd fgd;
    /* the low-band correction (opt->low_band): the moment table, the source's L2 radiance, the
     * high-pass GGX and Charlie cubes and the high-pass Lambert cube (the fitted lookup's blend;
     * none when the set has no Lambert cube) */
    float *moments;
    ss_low_band l2;
    ss_render_set high_pass;
    ss_cubemap lambert_high;
} render_job;

void rd_fgd_init(const ss_lut_options *o, rd_fgd *fgd)
{
    fgd->a = rd_lut_channel(o, "A");
    fgd->b = rd_lut_channel(o, "B");
    fgd->charlie = rd_lut_channel(o, "charlie");
}

void rd_split_factor(const ss_render_set *s, const rd_fgd *fgd, int kind, double r, double nv, double k[3],
                     float schlick[3])
{
    rd_material m;
    rd_material_init(&m, kind, r, s->lut_opt.charlie_visibility);
    double nvc = nv < 1e-4 ? 1e-4 : nv > 1.0 ? 1.0 : nv;
    float t[4];
    rd_lut_sample(&s->lut, &s->lut_opt, nvc, r, t);
    if (kind == SS_RENDER_SHEEN) {
        for (int c = 0; c < 3; c++)
            k[c] = m.sheen[c] * t[fgd->charlie];
        return;
    }
    double a, b;
    if (s->lut_opt.layout == SS_LUT_KARIS) {
        a = t[fgd->a];
        b = t[fgd->b];
    } else { /* multiscatter and hdrp: R = B, G = A + B */
        b = t[0];
        a = t[1] - t[0];
    }
    for (int c = 0; c < 3; c++) {
        k[c] = m.f0[c] * a + m.f90 * b;
        if (schlick)
            schlick[c] = k[c] > 0.0 ? (float)((m.f90 - m.f0[c]) * b / k[c]) : 0.0f;
    }
}

/* The weighted sum of a lookup's trilinear LD fetches, each from the cube it names. */
static void ld_fetch(const ss_render_set *s, const ss_lookup_tap *tap, int taps, float out[4])
{
    out[0] = out[1] = out[2] = out[3] = 0.0f;
    for (int k = 0; k < taps; k++) {
        float ld[4];
        const ss_cubemap *cm = tap[k].cube == SS_LOOKUP_CHARLIE ? &s->charlie : &s->ggx;
        ss_mapping mapping = tap[k].cube == SS_LOOKUP_CHARLIE ? s->charlie_mapping : s->ggx_mapping;
        ss_cubemap_sample_trilinear(cm, (float)rd_lod_from_roughness(mapping, tap[k].r_lod, cm->levels), tap[k].dir, ld);
        for (int c = 0; c < 4; c++)
            out[c] += tap[k].weight * ld[c];
    }
}

/* The low-band correction (splitsum/lookup.h): the taps read the high-pass cubes (the fitted
 * lookup's blended with the high-pass Lambert cube at n), then a and the true lobe's L2 term are
 * added, and the sum is clamped at 0 as a shader would. */
static void low_band(const render_job *j, ss_lookup lookup, int kind, double r, const float n[3], const float v[3],
                     const float schlick[3], const ss_lookup_tap *tap, int taps, float ld[4])
{
    float d[3];
    ss_lookup_lobe lobe = kind == SS_RENDER_SHEEN ? SS_LOOKUP_CHARLIE : SS_LOOKUP_GGX;
    ld_fetch(&j->high_pass, tap, taps, ld);
    float beta = lookup == SS_LOOKUP_FITTED && j->lambert_high.data
                     ? ss_lookup_lambert_weight(lobe, j->opt->taps, n[0] * v[0] + n[1] * v[1] + n[2] * v[2], (float)r)
                     : 0.0f;
    if (beta > 0.0f) {
        float h[4];
        ss_cubemap_sample_bilinear(&j->lambert_high, 0, n, h);
        for (int c = 0; c < 3; c++)
            ld[c] += beta * (h[c] - ld[c]);
    }
    ss_lookup_low_band(j->moments, &j->l2, lobe, n, v, (float)r, schlick, d);
    for (int c = 0; c < 3; c++) {
        float o = ld[c] + j->l2.a[c] + d[c];
        ld[c] = o > 0.0f ? o : 0.0f;
    }
}

/* The real-time shader: every lookup as a GPU would make it (render.h, docs/shading.md). */
static void shade_split(const render_job *j, ss_lookup lookup, int kind, double r, const double n[3], float out[3])
{
    const ss_render_set *s = j->set;
    const float nf[3] = {(float)n[0], (float)n[1], (float)n[2]}, v[3] = {0.0f, 0.0f, 1.0f};
    float ld[4];
    double k[3];
    float schlick[3] = {0.0f, 0.0f, 0.0f}; /* the low-band correction's weight of the Schlick part */
    rd_split_factor(s, &j->fgd, kind, r, n[2], k, schlick);
    ss_lookup_tap tap[SS_LOOKUP_MAX_TAPS];
    int taps = j->opt->taps > 1 ? j->opt->taps : 1;
    int lobe = kind == SS_RENDER_SHEEN ? SS_LOOKUP_CHARLIE : SS_LOOKUP_GGX;
    int nt = (j->moments ? ss_lookup_eval_low_band : ss_lookup_eval)(lookup, (ss_lookup_lobe)lobe, taps, nf, v, (float)r, tap);
    if (kind == SS_RENDER_SHEEN && j->opt->sheen_at_normal && lookup != SS_LOOKUP_FITTED)
        memcpy(tap[0].dir, nf, sizeof tap[0].dir);
    if (j->moments)
        low_band(j, lookup, kind, r, nf, v, schlick, tap, nt, ld);
    else
        ld_fetch(s, tap, nt, ld);
    double rgb[3];
    for (int c = 0; c < 3; c++)
        rgb[c] = ld[c] * k[c];
    if (kind == SS_RENDER_DIELECTRIC) {
        rd_material m;
        rd_material_init(&m, kind, r, s->lut_opt.charlie_visibility);
        double e[3];
        if (j->opt->diffuse == SS_RENDER_DIFFUSE_CUBE) {
            float irr[4];
            ss_cubemap_sample_bilinear(&s->lambert, 0, nf, irr);
            for (int c = 0; c < 3; c++)
                e[c] = M_PI * irr[c];
        } else {
            ss_sh_eval(&s->sh, n, e);
        }
        for (int c = 0; c < 3; c++)
            rgb[c] += m.albedo[c] * (e[c] > 0.0 ? e[c] : 0.0) / M_PI;
    }
    for (int c = 0; c < 3; c++)
        out[c] = (float)rgb[c];
}

/* Duff et al. 2017 orthonormal basis around n. */
static void onb(const double n[3], double t[3], double b[3])
{
    double sign = copysign(1.0, n[2]), a = -1.0 / (sign + n[2]), bb = n[0] * n[1] * a;
    t[0] = 1.0 + sign * n[0] * n[0] * a;
    t[1] = sign * bb;
    t[2] = -sign * n[0];
    b[0] = bb;
    b[1] = sign + n[1] * n[1] * a;
    b[2] = -n[1];
}

static void radiance(const ss_cubemap *cm, const double d[3], double out[3])
{
    float f[3] = {(float)d[0], (float)d[1], (float)d[2]}, p[4];
    ss_cubemap_sample_bilinear(cm, 0, f, p);
    for (int c = 0; c < 3; c++)
        out[c] = p[c];
}

/* Ground truth by MIS (balance heuristic over every strategy with its sample count), as two
 * independent halves whose mean is the estimate; half their difference in luminance goes to
 * *noise: its mean over a sphere is the mean absolute deviation of the estimate. */
static void shade_truth(const render_job *j, int kind, double r, const double n[3], uint64_t pixel, float out[3],
                        float *noise)
{
    const ss_render_set *s = j->set;
    rd_material m;
    rd_material_init(&m, kind, r, s->lut_opt.charlie_visibility);
    double t[3], b[3];
    onb(n, t, b);
    double v[3] = {t[2], b[2], n[2]}; /* the world view vector +Z in the local frame */
    int nstrat = rd_strategy_count(&m);
    double half[2][3] = {{0, 0, 0}, {0, 0, 0}};
    for (int hh = 0; hh < 2; hh++) {
        int ns = hh == 0 ? (j->opt->samples + 1) / 2 : j->opt->samples / 2;
        if (ns == 0)
            continue;
        int count[2] = {nstrat == 2 ? (ns + 1) / 2 : ns, nstrat == 2 ? ns / 2 : 0};
        ss_rng rng;
        ss_rng_seed(&rng, j->opt->seed, pixel, (uint64_t)(2 * kind + hh));
        double *sum = half[hh];
        for (int i = 0; i < 2 * ns; i++) {
            double u1 = ss_rng_uniform(&rng), u2 = ss_rng_uniform(&rng), u3 = ss_rng_uniform(&rng);
            double l[3], w[3], pe;
            if (i < ns) { /* BRDF strategies, in turn */
                int st = nstrat == 2 ? (i & 1) : 0;
                if (!rd_brdf_sample(&m, st, v, u1, u2, l))
                    continue;
                for (int c = 0; c < 3; c++)
                    w[c] = l[0] * t[c] + l[1] * b[c] + l[2] * n[c];
                pe = rd_env_pdf(j->env, w);
            } else {
                rd_env_sample(j->env, u1, u2, u3, w, &pe);
                l[0] = w[0] * t[0] + w[1] * t[1] + w[2] * t[2];
                l[1] = w[0] * b[0] + w[1] * b[1] + w[2] * b[2];
                l[2] = w[0] * n[0] + w[1] * n[1] + w[2] * n[2];
                if (!(l[2] > 0.0))
                    continue;
            }
            double den = ns * pe;
            for (int k = 0; k < nstrat; k++)
                den += count[k] * rd_brdf_pdf(&m, k, v, l);
            if (!(den > 0.0))
                continue;
            double f[3], li[3];
            rd_brdf_cos(&m, v, l, f);
            radiance(&s->source, w, li);
            for (int c = 0; c < 3; c++)
                sum[c] += f[c] * li[c] / den;
        }
    }
    if (j->opt->samples == 1) { /* one half only */
        for (int c = 0; c < 3; c++)
            out[c] = (float)half[0][c];
        *noise = 0.0f;
        return;
    }
    for (int c = 0; c < 3; c++)
        out[c] = (float)(0.5 * (half[0][c] + half[1][c]));
    double y0 = 0.2126 * half[0][0] + 0.7152 * half[0][1] + 0.0722 * half[0][2];
    double y1 = 0.2126 * half[1][0] + 0.7152 * half[1][1] + 0.0722 * half[1][2];
    *noise = (float)(0.5 * fabs(y0 - y1));
}

double rd_sphere_normal(const ss_render_result *res, int x, int y, double n[3])
{
    int cell = res->cell;
    double cx = ((x % cell) + 0.5) / cell * 2.0 - 1.0, cy = ((y % cell) + 0.5) / cell * 2.0 - 1.0;
    double sx = cx / RD_SPHERE_RADIUS, sy = cy / RD_SPHERE_RADIUS, q = sx * sx + sy * sy;
    n[0] = sx;
    n[1] = -sy;
    n[2] = q < 1.0 ? sqrt(1.0 - q) : 0.0;
    return (double)(x / cell) / (res->cols - 1);
}

static void render_row(void *ctx, int y)
{
    const render_job *j = ctx;
    const ss_render_result *res = j->res;
    int row = y / res->cell;
    for (int x = 0; x < j->width; x++) {
        double n[3];
        double r = rd_sphere_normal(res, x, y, n);
        size_t px = ((size_t)y * j->width + x) * 4;
        float *pt = res->truth.data + px;
        if (n[2] == 0.0) { /* background: a 90-degree pinhole over the panel */
            double d[3] = {(2.0 * (x + 0.5) / j->width - 1.0), -(2.0 * (y + 0.5) / j->height - 1.0) * j->height / j->width, -1.0};
            double li[3];
            radiance(&j->set->source, d, li);
            for (int c = 0; c < 3; c++)
                pt[c] = (float)li[c];
            pt[3] = 0.0f;
            for (int k = 0; k < res->lookups; k++)
                memcpy(res->split[k].data + px, pt, 4 * sizeof *pt);
            continue;
        }
        int kind = j->row_kind[row];
        for (int k = 0; k < res->lookups; k++) {
            float *ps = res->split[k].data + px;
            shade_split(j, res->lookup[k], kind, r, n, ps);
            ps[3] = 1.0f;
        }
        shade_truth(j, kind, r, n, (uint64_t)y * (uint64_t)j->width + (uint64_t)x, pt,
                    res->noise.data + (size_t)y * j->width + x);
        pt[3] = 1.0f;
    }
}

void rd_sphere_errors(const ss_render_result *res, const int row_kind[3], const ss_image *split, ss_render_sphere *out)
{
    enum { N = 3 * SS_RENDER_MAX_COLS };
    double sum_abs[N] = {0}, sum_s[N] = {0}, sum_t[N] = {0}, sum_n[N] = {0};
    long long pixels[N] = {0};
    int w = res->truth.width, h = res->truth.height;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = ((size_t)y * w + x) * 4;
            if (res->truth.data[i + 3] == 0.0f)
                continue;
            int k = (y / res->cell) * res->cols + x / res->cell;
            double ys = ss_luma(split->data + i), yt = ss_luma(res->truth.data + i);
            sum_abs[k] += fabs(ys - yt);
            sum_s[k] += ys;
            sum_t[k] += yt;
            sum_n[k] += res->noise.data[(size_t)y * w + x];
            pixels[k]++;
        }
    for (int k = 0; k < res->spheres; k++) {
        ss_render_sphere *sp = &out[k];
        sp->material = row_kind[k / res->cols];
        sp->roughness = (double)(k % res->cols) / (res->cols - 1);
        sp->pixels = pixels[k];
        sp->rel_l1 = sum_t[k] > 0.0 ? sum_abs[k] / sum_t[k] : 0.0;
        sp->rel_mean = sum_t[k] > 0.0 ? (sum_s[k] - sum_t[k]) / sum_t[k] : 0.0;
        sp->truth_noise = sum_t[k] > 0.0 ? sum_n[k] / sum_t[k] : 0.0;
    }
}

/* The moment table, the L2 radiance of the source (its raw SH bands 0..2, what a bake writes to
 * low_band.json) and the high-pass copies of the cubes (of the karis weight, the bake's default;
 * what a bake writes as ggx_high.ktx2, charlie_high.ktx2 and lambert_high.ktx2). */
static ss_status low_band_init(const ss_render_set *set, const ss_render_options *opt, render_job *j, ss_error *err)
{
    ss_sh sh;
    ss_status st = ss_sh_project(&set->source, 0, 3, opt->threads, opt->executor, &sh, err);
    if (st != SS_OK)
        return st;
    ss_low_band_from_sh(&sh, &j->l2);
    j->moments = malloc((size_t)4 * SS_LOOKUP_MOMENT_COLS * SS_LOOKUP_MOMENT_ROWS * 4 * sizeof(float));
    if (!j->moments)
        return ss_error_set(err, SS_ERR_NOMEM, "render: out of memory for the moment table");
    st = ss_lookup_moments_compute(set->lut_opt.charlie_visibility, opt->threads, opt->executor, j->moments, err);
    j->high_pass = *set;
    memset(&j->high_pass.ggx, 0, sizeof j->high_pass.ggx);
    memset(&j->high_pass.charlie, 0, sizeof j->high_pass.charlie);
    if (st == SS_OK)
        st = ss_cubemap_copy(&j->high_pass.ggx, &set->ggx, err);
    if (st == SS_OK)
        st = ss_low_band_high_pass(&j->high_pass.ggx, SS_LOOKUP_GGX, set->ggx_mapping, 0, &j->l2, err);
    if (st == SS_OK && set->lambert.data)
        st = ss_cubemap_copy(&j->lambert_high, &set->lambert, err);
    if (st == SS_OK && set->lambert.data)
        st = ss_low_band_high_pass_lambert(&j->lambert_high, &j->l2, err);
    if (st == SS_OK && set->charlie.data)
        st = ss_cubemap_copy(&j->high_pass.charlie, &set->charlie, err);
    if (st == SS_OK && set->charlie.data)
        st = ss_low_band_high_pass(&j->high_pass.charlie, SS_LOOKUP_CHARLIE, set->charlie_mapping, 0, &j->l2, err);
    return st;
}

static void low_band_free(render_job *j)
{
    free(j->moments);
    j->moments = NULL;
    ss_cubemap_free(&j->high_pass.ggx);
    ss_cubemap_free(&j->high_pass.charlie);
    ss_cubemap_free(&j->lambert_high);
}

ss_status ss_render(const ss_render_set *set, const ss_render_options *opt, ss_render_result *res, ss_error *err)
{
    memset(res, 0, sizeof *res);
    if (!set || !opt)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: missing set or options");
    if (opt->cols < 2 || opt->cols > SS_RENDER_MAX_COLS)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: %d columns outside 2..%d", opt->cols, SS_RENDER_MAX_COLS);
    if (opt->size < 8 * opt->cols || opt->size > 4096)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: panel width %d outside %d..4096", opt->size, 8 * opt->cols);
    if (opt->samples < 1 || opt->samples > 1 << 20)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: %d samples outside 1..%d", opt->samples, 1 << 20);
    if (!set->source.data || !set->ggx.data || !set->lut.data || set->lut.width < 2 || set->lut.height < 2)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: incomplete split-sum set");
    render_job j = {.set = set, .opt = opt, .res = res};
    int rows = 0;
    for (int k = 0; k < 3; k++) {
        int kind = 1 << k;
        if (!(opt->materials & (unsigned)kind))
            continue;
        if (kind == SS_RENDER_SHEEN && (!set->charlie.data || rd_lut_channel(&set->lut_opt, "charlie") < 0))
            return ss_error_set(err, SS_ERR_INVALID_ARG, "render: sheen needs a Charlie cube and a Charlie table channel");
        j.row_kind[rows++] = kind;
    }
    if (rows == 0)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: no materials selected");
    if (opt->diffuse == SS_RENDER_DIFFUSE_CUBE && (opt->materials & SS_RENDER_DIELECTRIC) && !set->lambert.data)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: Lambert diffuse needs a Lambert irradiance cube");
    if (opt->taps != 0 && !ss_lookup_taps_valid(opt->taps))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: %d taps (the fitted lookup has 1, 2 or 4)", opt->taps);
    if (opt->lookups < 0 || opt->lookups > SS_RENDER_MAX_LOOKUPS)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: %d lookups outside 0..%d", opt->lookups, SS_RENDER_MAX_LOOKUPS);
    res->lookups = opt->lookups > 0 ? opt->lookups : 1;
    res->lookup[0] = opt->dominant_direction ? SS_LOOKUP_FILAMENT : SS_LOOKUP_KARIS;
    for (int k = 0; k < opt->lookups; k++) {
        if ((unsigned)opt->lookup[k] >= SS_LOOKUP_COUNT)
            return ss_error_set(err, SS_ERR_INVALID_ARG, "render: unknown lookup %d", (int)opt->lookup[k]);
        for (int q = 0; q < k; q++)
            if (opt->lookup[q] == opt->lookup[k])
                return ss_error_set(err, SS_ERR_INVALID_ARG, "render: lookup %s named twice", ss_lookup_name(opt->lookup[k]));
        res->lookup[k] = opt->lookup[k];
    }
    rd_fgd_init(&set->lut_opt, &j.fgd);
    if (set->lut_opt.layout == SS_LUT_KARIS ? (j.fgd.a < 0 || j.fgd.b < 0)
                                            : rd_lut_channel(&set->lut_opt, "A+B") != 1 || j.fgd.b != 0)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: the FGD table has no GGX channels");
    if (set->lut.channels < ss_lut_channel_count(&set->lut_opt))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: the FGD table has %d channels, its metadata %d",
                            set->lut.channels, ss_lut_channel_count(&set->lut_opt));

    res->rows = rows;
    res->cols = opt->cols;
    res->cell = opt->size / opt->cols;
    j.width = res->cell * res->cols;
    j.height = res->cell * rows;
    ss_status st = ss_image_alloc(&res->truth, j.width, j.height, 4, err);
    for (int k = 0; st == SS_OK && k < res->lookups; k++)
        st = ss_image_alloc(&res->split[k], j.width, j.height, 4, err);
    if (st == SS_OK)
        st = ss_image_alloc(&res->noise, j.width, j.height, 1, err);
    rd_env env = {0};
    if (st == SS_OK)
        st = rd_env_build(&set->source, &env, err);
    if (st != SS_OK) {
        ss_render_result_free(res);
        return st;
    }
    j.env = &env;
    if (opt->low_band) {
        st = low_band_init(set, opt, &j, err);
        if (st != SS_OK) {
            low_band_free(&j);
            rd_env_free(&env);
            ss_render_result_free(res);
            return st;
        }
    }
    ss_parallel_for(opt->executor, opt->threads, j.height, render_row, &j);
    rd_env_free(&env);
    low_band_free(&j);

    res->spheres = rows * res->cols;
    for (int l = 0; l < res->lookups; l++)
        rd_sphere_errors(res, j.row_kind, &res->split[l], res->sphere[l]);
    if (opt->oracle_bins > 0) {
        const ss_render_result *one = res;
        st = ss_render_oracle_fit(&set, &one, 1, 1u, opt->oracle_bins, 0.0, opt->threads, opt->executor, &res->oracle, err);
        if (st != SS_OK) {
            ss_render_result_free(res);
            return st;
        }
    }
    return SS_OK;
}

void ss_render_result_free(ss_render_result *res)
{
    if (!res)
        return;
    for (int k = 0; k < SS_RENDER_MAX_LOOKUPS; k++)
        ss_image_free(&res->split[k]);
    ss_image_free(&res->truth);
    ss_image_free(&res->noise);
    ss_render_oracle_free(&res->oracle);
}
