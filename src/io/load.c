/* Public loading entry points: format detection by magic bytes, layout choice, limits,
 * sanitising, face-size selection and the rebuilt mip chain. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/formats.h"
#include "io/layouts.h"
#include "io/limits.h"

void ss_load_options_default(ss_load_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->layout = SS_LAYOUT_AUTO;
}

void ss_sanitize(float *rgba, size_t texels, ss_load_report *rep)
{
    long long neg = 0, nan = 0, inf = 0;
    for (size_t i = 0; i < texels; i++)
        for (int c = 0; c < 3; c++) {
            float v = rgba[i * 4 + c];
            if (isnan(v)) {
                nan++;
                rgba[i * 4 + c] = 0.0f;
            } else if (isinf(v)) {
                inf++;
                rgba[i * 4 + c] = 0.0f;
            } else if (v < 0.0f) {
                neg++;
                rgba[i * 4 + c] = 0.0f;
            }
        }
    if (rep) {
        rep->negative += neg;
        rep->nan += nan;
        rep->inf += inf;
    }
}

int ss_equirect_face_size(int width, int detail)
{
    if (!detail)
        return ss_nearest_pow2((double)width / 4.0);
    int f = 1;
    while (f < (1 << 30) && f * M_PI < width)
        f *= 2;
    return f;
}

int ss_nearest_pow2(double x)
{
    if (!(x > 1.0))
        return 1;
    double e = floor(log2(x) + 0.5);
    if (e > 30)
        e = 30;
    return 1 << (int)e;
}

ss_status ss_detect_magic(const char *path, ss_magic *out, ss_error *err)
{
    static const unsigned char ktx2[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, '\r', '\n', 0x1A, '\n'};
    static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    static const unsigned char exr[4] = {0x76, 0x2f, 0x31, 0x01};
    unsigned char b[16] = {0};
    *out = SS_MAGIC_UNKNOWN;
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot open for reading", path);
    size_t n = fread(b, 1, sizeof b, fp);
    fclose(fp);
    if (n >= 12 && memcmp(b, ktx2, 12) == 0)
        *out = SS_MAGIC_KTX2;
    else if (n >= 8 && memcmp(b, png, 8) == 0)
        *out = SS_MAGIC_PNG;
    else if (n >= 4 && memcmp(b, exr, 4) == 0)
        *out = SS_MAGIC_EXR;
    else if (n >= 4 && memcmp(b, "DDS ", 4) == 0)
        *out = SS_MAGIC_DDS;
    else if ((n >= 10 && memcmp(b, "#?RADIANCE", 10) == 0) || (n >= 6 && memcmp(b, "#?RGBE", 6) == 0))
        *out = SS_MAGIC_HDR;
    return SS_OK;
}

ss_status ss_load_image_into(const char *path, const ss_limits *lim, ss_image *out, ss_load_report *rep,
                             ss_error *err)
{
    ss_limits l;
    ss_magic m;
    ss_status st;
    memset(out, 0, sizeof *out);
    ss_limits_resolve(lim, &l);
    if ((st = ss_detect_magic(path, &m, err)) != SS_OK)
        return st;
    const char *fmt = "";
    switch (m) {
    case SS_MAGIC_HDR: st = ss_read_hdr(path, &l, out, err); fmt = "hdr"; break;
    case SS_MAGIC_EXR: st = ss_read_exr(path, &l, out, err); fmt = "exr"; break;
    case SS_MAGIC_PNG: st = ss_read_png(path, &l, out, err); fmt = "png"; break;
    case SS_MAGIC_KTX2:
    case SS_MAGIC_DDS:
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: a %s cubemap, not a 2D image", path,
                            m == SS_MAGIC_KTX2 ? "KTX2" : "DDS");
    default:
        return ss_error_set(err, SS_ERR_FORMAT,
                            "%s: not a Radiance .hdr, OpenEXR, PNG, KTX2 or DDS file (unknown magic bytes)", path);
    }
    if (st != SS_OK)
        return st;
    if (out->channels != 4) { /* every reader promises RGBA; guard the promise */
        ss_image_free(out);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: reader returned %d channels", path, out->channels);
    }
    ss_sanitize(out->data, (size_t)out->width * (size_t)out->height, rep);
    if (rep) {
        snprintf(rep->format, sizeof rep->format, "%s", fmt);
        rep->source_width = out->width;
        rep->source_height = out->height;
    }
    return SS_OK;
}

ss_status ss_load_image(const char *path, const ss_limits *limits, ss_image *out, ss_load_report *rep,
                        ss_error *err)
{
    if (rep)
        memset(rep, 0, sizeof *rep);
    return ss_load_image_into(path, limits, out, rep, err);
}

/* Sanitises every level of a cube read from a KTX2 / DDS file and gives it the chain the
 * options ask for. */
static ss_status finish_cube(const char *path, ss_cubemap *cm, const ss_load_options *opt, const ss_limits *lim,
                             ss_load_report *rep, ss_error *err)
{
    for (int k = 0; k < cm->levels; k++) {
        size_t w = (size_t)ss_level_size(cm->size, k);
        ss_sanitize(cm->level[k], w * w * 6, rep);
    }
    ss_status st;
    if (opt->face_size > 0 && opt->face_size != cm->size) {
        if ((st = ss_check_cube_limits(path, opt->face_size, 0, lim, err)) != SS_OK)
            return st;
        ss_cubemap full, res;
        /* The resampler reads the source pyramid: give it a full chain first. */
        if ((st = ss_cubemap_alloc(&full, cm->size, 0, err)) != SS_OK)
            return st;
        memcpy(full.level[0], cm->level[0], (size_t)cm->size * cm->size * 6 * 4 * sizeof(float));
        ss_cubemap_build_mips(&full, 0);
        st = ss_cube_resample(&full, opt->face_size, &res, err);
        ss_cubemap_free(&full);
        if (st != SS_OK)
            return st;
        ss_cubemap_free(cm);
        *cm = res;
        return SS_OK;
    }
    if (opt->all_levels)
        return SS_OK;
    if (opt->level0_only) { /* the reader's full chain stays allocated; only level 0 is filled and shown */
        cm->levels = 1;
        return SS_OK;
    }
    int full_levels = ss_full_chain_levels(cm->size);
    if (cm->levels != full_levels) {
        ss_cubemap full;
        if ((st = ss_cubemap_alloc(&full, cm->size, 0, err)) != SS_OK)
            return st;
        memcpy(full.level[0], cm->level[0], (size_t)cm->size * cm->size * 6 * 4 * sizeof(float));
        ss_cubemap_free(cm);
        *cm = full;
    }
    ss_cubemap_build_mips(cm, 0);
    return SS_OK;
}

static ss_status load_cube_file(const char *path, ss_magic m, const ss_load_options *opt, const ss_limits *lim,
                                ss_cubemap *out, ss_load_report *rep, ss_error *err)
{
    ss_status st;
    if (m == SS_MAGIC_KTX2)
        st = ss_read_ktx2(path, lim, opt->all_levels, out, rep ? rep->levels_json : NULL,
                          rep ? sizeof rep->levels_json : 0, err);
    else
        st = ss_read_dds(path, lim, opt->all_levels, out, err);
    if (st != SS_OK)
        return st;
    if (rep) {
        snprintf(rep->format, sizeof rep->format, "%s", m == SS_MAGIC_KTX2 ? "ktx2" : "dds");
        rep->layout = SS_LAYOUT_CUBE;
        rep->source_width = rep->source_height = out->size;
    }
    st = finish_cube(path, out, opt, lim, rep, err);
    if (st != SS_OK)
        ss_cubemap_free(out);
    return st;
}

static const char *layout_name(ss_layout l)
{
    switch (l) {
    case SS_LAYOUT_EQUIRECT: return "equirect";
    case SS_LAYOUT_FACES: return "faces";
    case SS_LAYOUT_HCROSS: return "hcross";
    case SS_LAYOUT_VCROSS: return "vcross";
    case SS_LAYOUT_CUBE: return "cube";
    default: return "auto";
    }
}

/* A 2D image in a cross or equirect layout -> cube with the requested face size. */
static ss_status image_to_cube(const char *path, const ss_image *img, const ss_load_options *opt,
                               const ss_limits *lim, ss_cubemap *out, ss_load_report *rep, ss_error *err)
{
    ss_layout layout = opt->layout;
    long long w = img->width, h = img->height;
    if (layout == SS_LAYOUT_AUTO) {
        if (w == 2 * h)
            layout = SS_LAYOUT_EQUIRECT;
        else if (3 * w == 4 * h)
            layout = SS_LAYOUT_HCROSS;
        else if (4 * w == 3 * h)
            layout = SS_LAYOUT_VCROSS;
        else
            return ss_error_set(err, SS_ERR_FORMAT,
                                "%s: cannot tell the layout of a %lldx%lld image (2:1 equirect, 4:3 or 3:4 cross); "
                                "name it with --layout",
                                path, w, h);
    }
    if (rep)
        rep->layout = layout;
    ss_status st;
    if (layout == SS_LAYOUT_EQUIRECT) {
        int fs = opt->face_size > 0 ? opt->face_size : ss_equirect_face_size((int)w, opt->face_size < 0);
        if ((st = ss_check_cube_limits(path, fs, 0, lim, err)) != SS_OK)
            return st;
        st = ss_equirect_to_cube_levels(img, fs, opt->rotate_deg, opt->level0_only ? 1 : 0, out, err);
        if (st != SS_OK && err && strstr(err->message, path) == NULL) {
            char msg[SS_ERROR_MESSAGE_MAX];
            snprintf(msg, sizeof msg, "%s", err->message);
            ss_error_set(err, st, "%s: %s", path, msg);
        }
        return st;
    }
    if (layout == SS_LAYOUT_HCROSS || layout == SS_LAYOUT_VCROSS) {
        long long fs = layout == SS_LAYOUT_HCROSS ? w / 4 : w / 3;
        if ((st = ss_check_cube_limits(path, fs, 0, lim, err)) != SS_OK)
            return st;
        ss_cubemap cube;
        if ((st = ss_cross_to_cube(img, layout, path, &cube, err)) != SS_OK)
            return st;
        int resample = opt->face_size > 0 && opt->face_size != cube.size;
        if (resample || !opt->level0_only)
            ss_cubemap_build_mips(&cube, 0); /* ss_cube_resample reads the pyramid */
        else
            cube.levels = 1;
        if (resample) {
            if ((st = ss_check_cube_limits(path, opt->face_size, 0, lim, err)) != SS_OK) {
                ss_cubemap_free(&cube);
                return st;
            }
            st = ss_cube_resample(&cube, opt->face_size, out, err);
            ss_cubemap_free(&cube);
            return st;
        }
        *out = cube;
        return SS_OK;
    }
    return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: layout %s does not apply to a 2D image", path,
                        layout_name(layout));
}

ss_status ss_load_environment(const char *path, const ss_load_options *opt, ss_cubemap *out,
                              ss_load_report *rep, ss_error *err)
{
    ss_load_options defaults;
    ss_limits lim;
    ss_status st;
    memset(out, 0, sizeof *out);
    if (rep)
        memset(rep, 0, sizeof *rep);
    if (!opt) {
        ss_load_options_default(&defaults);
        opt = &defaults;
    }
    if (!path || !*path)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "load: empty path");
    if (opt->face_size < 0 && opt->face_size != SS_FACE_SIZE_DETAIL)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid face size %d", path, opt->face_size);
    ss_limits_resolve(&opt->limits, &lim);
    if (opt->face_size > lim.max_face_size)
        return ss_error_set(err, SS_ERR_LIMIT, "%s: face size %d exceeds the limit %d", path, opt->face_size,
                            lim.max_face_size);

    if (strcmp(path, SS_BUILTIN_SKY) == 0) {
        st = ss_builtin_sky(opt->face_size > 0 ? opt->face_size : SS_BUILTIN_SKY_SIZE, out, err);
        if (st == SS_OK && rep) {
            snprintf(rep->format, sizeof rep->format, "sky");
            rep->layout = SS_LAYOUT_CUBE;
            rep->source_width = rep->source_height = out->size;
        }
        return st;
    }

    if (strstr(path, "{face}") || opt->layout == SS_LAYOUT_FACES) {
        char paths[6][1024];
        if (!strstr(path, "{face}"))
            return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: the faces layout needs a pattern containing {face}",
                                path);
        if ((st = ss_find_faces(path, paths, err)) != SS_OK)
            return st;
        const char *p[6];
        for (int f = 0; f < 6; f++)
            p[f] = paths[f];
        return ss_load_faces(p, opt, out, rep, err);
    }

    ss_magic m;
    if ((st = ss_detect_magic(path, &m, err)) != SS_OK)
        return st;
    if (m == SS_MAGIC_KTX2 || m == SS_MAGIC_DDS) {
        if (opt->layout != SS_LAYOUT_AUTO && opt->layout != SS_LAYOUT_CUBE)
            return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: a cubemap file cannot use layout %s", path,
                                layout_name(opt->layout));
        return load_cube_file(path, m, opt, &lim, out, rep, err);
    }
    if (opt->layout == SS_LAYOUT_CUBE)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: layout cube needs a KTX2 or DDS file", path);

    ss_image img;
    if ((st = ss_load_image_into(path, &lim, &img, rep, err)) != SS_OK)
        return st;
    st = image_to_cube(path, &img, opt, &lim, out, rep, err);
    ss_image_free(&img);
    return st;
}
