/* splitsum/image.h - a 2D float image (equirect inputs, LUTs, previews).
 * Rows top to bottom, `channels` interleaved floats per pixel (1..4). */
#ifndef SPLITSUM_IMAGE_H
#define SPLITSUM_IMAGE_H

#include "splitsum/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ss_image {
    int width, height, channels;
    float *data;
} ss_image;

/* Zero-filled; fails with SS_ERR_LIMIT on overflow, SS_ERR_NOMEM when allocation fails. */
ss_status ss_image_alloc(ss_image *img, int width, int height, int channels, ss_error *err);
void ss_image_free(ss_image *img);

#ifdef __cplusplus
}
#endif
#endif
