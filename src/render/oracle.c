/* The 1-tap floor ("oracle"): how close any one-fetch lookup can come to a ground truth.
 *
 * A 1-tap lookup reads LD once, in the plane of incidence (the true lobe is symmetric about it),
 * at an angle phi = s theta_R from n towards R (s < 0: the view side) and at some level. Its
 * table depends on (n.v, r); a sphere has one r, so on one sphere the lookup is a function of
 * n.v alone. Here that function is chosen, per sphere and per n.v bin, to minimise the L1 error
 * against the truths of the renders the fit sees (each render's sphere in its rel_l1 units):
 * on those renders no table fitted elsewhere, ours included, can do better (up to the bins'
 * resolution, and up to the truth's noise, which the search can only exploit: if anything the
 * floor is optimistic). Fitted to one render alone it is looser still: the pixels of a bin near
 * n.v = 1 see a small patch of the environment, which any fetch that lands on the right radiance
 * matches. The search is a coarse grid over (s, lod) refined twice around its best points. Each
 * job is one bin of one sphere and writes only its own result: bit-identical for any thread
 * count. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/render_internal.h"

#define OR_S_LO (-1.2) /* the sheen lobe's centroid reaches ~-66 degrees at grazing views */
#define OR_S_HI 1.1

typedef struct or_pixel {
    float n[3], u[3]; /* normal; unit tangent from n towards R in the plane of incidence */
    float theta;      /* angle between n and R */
    float k[3];       /* split-sum factor per channel: f0 A + f90 B (metal), colour S (sheen) */
    double yt;        /* truth luminance */
    size_t px;        /* pixel index (x 4 into the images) */
} or_pixel;

/* One render's metal and sheen pixels, sorted by sphere, then bin. */
typedef struct or_map {
    const ss_render_set *set;
    const ss_render_result *res;
    or_pixel *pix;
    size_t *start;      /* [sphere * bins + bin] .. [+ 1]: that bin's pixels */
    double norm[3 * SS_RENDER_MAX_COLS]; /* 1 / sum of the sphere's truth: errors in rel_l1 units */
    int levels[2];      /* GGX, Charlie */
} or_map;

typedef struct or_job {
    const or_map *map;
    int count, bins;
    unsigned mask;      /* the maps the search sees */
    double bias_weight; /* weight of each map's |signed error| of the bin beside its L1 error */
    double *fit;        /* per (sphere, bin): s, u (lod as a fraction of the chain) */
} or_job;

static void fetch(const or_map *m, int sheen, const or_pixel *p, double s, double u, float out[3])
{
    const ss_cubemap *cm = sheen ? &m->set->charlie : &m->set->ggx;
    double phi = s * p->theta, c = cos(phi), sn = sin(phi);
    float dir[3], ld[4];
    for (int q = 0; q < 3; q++)
        dir[q] = (float)(c * p->n[q] + sn * p->u[q]);
    ss_cubemap_sample_trilinear(cm, (float)(u * (m->levels[sheen] - 1)), dir, ld);
    for (int q = 0; q < 3; q++)
        out[q] = ld[q] * p->k[q];
}

/* The bin's L1 error over the maps the search sees, each in its sphere's rel_l1 units, plus
 * bias_weight times the bin's |signed error| per map (the bias of its mean). */
static double bin_error(const or_job *j, int key, int sheen, double s, double u)
{
    int sphere = key / j->bins;
    double total = 0.0;
    for (int m = 0; m < j->count; m++) {
        if (!(j->mask >> m & 1u))
            continue;
        const or_map *mp = &j->map[m];
        double e = 0.0, signed_e = 0.0;
        for (size_t i = mp->start[key]; i < mp->start[key + 1]; i++) {
            float v[3];
            fetch(mp, sheen, &mp->pix[i], s, u, v);
            double d = ss_luma(v) - mp->pix[i].yt;
            e += fabs(d);
            signed_e += d;
        }
        total += (e + j->bias_weight * fabs(signed_e)) * mp->norm[sphere];
    }
    return total;
}

/* The best point of a (2m + 1)^2 grid of step (hs, hu) around (s, u), within the range. */
static void grid(const or_job *j, int key, int sheen, int m, double hs, double hu, double *s, double *u, double *best)
{
    double s0 = *s, u0 = *u;
    for (int a = -m; a <= m; a++)
        for (int b = -m; b <= m; b++) {
            double sa = s0 + a * hs, ub = u0 + b * hu;
            if (sa < OR_S_LO - 1e-9 || sa > OR_S_HI + 1e-9 || ub < -1e-9 || ub > 1.0 + 1e-9)
                continue;
            double e = bin_error(j, key, sheen, sa, ub);
            if (e < *best) {
                *best = e;
                *s = sa;
                *u = ub;
            }
        }
}

static void oracle_job(void *ctx, int key)
{
    const or_job *j = ctx;
    const ss_render_result *res = j->map[0].res;
    int sphere = key / j->bins, sheen = res->sphere[0][sphere].material == SS_RENDER_SHEEN;
    size_t pixels = 0;
    for (int m = 0; m < j->count; m++)
        if (j->mask >> m & 1u)
            pixels += j->map[m].start[key + 1] - j->map[m].start[key];
    double *out = j->fit + 2 * (size_t)key;
    if (pixels == 0 || res->sphere[0][sphere].material == SS_RENDER_DIELECTRIC) {
        out[0] = out[1] = NAN;
        return;
    }
    /* coarse: s in steps of 0.05 over its range, lod in 32nds of the chain; each of the three
     * best coarse points, and karis's fetch (R at the sphere's own level: the mirror's optimum is
     * too sharp for a coarse grid), refined at 1/4 and 1/16 of those steps; the best kept */
    double cs[4] = {0}, cu[4] = {0}, ce[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
    for (int a = 0; a <= (int)lround((OR_S_HI - OR_S_LO) / 0.05); a++)
        for (int b = 0; b <= 32; b++) {
            double sa = OR_S_LO + 0.05 * a, ub = b / 32.0, e = bin_error(j, key, sheen, sa, ub);
            for (int q = 0; q < 3; q++)
                if (e < ce[q]) {
                    for (int z = 2; z > q; z--) {
                        ce[z] = ce[z - 1];
                        cs[z] = cs[z - 1];
                        cu[z] = cu[z - 1];
                    }
                    ce[q] = e;
                    cs[q] = sa;
                    cu[q] = ub;
                    break;
                }
        }
    const or_map *m0 = &j->map[0];
    int lv = m0->levels[sheen];
    cs[3] = 1.0;
    cu[3] = rd_lod_from_roughness(sheen ? m0->set->charlie_mapping : m0->set->ggx_mapping,
                                  res->sphere[0][sphere].roughness, lv) / (lv > 1 ? lv - 1 : 1);
    ce[3] = bin_error(j, key, sheen, cs[3], cu[3]);
    double s = 0.0, u = 0.0, best = INFINITY;
    for (int q = 0; q < 4; q++) {
        if (!(ce[q] < INFINITY))
            continue;
        double sq = cs[q], uq = cu[q], eq = ce[q];
        grid(j, key, sheen, 4, 0.0125, 0.0078125, &sq, &uq, &eq);
        grid(j, key, sheen, 4, 0.003125, 0.001953125, &sq, &uq, &eq);
        if (eq < best) {
            best = eq;
            s = sq;
            u = uq;
        }
    }
    out[0] = s;
    out[1] = u;
}

static int sphere_of(const ss_render_result *res, int x, int y)
{
    return (y / res->cell) * res->cols + x / res->cell;
}

static void map_free(or_map *m)
{
    free(m->pix);
    free(m->start);
    m->pix = NULL;
    m->start = NULL;
}

/* A counting sort of the render's metal and sheen pixels by (sphere, bin). */
static ss_status map_build(const ss_render_set *set, const ss_render_result *res, int bins, or_map *m, ss_error *err)
{
    memset(m, 0, sizeof *m);
    m->set = set;
    m->res = res;
    m->levels[0] = set->ggx.levels;
    m->levels[1] = set->charlie.levels;
    int w = res->truth.width, h = res->truth.height, nb = res->spheres * bins;
    rd_fgd fgd;
    rd_fgd_init(&set->lut_opt, &fgd);
    m->start = calloc((size_t)nb + 1, sizeof *m->start);
    m->pix = malloc((size_t)w * h * sizeof *m->pix);
    size_t *fill = calloc((size_t)nb, sizeof *fill);
    if (!m->start || !m->pix || !fill) {
        free(fill);
        map_free(m);
        return ss_error_set(err, SS_ERR_NOMEM, "render: out of memory for the oracle");
    }
    double sum[3 * SS_RENDER_MAX_COLS] = {0};
    for (int pass = 0; pass < 2; pass++) {
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                size_t i = (size_t)y * w + x;
                int sp = sphere_of(res, x, y), kind = res->sphere[0][sp].material;
                if (res->truth.data[i * 4 + 3] == 0.0f || kind == SS_RENDER_DIELECTRIC)
                    continue;
                double n[3];
                double r = rd_sphere_normal(res, x, y, n);
                int bin = (int)(n[2] * bins);
                bin = bin < 0 ? 0 : bin >= bins ? bins - 1 : bin;
                int key = sp * bins + bin;
                if (!pass) {
                    m->start[key + 1]++;
                    continue;
                }
                or_pixel *p = &m->pix[m->start[key] + fill[key]++];
                double nv = n[2], rf[3] = {2.0 * nv * n[0], 2.0 * nv * n[1], 2.0 * nv * n[2] - 1.0};
                double cr = 2.0 * nv * nv - 1.0, t[3], len = 0.0; /* cr = n.R */
                for (int q = 0; q < 3; q++) {
                    t[q] = rf[q] - cr * n[q]; /* R's part across n; |t| = sin(theta_R) */
                    len += t[q] * t[q];
                }
                len = sqrt(len);
                for (int q = 0; q < 3; q++) {
                    p->n[q] = (float)n[q];
                    p->u[q] = len > 1e-12 ? (float)(t[q] / len) : 0.0f;
                }
                p->theta = (float)atan2(len, cr);
                double k[3];
                rd_split_factor(set, &fgd, kind, r, nv, k, NULL);
                for (int q = 0; q < 3; q++)
                    p->k[q] = (float)k[q];
                p->yt = ss_luma(res->truth.data + i * 4);
                p->px = i;
                sum[sp] += p->yt;
            }
        if (!pass)
            for (int k = 0; k < nb; k++)
                m->start[k + 1] += m->start[k];
    }
    free(fill);
    for (int k = 0; k < res->spheres; k++)
        m->norm[k] = sum[k] > 0.0 ? 1.0 / sum[k] : 0.0;
    return SS_OK;
}

/* Map m's image and errors with the fetches `fit`. */
static ss_status map_apply(const or_map *m, const double *fit, int bins, ss_render_oracle *out, ss_error *err)
{
    const ss_render_result *res = m->res;
    int w = res->truth.width, h = res->truth.height;
    out->bins = bins;
    ss_status st = ss_image_alloc(&out->split, w, h, 4, err);
    if (st != SS_OK)
        return st;
    memcpy(out->split.data, res->split[0].data, (size_t)w * h * 4 * sizeof(float));
    for (int key = 0; key < res->spheres * bins; key++) {
        int sp = key / bins, bin = key % bins;
        ss_render_oracle_sphere *o = &out->fit[sp];
        o->material = res->sphere[0][sp].material;
        o->roughness = res->sphere[0][sp].roughness;
        int sheen = o->material == SS_RENDER_SHEEN;
        size_t n = m->start[key + 1] - m->start[key];
        o->s[bin] = n ? fit[2 * key] : NAN;
        o->lod[bin] = n ? fit[2 * key + 1] * (m->levels[sheen] - 1) : NAN;
        for (size_t i = m->start[key]; i < m->start[key + 1]; i++) {
            float *d = out->split.data + m->pix[i].px * 4;
            fetch(m, sheen, &m->pix[i], fit[2 * key], fit[2 * key + 1], d);
            d[3] = 1.0f;
        }
    }
    int row_kind[3] = {0, 0, 0};
    for (int r = 0; r < res->rows; r++)
        row_kind[r] = res->sphere[0][r * res->cols].material;
    rd_sphere_errors(res, row_kind, &out->split, out->sphere);
    return SS_OK;
}

ss_status ss_render_oracle_fit(const ss_render_set *const *sets, const ss_render_result *const *res, int count,
                               unsigned fit_mask, int bins, double bias_weight, int threads, const ss_executor *ex,
                               ss_render_oracle *out, ss_error *err)
{
    if (count < 1 || count > 32 || !sets || !res || !out)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "oracle: %d renders (1 .. 32)", count);
    if (bins < 1 || bins > SS_RENDER_ORACLE_MAX_BINS)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "oracle: %d n.v bins outside 1..%d", bins, SS_RENDER_ORACLE_MAX_BINS);
    if ((fit_mask & (count == 32 ? ~0u : (1u << count) - 1u)) == 0)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "oracle: the fit sees none of the renders");
    if (!(bias_weight >= 0.0 && bias_weight < 1e6))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "oracle: bias weight %g outside 0 .. 1e6", bias_weight);
    for (int m = 0; m < count; m++) {
        const ss_render_result *r = res[m];
        if (r->spheres != res[0]->spheres || r->cols != res[0]->cols || r->cell != res[0]->cell ||
            r->rows != res[0]->rows || r->truth.width != res[0]->truth.width)
            return ss_error_set(err, SS_ERR_INVALID_ARG, "oracle: render %d has another layout of spheres", m);
        for (int k = 0; k < r->spheres; k++)
            if (r->sphere[0][k].material != res[0]->sphere[0][k].material)
                return ss_error_set(err, SS_ERR_INVALID_ARG, "oracle: render %d has other materials", m);
        if (!sets[m]->ggx.data || (r->sphere[0][r->spheres - 1].material == SS_RENDER_SHEEN && !sets[m]->charlie.data))
            return ss_error_set(err, SS_ERR_INVALID_ARG, "oracle: render %d has no LD cube for its materials", m);
    }
    memset(out, 0, (size_t)count * sizeof *out);
    or_map map[32];
    int built = 0, nb = res[0]->spheres * bins;
    double *fit = malloc(2 * (size_t)nb * sizeof *fit);
    ss_status st = fit ? SS_OK : ss_error_set(err, SS_ERR_NOMEM, "oracle: out of memory");
    while (st == SS_OK && built < count) /* built: the maps to free, a failed one (freed) not among them */
        if ((st = map_build(sets[built], res[built], bins, &map[built], err)) == SS_OK)
            built++;
    if (st == SS_OK) {
        or_job j = {map, count, bins, fit_mask, bias_weight, fit};
        ss_parallel_for(ex, threads, nb, oracle_job, &j);
        for (int m = 0; st == SS_OK && m < count; m++)
            st = map_apply(&map[m], fit, bins, &out[m], err);
    }
    for (int m = 0; m < built; m++)
        map_free(&map[m]);
    free(fit);
    if (st != SS_OK)
        for (int m = 0; m < count; m++)
            ss_render_oracle_free(&out[m]);
    return st;
}

void ss_render_oracle_free(ss_render_oracle *o)
{
    if (o)
        ss_image_free(&o->split);
}
