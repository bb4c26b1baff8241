/* The FGD / DFG table: layouts, axes, metadata, and the row-parallel evaluation. */
#include "splitsum/lut.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fgd_internal.h"

#define LUT_MAX_SIZE 4096

void ss_lut_options_default(ss_lut_options *o)
{
    memset(o, 0, sizeof *o);
    o->size = 128;
    o->layout = SS_LUT_MULTISCATTER;
    o->x_axis = SS_LUT_X_NOV;
    o->channels = SS_LUT_GGX;
    o->charlie_visibility = SS_CHARLIE_V_ASHIKHMIN;
}

/* What each stored channel holds. */
typedef enum lut_chan { CH_A, CH_B, CH_AB, CH_DISNEY, CH_DISNEY_M05, CH_CHARLIE } lut_chan;

static int lut_plan(const ss_lut_options *o, lut_chan plan[4])
{
    int n = 0;
    unsigned ch = o->channels;
    if (ch & ~(unsigned)(SS_LUT_GGX | SS_LUT_DISNEY | SS_LUT_CHARLIE))
        return 0;
    switch (o->layout) {
    case SS_LUT_KARIS:
        if (ch & SS_LUT_GGX) {
            plan[n++] = CH_A;
            plan[n++] = CH_B;
        }
        if (ch & SS_LUT_DISNEY)
            plan[n++] = CH_DISNEY;
        break;
    case SS_LUT_MULTISCATTER:
        if (ch & SS_LUT_GGX) {
            plan[n++] = CH_B;
            plan[n++] = CH_AB;
        }
        if (ch & SS_LUT_DISNEY)
            plan[n++] = CH_DISNEY;
        break;
    case SS_LUT_HDRP:
        /* HDRP's layout always holds GGX and the remapped Disney term */
        plan[n++] = CH_B;
        plan[n++] = CH_AB;
        plan[n++] = CH_DISNEY_M05;
        break;
    default:
        return 0;
    }
    if (ch & SS_LUT_CHARLIE)
        plan[n++] = CH_CHARLIE;
    return n;
}

int ss_lut_channel_count(const ss_lut_options *o)
{
    lut_chan plan[4];
    return lut_plan(o, plan);
}

const char *ss_lut_channel_name(const ss_lut_options *o, int k)
{
    static const char *const names[] = {"A", "B", "A+B", "disney", "disney-0.5", "charlie"};
    lut_chan plan[4];
    int n = lut_plan(o, plan);
    return k >= 0 && k < n ? names[plan[k]] : NULL;
}

static double texel_coord(const ss_lut_options *o, int i)
{
    if (o->endpoints)
        return o->size > 1 ? (double)i / (o->size - 1) : 0.5;
    return (i + 0.5) / o->size;
}

double ss_lut_texel_nov(const ss_lut_options *o, int i)
{
    double x = texel_coord(o, i);
    return o->x_axis == SS_LUT_X_SQRT_NOV ? x * x : x;
}

double ss_lut_texel_roughness(const ss_lut_options *o, int j)
{
    return texel_coord(o, j);
}

typedef struct lut_job {
    const ss_lut_options *opt;
    ss_fgd_rules rules;
    lut_chan plan[4];
    int nch;
    ss_image *img;
} lut_job;

static void lut_row(void *ctx, int j)
{
    lut_job *job = ctx;
    const ss_lut_options *o = job->opt;
    double r = ss_lut_texel_roughness(o, j);
    int need_ggx = 0, need_dis = 0, need_ch = 0;
    for (int k = 0; k < job->nch; k++) {
        need_ggx |= job->plan[k] <= CH_AB;
        need_dis |= job->plan[k] == CH_DISNEY || job->plan[k] == CH_DISNEY_M05;
        need_ch |= job->plan[k] == CH_CHARLIE;
    }
    for (int i = 0; i < o->size; i++) {
        double mu = ss_lut_texel_nov(o, i), a = 0, b = 0, d = 0, s = 0;
        if (need_ggx)
            ss_fgd_ggx_q(&job->rules, mu, r, &a, &b);
        if (need_dis)
            d = ss_fgd_disney_q(&job->rules, mu, r);
        if (need_ch)
            s = ss_fgd_charlie_q(&job->rules, mu, r, o->charlie_visibility);
        float *px = job->img->data + ((size_t)j * o->size + i) * job->nch;
        for (int k = 0; k < job->nch; k++) {
            double v = 0;
            switch (job->plan[k]) {
            case CH_A: v = a; break;
            case CH_B: v = b; break;
            case CH_AB: v = a + b; break;
            case CH_DISNEY: v = d; break;
            case CH_DISNEY_M05: v = d - 0.5; break;
            case CH_CHARLIE: v = s; break;
            }
            px[k] = (float)v;
        }
    }
}

ss_status ss_lut_compute(const ss_lut_options *o, ss_image *out, ss_error *err)
{
    memset(out, 0, sizeof *out);
    if (!o || o->size < 1 || o->size > LUT_MAX_SIZE)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "lut: size %d out of range [1, %d]", o ? o->size : 0,
                            LUT_MAX_SIZE);
    if (o->x_axis != SS_LUT_X_NOV && o->x_axis != SS_LUT_X_SQRT_NOV)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "lut: invalid x axis");
    if (o->charlie_visibility != SS_CHARLIE_V_ASHIKHMIN && o->charlie_visibility != SS_CHARLIE_V_CHARLIE)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "lut: invalid Charlie visibility");
    lut_job job;
    memset(&job, 0, sizeof job);
    job.opt = o;
    job.nch = lut_plan(o, job.plan);
    if (job.nch < 1)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "lut: invalid layout or channel set");
    if (job.nch > 4)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "lut: more than 4 channels requested");
    ss_status st = ss_image_alloc(out, o->size, o->size, job.nch, err);
    if (st != SS_OK)
        return st;
    ss_fgd_rules_init(&job.rules);
    job.img = out;
    ss_parallel_for(o->executor, o->threads, o->size, lut_row, &job);
    return SS_OK;
}

int ss_lut_json(const ss_lut_options *o, char *buf, size_t n)
{
    int nch = ss_lut_channel_count(o);
    if (nch < 1)
        return -1;
    size_t len = 0;
    int w = snprintf(buf, n,
                     "{\"layout\": \"%s\", \"size\": %d, \"channels\": [", ss_lut_layout_name(o->layout), o->size);
    if (w < 0 || (size_t)w >= n)
        return -1;
    len = (size_t)w;
    for (int k = 0; k < nch; k++) {
        w = snprintf(buf + len, n - len, "%s\"%s\"", k ? ", " : "", ss_lut_channel_name(o, k));
        if (w < 0 || (size_t)w >= n - len)
            return -1;
        len += (size_t)w;
    }
    const char *ci = o->endpoints ? "i / (N - 1)" : "(i + 0.5) / N", *cj = o->endpoints ? "j / (N - 1)" : "(j + 0.5) / N";
    w = snprintf(buf + len, n - len,
                 "], \"x\": {\"quantity\": \"%s\", \"texel_centres\": \"%s\"}, "
                 "\"y\": {\"quantity\": \"perceptual_roughness\", \"texel_centres\": \"%s\", "
                 "\"row0\": \"first row in memory (texture v = 0)\"}, \"alpha\": \"roughness^2\", "
                 "\"ggx\": {\"D\": \"ggx\", \"V\": \"smith-height-correlated\", \"fresnel\": \"schlick\"}, "
                 "\"disney\": \"frostbite-renormalised-burley\", \"charlie_visibility\": \"%s\"}",
                 o->x_axis == SS_LUT_X_SQRT_NOV ? "sqrt(n.v)" : "n.v", ci, cj,
                 ss_charlie_visibility_name(o->charlie_visibility));
    if (w < 0 || (size_t)w >= n - len)
        return -1;
    return (int)(len + (size_t)w);
}

static const char *const layout_names[] = {"karis", "multiscatter", "hdrp"};
static const char *const x_names[] = {"nov", "sqrt-nov"};
static const char *const vis_names[] = {"ashikhmin", "charlie"};

#define NAME_OF(t, v) ((unsigned)(v) < sizeof t / sizeof t[0] ? t[v] : "unknown")

static int find_name(const char *const *t, int n, const char *s)
{
    for (int i = 0; i < n; i++)
        if (strcmp(t[i], s) == 0)
            return i;
    return -1;
}

const char *ss_lut_layout_name(ss_lut_layout v) { return NAME_OF(layout_names, v); }
const char *ss_lut_x_name(ss_lut_x v) { return NAME_OF(x_names, v); }
const char *ss_charlie_visibility_name(ss_charlie_visibility v) { return NAME_OF(vis_names, v); }
int ss_parse_lut_layout(const char *s) { return find_name(layout_names, 3, s); }
int ss_parse_lut_x(const char *s) { return find_name(x_names, 2, s); }
int ss_parse_charlie_visibility(const char *s) { return find_name(vis_names, 2, s); }

unsigned ss_parse_lut_channels(const char *s)
{
    unsigned bits = 0;
    while (*s) {
        const char *e = strchr(s, ',');
        size_t n = e ? (size_t)(e - s) : strlen(s);
        if (n == 3 && strncmp(s, "ggx", 3) == 0)
            bits |= SS_LUT_GGX;
        else if (n == 6 && strncmp(s, "disney", 6) == 0)
            bits |= SS_LUT_DISNEY;
        else if (n == 7 && strncmp(s, "charlie", 7) == 0)
            bits |= SS_LUT_CHARLIE;
        else
            return 0;
        s += n;
        if (*s == ',')
            s++;
    }
    return bits;
}
