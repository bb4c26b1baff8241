/* splitsum/prefilter.h - the LD term of the split-sum approximation (Karis 2013).
 *
 * With the isotropic assumption n = v = r and h = normalize(n + l), level k of the output holds
 *     LD(n) = Int L(l) W(n, l) dl / Int W(n, l) dl
 * for the level's perceptual roughness r_k (alpha = r_k^2), where W is
 *     GGX, weight karis:  D(h) (n.l)            (Filament, UE4, glTF viewers; the default)
 *     GGX, weight hdrp:   D(h) V(l, n) (n.l)    (HDRP)
 *     Charlie:            D_c(h) (n.l)          (Estevez & Kulla 2017)
 *     Lambert:            (n.l)                 (irradiance / pi)
 * over n.l > 0. Level 0 of the linear mapping has r = 0: the unfiltered source.
 *
 * Roughness per level k of N (docs/conventions.md):
 *     linear   r = k / (N - 1)                          (default; glTF viewers, three.js)
 *     hdrp     mip = 6 r (1.7 - 0.7 r), 7 levels        (inverted for r)
 *     filament r = 1 - sqrt(1 - k / (N - 1))
 *     ue4      r = 2^((k - N + 3) / 1.2), capped at 1
 *
 * Both ss_prefilter and ss_reference integrate the source at its own detail: the output size
 * only decides where LD is evaluated. Output is bit-identical for any thread count.
 */
#ifndef SPLITSUM_PREFILTER_H
#define SPLITSUM_PREFILTER_H

#include <stddef.h>
#include <stdint.h>

#include "splitsum/cubemap.h"
#include "splitsum/error.h"
#include "splitsum/parallel.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ss_lobe { SS_LOBE_GGX = 0, SS_LOBE_CHARLIE, SS_LOBE_LAMBERT } ss_lobe;

typedef enum ss_mapping {
    SS_MAPPING_LINEAR = 0,
    SS_MAPPING_HDRP,
    SS_MAPPING_FILAMENT,
    SS_MAPPING_UE4
} ss_mapping;

typedef enum ss_weight { SS_WEIGHT_KARIS = 0, SS_WEIGHT_HDRP } ss_weight;

typedef enum ss_method {
    SS_METHOD_DEFAULT = 0, /* the most accurate per unit of time: fast where it applies (GGX, karis,
                              output <= 256; a source that is not the output x 2^k is first
                              resampled up to one by exact area), else convolve */
    SS_METHOD_CONVOLVE,    /* deterministic: exact weights over an adaptive cut of the source pyramid */
    SS_METHOD_BRDF,        /* BRDF importance sampling + filtered importance sampling */
    SS_METHOD_ENV,         /* environment-map importance sampling */
    SS_METHOD_MIS,         /* both, combined by multiple importance sampling */
    SS_METHOD_REFERENCE,   /* the exact sum over every source texel (ss_reference) */
    SS_METHOD_FAST         /* precomputed sparse weights over the pyramid (fastfilter.h): GGX, karis */
} ss_method;

typedef enum ss_sequence {
    SS_SEQUENCE_SOBOL = 0, /* Owen-scrambled Sobol (Burley 2020) */
    SS_SEQUENCE_HAMMERSLEY,
    SS_SEQUENCE_FIBONACCI  /* golden-spiral / Fibonacci lattice, as HDRP */
} ss_sequence;

typedef enum ss_decorrelation {
    SS_DECORRELATE_OWEN = 0,    /* per-texel Owen scrambling seeded by the texel (default) */
    SS_DECORRELATE_NONE,        /* one pattern shared by every texel (HDRP; the seam) */
    SS_DECORRELATE_CRANLEY_PATTERSON, /* per-texel toroidal shift */
    SS_DECORRELATE_XOR,         /* per-texel XOR scrambling of the bits */
    SS_DECORRELATE_ROTATION,    /* per-texel random rotation about n */
    SS_DECORRELATE_BLUE_NOISE,  /* per-texel shift from a void-and-cluster blue-noise tile (Ulichney
                                   1993; the shift as in Heitz & Belcour 2019) */
    SS_DECORRELATE_FRAME_FREE,  /* frame-free sampling (no tangent basis), shared pattern */
    SS_DECORRELATE_R2           /* per-texel shift from Roberts' R2 lattice dither: the least
                                   low-frequency noise measured (docs/prefilter.md) */
} ss_decorrelation;

typedef enum ss_frame {
    SS_FRAME_DUFF = 0,     /* Duff et al. 2017 branchless ONB: continuous except at one pole */
    SS_FRAME_PIXAR_SIGNED, /* 'ortho_basis_pixar_r2' with the sign trick, as HDRP: flips at z = 0 */
    SS_FRAME_NONE          /* frame-free: h = normalize(a (m - (m.n) n) + (m.n) n), m = n + c */
} ss_frame;

typedef enum ss_pyramid_filter { SS_PYRAMID_SOLID_ANGLE = 0, SS_PYRAMID_BOX } ss_pyramid_filter;

typedef struct ss_prefilter_options {
    ss_lobe lobe;
    ss_mapping mapping;
    ss_weight weight;
    ss_method method;
    int size;             /* output face size; 0: the source face size */
    int levels;           /* 0: down to 1x1 (the hdrp mapping defaults to 7) */
    int samples;          /* samples per texel for sampling methods; 0: per-level automatic */
    int level_samples[SS_MAX_LEVELS]; /* explicit per-level counts (0 = unset), e.g. HDRP's */
    ss_sequence sequence;
    ss_decorrelation decorrelation;
    ss_frame frame;
    ss_pyramid_filter pyramid;
    int fis;              /* filtered importance sampling: read the source pyramid at a lod */
    double lod_bias;      /* added to the FIS lod (NaN: the measured default) */
    int fis_average_omega; /* HDRP: average texel solid angle, no cube-distortion correction */
    int horizon_reject;   /* HDRP: sample the whole lobe and replace below-horizon samples
                             (0: sample only above the horizon, none wasted) */
    double tolerance;     /* convolve: relative accuracy knob; fast: scales its cut tolerances (0: default) */
    uint32_t seed;
    int threads;          /* <= 0: all CPUs */
    const ss_executor *executor; /* an engine's job system, or NULL */
    volatile const int *cancel;  /* polled; nonzero stops the run with SS_ERR_INTERRUPTED */
    void (*progress)(void *user, double fraction); /* may be NULL; called from the calling thread */
    void *progress_user;
    const char *cache_dir; /* fast method: a folder that keeps its tables between runs (NULL: none;
                              fastfilter.h, ss_fast_filter_create_cached) */
    void (*warning)(void *user, const char *message); /* may be NULL: what happened to the cache */
    void *warning_user;
    struct ss_fast_filter **fast_context; /* fast method, may be NULL: a context kept between calls
                              (*fast_context NULL at first): used when it was built for this
                              call's sizes, levels, mapping and tolerance, else replaced; the
                              caller destroys the last one (ss_fast_filter_destroy) */
    const double *roughness; /* NULL: each level's roughness from `mapping`; else `levels` (which
                                must then be set) explicit perceptual roughness values in [0, 1],
                                for an engine's own schedule (docs/engines.md). Not with the fast
                                method, whose tables are built per mapping. */
    double target_error;  /* sampling methods, > 0: per level, the samples for an expected noise
                             rel_l1 of at most this (method_sampling.c: two pilot runs measure the
                             level's noise, which falls as N^-1/2); overrides samples */
} ss_prefilter_options;

/* The default configuration: GGX, linear mapping, karis weight, full chain, default method. */
void ss_prefilter_options_default(ss_prefilter_options *opt);

/* sizeof(ss_prefilter_options), for bindings that mirror the struct (python/splitsum checks its
 * mirror against it when it loads the library). */
size_t ss_prefilter_options_size(void);

/* Applies a named preset on top of opt: "default" or "hdrp" (HDRP's configuration: hdrp mapping,
 * 7 levels, 21/34/55/89/89/89 samples on levels 1-6, golden-spiral samples shared by every texel,
 * the signed pixar frame, box pyramid, lod bias = alpha, average texel solid angle). */
ss_status ss_prefilter_preset(ss_prefilter_options *opt, const char *name, ss_error *err);

/* Perceptual roughness of level k of `levels` under a mapping. */
double ss_level_roughness(ss_mapping mapping, int level, int levels);
/* Level k's roughness under opt: opt->roughness[k] when set, else the mapping's. */
double ss_prefilter_level_roughness(const ss_prefilter_options *opt, int level, int levels);

/* The level count a run will produce for an output of face size `size`. */
int ss_prefilter_level_count(const ss_prefilter_options *opt, int size);

/* Writes the splitsum.levels JSON, e.g. {"lobe": "ggx", "mapping": "linear", "weight": "karis",
 * "roughness": [0.0, 0.1429, ...]}; mapping "explicit" when opt->roughness is set. Returns the length, or -1 when it does not fit. */
int ss_levels_json(const ss_prefilter_options *opt, int levels, char *buf, size_t n);

/* Prefilters `src` (level 0 is used, at its own detail) into `out` (allocated here). */
ss_status ss_prefilter(const ss_cubemap *src, const ss_prefilter_options *opt, ss_cubemap *out, ss_error *err);

/* The exact convolution: every source texel with its exact solid angle, and sub-texel quadrature
 * wherever the lobe is narrow against a source texel. Same options (method is ignored). */
ss_status ss_reference(const ss_cubemap *src, const ss_prefilter_options *opt, ss_cubemap *out, ss_error *err);

/* Names for options and metadata ("ggx", "linear", "karis", "sobol", "owen", ...), and parsing
 * back; parse functions return -1 for an unknown name. */
const char *ss_lobe_name(ss_lobe v);
const char *ss_mapping_name(ss_mapping v);
const char *ss_weight_name(ss_weight v);
const char *ss_method_name(ss_method v);
const char *ss_sequence_name(ss_sequence v);
const char *ss_decorrelation_name(ss_decorrelation v);
int ss_parse_lobe(const char *s);
int ss_parse_mapping(const char *s);
int ss_parse_weight(const char *s);
int ss_parse_method(const char *s);
int ss_parse_sequence(const char *s);
int ss_parse_decorrelation(const char *s);

#ifdef __cplusplus
}
#endif
#endif
