/* Radiance RGBE (.hdr) reader. stb_image (libstb) checks the header: magic, FORMAT and the
 * "-Y h +X w" resolution line; the pixels are decoded here, for two reasons:
 *
 *  - stb's RLE decoder never terminates on a file truncated inside a run-length scanline (at
 *    EOF its byte reader returns 0, and a zero count makes no progress), and its flat decoder
 *    reads uninitialised bytes past the end; here every read is bounds-checked;
 *  - stb decodes a mantissa m with exponent e as m * 2^(e - 136). Every encoder (Radiance's
 *    setcolr, stb_image_write, ...) truncates, so that value is the bottom of the interval
 *    the texel stood for and the image comes out 0.2-0.4 % dark. The decode below is the
 *    interval's centre, (m + 0.5) * 2^(e - 136): the convention of Ward's "Real Pixels"
 *    (Graphics Gems II), which Radiance's own colr_color implements (setcolr truncates). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <stb_image.h>

#include "io/formats.h"
#include "io/limits.h"

/* The pixel stream after the header, read with bounds checks. */
typedef struct rgbe_stream {
    const unsigned char *b;
    size_t n, p;
} rgbe_stream;

typedef enum rgbe_result { RGBE_OK = 0, RGBE_TRUNCATED, RGBE_BAD_RLE, RGBE_BAD_LENGTH } rgbe_result;

/* Moves past the header lines (up to the empty one) and the resolution line, the way stb read
 * them (lines as C strings: a NUL first byte ends the header too). 0 when the file ends first. */
static int skip_header(rgbe_stream *s)
{
    int empty_seen = 0;
    while (!empty_seen) {
        size_t start = s->p;
        while (s->p < s->n && s->b[s->p] != '\n')
            s->p++;
        if (s->p >= s->n)
            return 0;
        if (s->p == start || s->b[start] == 0)
            empty_seen = 1;
        s->p++;
    }
    while (s->p < s->n && s->b[s->p] != '\n') /* resolution line */
        s->p++;
    if (s->p >= s->n)
        return 0;
    s->p++;
    return 1;
}

/* One scanline of plain RGBE quadruples (Radiance's flat format). */
static rgbe_result read_flat_scanline(rgbe_stream *s, int width, unsigned char *row)
{
    size_t bytes = (size_t)width * 4;
    if (s->n - s->p < bytes)
        return RGBE_TRUNCATED;
    memcpy(row, s->b + s->p, bytes);
    s->p += bytes;
    return RGBE_OK;
}

/* One component (k) of a "new" RLE scanline: counts > 128 are runs of one byte, others are
 * literal spans; neither may cross the end of the row. */
static rgbe_result read_rle_component(rgbe_stream *s, int width, int k, unsigned char *row)
{
    int i = 0;
    while (i < width) {
        if (s->p >= s->n)
            return RGBE_TRUNCATED;
        int count = s->b[s->p++];
        int run = count > 128;
        if (run)
            count -= 128;
        if (count > width - i) /* a zero count is a no-op, as in Radiance and stb */
            return RGBE_BAD_RLE;
        if (s->n - s->p < (run ? 1u : (size_t)count))
            return RGBE_TRUNCATED;
        for (int z = 0; z < count; z++, i++)
            row[(size_t)i * 4 + (size_t)k] = s->b[run ? s->p : s->p + (size_t)z];
        s->p += run ? 1u : (size_t)count;
    }
    return RGBE_OK;
}

/* A scanline is run-length encoded when it starts 2, 2, then its length (high byte < 128) and
 * the row is 8 .. 32767 wide; otherwise it is flat, its first four bytes its first pixel (a
 * normalised pixel never starts 2, 2, < 128). Each scanline is told apart on its own, as
 * Radiance's freadcolrs does. */
static rgbe_result read_scanline(rgbe_stream *s, int width, unsigned char *row)
{
    if (width < 8 || width >= 32768)
        return read_flat_scanline(s, width, row);
    if (s->n - s->p < 4)
        return RGBE_TRUNCATED;
    const unsigned char *q = s->b + s->p;
    if (q[0] != 2 || q[1] != 2 || (q[2] & 0x80))
        return read_flat_scanline(s, width, row);
    if (((q[2] << 8) | q[3]) != width)
        return RGBE_BAD_LENGTH;
    s->p += 4;
    for (int k = 0; k < 4; k++) {
        rgbe_result r = read_rle_component(s, width, k, row);
        if (r != RGBE_OK)
            return r;
    }
    return RGBE_OK;
}

/* (m + 0.5) * 2^(e - 136) = (2m + 1) * 2^(e - 137): a 9-bit integer times a power of two, exact
 * in float down to e = 1 (2^-136 is above the smallest subnormal). e = 0 is an exact zero. */
static void rgbe_to_float(const unsigned char rgbe[4], float out[4])
{
    int e = rgbe[3];
    for (int c = 0; c < 3; c++)
        out[c] = e == 0 ? 0.0f : ldexpf((float)(2 * rgbe[c] + 1), e - 137);
    out[3] = 1.0f;
}

static ss_status decode_pixels(const char *path, rgbe_stream *s, ss_image *img, ss_error *err)
{
    static const char *const why[] = {"", "", "bad RLE data", "scanline length differs from the width"};
    int w = img->width, h = img->height;
    unsigned char *row = malloc((size_t)w * 4);
    if (!row)
        return ss_error_set(err, SS_ERR_NOMEM, "%s: cannot allocate a %d-pixel scanline", path, w);
    rgbe_result r = RGBE_OK;
    for (int j = 0; j < h && r == RGBE_OK; j++) {
        r = read_scanline(s, w, row);
        for (int i = 0; i < w && r == RGBE_OK; i++)
            rgbe_to_float(row + (size_t)i * 4, img->data + ((size_t)j * (size_t)w + (size_t)i) * 4);
    }
    free(row);
    if (r == RGBE_TRUNCATED)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: Radiance data is truncated", path);
    if (r != RGBE_OK)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: cannot decode Radiance data (%s)", path, why[r]);
    return SS_OK;
}

ss_status ss_read_hdr(const char *path, const ss_limits *lim, ss_image *out, ss_error *err)
{
    ss_limits l;
    ss_status st;
    memset(out, 0, sizeof *out);
    ss_limits_resolve(lim, &l);
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot open for reading", path);
    int w = 0, h = 0, comp = 0;
    /* stbi_info reads only the header: the size is checked before anything is decoded. */
    if (!stbi_is_hdr_from_file(fp)) {
        fclose(fp);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: not a Radiance .hdr file", path);
    }
    if (!stbi_info_from_file(fp, &w, &h, &comp)) {
        const char *why = stbi_failure_reason();
        fclose(fp);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: bad Radiance header (%s)", path, why ? why : "unknown");
    }
    if ((st = ss_check_image_limits(path, w, h, &l, err)) != SS_OK) {
        fclose(fp);
        return st;
    }
    if (fseek(fp, 0, SEEK_END) != 0) {
        fclose(fp);
        return ss_error_set(err, SS_ERR_IO, "%s: cannot seek", path);
    }
    long fsize = ftell(fp);
    /* RLE never expands RGBE data by more than 129/128 plus 4 bytes a row; allow a margin. */
    unsigned long long cap = (unsigned long long)w * (unsigned long long)h * 8ULL + (unsigned long long)h * 8ULL +
                             (1ULL << 20);
    if (fsize < 0 || (unsigned long long)fsize > cap) {
        fclose(fp);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: file size %ld does not fit a %dx%d Radiance image", path,
                            fsize, w, h);
    }
    unsigned char *buf = malloc(fsize > 0 ? (size_t)fsize : 1);
    if (!buf) {
        fclose(fp);
        return ss_error_set(err, SS_ERR_NOMEM, "%s: cannot allocate %ld bytes", path, fsize);
    }
    rewind(fp);
    size_t got = fread(buf, 1, (size_t)fsize, fp);
    fclose(fp);
    if (got != (size_t)fsize) {
        free(buf);
        return ss_error_set(err, SS_ERR_IO, "%s: read error", path);
    }
    rgbe_stream s = {buf, got, 0};
    if (!skip_header(&s)) {
        free(buf);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: Radiance data is truncated", path);
    }
    if ((st = ss_image_alloc(out, w, h, 4, err)) != SS_OK) {
        free(buf);
        return st;
    }
    st = decode_pixels(path, &s, out, err);
    free(buf);
    if (st != SS_OK)
        ss_image_free(out);
    return st;
}
