/* splitsum bake --target: the engine-specific sets (filament, babylon, khronos) beside the
 * generic one, each in its own subfolder of the output (docs/engines.md). */
#ifndef SS_CLI_BAKE_TARGETS_H
#define SS_CLI_BAKE_TARGETS_H

#include "splitsum/cubemap.h"
#include "splitsum/engines.h"
#include "splitsum/prefilter.h"
#include "splitsum/sh.h"

#define BAKE_TARGET_BIT(e) (1u << (unsigned)(e))

/* Adds a comma list of target names to *mask; 0 on an unknown name (reported). */
int bake_parse_targets(const char *list, unsigned *mask);

/* Number of progress phases the non-generic targets in mask take. */
int bake_target_phases(unsigned mask);

typedef struct bake_target_ctx {
    const ss_cubemap *src; /* the loaded source, full chain */
    const ss_sh *sh;       /* L2 irradiance (windowed), as sh.json */
    int size, charlie_size, lambert_size, lut_size, threads;
    ss_prefilter_options po; /* progress / cancel / threads as the generic set's */
    void (*phase)(void *user, const char *name);
    void *phase_user;
} bake_target_ctx;

/* Writes DIR/filament, DIR/babylon, DIR/khronos for the targets in mask. */
ss_status bake_targets(const bake_target_ctx *c, unsigned mask, const char *dir, ss_error *err);

#endif
