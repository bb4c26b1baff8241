/* The input limits (ss_limits) every reader and the loader check before they allocate: on
 * their own so that the readers depend on them, not on the loader that calls the readers. */
#include <stdint.h>

#include "io/limits.h"
#include "splitsum/cubemap.h"

void ss_limits_resolve(const ss_limits *in, ss_limits *out)
{
    ss_limits l = {0, 0, 0};
    if (in)
        l = *in;
    if (l.max_face_size <= 0)
        l.max_face_size = SS_DEFAULT_MAX_FACE_SIZE;
    if (l.max_face_size > 32768)
        l.max_face_size = 32768;
    if (l.max_image_side <= 0)
        l.max_image_side = SS_DEFAULT_MAX_IMAGE_SIDE;
    if (l.max_bytes == 0)
        l.max_bytes = SS_DEFAULT_MAX_BYTES;
    *out = l;
}

ss_status ss_check_image_limits(const char *path, long long w, long long h, const ss_limits *lim,
                                ss_error *err)
{
    if (w < 1 || h < 1)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: invalid image size %lldx%lld", path, w, h);
    if (w > lim->max_image_side || h > lim->max_image_side)
        return ss_error_set(err, SS_ERR_LIMIT, "%s: image %lldx%lld exceeds the side limit %d", path, w, h,
                            lim->max_image_side);
    /* Sides are at most 2^31 each, so the product fits in 64 bits; the byte count is checked
     * against SIZE_MAX through the division. */
    unsigned long long px = (unsigned long long)w * (unsigned long long)h;
    if (px > SIZE_MAX / (4 * sizeof(float)) || px * 4 * sizeof(float) > lim->max_bytes)
        return ss_error_set(err, SS_ERR_LIMIT, "%s: image %lldx%lld needs more than the memory budget of %zu bytes",
                            path, w, h, lim->max_bytes);
    return SS_OK;
}

ss_status ss_check_cube_limits(const char *what, long long size, int levels, const ss_limits *lim,
                               ss_error *err)
{
    if (size < 1)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid face size %lld", what, size);
    if (size > lim->max_face_size)
        return ss_error_set(err, SS_ERR_LIMIT, "%s: face size %lld exceeds the limit %d", what, size,
                            lim->max_face_size);
    if (levels == 0)
        levels = ss_full_chain_levels((int)size);
    size_t bytes = ss_cubemap_bytes((int)size, levels);
    if (bytes == 0 || bytes > lim->max_bytes)
        return ss_error_set(err, SS_ERR_LIMIT, "%s: a %lld cube with %d levels exceeds the memory budget of %zu bytes",
                            what, size, levels, lim->max_bytes);
    return SS_OK;
}
