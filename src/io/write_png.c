/* PNG writers through libpng: 8-bit RGBA (previews, already sRGB-encoded by the caller) and
 * 16-bit (2D tables: values clamped to [0, 1], stored linearly as round(v * 65535)). libpng
 * reports errors by longjmp from its error callback; its default handlers print, so both are
 * replaced by silent ones that keep the message. */
#include <errno.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <png.h>

#include "io/formats.h"

typedef struct png_sink {
    jmp_buf jmp;
    char message[200];
} png_sink;

static void png_silent_error(png_structp png, png_const_charp msg)
{
    png_sink *s = png_get_error_ptr(png);
    snprintf(s->message, sizeof s->message, "%s", msg ? msg : "libpng error");
    longjmp(s->jmp, 1);
}

static void png_silent_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

/* Encodes `rows` (height pointers to packed rows) with the given colour type and depth onto fp;
 * `name` names the output in messages. */
static ss_status png_to_stream(FILE *fp, const char *name, int width, int height, int color_type, int depth,
                               unsigned char **rows, ss_error *err)
{
    png_sink sink;
    memset(&sink, 0, sizeof sink);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, png_silent_error, png_silent_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!png || !info) {
        png_destroy_write_struct(&png, &info);
        return ss_error_set(err, SS_ERR_NOMEM, "%s: cannot create the PNG writer", name);
    }
    if (setjmp(sink.jmp)) {
        png_destroy_write_struct(&png, &info);
        return ss_error_set(err, SS_ERR_IO, "%s: PNG write failed: %s", name, sink.message);
    }
    png_init_io(png, fp);
    png_set_IHDR(png, info, (png_uint_32)width, (png_uint_32)height, depth, color_type, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    png_write_image(png, rows);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return SS_OK;
}

static ss_status write_png_rows(const char *path, int width, int height, int color_type, int depth,
                                unsigned char **rows, ss_error *err)
{
    ss_atomic_file af;
    ss_status st = ss_atomic_open(&af, path, err);
    if (st != SS_OK)
        return st;
    st = png_to_stream(af.fp, path, width, height, color_type, depth, rows, err);
    if (st != SS_OK) {
        ss_atomic_abort(&af);
        return st;
    }
    return ss_atomic_commit(&af, err);
}

/* Row pointers into a packed RGBA8 image (libpng only reads them). */
static unsigned char **rgba8_rows(const unsigned char *rgba8, int width, int height)
{
    unsigned char **rows = malloc((size_t)height * sizeof *rows);
    for (int y = 0; rows && y < height; y++)
        rows[y] = (unsigned char *)rgba8 + (size_t)y * (size_t)width * 4;
    return rows;
}

ss_status ss_encode_png8(const unsigned char *rgba8, int width, int height, const char *name, unsigned char **out,
                         size_t *out_size, ss_error *err)
{
    *out = NULL;
    *out_size = 0;
    if (!rgba8 || width < 1 || height < 1 || width > (1 << 24) || height > (1 << 24))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid image to encode", name);
    unsigned char **rows = rgba8_rows(rgba8, width, height);
    char *buf = NULL;
    size_t n = 0;
    FILE *fp = rows ? open_memstream(&buf, &n) : NULL;
    if (!fp) {
        free(rows);
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", name);
    }
    ss_status st = png_to_stream(fp, name, width, height, PNG_COLOR_TYPE_RGBA, 8, rows, err);
    free(rows);
    if (fclose(fp) != 0 && st == SS_OK)
        st = ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", name);
    if (st != SS_OK) {
        free(buf);
        return st;
    }
    *out = (unsigned char *)buf;
    *out_size = n;
    return SS_OK;
}

ss_status ss_write_png8(const char *path, const unsigned char *rgba8, int width, int height, ss_error *err)
{
    if (!path || !rgba8 || width < 1 || height < 1 || width > (1 << 24) || height > (1 << 24))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid image to write", path ? path : "(null)");
    unsigned char **rows = rgba8_rows(rgba8, width, height);
    if (!rows)
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
    ss_status st = write_png_rows(path, width, height, PNG_COLOR_TYPE_RGBA, 8, rows, err);
    free(rows);
    return st;
}

ss_status ss_write_png16(const char *path, const ss_image *img, ss_error *err)
{
    if (!path || !img || !img->data || img->width < 1 || img->height < 1 || img->channels < 1 || img->channels > 4 ||
        img->width > (1 << 24) || img->height > (1 << 24))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid image to write", path ? path : "(null)");
    size_t w = (size_t)img->width, h = (size_t)img->height, nc = (size_t)img->channels;
    /* Grey for one channel; RG tables become RGB with B = 0 (PNG has no two-colour type). */
    size_t oc = nc == 1 ? 1 : (nc == 2 ? 3 : nc);
    int ctype = oc == 1 ? PNG_COLOR_TYPE_GRAY : (oc == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA);
    if (w * h > SIZE_MAX / (oc * 2))
        return ss_error_set(err, SS_ERR_LIMIT, "%s: image too large", path);
    unsigned char *px = malloc(w * h * oc * 2);
    unsigned char **rows = malloc(h * sizeof *rows);
    if (!px || !rows) {
        free(px);
        free(rows);
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
    }
    for (size_t i = 0; i < w * h; i++)
        for (size_t c = 0; c < oc; c++) {
            float v = c < nc ? img->data[i * nc + c] : 0.0f;
            v = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; /* also maps NaN to 0 */
            uint32_t q = (uint32_t)(v * 65535.0f + 0.5f);
            unsigned char *o = px + (i * oc + c) * 2;
            o[0] = (unsigned char)(q >> 8); /* PNG samples are big-endian */
            o[1] = (unsigned char)(q & 0xff);
        }
    for (size_t y = 0; y < h; y++)
        rows[y] = px + y * w * oc * 2;
    ss_status st = write_png_rows(path, img->width, img->height, ctype, 16, rows, err);
    free(px);
    free(rows);
    return st;
}
