/* 2D OpenEXR writer through OpenEXRCore (the C API of OpenEXR 3.x): one scanline part, ZIP
 * compression, channels named A B G R (OpenEXR keeps channel lists sorted by name), half or
 * float pixels. Bytes go through a custom write callback into the atomic temporary file, and
 * a silent error handler keeps the library from printing. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <openexr.h>

#include "io/formats.h"

typedef struct exr_sink {
    FILE *fp;
    int failed;
    char message[256];
} exr_sink;

static void silent_error(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    void *ud = NULL;
    if (exr_get_user_data(ctxt, &ud) == EXR_ERR_SUCCESS && ud) {
        exr_sink *s = ud;
        if (!s->message[0])
            snprintf(s->message, sizeof s->message, "%s (%s)", msg ? msg : "", exr_get_error_code_as_string(code));
    }
}

static int64_t sink_write(exr_const_context_t ctxt, void *userdata, const void *buffer, uint64_t sz, uint64_t offset,
                          exr_stream_error_func_ptr_t error_cb)
{
    (void)ctxt;
    (void)error_cb;
    exr_sink *s = userdata;
    if (offset > (uint64_t)INT64_MAX || fseeko(s->fp, (off_t)offset, SEEK_SET) != 0 ||
        fwrite(buffer, 1, (size_t)sz, s->fp) != sz) {
        s->failed = errno ? errno : EIO;
        return -1;
    }
    return (int64_t)sz;
}

/* OpenEXRCore up to 3.4.7 (AcademySoftwareFoundation/openexr issue #2306, fixed by PR #2307)
 * keeps the zlib output when it is exactly as long as the raw chunk; a reader then takes those
 * bytes for raw pixels. Incompressible chunks (noise-like tables) hit it. The wrapper stores
 * the raw packed bytes in that case, which is what the file format prescribes. */
typedef struct zip_fix {
    exr_result_t (*orig)(exr_encode_pipeline_t *);
} zip_fix;

static exr_result_t compress_fixed(exr_encode_pipeline_t *p)
{
    const zip_fix *z = p->encoding_user_data;
    exr_result_t rv = z->orig(p);
    if (rv == EXR_ERR_SUCCESS && p->compressed_bytes == p->packed_bytes && p->compressed_buffer &&
        p->compressed_buffer != p->packed_buffer)
        memcpy(p->compressed_buffer, p->packed_buffer, p->packed_bytes);
    return rv;
}

ss_status ss_write_exr(const char *path, const ss_image *img, const ss_save_options *opt, ss_error *err)
{
    if (!path || !img || !img->data || img->width < 1 || img->height < 1 || img->channels < 1 || img->channels > 4)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid image to write", path ? path : "(null)");
    ss_pixel_format pixel = opt ? opt->pixel : SS_PIXEL_RGBA16F;
    int use_half = pixel == SS_PIXEL_RGBA16F || pixel == SS_PIXEL_RG16F;
    size_t bpe = use_half ? 2 : 4;
    size_t w = (size_t)img->width, hgt = (size_t)img->height, nc = (size_t)img->channels;
    if (w > INT32_MAX / (nc * bpe) || hgt > SIZE_MAX / (w * nc * bpe))
        return ss_error_set(err, SS_ERR_LIMIT, "%s: image too large for EXR", path);
    /* Channel c of the input goes to the EXR channel named here; one channel is luminance Y. */
    static const char *names1[] = {"Y"}, *names4[] = {"R", "G", "B", "A"};
    const char *const *names = nc == 1 ? names1 : names4;

    size_t n = w * hgt * nc;
    unsigned char *buf = malloc(n * bpe);
    if (!buf)
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
    for (size_t i = 0; i < n; i++) {
        if (use_half) {
            float v = img->data[i];
            /* Saturate like the GPU writers: a value above the half range must not become Inf. */
            v = v > 65504.0f ? 65504.0f : (v < -65504.0f ? -65504.0f : v);
            uint16_t hv = ss_float_to_half(v);
            memcpy(buf + 2 * i, &hv, 2);
        } else {
            memcpy(buf + 4 * i, &img->data[i], 4);
        }
    }

    ss_atomic_file af;
    ss_status st = ss_atomic_open(&af, path, err);
    if (st != SS_OK) {
        free(buf);
        return st;
    }
    exr_sink sink = {af.fp, 0, {0}};
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = silent_error;
    init.user_data = &sink;
    init.write_fn = sink_write;
    exr_context_t ctx = NULL;
    exr_encode_pipeline_t enc;
    int enc_live = 0;
    zip_fix fix = {NULL};
    int part = 0;
    exr_result_t rv = exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_add_part(ctx, "rgba", EXR_STORAGE_SCANLINE, &part);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_initialize_required_attr_simple(ctx, part, (int32_t)w, (int32_t)hgt, EXR_COMPRESSION_ZIP);
    for (size_t c = 0; rv == EXR_ERR_SUCCESS && c < nc; c++)
        rv = exr_add_channel(ctx, part, names[c], use_half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT,
                             EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_write_header(ctx);
    int32_t lines = 1;
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_scanlines_per_chunk(ctx, part, &lines);
    for (int32_t y = 0; rv == EXR_ERR_SUCCESS && (size_t)y < hgt; y += lines) {
        exr_chunk_info_t ci;
        rv = exr_write_scanline_chunk_info(ctx, part, y, &ci);
        if (rv != EXR_ERR_SUCCESS)
            break;
        rv = enc_live ? exr_encoding_update(ctx, part, &ci, &enc) : exr_encoding_initialize(ctx, part, &ci, &enc);
        if (rv != EXR_ERR_SUCCESS)
            break;
        int first = !enc_live;
        enc_live = 1;
        for (int16_t c = 0; c < enc.channel_count; c++) {
            exr_coding_channel_info_t *ch = &enc.channels[c];
            size_t src = 0;
            while (src < nc && strcmp(names[src], ch->channel_name) != 0)
                src++;
            if (src == nc) {
                rv = EXR_ERR_INVALID_ARGUMENT;
                break;
            }
            ch->user_bytes_per_element = (int16_t)bpe;
            ch->user_data_type = use_half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;
            ch->user_pixel_stride = (int32_t)(nc * bpe);
            ch->user_line_stride = (int32_t)(w * nc * bpe);
            ch->encode_from_ptr = buf + (((size_t)y * w) * nc + src) * bpe;
        }
        if (rv == EXR_ERR_SUCCESS && first)
            rv = exr_encoding_choose_default_routines(ctx, part, &enc);
        if (rv == EXR_ERR_SUCCESS && enc.compress_fn && enc.compress_fn != compress_fixed) {
            fix.orig = enc.compress_fn;
            enc.compress_fn = compress_fixed;
        }
        enc.encoding_user_data = &fix;
        if (rv == EXR_ERR_SUCCESS)
            rv = exr_encoding_run(ctx, part, &enc);
    }
    if (enc_live)
        exr_encoding_destroy(ctx, &enc);
    exr_result_t frv = ctx ? exr_finish(&ctx) : EXR_ERR_SUCCESS;
    free(buf);
    if (rv == EXR_ERR_SUCCESS)
        rv = frv;
    if (rv != EXR_ERR_SUCCESS || sink.failed) {
        ss_atomic_abort(&af);
        if (sink.failed)
            return ss_error_set(err, SS_ERR_IO, "%s: write failed: %s", path, strerror(sink.failed));
        return ss_error_set(err, SS_ERR_IO, "%s: OpenEXR could not write the file: %s", path,
                            sink.message[0] ? sink.message : exr_get_error_code_as_string(rv));
    }
    return ss_atomic_commit(&af, err);
}
