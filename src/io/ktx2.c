/* KTX 2.0 cubemaps and 2D textures (Khronos, "KTX File Format Specification" 2.0).
 *
 * File layout written here (every offset little-endian):
 *   identifier (12) | header (9 x u32) | index (dfd, kvd: 4 x u32; sgd: 2 x u64)
 *   | level index (levelCount x {byteOffset, byteLength, uncompressedByteLength}: u64)
 *   | DFD (dfdTotalSize + one basic descriptor block) | key/value data
 *   | mip levels, smallest (levelCount - 1) first, level 0 last, each aligned to
 *     lcm(texel block size, 4) with zero mipPadding.
 * A cube level holds the faces +X -X +Y -Y +Z -Z, each face's rows top to bottom
 * (KTXorientation "rd"), rows tightly packed. No supercompression. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/formats.h"
#include "io/limits.h"
#include "io/pixel.h"

#ifndef SPLITSUM_VERSION
#define SPLITSUM_VERSION "0.1.0"
#endif

static const unsigned char ktx2_id[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};

enum {
    VK_R16G16_SFLOAT = 83,
    VK_R16G16B16A16_SFLOAT = 97,
    VK_R32G32_SFLOAT = 103,
    VK_R32G32B32A32_SFLOAT = 109,
    VK_B10G11R11_UFLOAT_PACK32 = 122,
    VK_E5B9G9R9_UFLOAT_PACK32 = 123
};

/* Khronos Data Format Specification 1.3 constants (basic descriptor block). */
enum {
    KHR_DF_MODEL_RGBSDA = 1,
    KHR_DF_PRIMARIES_BT709 = 1,
    KHR_DF_TRANSFER_LINEAR = 1,
    KHR_DF_CHANNEL_R = 0,
    KHR_DF_CHANNEL_G = 1,
    KHR_DF_CHANNEL_B = 2,
    KHR_DF_CHANNEL_A = 15,
    KHR_DF_QUAL_EXPONENT = 0x20,
    KHR_DF_QUAL_SIGNED = 0x40,
    KHR_DF_QUAL_FLOAT = 0x80
};

#define HEADER_BYTES 80u
#define LEVEL_ENTRY_BYTES 24u
#define FLOAT_BITS_ONE 0x3F800000u
#define FLOAT_BITS_MINUS_ONE 0xBF800000u

typedef struct dfd_sample {
    unsigned bit_offset, bit_length, channel_type;
    uint32_t lower, upper;
} dfd_sample;

typedef struct vk_info {
    uint32_t vk;
    ss_pixel_format pixel;
    uint32_t type_size;
    int nsamples;
    dfd_sample s[6];
} vk_info;

#define SF (KHR_DF_QUAL_FLOAT | KHR_DF_QUAL_SIGNED)
static const vk_info vk_formats[] = {
    {VK_R16G16B16A16_SFLOAT, SS_PIXEL_RGBA16F, 2, 4,
     {{0, 16, KHR_DF_CHANNEL_R | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE},
      {16, 16, KHR_DF_CHANNEL_G | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE},
      {32, 16, KHR_DF_CHANNEL_B | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE},
      {48, 16, KHR_DF_CHANNEL_A | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE}}},
    {VK_R32G32B32A32_SFLOAT, SS_PIXEL_RGBA32F, 4, 4,
     {{0, 32, KHR_DF_CHANNEL_R | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE},
      {32, 32, KHR_DF_CHANNEL_G | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE},
      {64, 32, KHR_DF_CHANNEL_B | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE},
      {96, 32, KHR_DF_CHANNEL_A | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE}}},
    {VK_B10G11R11_UFLOAT_PACK32, SS_PIXEL_B10G11R11, 4, 3,
     {{0, 11, KHR_DF_CHANNEL_R | KHR_DF_QUAL_FLOAT, 0, FLOAT_BITS_ONE},
      {11, 11, KHR_DF_CHANNEL_G | KHR_DF_QUAL_FLOAT, 0, FLOAT_BITS_ONE},
      {22, 10, KHR_DF_CHANNEL_B | KHR_DF_QUAL_FLOAT, 0, FLOAT_BITS_ONE}}},
    /* Shared exponent: a mantissa sample and an exponent sample per channel (the Khronos Data
     * Format Specification's RGB9E5 example: mantissa upper 8448, exponent bias 15, max 31). */
    {VK_E5B9G9R9_UFLOAT_PACK32, SS_PIXEL_E5B9G9R9, 4, 6,
     {{0, 9, KHR_DF_CHANNEL_R, 0, 8448},
      {27, 5, KHR_DF_CHANNEL_R | KHR_DF_QUAL_EXPONENT, 15, 31},
      {9, 9, KHR_DF_CHANNEL_G, 0, 8448},
      {27, 5, KHR_DF_CHANNEL_G | KHR_DF_QUAL_EXPONENT, 15, 31},
      {18, 9, KHR_DF_CHANNEL_B, 0, 8448},
      {27, 5, KHR_DF_CHANNEL_B | KHR_DF_QUAL_EXPONENT, 15, 31}}},
    {VK_R16G16_SFLOAT, SS_PIXEL_RG16F, 2, 2,
     {{0, 16, KHR_DF_CHANNEL_R | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE},
      {16, 16, KHR_DF_CHANNEL_G | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE}}},
    {VK_R32G32_SFLOAT, SS_PIXEL_RG32F, 4, 2,
     {{0, 32, KHR_DF_CHANNEL_R | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE},
      {32, 32, KHR_DF_CHANNEL_G | SF, FLOAT_BITS_MINUS_ONE, FLOAT_BITS_ONE}}},
};
#undef SF

static const vk_info *info_for_pixel(ss_pixel_format p)
{
    for (size_t i = 0; i < sizeof vk_formats / sizeof vk_formats[0]; i++)
        if (vk_formats[i].pixel == p)
            return &vk_formats[i];
    return NULL;
}

static const vk_info *info_for_vk(uint32_t vk)
{
    for (size_t i = 0; i < sizeof vk_formats / sizeof vk_formats[0]; i++)
        if (vk_formats[i].vk == vk)
            return &vk_formats[i];
    return NULL;
}

static uint32_t dfd_bytes(const vk_info *vi)
{
    return 4u + 24u + 16u * (uint32_t)vi->nsamples;
}

static void build_dfd(const vk_info *vi, unsigned char *p)
{
    uint32_t total = dfd_bytes(vi);
    memset(p, 0, total);
    ss_put_u32(p, total);
    /* vendorId 0 (Khronos) and descriptorType 0 (basic) share the first word. */
    ss_put_u32(p + 4, 0);
    ss_put_u16(p + 8, 2); /* versionNumber: KDFS 1.3 */
    ss_put_u16(p + 10, total - 4u);
    p[12] = KHR_DF_MODEL_RGBSDA;
    p[13] = KHR_DF_PRIMARIES_BT709;
    p[14] = KHR_DF_TRANSFER_LINEAR;
    p[15] = 0; /* flags: straight alpha */
    /* texelBlockDimension0..3 = 0 (1x1x1x1) at 16..19; bytesPlane0 at 20. */
    p[20] = (unsigned char)ss_pixel_bytes(vi->pixel);
    for (int i = 0; i < vi->nsamples; i++) {
        unsigned char *s = p + 28 + 16 * i;
        ss_put_u16(s, vi->s[i].bit_offset);
        s[2] = (unsigned char)(vi->s[i].bit_length - 1u);
        s[3] = (unsigned char)vi->s[i].channel_type;
        /* samplePosition0..3 = 0 */
        ss_put_u32(s + 8, vi->s[i].lower);
        ss_put_u32(s + 12, vi->s[i].upper);
    }
}

/* ---- key/value data ---- */

typedef struct kv_entry {
    const char *key, *value;
} kv_entry;

static int kv_cmp(const void *a, const void *b)
{
    return strcmp(((const kv_entry *)a)->key, ((const kv_entry *)b)->key);
}

/* Builds the sorted, padded key/value block into *out (malloc'd). */
static ss_status build_kvd(const char *path, const ss_save_options *opt, unsigned char **out, uint32_t *len,
                           ss_error *err)
{
    int extra = opt ? opt->kv_count : 0;
    if (extra < 0 || extra > 4096 || (extra > 0 && !opt->kv))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid key/value list (%d entries)", path, extra);
    size_t n = (size_t)extra + 2;
    kv_entry *e = malloc(n * sizeof *e);
    if (!e)
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory for key/value data", path);
    e[0].key = "KTXorientation";
    e[0].value = "rd";
    e[1].key = "KTXwriter";
    e[1].value = "splitsum " SPLITSUM_VERSION;
    for (int i = 0; i < extra; i++) {
        if (!opt->kv[i].key || !opt->kv[i].key[0] || !opt->kv[i].value) {
            free(e);
            return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: key/value entry %d has no key or value", path, i);
        }
        e[2 + i] = (kv_entry){opt->kv[i].key, opt->kv[i].value};
    }
    qsort(e, n, sizeof *e, kv_cmp);
    uint64_t total = 0;
    for (size_t i = 0; i < n; i++) {
        if (i > 0 && strcmp(e[i - 1].key, e[i].key) == 0) {
            ss_status st = ss_error_set(err, SS_ERR_INVALID_ARG, "%s: duplicate key '%s' in key/value data",
                                        path, e[i].key);
            free(e);
            return st;
        }
        uint64_t l = (uint64_t)strlen(e[i].key) + strlen(e[i].value) + 2u;
        total += 4u + ((l + 3u) & ~(uint64_t)3u);
        if (total > (1u << 24)) {
            free(e);
            return ss_error_set(err, SS_ERR_LIMIT, "%s: key/value data larger than 16 MiB", path);
        }
    }
    unsigned char *buf = calloc(1, (size_t)total);
    if (!buf) {
        free(e);
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory for key/value data", path);
    }
    size_t off = 0;
    for (size_t i = 0; i < n; i++) {
        size_t kl = strlen(e[i].key), vl = strlen(e[i].value);
        uint32_t l = (uint32_t)(kl + vl + 2u);
        ss_put_u32(buf + off, l);
        memcpy(buf + off + 4, e[i].key, kl);     /* followed by its NUL (calloc) */
        memcpy(buf + off + 4 + kl + 1, e[i].value, vl); /* the value is written with its NUL */
        off += 4u + ((l + 3u) & ~3u);
    }
    free(e);
    *out = buf;
    *len = (uint32_t)total;
    return SS_OK;
}

/* ---- writer ---- */

typedef struct ktx2_source {
    int width, height, faces, levels;
    int channels;                  /* floats per texel in data */
    const float *data[SS_MAX_LEVELS]; /* level k: faces * w * h texels */
} ktx2_source;

/* lcm(texel block size, 4): the KTX2 level alignment for uncompressed formats. */
static uint64_t level_alignment(size_t bpp)
{
    uint64_t a = bpp, b = 4;
    while (b) {
        uint64_t t = a % b;
        a = b;
        b = t;
    }
    return (uint64_t)bpp / a * 4u;
}

static uint64_t align_up(uint64_t v, uint64_t a)
{
    return (v + a - 1u) / a * a;
}

static int write_bytes(FILE *fp, const void *p, size_t n)
{
    return n == 0 || fwrite(p, 1, n, fp) == n;
}

static ss_status write_ktx2(const char *path, const ktx2_source *src, const ss_save_options *opt, ss_error *err)
{
    ss_pixel_format pixel = opt ? opt->pixel : SS_PIXEL_RGBA16F;
    const vk_info *vi = info_for_pixel(pixel);
    if (!vi)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: unknown pixel format %d", path, (int)pixel);
    size_t bpp = ss_pixel_bytes(pixel);
    uint64_t align = level_alignment(bpp);

    unsigned char *kvd = NULL;
    uint32_t kvd_len = 0;
    ss_status st = build_kvd(path, opt, &kvd, &kvd_len, err);
    if (st != SS_OK)
        return st;

    int L = src->levels;
    uint64_t level_off[SS_MAX_LEVELS], level_len[SS_MAX_LEVELS];
    uint32_t dfd_off = HEADER_BYTES + LEVEL_ENTRY_BYTES * (uint32_t)L;
    uint32_t dfd_len = dfd_bytes(vi);
    uint32_t kvd_off = dfd_off + dfd_len;
    uint64_t pos = (uint64_t)kvd_off + kvd_len;
    for (int k = L - 1; k >= 0; k--) {
        uint64_t w = (uint64_t)(src->width >> k ? src->width >> k : 1);
        uint64_t h = (uint64_t)(src->height >> k ? src->height >> k : 1);
        pos = align_up(pos, align);
        level_off[k] = pos;
        level_len[k] = w * h * (uint64_t)src->faces * bpp;
        pos += level_len[k];
    }

    unsigned char head[HEADER_BYTES + LEVEL_ENTRY_BYTES * SS_MAX_LEVELS + 4 + 24 + 16 * 6];
    memset(head, 0, sizeof head);
    memcpy(head, ktx2_id, sizeof ktx2_id);
    ss_put_u32(head + 12, vi->vk);
    ss_put_u32(head + 16, vi->type_size);
    ss_put_u32(head + 20, (uint32_t)src->width);
    ss_put_u32(head + 24, (uint32_t)src->height);
    ss_put_u32(head + 28, 0); /* pixelDepth */
    ss_put_u32(head + 32, 0); /* layerCount: not an array */
    ss_put_u32(head + 36, (uint32_t)src->faces);
    ss_put_u32(head + 40, (uint32_t)L);
    ss_put_u32(head + 44, 0); /* supercompressionScheme: none */
    ss_put_u32(head + 48, dfd_off);
    ss_put_u32(head + 52, dfd_len);
    ss_put_u32(head + 56, kvd_off);
    ss_put_u32(head + 60, kvd_len);
    ss_put_u64(head + 64, 0); /* sgd */
    ss_put_u64(head + 72, 0);
    for (int k = 0; k < L; k++) {
        unsigned char *e = head + HEADER_BYTES + LEVEL_ENTRY_BYTES * (unsigned)k;
        ss_put_u64(e, level_off[k]);
        ss_put_u64(e + 8, level_len[k]);
        ss_put_u64(e + 16, level_len[k]);
    }
    build_dfd(vi, head + dfd_off);

    enum { CHUNK = 16384 };
    unsigned char *buf = malloc(CHUNK * bpp);
    if (!buf) {
        free(kvd);
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
    }
    ss_atomic_file af;
    st = ss_atomic_open(&af, path, err);
    if (st != SS_OK) {
        free(kvd);
        free(buf);
        return st;
    }
    int ok = write_bytes(af.fp, head, dfd_off + dfd_len) && write_bytes(af.fp, kvd, kvd_len);
    uint64_t at = (uint64_t)kvd_off + kvd_len;
    static const unsigned char zeros[16] = {0};
    for (int k = L - 1; ok && k >= 0; k--) {
        if (level_off[k] > at)
            ok = write_bytes(af.fp, zeros, (size_t)(level_off[k] - at));
        size_t texels = (size_t)(level_len[k] / bpp);
        const float *d = src->data[k];
        for (size_t t = 0; ok && t < texels; t += CHUNK) {
            size_t n = texels - t < CHUNK ? texels - t : CHUNK;
            ss_pack_texels(pixel, d + t * (size_t)src->channels, src->channels, n, buf);
            ok = write_bytes(af.fp, buf, n * bpp);
        }
        at = level_off[k] + level_len[k];
    }
    free(kvd);
    free(buf);
    if (!ok) {
        int e = errno;
        ss_atomic_abort(&af);
        return ss_error_set(err, SS_ERR_IO, "%s: write failed: %s", path, strerror(e));
    }
    return ss_atomic_commit(&af, err);
}

ss_status ss_write_ktx2_cube(const char *path, const ss_cubemap *cm, const ss_save_options *opt, ss_error *err)
{
    if (!path || !cm || !cm->data || cm->size < 1 || cm->levels < 1 || cm->levels > ss_full_chain_levels(cm->size))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid cubemap to write", path ? path : "(null)");
    ktx2_source src = {cm->size, cm->size, 6, cm->levels, 4, {0}};
    for (int k = 0; k < cm->levels; k++) {
        if (!cm->level[k])
            return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: cubemap level %d has no data", path, k);
        src.data[k] = cm->level[k];
    }
    return write_ktx2(path, &src, opt, err);
}

ss_status ss_write_ktx2_2d(const char *path, const ss_image *img, const ss_save_options *opt, ss_error *err)
{
    if (!path || !img || !img->data || img->width < 1 || img->height < 1 || img->channels < 1 || img->channels > 4)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid image to write", path ? path : "(null)");
    ktx2_source src = {img->width, img->height, 1, 1, img->channels, {img->data}};
    return write_ktx2(path, &src, opt, err);
}

/* ---- reader ---- */

static int read_at(FILE *fp, uint64_t off, void *p, size_t n)
{
    if (off > (uint64_t)INT64_MAX || fseeko(fp, (off_t)off, SEEK_SET) != 0)
        return 0;
    return n == 0 || fread(p, 1, n, fp) == n;
}

/* Finds `key` in a key/value block and copies its value (without the NUL) into out. */
static ss_status find_kv(const char *path, const unsigned char *kvd, uint32_t len, const char *key, char *out,
                         size_t out_size, ss_error *err)
{
    uint32_t off = 0;
    size_t klen = strlen(key);
    while (off < len) {
        if (len - off < 4)
            return ss_error_set(err, SS_ERR_FORMAT, "%s: truncated key/value entry", path);
        uint32_t l = ss_get_u32(kvd + off);
        if (l > len - off - 4)
            return ss_error_set(err, SS_ERR_FORMAT, "%s: key/value entry runs past its block", path);
        const unsigned char *kv = kvd + off + 4;
        const unsigned char *nul = memchr(kv, 0, l);
        if (!nul)
            return ss_error_set(err, SS_ERR_FORMAT, "%s: key/value entry has no NUL after its key", path);
        size_t kl = (size_t)(nul - kv);
        if (kl == klen && memcmp(kv, key, kl) == 0 && out && out_size > 0) {
            size_t vl = l - kl - 1;
            if (vl > 0 && kv[kl + vl] == 0)
                vl--; /* the value's own NUL */
            if (vl < out_size) {
                memcpy(out, kv + kl + 1, vl);
                out[vl] = '\0';
            }
        }
        uint64_t next = (uint64_t)off + 4u + ((l + 3u) & ~3u);
        if (next > len)
            next = len; /* the last entry's padding may be left out */
        off = (uint32_t)next;
    }
    return SS_OK;
}

ss_status ss_read_ktx2(const char *path, const ss_limits *lim, int all_levels, ss_cubemap *out,
                       char *levels_json, size_t levels_json_size, ss_error *err)
{
    memset(out, 0, sizeof *out);
    if (levels_json && levels_json_size > 0)
        levels_json[0] = '\0';
    ss_limits L;
    ss_limits_resolve(lim, &L);
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    ss_status st = SS_OK;
    unsigned char *kvd = NULL, *buf = NULL;
    unsigned char h[HEADER_BYTES + LEVEL_ENTRY_BYTES * SS_MAX_LEVELS];
    uint64_t fsize = 0;
    if (fseeko(fp, 0, SEEK_END) == 0) {
        off_t e = ftello(fp);
        fsize = e > 0 ? (uint64_t)e : 0;
    }
    if (fsize < HEADER_BYTES || !read_at(fp, 0, h, HEADER_BYTES)) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: truncated KTX2 header", path);
        goto done;
    }
    if (memcmp(h, ktx2_id, sizeof ktx2_id) != 0) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: not a KTX2 file (bad identifier)", path);
        goto done;
    }
    uint32_t vk = ss_get_u32(h + 12), type_size = ss_get_u32(h + 16);
    uint32_t width = ss_get_u32(h + 20), height = ss_get_u32(h + 24), depth = ss_get_u32(h + 28);
    uint32_t layers = ss_get_u32(h + 32), faces = ss_get_u32(h + 36), levels = ss_get_u32(h + 40);
    uint32_t scheme = ss_get_u32(h + 44);
    uint32_t dfd_off = ss_get_u32(h + 48), dfd_len = ss_get_u32(h + 52);
    uint32_t kvd_off = ss_get_u32(h + 56), kvd_len = ss_get_u32(h + 60);
    uint64_t sgd_off = ss_get_u64(h + 64), sgd_len = ss_get_u64(h + 72);
    const vk_info *vi = info_for_vk(vk);
    if (!vi || vi->pixel == SS_PIXEL_RG16F || vi->pixel == SS_PIXEL_RG32F) {
        st = ss_error_set(err, SS_ERR_UNSUPPORTED,
                          "%s: KTX2 vkFormat %u is not supported (RGBA16F 97, RGBA32F 109, B10G11R11 122, "
                          "E5B9G9R9 123)", path, vk);
        goto done;
    }
    if (type_size != vi->type_size) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: KTX2 typeSize %u does not match vkFormat %u", path, type_size, vk);
        goto done;
    }
    if (faces != 6) {
        st = ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: KTX2 file is not a cubemap (faceCount %u)", path, faces);
        goto done;
    }
    if (width == 0 || width != height || depth != 0) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: KTX2 cubemap has invalid size %ux%ux%u", path, width, height, depth);
        goto done;
    }
    if (layers != 0) {
        st = ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: KTX2 cubemap arrays (layerCount %u) are not supported", path,
                          layers);
        goto done;
    }
    if (width > (uint32_t)L.max_face_size) {
        st = ss_error_set(err, SS_ERR_LIMIT, "%s: KTX2 face size %u exceeds the limit %d", path, width, L.max_face_size);
        goto done;
    }
    if (scheme != 0) {
        st = ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: KTX2 supercompression scheme %u is not supported", path, scheme);
        goto done;
    }
    int full = ss_full_chain_levels((int)width);
    if (levels == 0)
        levels = 1; /* 0 asks the loader to generate mips: we store level 0 only */
    if (levels > (uint32_t)full) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: KTX2 levelCount %u exceeds the full chain of %d for size %u", path,
                          levels, full, width);
        goto done;
    }
    if (fsize < HEADER_BYTES + (uint64_t)LEVEL_ENTRY_BYTES * levels ||
        !read_at(fp, HEADER_BYTES, h + HEADER_BYTES, LEVEL_ENTRY_BYTES * levels)) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: truncated KTX2 level index", path);
        goto done;
    }
    if ((uint64_t)dfd_off + dfd_len > fsize || (uint64_t)kvd_off + kvd_len > fsize || sgd_len > fsize ||
        sgd_off > fsize - sgd_len || dfd_len < 4) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: KTX2 DFD / key-value / global data lie outside the file", path);
        goto done;
    }
    unsigned char dfd4[4];
    if (!read_at(fp, dfd_off, dfd4, 4) || ss_get_u32(dfd4) != dfd_len) {
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: KTX2 DFD total size does not match its index entry", path);
        goto done;
    }
    if (kvd_len > (1u << 24)) {
        st = ss_error_set(err, SS_ERR_LIMIT, "%s: KTX2 key/value data larger than 16 MiB", path);
        goto done;
    }
    if (kvd_len > 0) {
        kvd = malloc(kvd_len);
        if (!kvd) {
            st = ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
            goto done;
        }
        if (!read_at(fp, kvd_off, kvd, kvd_len)) {
            st = ss_error_set(err, SS_ERR_FORMAT, "%s: cannot read KTX2 key/value data", path);
            goto done;
        }
        st = find_kv(path, kvd, kvd_len, "splitsum.levels", levels_json, levels_json_size, err);
        if (st != SS_OK)
            goto done;
    }
    size_t bpp = ss_pixel_bytes(vi->pixel);
    uint64_t align = level_alignment(bpp);
    int keep = all_levels ? (int)levels : 1;
    size_t need = ss_cubemap_bytes((int)width, all_levels ? (int)levels : full);
    if (need == 0 || need > L.max_bytes) {
        st = ss_error_set(err, SS_ERR_LIMIT, "%s: KTX2 cubemap of size %u needs more memory than the limit allows",
                          path, width);
        goto done;
    }
    for (uint32_t k = 0; k < levels; k++) {
        const unsigned char *e = h + HEADER_BYTES + LEVEL_ENTRY_BYTES * k;
        uint64_t off = ss_get_u64(e), len = ss_get_u64(e + 8), ulen = ss_get_u64(e + 16);
        uint64_t w = (uint64_t)ss_level_size((int)width, (int)k);
        uint64_t expect = w * w * 6u * bpp;
        if (len != expect || ulen != expect) {
            st = ss_error_set(err, SS_ERR_FORMAT, "%s: KTX2 level %u holds %llu bytes, expected %llu", path, k,
                              (unsigned long long)len, (unsigned long long)expect);
            goto done;
        }
        if (off > fsize || len > fsize - off) {
            st = ss_error_set(err, SS_ERR_FORMAT, "%s: KTX2 level %u lies outside the file (truncated?)", path, k);
            goto done;
        }
        if (off % align != 0) {
            st = ss_error_set(err, SS_ERR_FORMAT, "%s: KTX2 level %u is not aligned to %llu bytes", path, k,
                              (unsigned long long)align);
            goto done;
        }
    }
    st = ss_cubemap_alloc(out, (int)width, all_levels ? (int)levels : full, err);
    if (st != SS_OK)
        goto done;
    enum { CHUNK = 16384 };
    buf = malloc(CHUNK * bpp);
    if (!buf) {
        st = ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
        goto done;
    }
    for (int k = 0; k < keep; k++) {
        const unsigned char *e = h + HEADER_BYTES + LEVEL_ENTRY_BYTES * (unsigned)k;
        uint64_t off = ss_get_u64(e);
        size_t texels = (size_t)(ss_get_u64(e + 8) / bpp);
        if (fseeko(fp, (off_t)off, SEEK_SET) != 0) {
            st = ss_error_set(err, SS_ERR_IO, "%s: cannot seek to KTX2 level %d", path, k);
            goto done;
        }
        for (size_t t = 0; t < texels; t += CHUNK) {
            size_t n = texels - t < CHUNK ? texels - t : CHUNK;
            if (fread(buf, bpp, n, fp) != n) {
                st = ss_error_set(err, SS_ERR_FORMAT, "%s: truncated KTX2 level %d", path, k);
                goto done;
            }
            ss_unpack_texels(vi->pixel, buf, n, out->level[k] + 4 * t);
        }
    }
done:
    if (st != SS_OK)
        ss_cubemap_free(out);
    free(kvd);
    free(buf);
    fclose(fp);
    return st;
}
