/* ss_prefilter / ss_reference: options, roughness mappings, metadata and the level loop. */
#include "splitsum/prefilter.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cancel.h"
#include "methods.h"
#include "blue_noise.h"
#include "splitsum/fastfilter.h"

size_t ss_prefilter_options_size(void) { return sizeof(ss_prefilter_options); }

void ss_prefilter_options_default(ss_prefilter_options *o)
{
    memset(o, 0, sizeof *o);
    o->lobe = SS_LOBE_GGX;
    o->mapping = SS_MAPPING_LINEAR;
    o->weight = SS_WEIGHT_KARIS;
    o->method = SS_METHOD_DEFAULT;
    o->sequence = SS_SEQUENCE_SOBOL;
    o->decorrelation = SS_DECORRELATE_OWEN;
    o->frame = SS_FRAME_DUFF;
    o->pyramid = SS_PYRAMID_SOLID_ANGLE;
    o->fis = 1;
    o->lod_bias = NAN;
    o->seed = 0x5eed5u;
}

ss_status ss_prefilter_preset(ss_prefilter_options *o, const char *name, ss_error *err)
{
    if (strcmp(name, "default") == 0) {
        ss_prefilter_options keep = *o;
        ss_prefilter_options_default(o);
        o->size = keep.size;
        o->threads = keep.threads;
        o->executor = keep.executor;
        o->cancel = keep.cancel;
        o->progress = keep.progress;
        o->progress_user = keep.progress_user;
        return SS_OK;
    }
    if (strcmp(name, "hdrp") == 0) {
        /* HDRP's GGX convolution (RuntimeFilterIBL / GGXConvolution): 7 levels on the hdrp
         * mapping, 21/34/55/89/89/89 golden-spiral samples on mips 1-6, one pattern for every
         * texel, the signed pixar frame, a box-filtered input pyramid, lod bias = alpha. */
        static const int counts[6] = {21, 34, 55, 89, 89, 89};
        o->lobe = SS_LOBE_GGX;
        o->mapping = SS_MAPPING_HDRP;
        o->levels = 7;
        o->weight = SS_WEIGHT_HDRP;
        o->method = SS_METHOD_BRDF;
        o->samples = 0;
        memset(o->level_samples, 0, sizeof o->level_samples);
        for (int k = 0; k < 6; k++)
            o->level_samples[k + 1] = counts[k];
        o->sequence = SS_SEQUENCE_FIBONACCI;
        o->decorrelation = SS_DECORRELATE_NONE;
        o->frame = SS_FRAME_PIXAR_SIGNED;
        o->pyramid = SS_PYRAMID_BOX;
        o->fis = 1;
        o->lod_bias = NAN; /* the sampler applies bias = alpha when fis_average_omega is set */
        o->fis_average_omega = 1;
        o->horizon_reject = 1;
        return SS_OK;
    }
    return ss_error_set(err, SS_ERR_INVALID_ARG, "unknown preset '%s' (expected default or hdrp)", name);
}

double ss_level_roughness(ss_mapping m, int k, int n)
{
    if (n <= 1)
        return 0.0;
    double x = (double)k / (n - 1);
    switch (m) {
    case SS_MAPPING_LINEAR:
        return x;
    case SS_MAPPING_HDRP: {
        /* HDRP: mip = 6 r (1.7 - 0.7 r) over 7 levels, solved for r at mip = 6 x. */
        double mip = 6.0 * x, disc = 10.2 * 10.2 - 4.0 * 4.2 * mip;
        double r = (10.2 - sqrt(disc > 0 ? disc : 0)) / 8.4;
        return r < 0 ? 0 : r > 1 ? 1 : r;
    }
    case SS_MAPPING_FILAMENT:
        return 1.0 - sqrt(1.0 - x);
    case SS_MAPPING_UE4: {
        double r = pow(2.0, (k - n + 3) / 1.2);
        return r > 1.0 ? 1.0 : r;
    }
    }
    return x;
}

double ss_prefilter_level_roughness(const ss_prefilter_options *o, int k, int levels)
{
    return o->roughness ? o->roughness[k] : ss_level_roughness(o->mapping, k, levels);
}

int ss_prefilter_level_count(const ss_prefilter_options *o, int size)
{
    int full = ss_full_chain_levels(size);
    /* Lambert is one irradiance level (roughness does not enter its kernel) unless asked */
    int n = o->levels > 0 ? o->levels
                          : (o->lobe == SS_LOBE_LAMBERT ? 1 : o->mapping == SS_MAPPING_HDRP ? 7 : full);
    return n > full ? full : n;
}

int ss_levels_json(const ss_prefilter_options *o, int levels, char *buf, size_t n)
{
    size_t len = 0;
    int w = snprintf(buf, n, "{\"lobe\": \"%s\", \"mapping\": \"%s\", \"weight\": \"%s\", \"roughness\": [",
                     ss_lobe_name(o->lobe), o->roughness ? "explicit" : ss_mapping_name(o->mapping),
                     ss_weight_name(o->weight));
    if (w < 0 || (size_t)w >= n)
        return -1;
    len = (size_t)w;
    for (int k = 0; k < levels; k++) {
        w = snprintf(buf + len, n - len, "%s%.4f", k ? ", " : "", ss_prefilter_level_roughness(o, k, levels));
        if (w < 0 || (size_t)w >= n - len)
            return -1;
        len += (size_t)w;
    }
    w = snprintf(buf + len, n - len, "]}");
    if (w < 0 || (size_t)w >= n - len)
        return -1;
    return (int)(len + (size_t)w);
}

/* Level with r = 0 (a mirror): the source averaged over each output texel. The output face
 * is the source pyramid level of the same size, or, for sizes that are not a power-of-two
 * fraction of the source, a 4x4 supersampled trilinear read at the matching lod. */
static void copy_unfiltered(const ss_cubemap *src, ss_cubemap *out, int level)
{
    int w = ss_level_size(out->size, level);
    for (int j = 0; j < src->levels; j++)
        if (ss_level_size(src->size, j) == w) {
            memcpy(out->level[level], src->level[j], (size_t)w * w * 6 * 4 * sizeof(float));
            return;
        }
    float lod = (float)log2((double)src->size / w) - 2.0f;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                double acc[3] = {0, 0, 0};
                for (int sy = 0; sy < 4; sy++)
                    for (int sx = 0; sx < 4; sx++) {
                        double d[3];
                        ss_face_st_to_dir(f, 2.0 * (x + (sx + 0.5) / 4) / w - 1.0, 2.0 * (y + (sy + 0.5) / 4) / w - 1.0,
                                          d);
                        float fd[3] = {(float)d[0], (float)d[1], (float)d[2]}, s[4];
                        ss_cubemap_sample_trilinear(src, lod, fd, s);
                        for (int c = 0; c < 3; c++)
                            acc[c] += s[c];
                    }
                float *o = ss_cubemap_texel(out, level, f, x, y);
                for (int c = 0; c < 3; c++)
                    o[c] = (float)(acc[c] / 16.0);
            }
}


/* The default method is the fast one where it applies and was measured (docs/fast.md): GGX
 * (karis and hdrp weights; hdrp measured at 128 from 128: rel_l1 <= 0.19 % and energy within
 * 0.07 % where convolve was 0.66 % and 0.63 %, seams up to 5.5 where convolve's were 2.4) and
 * Lambert, outputs up to 512 (GGX's tables grow 4.5x per doubling; 512
 * from a 2k map's 1024 cube: 534 MB of tables, 1.7 GB at the peak of their set-up, 23 s cold and
 * 2.8 s warm against convolve's 226 s, the two within 0.1 % rel_l1 per level; 1024 from 2048
 * peaks at 6.6 GB, so it takes --method fast); Charlie while its tables stay under ~85 M weights (~640 MB: they grow
 * as output texels x source width, the ring of source texels at every output texel's horizon;
 * 128 from 128 measured closer to the reference than convolve in rel_l1, energy and seam, and
 * 20-30x faster). Elsewhere: convolve. */
/* Below it the cut of Charlie's level 0 (its horizon band) fails: the built-in sky at 8 was 80 %
 * off the reference at level 0 and 30 % in energy after; at 16 within 1 %. */
#define CHARLIE_FAST_MIN 16

static int fast_applies(const ss_prefilter_options *opt, int size, int source_size)
{
    if (opt->lobe == SS_LOBE_CHARLIE &&
        ((long long)size * size * source_size > 128LL * 128 * 128 || size < CHARLIE_FAST_MIN))
        return 0;
    return !opt->roughness && opt->pyramid == SS_PYRAMID_SOLID_ANGLE && size <= 512;
}

/* The fast method's tables take the output times a power of two, or any source whose exact
 * halvings end at a small width (96, 384, 640, ...). Another (1000: 500, 250, 125) is
 * resampled by exact area (ss_cubemap_area_resample) up to a power of two times the output at
 * least twice as fine as itself (up to 1024; beyond, the next one up), so that the texels that
 * straddle its texels' edges are narrow (measured, the built-in sky at 96 -> 64 forced through
 * this path: level 1 rel_l1 0.74 % resampled to 128, 0.20 % to 256, 0.08 % to 512, 1.6 % down
 * to 64; tables for the 96 source itself: 0.066 %). *tmp holds the resampled cube (or nothing). */
static ss_status fast_source(const ss_cubemap *src, int size, ss_cubemap *tmp, const ss_cubemap **use, ss_error *err)
{
    memset(tmp, 0, sizeof *tmp);
    *use = src;
    long long p2 = size;
    while (p2 < src->size)
        p2 *= 2;
    if (p2 == src->size || ss_fast_filter_pyramid_top(src->size) <= SS_FAST_FILTER_MAX_TOP)
        return SS_OK;
    long long s = size;
    while (s < 2LL * src->size)
        s *= 2;
    if (s > 1024) { /* its tables' face rotations alone would take 4 x 268 MB: the next size up */
        s = size;
        while (s < src->size)
            s *= 2;
    }
    if (s > 8192)
        return ss_error_set(err, SS_ERR_LIMIT, "prefilter: a source of face width %d would be resampled to %lld for "
                                               "the fast method (at most 8192)", src->size, s);
    ss_status st = ss_cubemap_area_resample(src, (int)s, tmp, err);
    if (st == SS_OK)
        *use = tmp;
    return st;
}

/* The fast method builds its context (the tables) and filters once: for one-shot use. An engine
 * filtering many probes keeps the context (fastfilter.h). */
static ss_status run_fast(const ss_cubemap *src, const ss_prefilter_options *opt, int size, int levels,
                          ss_cubemap *out, ss_error *err)
{
    if (opt->lobe == SS_LOBE_CHARLIE && size < CHARLIE_FAST_MIN)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "prefilter: method fast takes Charlie outputs of %d or more "
                                                     "(use --method convolve)", CHARLIE_FAST_MIN);
    ss_cubemap resampled;
    const ss_cubemap *use;
    ss_status st = fast_source(src, size, &resampled, &use, err);
    if (st != SS_OK)
        return st;
    src = use;
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, size);
    d.source_size = src->size;
    d.levels = levels;
    d.mapping = opt->mapping;
    d.lobe = opt->lobe;
    d.weight = opt->weight;
    d.tolerance = opt->tolerance;
    d.threads = opt->threads;
    d.executor = opt->executor;
    d.cancel = opt->cancel;
    ss_fast_filter *f = opt->fast_context ? *opt->fast_context : NULL;
    if (!f || !ss_fast_filter_matches(f, &d)) {
        if (opt->fast_context) {
            ss_fast_filter_destroy(f);
            *opt->fast_context = NULL;
        }
        ss_fast_cache_result cached;
        char warning[SS_ERROR_MESSAGE_MAX];
        if ((st = ss_fast_filter_create_cached(&d, opt->cache_dir, &f, &cached, warning, sizeof warning, err)) !=
            SS_OK) {
            ss_cubemap_free(&resampled);
            return st;
        }
        if (warning[0] && opt->warning)
            opt->warning(opt->warning_user, warning);
        if (opt->fast_context)
            *opt->fast_context = f;
    }
    if ((st = ss_cubemap_alloc(out, size, levels, err)) == SS_OK) {
        st = ss_fast_filter_run(f, src, out, opt->threads, opt->executor, err);
        if (st == SS_OK && opt->cancel && *opt->cancel)
            st = ss_error_set(err, SS_ERR_INTERRUPTED, "prefilter: interrupted");
        if (st != SS_OK)
            ss_cubemap_free(out);
    }
    if (!opt->fast_context)
        ss_fast_filter_destroy(f);
    ss_cubemap_free(&resampled);
    if (st == SS_OK && opt->progress)
        opt->progress(opt->progress_user, 1.0);
    return st;
}

static ss_status run_levels(const ss_cubemap *src, const ss_prefilter_options *opt, ss_cubemap *out,
                            int reference, ss_error *err)
{
    memset(out, 0, sizeof *out);
    if (!src || !src->data || src->size < 1)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "prefilter: empty source cubemap");
    int size = opt->size > 0 ? opt->size : src->size;
    if (opt->size <= 0 && opt->lobe == SS_LOBE_LAMBERT && size > 32)
        size = 32; /* an irradiance cube: smooth, 32 per face resolves it (docs/sh.md) */
    if (size > src->size)
        return ss_error_set(err, SS_ERR_INVALID_ARG,
                            "prefilter: output size %d is larger than the source face size %d", size, src->size);
    if (opt->lobe < SS_LOBE_GGX || opt->lobe > SS_LOBE_LAMBERT || opt->mapping < SS_MAPPING_LINEAR ||
        opt->mapping > SS_MAPPING_UE4)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "prefilter: invalid lobe or mapping");
    int levels = ss_prefilter_level_count(opt, size);
    if (opt->roughness) {
        if (opt->levels <= 0 || levels != opt->levels)
            return ss_error_set(err, SS_ERR_INVALID_ARG,
                                "prefilter: explicit roughness needs levels set (at most %d for size %d)",
                                ss_full_chain_levels(size), size);
        if (!reference && opt->method == SS_METHOD_FAST)
            return ss_error_set(err, SS_ERR_INVALID_ARG, "prefilter: the fast method takes a mapping, not explicit roughness");
        for (int k = 0; k < levels; k++)
            if (!(opt->roughness[k] >= 0.0 && opt->roughness[k] <= 1.0))
                return ss_error_set(err, SS_ERR_INVALID_ARG, "prefilter: roughness of level %d is not in [0, 1]", k);
    }
    if (!reference && (opt->method == SS_METHOD_FAST || (opt->method == SS_METHOD_DEFAULT && fast_applies(opt, size, src->size))))
        return run_fast(src, opt, size, levels, out, err);

    ss_cubemap pyr;
    ss_status st = ss_cubemap_alloc(&pyr, src->size, 0, err);
    if (st != SS_OK)
        return st;
    memcpy(pyr.level[0], src->level[0], (size_t)src->size * src->size * 6 * 4 * sizeof(float));
    if (opt->pyramid == SS_PYRAMID_BOX)
        ss_cubemap_build_mips_box(&pyr, 0);
    else
        ss_cubemap_build_mips(&pyr, 0);

    st = ss_cubemap_alloc(out, size, levels, err);
    if (st != SS_OK) {
        ss_cubemap_free(&pyr);
        return st;
    }
    ss_run run = {.src = &pyr, .opt = opt, .out = out};
    for (int k = 0; k < levels; k++)
        run.roughness[k] = ss_prefilter_level_roughness(opt, k, levels);
    uint16_t *blue = NULL;
    if (!reference && opt->decorrelation == SS_DECORRELATE_BLUE_NOISE &&
        (opt->method == SS_METHOD_BRDF || opt->method == SS_METHOD_ENV || opt->method == SS_METHOD_MIS)) {
        blue = malloc((size_t)SS_BLUE_NOISE_SIZE * SS_BLUE_NOISE_SIZE * sizeof *blue);
        if (!blue || !ss_blue_noise_ranks(SS_BLUE_NOISE_SIZE, blue)) {
            free(blue);
            ss_cubemap_free(&pyr);
            ss_cubemap_free(out);
            return ss_error_set(err, SS_ERR_NOMEM, "prefilter: cannot allocate the blue-noise mask");
        }
        run.blue_noise = blue;
    }

    for (int k = 0; k < levels && st == SS_OK; k++) {
        if (ss_run_cancelled(&run)) {
            st = ss_error_set(err, SS_ERR_INTERRUPTED, "prefilter: interrupted");
            break;
        }
        if (run.roughness[k] == 0.0 && opt->lobe == SS_LOBE_GGX)
            copy_unfiltered(&pyr, out, k);
        else if (reference || opt->method == SS_METHOD_REFERENCE)
            st = ss_method_reference(&run, k, err);
        else if (opt->method == SS_METHOD_DEFAULT || opt->method == SS_METHOD_CONVOLVE)
            st = ss_method_convolve(&run, k, err);
        else
            st = ss_method_sampling(&run, k, err);
        if (st == SS_OK && ss_run_cancelled(&run))
            st = ss_error_set(err, SS_ERR_INTERRUPTED, "prefilter: interrupted");
        if (opt->progress)
            opt->progress(opt->progress_user, (double)(k + 1) / levels);
    }
    ss_cubemap_free(&pyr);
    free(blue);
    if (st != SS_OK)
        ss_cubemap_free(out);
    return st;
}

ss_status ss_prefilter(const ss_cubemap *src, const ss_prefilter_options *opt, ss_cubemap *out, ss_error *err)
{
    return run_levels(src, opt, out, 0, err);
}

ss_status ss_reference(const ss_cubemap *src, const ss_prefilter_options *opt, ss_cubemap *out, ss_error *err)
{
    return run_levels(src, opt, out, 1, err);
}

/* ---- names ---- */

static const char *const lobe_names[] = {"ggx", "charlie", "lambert"};
static const char *const mapping_names[] = {"linear", "hdrp", "filament", "ue4"};
static const char *const weight_names[] = {"karis", "hdrp"};
static const char *const method_names[] = {"default", "convolve", "brdf", "env", "mis", "reference", "fast"};
static const char *const sequence_names[] = {"sobol", "hammersley", "fibonacci"};
static const char *const decorrelation_names[] = {"owen", "none", "cranley-patterson", "xor",
                                                  "rotation", "blue-noise", "frame-free", "r2"};

#define NAME_OF(table, v) ((unsigned)(v) < sizeof table / sizeof table[0] ? table[v] : "unknown")

static int parse_name(const char *const *table, int n, const char *s)
{
    for (int i = 0; i < n; i++)
        if (strcmp(table[i], s) == 0)
            return i;
    return -1;
}

#define PARSE(table, s) parse_name(table, (int)(sizeof table / sizeof table[0]), s)

const char *ss_lobe_name(ss_lobe v) { return NAME_OF(lobe_names, v); }
const char *ss_mapping_name(ss_mapping v) { return NAME_OF(mapping_names, v); }
const char *ss_weight_name(ss_weight v) { return NAME_OF(weight_names, v); }
const char *ss_method_name(ss_method v) { return NAME_OF(method_names, v); }
const char *ss_sequence_name(ss_sequence v) { return NAME_OF(sequence_names, v); }
const char *ss_decorrelation_name(ss_decorrelation v) { return NAME_OF(decorrelation_names, v); }
int ss_parse_lobe(const char *s) { return PARSE(lobe_names, s); }
int ss_parse_mapping(const char *s) { return PARSE(mapping_names, s); }
int ss_parse_weight(const char *s) { return PARSE(weight_names, s); }
int ss_parse_method(const char *s) { return PARSE(method_names, s); }
int ss_parse_sequence(const char *s) { return PARSE(sequence_names, s); }
int ss_parse_decorrelation(const char *s) { return PARSE(decorrelation_names, s); }
