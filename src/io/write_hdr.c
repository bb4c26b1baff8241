/* Radiance RGBE (.hdr) writer: stb_image_write's RLE encoder, fed through its callback API
 * into the atomic temporary file. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <stb_image_write.h>

#include "io/formats.h"

typedef struct hdr_sink {
    FILE *fp;
    int failed;
} hdr_sink;

static void hdr_sink_write(void *ctx, void *data, int size)
{
    hdr_sink *s = ctx;
    if (s->failed || size <= 0)
        return;
    if (fwrite(data, 1, (size_t)size, s->fp) != (size_t)size)
        s->failed = errno ? errno : EIO;
}

ss_status ss_write_hdr(const char *path, const ss_image *img, ss_error *err)
{
    if (!path || !img || !img->data || img->width < 1 || img->height < 1 || img->channels < 1 || img->channels > 4)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid image to write", path ? path : "(null)");
    size_t w = (size_t)img->width, h = (size_t)img->height, nc = (size_t)img->channels;
    if (w > SIZE_MAX / 3 / sizeof(float) / h)
        return ss_error_set(err, SS_ERR_LIMIT, "%s: image too large", path);
    /* stb reads 1 and 2 channels as grey (+ alpha): expand to RGB so a two-channel table keeps
     * its G. RGBE cannot hold negatives, NaN or Inf: those become 0. */
    float *rgb = malloc(w * h * 3 * sizeof(float));
    if (!rgb)
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
    for (size_t i = 0; i < w * h; i++) {
        const float *s = img->data + i * nc;
        float c[3] = {s[0], nc == 1 ? s[0] : s[1], nc == 1 ? s[0] : (nc == 2 ? 0.0f : s[2])};
        for (int k = 0; k < 3; k++) {
            float v = c[k];
            rgb[3 * i + (size_t)k] = (v > 0.0f && v <= 3.4e38f) ? v : 0.0f;
        }
    }
    ss_atomic_file af;
    ss_status st = ss_atomic_open(&af, path, err);
    if (st != SS_OK) {
        free(rgb);
        return st;
    }
    hdr_sink sink = {af.fp, 0};
    int ok = stbi_write_hdr_to_func(hdr_sink_write, &sink, img->width, img->height, 3, rgb);
    free(rgb);
    if (!ok || sink.failed) {
        ss_atomic_abort(&af);
        return ss_error_set(err, SS_ERR_IO, "%s: write failed: %s", path,
                            sink.failed ? strerror(sink.failed) : "stb_image_write rejected the image");
    }
    return ss_atomic_commit(&af, err);
}
