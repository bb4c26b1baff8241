/* Readers and layouts: .hdr / .exr / .png decoding, the DWAB refusal, broken files, limits,
 * sanitising, the equirect orientation, cross and face layouts. Synthetic EXR files are written
 * with OpenEXRCore's own encoder (scanline, tiled, float, half, data-window offsets). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <OpenEXR/openexr.h>
#include <stb/stb_image_write.h>

#include "io/formats.h"
#include "splitsum/cubemap.h"
#include "splitsum/io.h"
#include "testutil.h"

static void quiet(exr_const_context_t c, exr_result_t code, const char *msg)
{
    (void)c;
    (void)code;
    (void)msg;
}

/* Writes `rgba` (w x h x 4 floats) as an EXR with the channels named in `names` (each maps to
 * slot 0..3 of rgba by its position in "RGBA", Y reads slot 0). Returns 0 on success. */
static int write_exr(const char *path, int w, int h, const char *names, exr_pixel_type_t type, int tiled,
                     exr_compression_t comp, int x0, int y0, const float *rgba)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = quiet;
    exr_context_t ctxt;
    int part;
    if (exr_start_write(&ctxt, path, EXR_WRITE_FILE_DIRECTLY, &init) != EXR_ERR_SUCCESS)
        return 1;
    exr_result_t rv = exr_add_part(ctxt, "main", tiled ? EXR_STORAGE_TILED : EXR_STORAGE_SCANLINE, &part);
    exr_attr_box2i_t dw;
    exr_attr_v2f_t swc;
    dw.min.x = x0;
    dw.min.y = y0;
    dw.max.x = x0 + w - 1;
    dw.max.y = y0 + h - 1;
    swc.x = swc.y = 0.f;
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_initialize_required_attr(ctxt, part, &dw, &dw, 1.f, &swc, 1.f, EXR_LINEORDER_INCREASING_Y, comp);
    for (const char *c = names; *c && rv == EXR_ERR_SUCCESS; c++) {
        char nm[2] = {*c, 0};
        rv = exr_add_channel(ctxt, part, nm, type, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    }
    if (tiled && rv == EXR_ERR_SUCCESS)
        rv = exr_set_tile_descriptor(ctxt, part, 16, 16, EXR_TILE_ONE_LEVEL, EXR_TILE_ROUND_DOWN);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_write_header(ctxt);
    int nx = tiled ? (w + 15) / 16 : 1, ny;
    int32_t spc = 16;
    if (!tiled && rv == EXR_ERR_SUCCESS)
        rv = exr_get_scanlines_per_chunk(ctxt, part, &spc);
    ny = tiled ? (h + 15) / 16 : (h + spc - 1) / spc;
    for (int cy = 0; cy < ny && rv == EXR_ERR_SUCCESS; cy++)
        for (int cx = 0; cx < nx && rv == EXR_ERR_SUCCESS; cx++) {
            exr_chunk_info_t ci;
            int px = tiled ? cx * 16 : 0, py = tiled ? cy * 16 : cy * spc;
            rv = tiled ? exr_write_tile_chunk_info(ctxt, part, cx, cy, 0, 0, &ci)
                       : exr_write_scanline_chunk_info(ctxt, part, y0 + py, &ci);
            if (rv != EXR_ERR_SUCCESS)
                break;
            exr_encode_pipeline_t enc;
            memset(&enc, 0, sizeof enc);
            rv = exr_encoding_initialize(ctxt, part, &ci, &enc);
            if (rv != EXR_ERR_SUCCESS)
                break;
            for (int k = 0; k < enc.channel_count; k++) {
                const char *pos = strchr("RGBA", enc.channels[k].channel_name[0]);
                int slot = pos ? (int)(pos - "RGBA") : 0;
                enc.channels[k].encode_from_ptr = (const uint8_t *)(rgba + ((size_t)py * w + px) * 4 + slot);
                enc.channels[k].user_pixel_stride = 16;
                enc.channels[k].user_line_stride = w * 16;
                enc.channels[k].user_data_type = EXR_PIXEL_FLOAT;
                enc.channels[k].user_bytes_per_element = 4;
            }
            rv = exr_encoding_choose_default_routines(ctxt, part, &enc);
            if (rv == EXR_ERR_SUCCESS)
                rv = exr_encoding_run(ctxt, part, &enc);
            exr_encoding_destroy(ctxt, &enc);
        }
    exr_finish(&ctxt);
    return rv != EXR_ERR_SUCCESS;
}

static void write_bytes(const char *path, const unsigned char *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (f) {
        fwrite(b, 1, n, f);
        fclose(f);
    }
}

/* Copies the first `n` bytes of src to dst. */
static void truncate_copy(const char *src, const char *dst, long n)
{
    FILE *f = fopen(src, "rb");
    if (!f)
        return;
    unsigned char *b = malloc((size_t)n);
    size_t got = b ? fread(b, 1, (size_t)n, f) : 0;
    fclose(f);
    if (b)
        write_bytes(dst, b, got);
    free(b);
}

static void test_real_files(void)
{
    char p[1024];
    ss_image img;
    ss_load_report rep;
    ss_error err;
    if (test_data_path("env/piz_half/pmndrs_studio_512.exr", p, sizeof p)) {
        CHECK(ss_load_image(p, NULL, &img, &rep, &err) == SS_OK);
        CHECK(img.width == 512 && img.height == 256 && img.channels == 4);
        CHECK(strcmp(rep.format, "exr") == 0);
        /* SOURCES.md lists 2028 negative samples in this map. */
        CHECK_MSG(rep.negative == 2028, "negative %lld", rep.negative);
        CHECK(rep.nan == 0 && rep.inf == 0);
        double mx = 0, mn = 0;
        for (size_t i = 0; i < (size_t)img.width * img.height * 4; i++) {
            mn = img.data[i] < mn ? img.data[i] : mn;
            mx = img.data[i] > mx ? img.data[i] : mx;
        }
        CHECK(mn == 0.0);
        CHECK(mx > 1000.0); /* a real HDR map: max lum about 3.5e3 */
        ss_image_free(&img);
    }
    if (test_data_path("env/rgbe/blender_sunrise_1k.hdr", p, sizeof p)) {
        CHECK(ss_load_image(p, NULL, &img, &rep, &err) == SS_OK);
        CHECK(img.width == 1024 && img.height == 512);
        CHECK(strcmp(rep.format, "hdr") == 0 && rep.negative == 0);
        /* Sin-weighted mean luminance. SOURCES.md gives 0.696, measured through stb_image's
         * m * 2^(e - 136); the half-step decode gives 0.6982, and the same map's PIZ-half EXR
         * 0.6980. */
        double acc = 0, wsum = 0;
        for (int y = 0; y < img.height; y++) {
            double wy = cos(M_PI * y / img.height) - cos(M_PI * (y + 1) / img.height);
            for (int x = 0; x < img.width; x++) {
                const float *q = img.data + ((size_t)y * img.width + x) * 4;
                acc += wy * (0.2126 * q[0] + 0.7152 * q[1] + 0.0722 * q[2]);
                wsum += wy;
            }
        }
        CHECK_NEAR(acc / wsum, 0.698, 0.001);
        ss_image_free(&img);
    }
    /* Every DWAB original must be refused before decoding, naming the file and the codec. */
    const char *dwab[] = {"env/original/blender_forest.exr", "env/original/blender_studio.exr",
                          "env/original/blender_sunrise.exr", "env/original/pmndrs_studio.exr"};
    for (int i = 0; i < 4; i++) {
        if (!test_data_path(dwab[i], p, sizeof p))
            continue;
        ss_error_clear(&err);
        CHECK(ss_load_image(p, NULL, &img, &rep, &err) == SS_ERR_UNSUPPORTED);
        CHECK(strstr(err.message, "DWAB") != NULL);
        CHECK(strstr(err.message, p) != NULL);
        CHECK(strstr(err.message, "PIZ") != NULL);
        ss_cubemap cm;
        CHECK(ss_load_environment(p, NULL, &cm, NULL, &err) == SS_ERR_UNSUPPORTED);
    }
    if (test_data_path("env/original/blender_studio.exr", p, sizeof p)) {
        ss_error_clear(&err);
        ss_read_exr(p, NULL, &img, &err);
        printf("DWAB message: %s\n", err.message);
    }
}

static void test_broken_files(void)
{
    char p[1024], src[1024];
    ss_image img;
    ss_error err;
    /* Truncations of real files at several points: must fail cleanly. */
    const char *real[] = {"env/piz_half/pmndrs_studio_512.exr", "env/rgbe/pmndrs_studio_512.hdr"};
    for (int r = 0; r < 2; r++) {
        if (!test_data_path(real[r], src, sizeof src))
            continue;
        long n = test_file_size(src);
        long cuts[] = {3, 8, 40, 300, 2000, n / 2, n - 10};
        for (size_t c = 0; c < sizeof cuts / sizeof cuts[0]; c++) {
            test_tmp_path(r == 0 ? "trunc.exr" : "trunc.hdr", p, sizeof p);
            truncate_copy(src, p, cuts[c]);
            ss_status st = ss_load_image(p, NULL, &img, NULL, &err);
            /* (stb_image alone loops forever on a cut inside an RLE scanline: ss_read_hdr must
             * catch it first.) */
            CHECK_MSG(st != SS_OK, "cut at %ld of %s accepted", cuts[c], real[r]);
            if (st == SS_OK) {
                CHECK(img.width == 512 && img.height == 256);
                ss_image_free(&img);
            } else {
                CHECK(strstr(err.message, p) != NULL);
            }
        }
    }
    /* Garbage after each magic. */
    unsigned char buf[4096];
    uint32_t s = 12345;
    for (size_t i = 0; i < sizeof buf; i++) {
        s = s * 1103515245u + 12345u;
        buf[i] = (unsigned char)(s >> 16);
    }
    static const unsigned char magics[][12] = {
        {0x76, 0x2f, 0x31, 0x01}, {'#', '?', 'R', 'A', 'D', 'I', 'A', 'N', 'C', 'E', '\n'},
        {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'}, {'G', 'I', 'F', '8'}};
    for (int m = 0; m < 4; m++) {
        memcpy(buf, magics[m], 12);
        test_tmp_path("garbage.bin", p, sizeof p);
        write_bytes(p, buf, sizeof buf);
        ss_error_clear(&err);
        CHECK(ss_load_image(p, NULL, &img, NULL, &err) != SS_OK);
        CHECK(strstr(err.message, p) != NULL);
    }
    CHECK(ss_load_image("/nonexistent/none.exr", NULL, &img, NULL, &err) == SS_ERR_IO);
    CHECK(strstr(err.message, "/nonexistent/none.exr") != NULL);
}

static void test_limits(void)
{
    char p[1024];
    ss_image img;
    ss_error err;
    ss_cubemap cm;
    if (!test_data_path("env/piz_half/pmndrs_studio_512.exr", p, sizeof p))
        return;
    ss_limits lim = {0, 256, 0};
    CHECK(ss_load_image(p, &lim, &img, NULL, &err) == SS_ERR_LIMIT);
    ss_limits lim2 = {0, 0, 512 * 256 * 16 - 1};
    CHECK(ss_load_image(p, &lim2, &img, NULL, &err) == SS_ERR_LIMIT);
    char h[1024];
    if (test_data_path("env/rgbe/pmndrs_studio_512.hdr", h, sizeof h))
        CHECK(ss_load_image(h, &lim, &img, NULL, &err) == SS_ERR_LIMIT);
    ss_load_options opt;
    ss_load_options_default(&opt);
    opt.limits.max_face_size = 64; /* the default face for a 512-wide map is 128 */
    CHECK(ss_load_environment(p, &opt, &cm, NULL, &err) == SS_ERR_LIMIT);
    opt.face_size = 64;
    CHECK(ss_load_environment(p, &opt, &cm, NULL, &err) == SS_OK);
    CHECK(cm.size == 64 && cm.levels == 7);
    ss_cubemap_free(&cm);
    opt.face_size = 65;
    CHECK(ss_load_environment(p, &opt, &cm, NULL, &err) == SS_ERR_LIMIT);
    ss_load_options_default(&opt);
    opt.limits.max_bytes = 512 * 256 * 16; /* enough for the image, not for a 256 cube */
    opt.face_size = 256;
    CHECK(ss_load_environment(p, &opt, &cm, NULL, &err) == SS_ERR_LIMIT);
    ss_load_options_default(&opt);
    CHECK(ss_load_environment(p, &opt, &cm, NULL, &err) == SS_OK);
    CHECK(cm.size == 128 && cm.levels == 8);
    ss_cubemap_free(&cm);
}

static void test_sanitize_and_exr_variants(void)
{
    char p[1024];
    ss_image img;
    ss_load_report rep;
    ss_error err;
    int w = 40, h = 20; /* not a multiple of the 16 x 16 tiles nor of the scanline blocks */
    float *src = malloc((size_t)w * h * 16);
    for (int i = 0; i < w * h; i++)
        for (int c = 0; c < 4; c++)
            src[i * 4 + c] = c == 3 ? 0.5f : (float)(0.25 * (i % 97) + c + 0.125);
    /* Float, tiled, ZIP: values must come back exactly. */
    test_tmp_path("tiled_float.exr", p, sizeof p);
    CHECK(write_exr(p, w, h, "RGBA", EXR_PIXEL_FLOAT, 1, EXR_COMPRESSION_ZIP, 0, 0, src) == 0);
    CHECK(ss_load_image(p, NULL, &img, &rep, &err) == SS_OK);
    if (img.data) {
        CHECK(img.width == w && img.height == h);
        int same = 1;
        for (int i = 0; i < w * h * 4; i++)
            same &= img.data[i] == src[i];
        CHECK(same);
        ss_image_free(&img);
    }
    /* Half, scanline, PIZ, data window offset, no alpha: half rounding only, alpha = 1. */
    test_tmp_path("offset_half.exr", p, sizeof p);
    CHECK(write_exr(p, w, h, "RGB", EXR_PIXEL_HALF, 0, EXR_COMPRESSION_PIZ, -7, 5, src) == 0);
    CHECK(ss_load_image(p, NULL, &img, &rep, &err) == SS_OK);
    if (img.data) {
        double maxrel = 0;
        for (int i = 0; i < w * h; i++) {
            for (int c = 0; c < 3; c++)
                maxrel = fmax(maxrel, fabs(img.data[i * 4 + c] - src[i * 4 + c]) / src[i * 4 + c]);
            CHECK(img.data[i * 4 + 3] == 1.0f);
        }
        CHECK_MSG(maxrel < 1e-3, "half error %g", maxrel);
        ss_image_free(&img);
    }
    /* Half tiled, Y only: grey. */
    test_tmp_path("grey_tiled.exr", p, sizeof p);
    CHECK(write_exr(p, w, h, "Y", EXR_PIXEL_HALF, 1, EXR_COMPRESSION_RLE, 0, 0, src) == 0);
    CHECK(ss_load_image(p, NULL, &img, &rep, &err) == SS_OK);
    if (img.data) {
        int ok = 1;
        for (int i = 0; i < w * h; i++)
            ok &= img.data[i * 4] == img.data[i * 4 + 1] && img.data[i * 4] == img.data[i * 4 + 2] &&
                  fabs(img.data[i * 4] - src[i * 4]) <= 1e-3 * src[i * 4];
        CHECK(ok);
        ss_image_free(&img);
    }
    /* 32-bit unsigned integer channels (whole numbers survive exactly). */
    for (int i = 0; i < w * h; i++)
        for (int c = 0; c < 3; c++)
            src[i * 4 + c] = (float)((i * 7 + c) % 1000);
    test_tmp_path("uint.exr", p, sizeof p);
    CHECK(write_exr(p, w, h, "RGB", EXR_PIXEL_UINT, 0, EXR_COMPRESSION_ZIP, 0, 0, src) == 0);
    CHECK(ss_load_image(p, NULL, &img, &rep, &err) == SS_OK);
    if (img.data) {
        int ok = 1;
        for (int i = 0; i < w * h; i++)
            for (int c = 0; c < 3; c++)
                ok &= img.data[i * 4 + c] == src[i * 4 + c];
        CHECK_MSG(ok, "uint channels differ: %g vs %g", img.data[4], src[4]);
        ss_image_free(&img);
    }
    /* NaN, Inf, negatives: 3 NaN, 2 Inf (one negative Inf), 4 negatives. */
    for (int i = 0; i < w * h * 4; i++)
        src[i] = 1.0f;
    src[0] = NAN;
    src[5] = NAN;
    src[10] = NAN;
    src[12] = INFINITY;
    src[17] = -INFINITY;
    src[20] = -1.0f;
    src[21] = -0.004f;
    src[26] = -1e30f;
    src[40] = -2.0f;
    test_tmp_path("bad_values.exr", p, sizeof p);
    CHECK(write_exr(p, w, h, "RGB", EXR_PIXEL_FLOAT, 0, EXR_COMPRESSION_NONE, 0, 0, src) == 0);
    CHECK(ss_load_image(p, NULL, &img, &rep, &err) == SS_OK);
    CHECK_MSG(rep.nan == 3 && rep.inf == 2 && rep.negative == 4, "nan %lld inf %lld neg %lld", rep.nan, rep.inf,
              rep.negative);
    if (img.data) {
        int ok = 1;
        for (int i = 0; i < w * h * 4; i++)
            ok &= isfinite(img.data[i]) && img.data[i] >= 0.0f;
        CHECK(ok && img.data[0] == 0.0f && img.data[12] == 0.0f && img.data[20] == 0.0f && img.data[1] == 1.0f);
        ss_image_free(&img);
    }
    /* The same through ss_load_environment (as a 40 x 20 equirect). */
    ss_cubemap cm;
    CHECK(ss_load_environment(p, NULL, &cm, &rep, &err) == SS_OK);
    CHECK(rep.nan == 3 && rep.inf == 2 && rep.negative == 4 && rep.layout == SS_LAYOUT_EQUIRECT);
    CHECK(cm.size == 8); /* nearest power of two to 40 / 4 */
    ss_cubemap_free(&cm);
    free(src);
}

static void test_png(void)
{
    char p[1024];
    unsigned char px[4 * 4] = {0, 128, 255, 255, 255, 0, 10, 128, 64, 64, 64, 0, 200, 100, 50, 255};
    test_tmp_path("small.png", p, sizeof p);
    CHECK(stbi_write_png(p, 2, 2, 4, px, 8) != 0);
    ss_image img;
    ss_load_report rep;
    ss_error err;
    CHECK(ss_load_image(p, NULL, &img, &rep, &err) == SS_OK);
    if (img.data) {
        CHECK(strcmp(rep.format, "png") == 0);
        CHECK_NEAR(img.data[0], 0.0, 1e-7);
        CHECK_NEAR(img.data[1], pow((128 / 255.0 + 0.055) / 1.055, 2.4), 1e-6); /* 0.21586 */
        CHECK_NEAR(img.data[2], 1.0, 1e-6);
        CHECK_NEAR(img.data[6], 10 / 255.0 / 12.92, 1e-6); /* linear toe */
        CHECK_NEAR(img.data[7], 128 / 255.0, 1e-6);        /* alpha stays linear */
        ss_image_free(&img);
    }
}

/* A synthetic equirect with one bright square around (u, v); returns the face of the
 * brightest texel of the loaded cube and its centre direction. */
static int brightest_face(double u, double v, double rot, float dir[3])
{
    ss_image eq;
    ss_error err;
    ss_image_alloc(&eq, 128, 64, 4, &err);
    int cx = (int)(u * 128), cy = (int)(v * 64);
    /* Near a pole a spot is a cap: whole rows. */
    int cap = cy < 2 || cy > 61;
    for (int y = cy - 1; y <= cy + 1; y++)
        for (int x = cap ? 0 : cx - 1; x <= (cap ? 127 : cx + 1); x++)
            if (y >= 0 && y < 64)
                eq.data[((size_t)y * 128 + (size_t)((x + 128) % 128)) * 4] = 100.0f;
    ss_cubemap cm;
    int best_f = -1;
    if (ss_equirect_to_cube(&eq, 16, rot, &cm, &err) == SS_OK) {
        float best = -1;
        for (int f = 0; f < 6; f++)
            for (int y = 0; y < 16; y++)
                for (int x = 0; x < 16; x++) {
                    float r = ss_cubemap_texel(&cm, 0, f, x, y)[0];
                    if (r > best) {
                        best = r;
                        best_f = f;
                        ss_texel_dir(f, x, y, 16, dir);
                    }
                }
        ss_cubemap_free(&cm);
    }
    ss_image_free(&eq);
    return best_f;
}

static void test_equirect_orientation(void)
{
    float d[3];
    CHECK(brightest_face(0.25, 0.5, 0, d) == SS_FACE_PX && d[0] > 0.98f);
    CHECK(brightest_face(0.75, 0.5, 0, d) == SS_FACE_NX && d[0] < -0.98f);
    CHECK(brightest_face(0.5, 0.5, 0, d) == SS_FACE_PZ && d[2] > 0.98f);
    CHECK(brightest_face(0.0, 0.5, 0, d) == SS_FACE_NZ && d[2] < -0.98f);
    CHECK(brightest_face(0.5, 0.01, 0, d) == SS_FACE_PY && d[1] > 0.98f);
    CHECK(brightest_face(0.5, 0.99, 0, d) == SS_FACE_NY && d[1] < -0.98f);
    /* 45 degrees above the horizon towards +Z. */
    CHECK(brightest_face(0.5, 0.25, 0, d) >= 0 && fabs(d[1] - d[2]) < 0.15 && fabs(d[0]) < 0.1);
    /* rotate_deg = 90 turns +Z towards +X. */
    CHECK(brightest_face(0.5, 0.5, 90, d) == SS_FACE_PX && d[0] > 0.98f);
    CHECK(brightest_face(0.5, 0.5, -90, d) == SS_FACE_NX);
}

/* A smooth function of direction, distinct per axis. */
static void smooth_fn(const float d[3], float out[3])
{
    out[0] = 2.0f + d[0];
    out[1] = 2.0f + d[1] + 0.5f * d[0] * d[2];
    out[2] = 2.0f + d[2];
}

/* Cell positions restated independently of cross.c: {face, col, row, rotated 180}. */
static const int hcells[6][4] = {{0, 2, 1, 0}, {1, 0, 1, 0}, {2, 1, 0, 0}, {3, 1, 2, 0}, {4, 1, 1, 0}, {5, 3, 1, 0}};
static const int vcells[6][4] = {{0, 2, 1, 0}, {1, 0, 1, 0}, {2, 1, 0, 0}, {3, 1, 2, 0}, {4, 1, 1, 0}, {5, 1, 3, 1}};

static void test_cross(int vertical)
{
    int w = 16, cols = vertical ? 3 : 4, rows = vertical ? 4 : 3;
    int iw = w * cols, ih = w * rows;
    float *img = calloc((size_t)iw * ih * 4, sizeof(float));
    const int(*cells)[4] = vertical ? vcells : hcells;
    for (int i = 0; i < 6; i++)
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                int fx = cells[i][3] ? w - 1 - x : x, fy = cells[i][3] ? w - 1 - y : y;
                float d[3];
                ss_texel_dir(cells[i][0], fx, fy, w, d);
                float *o = img + (((size_t)cells[i][2] * w + y) * iw + (size_t)cells[i][1] * w + x) * 4;
                smooth_fn(d, o);
                o[3] = 1;
            }
    /* The documented arrangement is the continuous one: across every border between two
     * used cells the image steps no more than inside a cell. */
    double inside = 0, across = 0;
    for (int y = 0; y < ih; y++)
        for (int x = 0; x + 1 < iw; x++) {
            const float *a = img + ((size_t)y * iw + x) * 4, *b = a + 4;
            if (a[3] == 0 || b[3] == 0)
                continue;
            double dd = fabs(a[0] - b[0]) + fabs(a[1] - b[1]) + fabs(a[2] - b[2]);
            if ((x + 1) % w == 0)
                across = fmax(across, dd);
            else
                inside = fmax(inside, dd);
        }
    for (int y = 0; y + 1 < ih; y++)
        for (int x = 0; x < iw; x++) {
            const float *a = img + ((size_t)y * iw + x) * 4, *b = a + (size_t)iw * 4;
            if (a[3] == 0 || b[3] == 0)
                continue;
            double dd = fabs(a[0] - b[0]) + fabs(a[1] - b[1]) + fabs(a[2] - b[2]);
            if ((y + 1) % w == 0)
                across = fmax(across, dd);
            else
                inside = fmax(inside, dd);
        }
    CHECK_MSG(across < 1.5 * inside, "cross step across cells %g, inside %g", across, inside);
    for (size_t i = 0; i < (size_t)iw * ih; i++)
        img[i * 4 + 3] = 1;
    char p[1024];
    test_tmp_path(vertical ? "vcross.exr" : "hcross.exr", p, sizeof p);
    CHECK(write_exr(p, iw, ih, "RGB", EXR_PIXEL_FLOAT, 0, EXR_COMPRESSION_ZIP, 0, 0, img) == 0);
    ss_cubemap cm;
    ss_load_report rep;
    ss_error err;
    CHECK(ss_load_environment(p, NULL, &cm, &rep, &err) == SS_OK);
    if (cm.data) {
        CHECK(rep.layout == (vertical ? SS_LAYOUT_VCROSS : SS_LAYOUT_HCROSS));
        CHECK(cm.size == w && cm.levels == 5);
        int ok = 1;
        for (int f = 0; f < 6; f++)
            for (int y = 0; y < w; y++)
                for (int x = 0; x < w; x++) {
                    float d[3], e[3];
                    ss_texel_dir(f, x, y, w, d);
                    smooth_fn(d, e);
                    const float *t = ss_cubemap_texel(&cm, 0, f, x, y);
                    ok &= t[0] == e[0] && t[1] == e[1] && t[2] == e[2];
                }
        CHECK(ok);
        ss_cubemap_free(&cm);
    }
    /* A forced layout of the wrong shape is refused. */
    ss_load_options opt;
    ss_load_options_default(&opt);
    opt.layout = vertical ? SS_LAYOUT_HCROSS : SS_LAYOUT_VCROSS;
    CHECK(ss_load_environment(p, &opt, &cm, NULL, &err) == SS_ERR_FORMAT);
    free(img);
}

static void test_faces(void)
{
    static const char *names[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
    int w = 8;
    float *face = malloc((size_t)w * w * 16);
    char p[1024], pattern[1024];
    for (int f = 0; f < 6; f++) {
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                float d[3];
                ss_texel_dir(f, x, y, w, d);
                smooth_fn(d, face + ((size_t)y * w + x) * 4);
                face[((size_t)y * w + x) * 4 + 3] = 1;
            }
        char nm[64];
        snprintf(nm, sizeof nm, "face_%s.exr", names[f]);
        test_tmp_path(nm, p, sizeof p);
        CHECK(write_exr(p, w, w, "RGB", EXR_PIXEL_FLOAT, 0, EXR_COMPRESSION_NONE, 0, 0, face) == 0);
    }
    test_tmp_path("face_{face}.exr", pattern, sizeof pattern);
    ss_cubemap cm;
    ss_load_report rep;
    ss_error err;
    CHECK(ss_load_environment(pattern, NULL, &cm, &rep, &err) == SS_OK);
    if (cm.data) {
        CHECK(rep.layout == SS_LAYOUT_FACES && cm.size == w && cm.levels == 4);
        int ok = 1;
        for (int f = 0; f < 6; f++)
            for (int y = 0; y < w; y++)
                for (int x = 0; x < w; x++) {
                    float d[3], e[3];
                    ss_texel_dir(f, x, y, w, d);
                    smooth_fn(d, e);
                    ok &= ss_cubemap_texel(&cm, 0, f, x, y)[0] == e[0] && ss_cubemap_texel(&cm, 0, f, x, y)[2] == e[2];
                }
        CHECK(ok);
        ss_cubemap_free(&cm);
    }
    /* One face of another size: the error names that file. */
    test_tmp_path("face_-y.exr", p, sizeof p);
    CHECK(write_exr(p, 4, 4, "RGB", EXR_PIXEL_FLOAT, 0, EXR_COMPRESSION_NONE, 0, 0, face) == 0);
    CHECK(ss_load_environment(pattern, NULL, &cm, NULL, &err) == SS_ERR_FORMAT);
    CHECK(strstr(err.message, p) != NULL);
    /* A missing face: SS_ERR_IO naming it. */
    remove(p);
    CHECK(ss_load_environment(pattern, NULL, &cm, NULL, &err) == SS_ERR_IO);
    CHECK(strstr(err.message, "face_-y.exr") != NULL);
    free(face);
}

static void test_magic_not_extension(void)
{
    char src[1024], p[1024];
    if (!test_data_path("env/rgbe/pmndrs_studio_512.hdr", src, sizeof src))
        return;
    test_tmp_path("really_hdr.exr", p, sizeof p);
    truncate_copy(src, p, test_file_size(src));
    ss_image img;
    ss_load_report rep;
    ss_error err;
    CHECK(ss_load_image(p, NULL, &img, &rep, &err) == SS_OK);
    CHECK(strcmp(rep.format, "hdr") == 0 && img.width == 512);
    ss_image_free(&img);
}

/* KTX2 / DDS cubes (written by the library's own writers): detected by magic, every level
 * kept with all_levels, face-size changes through the pyramid keep the mean. */
static void test_cube_files(void)
{
    ss_cubemap sky, cm;
    ss_error err;
    ss_load_report rep;
    if (ss_builtin_sky(32, &sky, &err) != SS_OK) {
        CHECK_MSG(0, "%s", err.message);
        return;
    }
    const char *names[2] = {"cube.ktx2", "cube.dds"};
    for (int i = 0; i < 2; i++) {
        char p[1024];
        test_tmp_path(names[i], p, sizeof p);
        ss_save_options so;
        ss_save_options_default(&so);
        so.pixel = SS_PIXEL_RGBA32F;
        if (ss_save_cubemap(p, &sky, &so, &err) != SS_OK) {
            CHECK_MSG(0, "%s", err.message);
            continue;
        }
        ss_load_options opt;
        ss_load_options_default(&opt);
        opt.all_levels = 1;
        CHECK(ss_load_environment(p, &opt, &cm, &rep, &err) == SS_OK);
        if (cm.data) {
            CHECK(rep.layout == SS_LAYOUT_CUBE && strcmp(rep.format, i ? "dds" : "ktx2") == 0);
            CHECK(cm.size == 32 && cm.levels == sky.levels);
            CHECK(memcmp(cm.data, sky.data, ss_cubemap_bytes(32, sky.levels)) == 0);
            ss_cubemap_free(&cm);
        }
        opt.all_levels = 0;
        opt.face_size = 8;
        CHECK(ss_load_environment(p, &opt, &cm, &rep, &err) == SS_OK);
        if (cm.data) {
            double a[3], b[3];
            ss_cubemap_mean(&cm, 0, a);
            ss_cubemap_mean(&sky, 0, b);
            CHECK(cm.size == 8 && cm.levels == 4);
            CHECK_NEAR(a[1], b[1], 1e-5 * b[1]);
            ss_cubemap_free(&cm);
        }
        opt.face_size = 0;
        opt.layout = SS_LAYOUT_EQUIRECT;
        CHECK(ss_load_environment(p, &opt, &cm, &rep, &err) == SS_ERR_INVALID_ARG);
    }
    ss_cubemap_free(&sky);
}

/* level0_only: the same level 0 as a full load, alone (levels = 1), from a cube file, a cross
 * and an equirect (whose texels fs - 1 - x reuse texel x's samples: both halves checked). */
static void test_level0_only(void)
{
    int ew = 64, eh = 32;
    float *img = malloc((size_t)ew * eh * 4 * sizeof(float));
    for (int y = 0; y < eh; y++)
        for (int x = 0; x < ew; x++) {
            float *o = img + ((size_t)y * ew + x) * 4;
            o[0] = 1.0f + (float)((x * 7 + y * 3) % 11);
            o[1] = 0.5f + (float)(x % 5) * (float)y;
            o[2] = (float)((x * x + y) % 13);
            o[3] = 1.0f;
        }
    char eq[1024], cube[1024], cross[1024];
    test_tmp_path("level0_eq.exr", eq, sizeof eq);
    test_tmp_path("cube.ktx2", cube, sizeof cube);
    test_tmp_path("hcross.exr", cross, sizeof cross);
    CHECK(write_exr(eq, ew, eh, "RGB", EXR_PIXEL_FLOAT, 0, EXR_COMPRESSION_ZIP, 0, 0, img) == 0);
    free(img);
    const char *paths[3] = {eq, cube, cross};
    for (int i = 0; i < 3; i++) {
        ss_load_options opt;
        ss_load_options_default(&opt);
        ss_cubemap full, base;
        ss_error err;
        if (ss_load_environment(paths[i], &opt, &full, NULL, &err) != SS_OK) {
            CHECK_MSG(0, "%s", err.message);
            continue;
        }
        opt.level0_only = 1;
        if (ss_load_environment(paths[i], &opt, &base, NULL, &err) != SS_OK) {
            CHECK_MSG(0, "%s", err.message);
            ss_cubemap_free(&full);
            continue;
        }
        CHECK_MSG(base.levels == 1 && full.levels > 1 && base.size == full.size, "%s: %d levels", paths[i], base.levels);
        CHECK_MSG(memcmp(base.level[0], full.level[0], ss_cubemap_bytes(full.size, 1)) == 0, "%s: level 0 differs",
                  paths[i]);
        ss_cubemap_free(&full);
        ss_cubemap_free(&base);
    }
}

int main(void)
{
    test_real_files();
    test_broken_files();
    test_limits();
    test_sanitize_and_exr_variants();
    test_png();
    test_equirect_orientation();
    test_cross(0);
    test_cross(1);
    test_faces();
    test_magic_not_extension();
    test_cube_files();
    test_level0_only();
    return test_finish("test_io_readers");
}
