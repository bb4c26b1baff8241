/* Internal interface between the environment loader (load.c) and the layout converters
 * (cross.c, faces.c, resample.c). Owned by the input side; the limits checks they share with
 * the per-format readers are in limits.h. */
#ifndef SS_IO_LAYOUTS_H
#define SS_IO_LAYOUTS_H

#include <stddef.h>

#include "splitsum/cubemap.h"
#include "splitsum/image.h"
#include "splitsum/io.h"

/* File types told apart by their first bytes (never by the extension alone). */
typedef enum ss_magic {
    SS_MAGIC_UNKNOWN = 0,
    SS_MAGIC_HDR,
    SS_MAGIC_EXR,
    SS_MAGIC_KTX2,
    SS_MAGIC_DDS,
    SS_MAGIC_PNG
} ss_magic;

/* Reads the first bytes of `path`. SS_ERR_IO when it cannot be opened. */
ss_status ss_detect_magic(const char *path, ss_magic *out, ss_error *err);

/* ss_load_image without resetting rep: sanitise counts are added to it (rep may be NULL). */
ss_status ss_load_image_into(const char *path, const ss_limits *lim, ss_image *out, ss_load_report *rep,
                             ss_error *err);

/* Horizontal (4x3) or vertical (3x4) cross -> cube (full chain allocated, level 0 filled,
 * mips not built). Arrangement: docs/conventions.md and cross.c. */
ss_status ss_cross_to_cube(const ss_image *img, ss_layout layout, const char *path, ss_cubemap *out,
                           ss_error *err);

/* Level 0 of `src` resampled to face width `size` (full chain, mips built). Downsizing by a
 * power of two averages exactly through the pyramid; any other ratio supersamples with
 * trilinear reads of the source pyramid. `src` needs a full mip chain. */
ss_status ss_cube_resample(const ss_cubemap *src, int size, ss_cubemap *out, ss_error *err);

/* Power of two nearest (in log2) to x, at least 1. */
int ss_nearest_pow2(double x);

#endif
