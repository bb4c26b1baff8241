/* OpenEXR reader through OpenEXRCore's C API (3.1): part 0, scanline or tiled (level 0),
 * channels R, G, B (A) or Y (grey), half / float / uint decoded to float RGBA. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <openexr.h>

#include "io/formats.h"
#include "io/limits.h"

/* The library's default handler prints to stderr; a library must not print, and every error
 * is reported through the returned code instead. */
static void silent_handler(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt;
    (void)code;
    (void)msg;
}

static const char *compression_name(exr_compression_t c)
{
    static const char *names[] = {"NONE", "RLE", "ZIPS", "ZIP", "PIZ", "PXR24", "B44", "B44A", "DWAA", "DWAB"};
    return (int)c >= 0 && (int)c < (int)(sizeof names / sizeof names[0]) ? names[c] : "unknown";
}

/* Output channel (0..3) for a channel name, -1 to skip; Y goes to slot 4 (grey). */
static int channel_slot(const char *name)
{
    if (!strcmp(name, "R") || !strcmp(name, "r"))
        return 0;
    if (!strcmp(name, "G") || !strcmp(name, "g"))
        return 1;
    if (!strcmp(name, "B") || !strcmp(name, "b"))
        return 2;
    if (!strcmp(name, "A") || !strcmp(name, "a"))
        return 3;
    if (!strcmp(name, "Y") || !strcmp(name, "y"))
        return 4;
    return -1;
}

typedef struct exr_job {
    const char *path;
    exr_context_t ctxt;
    ss_image *img;
    int x0, y0;   /* data window origin */
    int grey;     /* Y-only: replicate into R, G, B */
    ss_error *err;
} exr_job;

/* Decodes one chunk whose top-left pixel is (px, py) relative to the data window. */
static ss_status decode_chunk(exr_job *j, const exr_chunk_info_t *ci, int px, int py)
{
    exr_decode_pipeline_t dec;
    memset(&dec, 0, sizeof dec);
    exr_result_t rv = exr_decoding_initialize(j->ctxt, 0, ci, &dec);
    if (rv != EXR_ERR_SUCCESS)
        return ss_error_set(j->err, SS_ERR_FORMAT, "%s: cannot start decoding a block at row %d (%s)", j->path,
                            py, exr_get_default_error_message(rv));
    int w = j->img->width, h = j->img->height;
    if (px < 0 || py < 0 || ci->width < 0 || ci->height < 0 || px + ci->width > w || py + ci->height > h) {
        exr_decoding_destroy(j->ctxt, &dec);
        return ss_error_set(j->err, SS_ERR_FORMAT, "%s: a block lies outside the data window", j->path);
    }
    float *base = j->img->data + ((size_t)py * (size_t)w + (size_t)px) * 4;
    /* Channels are decoded into planes and interleaved here: OpenEXRCore 3.1 picks a 4-channel
     * interleaving fast path for half data that writes the channels in file order (A B G R)
     * whatever the pointers say, so an RGBA half file came back as ABGR. */
    size_t npix = (size_t)ci->width * (size_t)ci->height;
    float *planes = calloc(4 * npix + 1, sizeof(float));
    int used[4] = {0, 0, 0, 0};
    if (!planes) {
        exr_decoding_destroy(j->ctxt, &dec);
        return ss_error_set(j->err, SS_ERR_NOMEM, "%s: out of memory decoding a block", j->path);
    }
    /* OpenEXRCore 3.1's unpackers do not all honour a NULL decode_to_ptr: a file with one
     * channel besides R, G, B, A crashed inside exr_decoding_run (found by fuzz_read_exr,
     * tests/regress/exr/). Unused channels are decoded into a scratch plane instead. */
    float *scratch = NULL;
    for (int c = 0; c < dec.channel_count; c++) {
        exr_coding_channel_info_t *ch = &dec.channels[c];
        int slot = channel_slot(ch->channel_name);
        if (j->grey) /* Y is decoded into R and copied to G and B afterwards */
            slot = slot == 4 ? 0 : slot == 3 ? 3 : -1;
        else if (slot == 4)
            slot = -1;
        if (slot < 0) {
            if (!scratch)
                scratch = calloc((size_t)ci->width * (size_t)ci->height + 1, sizeof(float));
            if (!scratch) {
                free(planes);
                exr_decoding_destroy(j->ctxt, &dec);
                return ss_error_set(j->err, SS_ERR_NOMEM, "%s: out of memory decoding a block", j->path);
            }
            ch->decode_to_ptr = (uint8_t *)scratch;
            ch->user_pixel_stride = (int32_t)sizeof(float);
            ch->user_line_stride = (ch->width > 0 ? ch->width : 1) * (int32_t)sizeof(float);
            ch->user_data_type = EXR_PIXEL_FLOAT;
            ch->user_bytes_per_element = (int16_t)sizeof(float);
            continue;
        }
        ch->decode_to_ptr = (uint8_t *)(planes + (size_t)slot * npix);
        used[slot] = 1;
        ch->user_pixel_stride = (int32_t)sizeof(float);
        ch->user_line_stride = ci->width * (int32_t)sizeof(float);
        ch->user_data_type = EXR_PIXEL_FLOAT;
        ch->user_bytes_per_element = (int16_t)sizeof(float);
    }
    rv = exr_decoding_choose_default_routines(j->ctxt, 0, &dec);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_decoding_run(j->ctxt, 0, &dec);
    exr_decoding_destroy(j->ctxt, &dec);
    free(scratch);
    if (rv == EXR_ERR_SUCCESS)
        for (int slot = 0; slot < 4; slot++) {
            if (!used[slot])
                continue;
            const float *pl = planes + (size_t)slot * npix;
            for (int yy = 0; yy < ci->height; yy++)
                for (int xx = 0; xx < ci->width; xx++)
                    base[((size_t)yy * (size_t)w + (size_t)xx) * 4 + (size_t)slot] = pl[(size_t)yy * ci->width + xx];
        }
    free(planes);
    if (rv != EXR_ERR_SUCCESS)
        return ss_error_set(j->err, SS_ERR_FORMAT, "%s: cannot decode the block at row %d (%s; truncated or corrupt?)",
                            j->path, py, exr_get_default_error_message(rv));
    return SS_OK;
}

static ss_status read_scanlines(exr_job *j, int y1)
{
    int32_t spc = 0;
    exr_result_t rv = exr_get_scanlines_per_chunk(j->ctxt, 0, &spc);
    if (rv != EXR_ERR_SUCCESS || spc < 1)
        return ss_error_set(j->err, SS_ERR_FORMAT, "%s: bad scanline block size", j->path);
    for (long long y = j->y0; y <= y1; y += spc) {
        exr_chunk_info_t ci;
        rv = exr_read_scanline_chunk_info(j->ctxt, 0, (int)y, &ci);
        if (rv != EXR_ERR_SUCCESS)
            return ss_error_set(j->err, SS_ERR_FORMAT, "%s: cannot read the block of row %lld (%s; truncated?)",
                                j->path, y - j->y0, exr_get_default_error_message(rv));
        ss_status st = decode_chunk(j, &ci, ci.start_x - j->x0, ci.start_y - j->y0);
        if (st != SS_OK)
            return st;
    }
    return SS_OK;
}

static ss_status read_tiles(exr_job *j)
{
    int32_t tw = 0, th = 0, lw = 0, lh = 0;
    exr_result_t rv = exr_get_tile_sizes(j->ctxt, 0, 0, 0, &tw, &th);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_level_sizes(j->ctxt, 0, 0, 0, &lw, &lh);
    if (rv != EXR_ERR_SUCCESS || tw < 1 || th < 1 || lw != j->img->width || lh != j->img->height)
        return ss_error_set(j->err, SS_ERR_FORMAT, "%s: bad tile description", j->path);
    int nx = (lw + tw - 1) / tw, ny = (lh + th - 1) / th;
    for (int ty = 0; ty < ny; ty++)
        for (int tx = 0; tx < nx; tx++) {
            exr_chunk_info_t ci;
            rv = exr_read_tile_chunk_info(j->ctxt, 0, tx, ty, 0, 0, &ci);
            if (rv != EXR_ERR_SUCCESS)
                return ss_error_set(j->err, SS_ERR_FORMAT, "%s: cannot read tile (%d, %d) (%s; truncated?)", j->path,
                                    tx, ty, exr_get_default_error_message(rv));
            /* Tile chunks carry tile indices, not pixel positions: place them from the grid. */
            ss_status st = decode_chunk(j, &ci, tx * tw, ty * th);
            if (st != SS_OK)
                return st;
        }
    return SS_OK;
}

static ss_status read_open(exr_job *j, const ss_limits *lim)
{
    const char *path = j->path;
    exr_context_t ctxt = j->ctxt;
    ss_error *err = j->err;
    int parts = 0;
    exr_storage_t storage;
    exr_compression_t comp;
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *chl = NULL;
    if (exr_get_count(ctxt, &parts) != EXR_ERR_SUCCESS || parts < 1)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: EXR file without parts", path);
    if (exr_get_storage(ctxt, 0, &storage) != EXR_ERR_SUCCESS)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: EXR part 0 has no storage type", path);
    if (storage != EXR_STORAGE_SCANLINE && storage != EXR_STORAGE_TILED)
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: deep EXR images are not supported", path);
    if (exr_get_compression(ctxt, 0, &comp) != EXR_ERR_SUCCESS)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: EXR part 0 has no compression attribute", path);
    /* OpenEXRCore 3.1 has no DWA decoder ("DWA/B decompression not yet implemented in C"): say so
     * before decoding, with the way out. */
    if (comp == EXR_COMPRESSION_DWAA || comp == EXR_COMPRESSION_DWAB)
        return ss_error_set(err, SS_ERR_UNSUPPORTED,
                            "%s: EXR compression %s is not supported by this OpenEXR C library (3.1); re-save it "
                            "with PIZ or ZIP, e.g. `oiiotool in.exr --compression piz -o out.exr`",
                            path, compression_name(comp));
    if (exr_get_data_window(ctxt, 0, &dw) != EXR_ERR_SUCCESS)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: EXR part 0 has no data window", path);
    long long w = (long long)dw.max.x - dw.min.x + 1, h = (long long)dw.max.y - dw.min.y + 1;
    ss_status st = ss_check_image_limits(path, w, h, lim, err);
    if (st != SS_OK)
        return st;
    if (exr_get_channels(ctxt, 0, &chl) != EXR_ERR_SUCCESS || !chl)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: EXR part 0 has no channel list", path);
    int have[5] = {0, 0, 0, 0, 0};
    for (int c = 0; c < chl->num_channels; c++) {
        const exr_attr_chlist_entry_t *e = &chl->entries[c];
        int slot = channel_slot(e->name.str);
        if (slot < 0)
            continue;
        if (e->x_sampling != 1 || e->y_sampling != 1)
            return ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: subsampled channel %s is not supported", path,
                                e->name.str);
        have[slot] = 1;
    }
    if (!(have[0] || have[1] || have[2]) && !have[4])
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: EXR part 0 has neither R, G, B nor Y channels", path);
    /* Y alone is grey; any of R, G, B is colour, missing ones read as 0 (a 2-channel table). */
    j->grey = !(have[0] || have[1] || have[2]);
    j->x0 = dw.min.x;
    j->y0 = dw.min.y;
    if ((st = ss_image_alloc(j->img, (int)w, (int)h, 4, err)) != SS_OK)
        return st;
    size_t n = (size_t)w * (size_t)h;
    for (size_t i = 0; i < n; i++)
        j->img->data[i * 4 + 3] = 1.0f; /* alpha when the file has none */
    st = storage == EXR_STORAGE_TILED ? read_tiles(j) : read_scanlines(j, dw.max.y);
    if (st == SS_OK && j->grey)
        for (size_t i = 0; i < n; i++)
            j->img->data[i * 4 + 1] = j->img->data[i * 4 + 2] = j->img->data[i * 4];
    if (st != SS_OK)
        ss_image_free(j->img);
    return st;
}

ss_status ss_read_exr(const char *path, const ss_limits *lim, ss_image *out, ss_error *err)
{
    ss_limits l;
    memset(out, 0, sizeof *out);
    ss_limits_resolve(lim, &l);
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot open for reading", path);
    fclose(fp);
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = silent_handler;
    exr_context_t ctxt = NULL;
    exr_result_t rv = exr_start_read(&ctxt, path, &init);
    if (rv != EXR_ERR_SUCCESS) {
        if (ctxt)
            exr_finish(&ctxt);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: not a readable OpenEXR file (%s)", path,
                            exr_get_default_error_message(rv));
    }
    exr_job j = {path, ctxt, out, 0, 0, 0, err};
    ss_status st = read_open(&j, &l);
    exr_finish(&ctxt);
    return st;
}
