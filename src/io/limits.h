/* Input limits shared by the per-format readers, the layout converters and the loader
 * (limits.c). Every size is checked here before anything is allocated. */
#ifndef SS_IO_LIMITS_H
#define SS_IO_LIMITS_H

#include "splitsum/io.h"

/* Fills zero fields of *out from *in (NULL: all defaults). */
void ss_limits_resolve(const ss_limits *in, ss_limits *out);

/* Checks a 2D input of w x h RGBA floats against the limits (already resolved). */
ss_status ss_check_image_limits(const char *path, long long w, long long h, const ss_limits *lim,
                                ss_error *err);

/* Checks a cube of face `size` with `levels` levels (0: full chain) against the limits. */
ss_status ss_check_cube_limits(const char *what, long long size, int levels, const ss_limits *lim,
                               ss_error *err);

#endif
