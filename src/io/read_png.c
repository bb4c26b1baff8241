/* PNG reader (8 and 16 bit) through stb_image; colour is sRGB-decoded to linear, alpha kept
 * linear. stbi_loadf is not used: it applies a plain 2.2 gamma, not the sRGB curve. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <stb_image.h>

#include "io/formats.h"
#include "io/limits.h"

static unsigned long be32(const unsigned char *b)
{
    return (unsigned long)b[0] << 24 | (unsigned long)b[1] << 16 | (unsigned long)b[2] << 8 | b[3];
}

/* Walks the chunk list before stb sees the file: stb trusts each chunk's declared length
 * (it grows its IDAT buffer to that size before reading), so a 100-byte file that claims a 2 GB
 * chunk would make it allocate 2 GB. Here every chunk must fit inside the file, IHDR must come
 * first, and the image data must be long enough to inflate to the declared image: deflate
 * expands at most ~1032:1 (RFC 1951: a 258-byte match per 2-bit code at best), so less data
 * than that can only be a truncated or forged file. */
static ss_status check_chunks(const char *path, FILE *fp, ss_error *err)
{
    if (fseek(fp, 0, SEEK_END) != 0)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot seek", path);
    long size = ftell(fp);
    if (size < 0 || fseek(fp, 8, SEEK_SET) != 0)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot seek", path);
    long pos = 8;
    unsigned long long idat = 0, raw_min = 0;
    int seen_ihdr = 0;
    for (;;) {
        unsigned char h[8];
        if (size - pos < 12 || fread(h, 1, 8, fp) != 8)
            return ss_error_set(err, SS_ERR_FORMAT, "%s: truncated PNG (no IEND chunk)", path);
        unsigned long len = be32(h);
        if (len > 0x7fffffffUL || (unsigned long long)len > (unsigned long long)(size - pos - 12))
            return ss_error_set(err, SS_ERR_FORMAT, "%s: PNG chunk '%.4s' at byte %ld claims %lu bytes, past the end of the file",
                                path, (const char *)h + 4, pos, len);
        if (!seen_ihdr) {
            unsigned char d[13];
            if (memcmp(h + 4, "IHDR", 4) != 0 || len != 13 || fread(d, 1, 13, fp) != 13)
                return ss_error_set(err, SS_ERR_FORMAT, "%s: PNG does not start with a valid IHDR chunk", path);
            static const int channels[7] = {1, 0, 3, 1, 2, 0, 4};
            int ch = d[9] <= 6 ? channels[d[9]] : 0;
            if (ch == 0)
                return ss_error_set(err, SS_ERR_FORMAT, "%s: invalid PNG colour type %d", path, d[9]);
            raw_min = ((unsigned long long)be32(d) * ch * d[8] + 7) / 8 * be32(d + 4);
            seen_ihdr = 1;
        } else if (memcmp(h + 4, "IDAT", 4) == 0) {
            idat += len;
        } else if (memcmp(h + 4, "IEND", 4) == 0) {
            break;
        }
        pos += 12 + (long)len;
        if (fseek(fp, pos, SEEK_SET) != 0)
            return ss_error_set(err, SS_ERR_IO, "%s: cannot seek", path);
    }
    if (idat * 1032 + 64 < raw_min)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: PNG holds %llu bytes of image data, too few for its declared size (truncated?)",
                            path, idat);
    return SS_OK;
}

/* IEC 61966-2-1 sRGB electro-optical transfer function. */
static float srgb_to_linear(double c)
{
    return (float)(c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4));
}

ss_status ss_read_png(const char *path, const ss_limits *lim, ss_image *out, ss_error *err)
{
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    ss_limits l;
    ss_status st;
    unsigned char head[8];
    memset(out, 0, sizeof *out);
    ss_limits_resolve(lim, &l);
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot open for reading", path);
    if (fread(head, 1, 8, fp) != 8 || memcmp(head, sig, 8) != 0) {
        fclose(fp);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: not a PNG file", path);
    }
    if ((st = check_chunks(path, fp, err)) != SS_OK) {
        fclose(fp);
        return st;
    }
    rewind(fp);
    int w = 0, h = 0, comp = 0;
    if (!stbi_info_from_file(fp, &w, &h, &comp)) {
        const char *why = stbi_failure_reason();
        fclose(fp);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: bad PNG header (%s)", path, why ? why : "unknown");
    }
    if ((st = ss_check_image_limits(path, w, h, &l, err)) != SS_OK) {
        fclose(fp);
        return st;
    }
    int w2 = 0, h2 = 0;
    /* 8-bit files come back scaled to 16 bits (v * 257), exactly representable. */
    stbi_us *px = stbi_load_from_file_16(fp, &w2, &h2, &comp, 4);
    fclose(fp);
    if (!px) {
        const char *why = stbi_failure_reason();
        return ss_error_set(err, SS_ERR_FORMAT, "%s: cannot decode PNG data (%s)", path, why ? why : "unknown");
    }
    if (w2 != w || h2 != h) {
        stbi_image_free(px);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: header size changed while decoding", path);
    }
    if ((st = ss_image_alloc(out, w, h, 4, err)) != SS_OK) {
        stbi_image_free(px);
        return st;
    }
    size_t n = (size_t)w * (size_t)h;
    for (size_t i = 0; i < n; i++) {
        for (int c = 0; c < 3; c++)
            out->data[i * 4 + c] = srgb_to_linear(px[i * 4 + c] / 65535.0);
        out->data[i * 4 + 3] = (float)(px[i * 4 + 3] / 65535.0);
    }
    stbi_image_free(px);
    return SS_OK;
}
