#include "splitsum/image.h"

#include "core/memory.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

ss_status ss_image_alloc(ss_image *img, int width, int height, int channels, ss_error *err)
{
    memset(img, 0, sizeof *img);
    if (width < 1 || height < 1 || channels < 1 || channels > 4)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "image: invalid size %dx%d with %d channels", width,
                            height, channels);
    size_t n = (size_t)width * (size_t)height;
    if (n > SIZE_MAX / sizeof(float) / (size_t)channels)
        return ss_error_set(err, SS_ERR_LIMIT, "image: %dx%d overflows memory sizes", width, height);
    size_t bytes = n * (size_t)channels * sizeof(float);
    img->data = ss_alloc_large(bytes); /* then zeroed: on huge pages, one fault per 2 MiB */
    if (img->data)
        memset(img->data, 0, bytes);
    if (!img->data)
        return ss_error_set(err, SS_ERR_NOMEM, "image: cannot allocate %dx%dx%d floats", width, height,
                            channels);
    img->width = width;
    img->height = height;
    img->channels = channels;
    return SS_OK;
}

void ss_image_free(ss_image *img)
{
    if (!img)
        return;
    free(img->data);
    memset(img, 0, sizeof *img);
}
