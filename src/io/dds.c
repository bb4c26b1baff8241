/* DirectDraw Surface cubemaps with the DX10 extension header (Microsoft, "DDS programming
 * guide": DDS_HEADER, DDS_HEADER_DXT10). Data order: face-major (+X -X +Y -Y +Z -Z, D3D's
 * TextureCube order), each face its whole mip chain, rows top to bottom, tightly packed. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/formats.h"
#include "io/limits.h"
#include "io/pixel.h"

enum {
    DDSD_CAPS = 0x1,
    DDSD_HEIGHT = 0x2,
    DDSD_WIDTH = 0x4,
    DDSD_PITCH = 0x8,
    DDSD_PIXELFORMAT = 0x1000,
    DDSD_MIPMAPCOUNT = 0x20000,
    DDPF_FOURCC = 0x4,
    DDSCAPS_COMPLEX = 0x8,
    DDSCAPS_TEXTURE = 0x1000,
    DDSCAPS_MIPMAP = 0x400000,
    DDSCAPS2_CUBEMAP = 0x200,
    DDSCAPS2_CUBEMAP_ALLFACES = 0xFC00, /* +X -X +Y -Y +Z -Z bits */
    DXGI_FORMAT_R32G32B32A32_FLOAT = 2,
    DXGI_FORMAT_R16G16B16A16_FLOAT = 10,
    D3D10_RESOURCE_DIMENSION_TEXTURE2D = 3,
    DDS_RESOURCE_MISC_TEXTURECUBE = 0x4
};

#define DDS_BYTES 148u /* magic 4 + DDS_HEADER 124 + DDS_HEADER_DXT10 20 */

static uint32_t fourcc(const char *s)
{
    return (uint32_t)(unsigned char)s[0] | ((uint32_t)(unsigned char)s[1] << 8) |
           ((uint32_t)(unsigned char)s[2] << 16) | ((uint32_t)(unsigned char)s[3] << 24);
}

ss_status ss_write_dds_cube(const char *path, const ss_cubemap *cm, const ss_save_options *opt, ss_error *err)
{
    if (!path || !cm || !cm->data || cm->size < 1 || cm->levels < 1 || cm->levels > ss_full_chain_levels(cm->size))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid cubemap to write", path ? path : "(null)");
    ss_pixel_format pixel = opt ? opt->pixel : SS_PIXEL_RGBA16F;
    uint32_t dxgi;
    if (pixel == SS_PIXEL_RGBA16F)
        dxgi = DXGI_FORMAT_R16G16B16A16_FLOAT;
    else if (pixel == SS_PIXEL_RGBA32F)
        dxgi = DXGI_FORMAT_R32G32B32A32_FLOAT;
    else
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: DDS output supports rgba16f and rgba32f only", path);
    size_t bpp = ss_pixel_bytes(pixel);
    unsigned char h[DDS_BYTES];
    memset(h, 0, sizeof h);
    ss_put_u32(h, fourcc("DDS "));
    unsigned char *d = h + 4;
    ss_put_u32(d + 0, 124);
    ss_put_u32(d + 4, DDSD_CAPS | DDSD_HEIGHT | DDSD_WIDTH | DDSD_PITCH | DDSD_PIXELFORMAT | DDSD_MIPMAPCOUNT);
    ss_put_u32(d + 8, (uint32_t)cm->size);
    ss_put_u32(d + 12, (uint32_t)cm->size);
    ss_put_u32(d + 16, (uint32_t)((size_t)cm->size * bpp)); /* row pitch */
    ss_put_u32(d + 20, 0);
    ss_put_u32(d + 24, (uint32_t)cm->levels);
    /* ddspf at 72: size 32, FOURCC "DX10" */
    ss_put_u32(d + 72, 32);
    ss_put_u32(d + 76, DDPF_FOURCC);
    ss_put_u32(d + 80, fourcc("DX10"));
    ss_put_u32(d + 104, DDSCAPS_COMPLEX | DDSCAPS_TEXTURE | (cm->levels > 1 ? DDSCAPS_MIPMAP : 0));
    ss_put_u32(d + 108, DDSCAPS2_CUBEMAP | DDSCAPS2_CUBEMAP_ALLFACES);
    unsigned char *x = h + 128;
    ss_put_u32(x + 0, dxgi);
    ss_put_u32(x + 4, D3D10_RESOURCE_DIMENSION_TEXTURE2D);
    ss_put_u32(x + 8, DDS_RESOURCE_MISC_TEXTURECUBE);
    ss_put_u32(x + 12, 1); /* arraySize: one cube */
    ss_put_u32(x + 16, 0); /* miscFlags2: alpha mode unknown */

    size_t w0 = (size_t)cm->size;
    unsigned char *buf = malloc(w0 * bpp);
    if (!buf)
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
    ss_atomic_file af;
    ss_status st = ss_atomic_open(&af, path, err);
    if (st != SS_OK) {
        free(buf);
        return st;
    }
    int ok = fwrite(h, 1, sizeof h, af.fp) == sizeof h;
    for (int f = 0; ok && f < 6; f++)
        for (int k = 0; ok && k < cm->levels; k++) {
            if (!cm->level[k]) {
                ss_atomic_abort(&af);
                free(buf);
                return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: cubemap level %d has no data", path, k);
            }
            size_t w = (size_t)ss_level_size(cm->size, k);
            const float *face = ss_cubemap_face(cm, k, f);
            for (size_t y = 0; ok && y < w; y++) {
                ss_pack_texels(pixel, face + y * w * 4, 4, w, buf);
                ok = fwrite(buf, bpp, w, af.fp) == w;
            }
        }
    free(buf);
    if (!ok) {
        int e = errno;
        ss_atomic_abort(&af);
        return ss_error_set(err, SS_ERR_IO, "%s: write failed: %s", path, strerror(e));
    }
    return ss_atomic_commit(&af, err);
}

ss_status ss_read_dds(const char *path, const ss_limits *lim, int all_levels, ss_cubemap *out, ss_error *err)
{
    memset(out, 0, sizeof *out);
    ss_limits L;
    ss_limits_resolve(lim, &L);
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    ss_status st = SS_OK;
    unsigned char *buf = NULL;
    unsigned char h[DDS_BYTES];
    uint64_t fsize = 0;
    if (fseeko(fp, 0, SEEK_END) == 0) {
        off_t e = ftello(fp);
        fsize = e > 0 ? (uint64_t)e : 0;
    }
    rewind(fp);
    size_t got = fread(h, 1, sizeof h, fp);
    if (got < 128 || ss_get_u32(h) != fourcc("DDS ") || ss_get_u32(h + 4) != 124 || ss_get_u32(h + 4 + 72) != 32) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: not a DDS file (bad magic or header size)", path);
        goto done;
    }
    const unsigned char *d = h + 4, *x = h + 128;
    if (!(ss_get_u32(d + 76) & DDPF_FOURCC) || ss_get_u32(d + 80) != fourcc("DX10")) {
        st = ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: only DDS files with the DX10 header are supported", path);
        goto done;
    }
    if (got < DDS_BYTES) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: truncated DDS DX10 header", path);
        goto done;
    }
    uint32_t height = ss_get_u32(d + 8), width = ss_get_u32(d + 12), mips = ss_get_u32(d + 24);
    uint32_t caps2 = ss_get_u32(d + 108);
    uint32_t dxgi = ss_get_u32(x), dim = ss_get_u32(x + 4), misc = ss_get_u32(x + 8), arr = ss_get_u32(x + 12);
    ss_pixel_format pixel;
    if (dxgi == DXGI_FORMAT_R16G16B16A16_FLOAT)
        pixel = SS_PIXEL_RGBA16F;
    else if (dxgi == DXGI_FORMAT_R32G32B32A32_FLOAT)
        pixel = SS_PIXEL_RGBA32F;
    else {
        st = ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: DXGI format %u is not supported (10 RGBA16F, 2 RGBA32F)",
                          path, dxgi);
        goto done;
    }
    if (dim != D3D10_RESOURCE_DIMENSION_TEXTURE2D || !(misc & DDS_RESOURCE_MISC_TEXTURECUBE) ||
        (caps2 & (DDSCAPS2_CUBEMAP | DDSCAPS2_CUBEMAP_ALLFACES)) != (DDSCAPS2_CUBEMAP | DDSCAPS2_CUBEMAP_ALLFACES)) {
        st = ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: DDS file is not a cubemap with all six faces", path);
        goto done;
    }
    if (arr != 1) {
        st = ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: DDS cube arrays (arraySize %u) are not supported", path, arr);
        goto done;
    }
    if (width == 0 || width != height) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: DDS cube faces are %ux%u, not square", path, width, height);
        goto done;
    }
    if (width > (uint32_t)L.max_face_size) {
        st = ss_error_set(err, SS_ERR_LIMIT, "%s: DDS face size %u exceeds the limit %d", path, width, L.max_face_size);
        goto done;
    }
    int full = ss_full_chain_levels((int)width);
    if (!(ss_get_u32(d + 4) & DDSD_MIPMAPCOUNT) || mips == 0)
        mips = 1;
    if (mips > (uint32_t)full) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: DDS mip count %u exceeds the full chain of %d", path, mips, full);
        goto done;
    }
    size_t bpp = ss_pixel_bytes(pixel);
    uint64_t face_bytes = 0;
    for (uint32_t k = 0; k < mips; k++) {
        uint64_t w = (uint64_t)ss_level_size((int)width, (int)k);
        face_bytes += w * w * bpp;
    }
    if (fsize < DDS_BYTES + 6u * face_bytes) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: DDS file is truncated (%llu bytes, needs %llu)", path,
                          (unsigned long long)fsize, (unsigned long long)(DDS_BYTES + 6u * face_bytes));
        goto done;
    }
    int keep = all_levels ? (int)mips : 1;
    size_t need = ss_cubemap_bytes((int)width, all_levels ? (int)mips : full);
    if (need == 0 || need > L.max_bytes) {
        st = ss_error_set(err, SS_ERR_LIMIT, "%s: DDS cubemap of size %u needs more memory than the limit allows",
                          path, width);
        goto done;
    }
    st = ss_cubemap_alloc(out, (int)width, all_levels ? (int)mips : full, err);
    if (st != SS_OK)
        goto done;
    buf = malloc((size_t)width * bpp);
    if (!buf) {
        st = ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
        goto done;
    }
    for (int f = 0; f < 6; f++) {
        uint64_t off = DDS_BYTES + (uint64_t)f * face_bytes;
        for (int k = 0; k < keep; k++) {
            size_t w = (size_t)ss_level_size((int)width, k);
            if (fseeko(fp, (off_t)off, SEEK_SET) != 0) {
                st = ss_error_set(err, SS_ERR_IO, "%s: cannot seek in the DDS data", path);
                goto done;
            }
            float *face = ss_cubemap_face(out, k, f);
            for (size_t y = 0; y < w; y++) {
                if (fread(buf, bpp, w, fp) != w) {
                    st = ss_error_set(err, SS_ERR_FORMAT, "%s: truncated DDS data (face %d, level %d)", path, f, k);
                    goto done;
                }
                ss_unpack_texels(pixel, buf, w, face + y * w * 4);
            }
            off += (uint64_t)w * w * bpp;
        }
    }
done:
    if (st != SS_OK)
        ss_cubemap_free(out);
    free(buf);
    fclose(fp);
    return st;
}
