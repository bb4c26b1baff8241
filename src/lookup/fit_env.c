/* The fitter's training environments: four families that splitsum generates from a seed
 * (random band-limited log-radiance, an outdoor sky with a horizon and a sun of several sizes,
 * a studio of area lights, an overcast horizon with one large soft light), rasterised into a
 * cube and prefiltered the way a bake does. Deterministic: the same options give the same bits
 * on every machine (the fast filter's portable gather, no thread-count dependence). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "lookup/fit.h"
#include "splitsum/fastfilter.h"
#include "splitsum/prefilter.h"
#include "splitsum/sh.h"

#define LK_SEED 0x5e1f17u
#define DEG (M_PI / 180.0)

void lk_fit_options_default(lk_fit_options *o)
{
    memset(o, 0, sizeof *o);
    o->envs = 24;
    o->rotations = 48;
    o->ggx_size = 256;
    o->charlie_size = 32;
    o->points = 24;
    o->vis = SS_CHARLIE_V_CHARLIE;
}

static double smoothstep(double e0, double e1, double x)
{
    double t = (x - e0) / (e1 - e0);
    t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
    return t * t * (3.0 - 2.0 * t);
}

double lk_env_smooth(const lk_env *e, const double d[3])
{
    double y[LK_SH_BANDS * LK_SH_BANDS], s = 0.0;
    ss_sh_basis(LK_SH_BANDS, d, y);
    for (int k = 1; k < LK_SH_BANDS * LK_SH_BANDS; k++)
        s += e->sh[k] * y[k];
    double hz = e->ground + (e->sky - e->ground) * smoothstep(-e->horizon_width, e->horizon_width, d[1]);
    return e->base * exp(s) * hz;
}

static double gauss(ss_rng *r)
{
    double u1 = ss_rng_uniform(r), u2 = ss_rng_uniform(r);
    return sqrt(-2.0 * log(1.0 - u1)) * cos(2.0 * M_PI * u2);
}

/* A uniform direction, or one above the horizon at elevation el0 .. el1 (degrees). */
static void random_dir(ss_rng *r, double el0, double el1, double d[3])
{
    double z0 = sin(el0 * DEG), z1 = sin(el1 * DEG);
    double y = z0 + (z1 - z0) * ss_rng_uniform(r), phi = 2.0 * M_PI * ss_rng_uniform(r);
    double s = sqrt(fmax(0.0, 1.0 - y * y));
    d[0] = s * cos(phi);
    d[1] = y;
    d[2] = s * sin(phi);
}

static void add_cap(lk_env *e, const double dir[3], double radius_deg, double flux)
{
    lk_cap *c = &e->cap[e->caps++];
    memcpy(c->dir, dir, sizeof c->dir);
    c->cos_radius = cos(radius_deg * DEG);
    c->radiance = flux / (2.0 * M_PI * (1.0 - c->cos_radius));
}

/* The parameters of environment `index`: family index % 4. */
static void env_params(int index, lk_env *e)
{
    ss_rng r;
    ss_rng_seed(&r, LK_SEED, (uint64_t)index, 0);
    memset(e, 0, sizeof *e);
    e->family = index % 4;
    e->base = 1.0;
    e->sky = e->ground = 1.0;
    e->horizon_width = 1.0;
    static const double amp[4] = {1.0, 0.3, 0.5, 0.4};
    double a = amp[e->family] * (0.6 + 0.8 * ss_rng_uniform(&r)), slope = 0.5 + ss_rng_uniform(&r);
    for (int l = 1; l < LK_SH_BANDS; l++)
        for (int m = -l; m <= l; m++)
            e->sh[l * l + l + m] = a * pow(1.0 + l, -slope) * gauss(&r);
    double d[3];
    switch (e->family) {
    case 1: { /* outdoor: sky over a dark ground, a sun of 0.27 .. 3 degrees radius (the real sun: 0.27) */
        static const double sun_radius[3] = {0.27, 1.0, 3.0};
        e->ground = 0.05 + 0.25 * ss_rng_uniform(&r);
        e->horizon_width = sin((0.5 + 4.0 * ss_rng_uniform(&r)) * DEG);
        random_dir(&r, 0.0, 70.0, d);
        /* sun : sky flux from 0.3 to 18, log-uniform: from a hazy sun to a clear noon */
        add_cap(e, d, sun_radius[(index / 4) % 3], 2.0 * M_PI * 0.3 * pow(60.0, ss_rng_uniform(&r)));
        break;
    }
    case 2: { /* studio: a dim room and two or three softboxes of 4 .. 20 degrees */
        e->base = 0.2;
        int n = 2 + (int)(2.0 * ss_rng_uniform(&r));
        for (int k = 0; k < n; k++) {
            random_dir(&r, -90.0, 90.0, d);
            add_cap(e, d, 4.0 + 16.0 * ss_rng_uniform(&r), 4.0 * M_PI * 0.2 * (0.5 + 1.5 * ss_rng_uniform(&r)));
        }
        break;
    }
    case 3: /* overcast: a soft horizon, a ground that may be brighter than the sky, one big light */
        e->ground = 0.3 + 1.2 * ss_rng_uniform(&r);
        e->horizon_width = sin((2.0 + 8.0 * ss_rng_uniform(&r)) * DEG);
        random_dir(&r, 10.0, 80.0, d);
        add_cap(e, d, 10.0 + 20.0 * ss_rng_uniform(&r), 2.0 * M_PI * (0.3 + 1.2 * ss_rng_uniform(&r)));
        break;
    default: /* smooth log-radiance only */
        break;
    }
}

typedef struct raster_job {
    const lk_env *e;
    ss_cubemap *cm;
} raster_job;

static void raster_row(void *ctx, int index)
{
    const raster_job *j = ctx;
    int w = j->cm->size, face = index / w, y = index % w;
    for (int x = 0; x < w; x++) {
        float f[3];
        ss_texel_dir(face, x, y, w, f);
        double d[3] = {f[0], f[1], f[2]};
        float v = (float)lk_env_smooth(j->e, d), *p = ss_cubemap_texel(j->cm, 0, face, x, y);
        p[0] = p[1] = p[2] = v;
    }
}

void lk_cap_points_init(lk_cap_points *p, const double c[3], double cos_radius, long n)
{
    memcpy(p->c, c, sizeof p->c);
    p->cos_radius = cos_radius;
    p->n = n;
    double ax[3] = {fabs(c[0]) < 0.9 ? 1.0 : 0.0, fabs(c[0]) < 0.9 ? 0.0 : 1.0, 0.0};
    p->t1[0] = c[1] * ax[2] - c[2] * ax[1];
    p->t1[1] = c[2] * ax[0] - c[0] * ax[2];
    p->t1[2] = c[0] * ax[1] - c[1] * ax[0];
    double l = sqrt(p->t1[0] * p->t1[0] + p->t1[1] * p->t1[1] + p->t1[2] * p->t1[2]);
    for (int k = 0; k < 3; k++)
        p->t1[k] /= l;
    p->t2[0] = c[1] * p->t1[2] - c[2] * p->t1[1];
    p->t2[1] = c[2] * p->t1[0] - c[0] * p->t1[2];
    p->t2[2] = c[0] * p->t1[1] - c[1] * p->t1[0];
}

void lk_cap_point(const lk_cap_points *p, long i, double d[3])
{
    double z = 1.0 - (1.0 - p->cos_radius) * ((double)i + 0.5) / (double)p->n, s = sqrt(fmax(0.0, 1.0 - z * z));
    double phi = M_PI * (3.0 - sqrt(5.0)) * (double)i;
    for (int k = 0; k < 3; k++)
        d[k] = z * p->c[k] + s * (cos(phi) * p->t1[k] + sin(phi) * p->t2[k]);
}

/* Splats a cap with its equal-solid-angle point set, each point carrying its share of the
 * cap's flux divided by the solid angle of the texel it falls in: the flux is exact at any face
 * size, as the built-in sky's sun (src/io/sky.c). */
static void splat_cap(ss_cubemap *cm, const lk_cap *c)
{
    int w = cm->size;
    double omega = 2.0 * M_PI * (1.0 - c->cos_radius);
    double texel = 4.0 * M_PI / (6.0 * w * w);
    long n = (long)(4.0 * omega / texel);
    if (n < 256)
        n = 256;
    lk_cap_points pts;
    lk_cap_points_init(&pts, c->dir, c->cos_radius, n);
    double share = c->radiance * omega / (double)n;
    for (long i = 0; i < n; i++) {
        double dd[3], u, v;
        lk_cap_point(&pts, i, dd);
        float d[3] = {(float)dd[0], (float)dd[1], (float)dd[2]};
        int face = ss_dir_to_texel(d, w, &u, &v);
        int x = (int)u, y = (int)v;
        x = x < 0 ? 0 : x >= w ? w - 1 : x;
        y = y < 0 ? 0 : y >= w ? w - 1 : y;
        float *p = ss_cubemap_texel(cm, 0, face, x, y);
        float add = (float)(share / ss_texel_solid_angle(x, y, w));
        p[0] += add;
        p[1] += add;
        p[2] += add;
    }
}

/* The environment's L2 radiance, as a bake projects it from its source (low_band.json). */
static ss_status low_band_env(const lk_fit_options *o, const ss_cubemap *raster, lk_env *e, ss_error *err)
{
    ss_sh sh;
    ss_status st = ss_sh_project(raster, 0, 3, o->threads, o->executor, &sh, err);
    if (st == SS_OK)
        ss_low_band_from_sh(&sh, &e->l2);
    return st;
}

static ss_status env_build(const lk_fit_options *o, int index, lk_env *e, ss_fast_filter *fast, ss_error *err)
{
    env_params(index, e);
    ss_cubemap raster = {0}, small = {0};
    ss_status st = ss_cubemap_alloc(&raster, o->ggx_size, 0, err);
    if (st != SS_OK)
        return st;
    raster_job j = {e, &raster};
    ss_parallel_for(o->executor, o->threads, 6 * raster.size, raster_row, &j);
    for (int k = 0; k < e->caps; k++)
        splat_cap(&raster, &e->cap[k]);
    ss_cubemap_build_mips(&raster, 0);
    double mean[3];
    ss_cubemap_mean(&raster, 0, mean);
    e->mean = mean[0];
    ss_status st0 = o->low_band ? low_band_env(o, &raster, e, err) : SS_OK;
    if (st0 != SS_OK) {
        ss_cubemap_free(&raster);
        return st0;
    }
    st = ss_cubemap_alloc(&e->ggx, o->ggx_size, 0, err);
    if (st == SS_OK)
        st = ss_fast_filter_run(fast, &raster, &e->ggx, o->threads, o->executor, err);
    if (st == SS_OK)
        st = ss_cubemap_from_level(&raster, o->charlie_size, &small, err);
    if (st == SS_OK) {
        ss_prefilter_options po;
        ss_prefilter_options_default(&po);
        po.lobe = SS_LOBE_CHARLIE;
        po.size = small.size;
        po.threads = o->threads;
        po.executor = o->executor;
        st = ss_prefilter(&small, &po, &e->charlie, err);
        if (st == SS_OK && o->lambert) { /* as bake makes it, from the same small cube */
            po.lobe = SS_LOBE_LAMBERT;
            st = ss_prefilter(&small, &po, &e->lambert, err);
        }
    }
    ss_cubemap_free(&small);
    ss_cubemap_free(&raster);
    if (st == SS_OK && o->low_band) /* both chains have the linear mapping */
        st = ss_low_band_high_pass(&e->ggx, SS_LOOKUP_GGX, SS_MAPPING_LINEAR, 0, &e->l2, err);
    if (st == SS_OK && o->low_band)
        st = ss_low_band_high_pass(&e->charlie, SS_LOOKUP_CHARLIE, SS_MAPPING_LINEAR, 0, &e->l2, err);
    if (st == SS_OK && o->low_band && e->lambert.data)
        st = ss_low_band_high_pass_lambert(&e->lambert, &e->l2, err);
    return st;
}

/* Shoemake 1992, "Uniform random rotations": a unit quaternion from three uniforms. */
static void random_rotation(ss_rng *r, double m[9])
{
    double u1 = ss_rng_uniform(r), u2 = 2.0 * M_PI * ss_rng_uniform(r), u3 = 2.0 * M_PI * ss_rng_uniform(r);
    double a = sqrt(1.0 - u1), b = sqrt(u1);
    double x = a * sin(u2), y = a * cos(u2), z = b * sin(u3), w = b * cos(u3);
    m[0] = 1 - 2 * (y * y + z * z), m[1] = 2 * (x * y - z * w), m[2] = 2 * (x * z + y * w);
    m[3] = 2 * (x * y + z * w), m[4] = 1 - 2 * (x * x + z * z), m[5] = 2 * (y * z - x * w);
    m[6] = 2 * (x * z - y * w), m[7] = 2 * (y * z + x * w), m[8] = 1 - 2 * (x * x + y * y);
}

ss_status lk_training_build(const lk_fit_options *o, lk_training *tr, ss_error *err)
{
    memset(tr, 0, sizeof *tr);
    tr->opt = *o;
    if (o->envs < 1 || o->rotations < 1 || o->points < 2 || o->ggx_size < 8 || o->charlie_size < 4 ||
        o->charlie_size > o->ggx_size)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "lookup fit: invalid training options");
    tr->env = calloc((size_t)o->envs, sizeof *tr->env);
    tr->rot = calloc((size_t)o->rotations, sizeof *tr->rot);
    if (!tr->env || !tr->rot) {
        lk_training_free(tr);
        return ss_error_set(err, SS_ERR_NOMEM, "lookup fit: out of memory");
    }
    ss_rng r;
    ss_rng_seed(&r, LK_SEED, 0xa11, 1);
    for (int k = 0; k < o->rotations; k++)
        random_rotation(&r, tr->rot[k]);
    ss_fast_filter_desc fd;
    ss_fast_filter_desc_default(&fd, o->ggx_size);
    fd.portable = 1; /* the same bits on every machine: the table must regenerate exactly */
    fd.threads = o->threads;
    fd.executor = o->executor;
    ss_fast_filter *fast = NULL;
    ss_status st = ss_fast_filter_create(&fd, &fast, err);
    for (int k = 0; st == SS_OK && k < o->envs; k++)
        st = env_build(o, k, &tr->env[k], fast, err);
    ss_fast_filter_destroy(fast);
    if (st != SS_OK)
        lk_training_free(tr);
    return st;
}

void lk_training_free(lk_training *tr)
{
    if (!tr)
        return;
    if (tr->env)
        for (int k = 0; k < tr->opt.envs; k++) {
            ss_cubemap_free(&tr->env[k].ggx);
            ss_cubemap_free(&tr->env[k].charlie);
            ss_cubemap_free(&tr->env[k].lambert);
        }
    free(tr->env);
    free(tr->rot);
    memset(tr, 0, sizeof *tr);
}
