/* The prefilter methods behind ss_prefilter / ss_reference. Internal header.
 * Each method fills one output level; the dispatcher (prefilter.c) validates options, builds
 * the source pyramid, copies r = 0 levels, and handles progress and cancellation between levels. */
#ifndef SS_FILTER_METHODS_H
#define SS_FILTER_METHODS_H

#include <stdint.h>

#include "splitsum/prefilter.h"

typedef struct ss_run {
    const ss_cubemap *src;        /* source pyramid: level 0 at the source's own detail, full chain,
                                     built with opt->pyramid */
    const ss_prefilter_options *opt;
    ss_cubemap *out;              /* output, out->levels levels */
    double roughness[SS_MAX_LEVELS];
    const uint16_t *blue_noise;   /* --decorrelation blue-noise: the SS_BLUE_NOISE_SIZE^2 ranks
                                     (blue_noise.h), made once per run */
} ss_run;

ss_status ss_method_convolve(const ss_run *run, int level, ss_error *err);
ss_status ss_method_sampling(const ss_run *run, int level, ss_error *err); /* BRDF, ENV, MIS */
ss_status ss_method_reference(const ss_run *run, int level, ss_error *err);

#endif
