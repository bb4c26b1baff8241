/* PNG reader (8 and 16 bit) through stb_image; colour is sRGB-decoded to linear, alpha kept
 * linear. stbi_loadf is not used: it applies a plain 2.2 gamma, not the sRGB curve. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <stb_image.h>

#include "io/formats.h"
#include "io/layouts.h"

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
