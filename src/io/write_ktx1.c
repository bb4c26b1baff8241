/* Filament's IBL files: KTX 1.1 cubemaps as cmgen --format=ktx writes them, and sh.txt.
 *
 * KTX 1.1 (Khronos, "KTX File Format Specification" 1.1): identifier (12) | 13 x u32 header
 * (endianness 0x04030201, glType, glTypeSize, glFormat, glInternalFormat, glBaseInternalFormat,
 * width, height, depth 0, array elements 0, faces 6, mip levels, key/value bytes) | key/value
 * pairs (u32 size of "key\0value\0", then padding to 4) | per level: u32 imageSize (one face),
 * the 6 faces +X -X +Y -Y +Z -Z each padded to 4, rows top to bottom.
 * The header values are those of cmgen 1.9 (Debian's libfilament-tools): glType = glInternalFormat
 * = glBaseInternalFormat = GL_R11F_G11F_B10F (0x8C3A), glTypeSize 1, glFormat GL_RGB, texels the
 * packed 11/11/10 floats (R in the low bits: VK_FORMAT_B10G11R11_UFLOAT_PACK32's layout). The
 * "sh" value is the 9 pre-scaled bands, "r g b\n" each (cmgen's iblRoughnessPrefilter). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/formats.h"
#include "io/pixel.h"
#include "splitsum/engines.h"

static const unsigned char ktx1_id[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x31, 0x31, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};

enum { GL_RGB = 0x1907, GL_R11F_G11F_B10F = 0x8C3A };

static int put_u32(FILE *fp, uint32_t v)
{
    unsigned char b[4];
    ss_put_u32(b, v);
    return fwrite(b, 1, 4, fp) == 4;
}

/* The sh value: 9 lines "r g b" of Filament's pre-scaled bands. */
static int sh_value(const ss_sh *sh, char *buf, size_t n)
{
    double f[9][3];
    ss_sh_filament(sh, f);
    size_t len = 0;
    for (int i = 0; i < 9; i++) {
        int w = snprintf(buf + len, n - len, "%.9g %.9g %.9g\n", f[i][0], f[i][1], f[i][2]);
        if (w < 0 || (size_t)w >= n - len)
            return -1;
        len += (size_t)w;
    }
    return (int)len;
}

ss_status ss_save_filament_ktx(const char *path, const ss_cubemap *cm, const ss_sh *sh, ss_error *err)
{
    if (!path || !cm || !cm->data || cm->size < 1 || cm->levels < 1)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: no cubemap to write", path ? path : "(null)");
    if (sh && sh->bands < 3)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: Filament's sh needs 3 bands", path);
    char value[1024];
    int vlen = sh ? sh_value(sh, value, sizeof value) : 0;
    if (vlen < 0)
        return ss_error_set(err, SS_ERR_LIMIT, "%s: sh metadata does not fit", path);
    uint32_t kv_size = sh ? 3u + (uint32_t)vlen + 1u : 0u; /* "sh\0" + value + NUL */
    uint32_t kv_bytes = sh ? 4u + ((kv_size + 3u) & ~3u) : 0u;
    ss_atomic_file af;
    ss_status st = ss_atomic_open(&af, path, err);
    if (st != SS_OK)
        return st;
    unsigned char *px = malloc((size_t)cm->size * cm->size * 4); /* one packed face */
    if (!px) {
        ss_atomic_abort(&af);
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
    }
    FILE *fp = af.fp;
    const uint32_t header[13] = {0x04030201u, GL_R11F_G11F_B10F, 1, GL_RGB, GL_R11F_G11F_B10F, GL_R11F_G11F_B10F,
                                 (uint32_t)cm->size, (uint32_t)cm->size, 0, 0, 6, (uint32_t)cm->levels, kv_bytes};
    int ok = fwrite(ktx1_id, 1, sizeof ktx1_id, fp) == sizeof ktx1_id;
    for (int i = 0; ok && i < 13; i++)
        ok = put_u32(fp, header[i]);
    if (ok && sh) {
        static const unsigned char zeros[4] = {0};
        ok = put_u32(fp, kv_size) && fwrite("sh", 1, 3, fp) == 3 && fwrite(value, 1, (size_t)vlen + 1, fp) == (size_t)vlen + 1 &&
             fwrite(zeros, 1, ((kv_size + 3u) & ~3u) - kv_size, fp) == ((kv_size + 3u) & ~3u) - kv_size;
    }
    for (int k = 0; ok && k < cm->levels; k++) {
        int w = ss_level_size(cm->size, k);
        size_t bytes = (size_t)w * w * 4; /* a multiple of 4: no cube or mip padding */
        ok = put_u32(fp, (uint32_t)bytes);
        for (int f = 0; ok && f < 6; f++) {
            ss_pack_texels(SS_PIXEL_B10G11R11, ss_cubemap_face(cm, k, f), 4, (size_t)w * w, px);
            ok = fwrite(px, 1, bytes, fp) == bytes;
        }
    }
    free(px);
    if (!ok) {
        ss_atomic_abort(&af);
        return ss_error_set(err, SS_ERR_IO, "%s: write failed", path);
    }
    return ss_atomic_commit(&af, err);
}

ss_status ss_save_filament_sh_text(const char *path, const ss_sh *sh, ss_error *err)
{
    if (!path || !sh || sh->bands < 3)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: Filament's sh.txt needs 3 bands", path ? path : "(null)");
    double f[9][3];
    ss_sh_filament(sh, f);
    ss_atomic_file af;
    ss_status st = ss_atomic_open(&af, path, err);
    if (st != SS_OK)
        return st;
    static const char *const names[9] = {"L00", "L1-1", "L10", "L11", "L2-2", "L2-1", "L20", "L21", "L22"};
    int ok = 1;
    for (int i = 0; ok && i < 9; i++)
        ok = fprintf(af.fp, "(%18.15f, %18.15f, %18.15f); // %s, irradiance, pre-scaled base\n", f[i][0], f[i][1],
                     f[i][2], names[i]) > 0;
    if (!ok) {
        ss_atomic_abort(&af);
        return ss_error_set(err, SS_ERR_IO, "%s: write failed", path);
    }
    return ss_atomic_commit(&af, err);
}
