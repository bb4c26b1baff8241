/* Internal interface between the per-format readers / writers and the public io.h entry
 * points (load.c, save.c). Every reader checks limits before allocating and names the file in
 * its errors; every writer goes through ss_atomic_* so no partial file is ever left. */
#ifndef SS_IO_FORMATS_H
#define SS_IO_FORMATS_H

#include <stdint.h>
#include <stdio.h>

#include "splitsum/io.h"

/* ---- 2D readers: float RGBA (4 channels), rows top to bottom ---- */
ss_status ss_read_hdr(const char *path, const ss_limits *lim, ss_image *out, ss_error *err);
ss_status ss_read_exr(const char *path, const ss_limits *lim, ss_image *out, ss_error *err);
ss_status ss_read_png(const char *path, const ss_limits *lim, ss_image *out, ss_error *err);

/* ---- cube readers (KTX2 RGBA16F/RGBA32F cubemaps, DDS DX10 cubemaps) ----
 * all_levels: keep every stored level (else level 0 only, in a full chain whose mips the caller
 * builds: load.c's finish_cube, after sanitising).
 * levels_json (may be NULL): receives the splitsum.levels key/value, or "". */
ss_status ss_read_ktx2(const char *path, const ss_limits *lim, int all_levels, ss_cubemap *out,
                       char *levels_json, size_t levels_json_size, ss_error *err);
ss_status ss_read_dds(const char *path, const ss_limits *lim, int all_levels, ss_cubemap *out, ss_error *err);

/* ---- equirect to cube (equirect.c) ---- */
/* ss_equirect_to_cube with `levels` levels (0: the full chain), the mips built from level 0. */
ss_status ss_equirect_to_cube_levels(const ss_image *eq, int face_size, double rotate_deg, int levels, ss_cubemap *out,
                                     ss_error *err);

/* ---- writers ---- */
ss_status ss_write_ktx2_cube(const char *path, const ss_cubemap *cm, const ss_save_options *opt, ss_error *err);
ss_status ss_write_ktx2_2d(const char *path, const ss_image *img, const ss_save_options *opt, ss_error *err);
ss_status ss_write_dds_cube(const char *path, const ss_cubemap *cm, const ss_save_options *opt, ss_error *err);
/* 2D float images; channels 1..4 of img are written (EXR: half or float per opt->pixel). */
ss_status ss_write_exr(const char *path, const ss_image *img, const ss_save_options *opt, ss_error *err);
ss_status ss_write_hdr(const char *path, const ss_image *img, ss_error *err);
ss_status ss_write_png16(const char *path, const ss_image *img, ss_error *err);
ss_status ss_write_png8(const char *path, const unsigned char *rgba8, int width, int height, ss_error *err);
/* An 8-bit RGBA PNG in memory (*out malloc'ed, freed by the caller); `name` names it in errors. */
ss_status ss_encode_png8(const unsigned char *rgba8, int width, int height, const char *name, unsigned char **out,
                         size_t *out_size, ss_error *err);
/* preview.c's per-texel transform: linear * scale, tonemap operator, sRGB OETF, A = 255. */
void ss_preview_shade_rgba8(const float *rgba, float scale, ss_tonemap op, unsigned char out[4]);

/* ---- atomic output: write to "<path>.tmp-XXXXXX" beside the target, rename on commit ---- */
typedef struct ss_atomic_file {
    FILE *fp;
    char tmp[4096];
    char path[4096];
} ss_atomic_file;

ss_status ss_atomic_open(ss_atomic_file *f, const char *path, ss_error *err);
/* Flushes, fsyncs, closes and renames into place; on failure removes the temporary. */
ss_status ss_atomic_commit(ss_atomic_file *f, ss_error *err);
/* Closes and removes the temporary. Safe to call after a failed commit. */
void ss_atomic_abort(ss_atomic_file *f);

/* A C identifier from `name` (or `fallback` when empty): other characters become '_', and a
 * leading digit too. For the C-header writers. */
void ss_c_identifier(const char *name, const char *fallback, char *out, size_t n);

/* ---- half floats (IEEE 754 binary16, round to nearest even) ---- */
uint16_t ss_float_to_half(float f);
float ss_half_to_float(uint16_t h);

#endif
