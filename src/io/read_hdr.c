/* Radiance RGBE (.hdr) reader through stb_image (libstb provides the implementation).
 *
 * stb_image's RLE decoder never terminates on a file truncated inside a run-length scanline
 * (at EOF its byte reader returns 0, and a zero count makes no progress), so the file is read
 * into memory and its scanline structure walked first, exactly as stb will walk it; only a
 * stream that stays inside the buffer is handed to stbi_loadf_from_memory. */
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <stb_image.h>

#include "io/formats.h"
#include "io/layouts.h"

/* Follows stb_image 2.x's stbi__hdr_load: header lines up to an empty line, the resolution
 * line, then either flat RGBE (safe: stb reads a fixed count of bytes) or "new" RLE scanlines.
 * Returns 0 when stb would read past the end of the buffer. */
static int rle_stream_complete(const unsigned char *b, size_t n, int width, int height)
{
    size_t p = 0;
    int empty_seen = 0;
    while (!empty_seen) { /* header lines; the first is the magic */
        size_t start = p;
        while (p < n && b[p] != '\n')
            p++;
        if (p >= n)
            return 0;
        if (p == start || b[start] == 0) /* stb reads lines as C strings: a NUL first byte is empty */
            empty_seen = 1;
        p++;
    }
    while (p < n && b[p] != '\n') /* resolution line */
        p++;
    if (p >= n)
        return 0;
    p++;
    if (width < 8 || width >= 32768)
        return 1;
    for (int j = 0; j < height; j++) {
        if (n - p < 4)
            return 0;
        if (b[p] != 2 || b[p + 1] != 2 || (b[p + 2] & 0x80))
            return 1; /* stb switches to flat decoding here */
        int len = (b[p + 2] << 8) | b[p + 3];
        p += 4;
        if (len != width)
            return 1; /* stb reports the corrupt length itself */
        for (int k = 0; k < 4; k++) {
            int i = 0;
            while (i < width) {
                if (p >= n)
                    return 0;
                int count = b[p++];
                if (count > 128) {
                    count -= 128;
                    if (count > width - i)
                        return 1; /* stb reports it */
                    if (p >= n)
                        return 0;
                    p++;
                } else {
                    if (count > width - i)
                        return 1;
                    if (n - p < (size_t)count)
                        return 0;
                    p += (size_t)count;
                }
                i += count;
            }
        }
    }
    return 1;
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
    if (fsize < 0 || fsize > INT_MAX || (unsigned long long)fsize > cap) {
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
    if (!rle_stream_complete(buf, got, w, h)) {
        free(buf);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: Radiance data is truncated", path);
    }
    int w2 = 0, h2 = 0;
    float *px = stbi_loadf_from_memory(buf, (int)got, &w2, &h2, &comp, 4);
    free(buf);
    if (!px) {
        const char *why = stbi_failure_reason();
        return ss_error_set(err, SS_ERR_FORMAT, "%s: cannot decode Radiance data (%s)", path,
                            why ? why : "unknown");
    }
    if (w2 != w || h2 != h) {
        stbi_image_free(px);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: header size changed while decoding", path);
    }
    if ((st = ss_image_alloc(out, w, h, 4, err)) != SS_OK) {
        stbi_image_free(px);
        return st;
    }
    memcpy(out->data, px, (size_t)w * (size_t)h * 4 * sizeof(float));
    stbi_image_free(px);
    return SS_OK;
}
