/* Public save entry points: pick the writer from the options or the path's extension. */
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "io/formats.h"

void ss_save_options_default(ss_save_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->format = SS_FILE_AUTO;
    opt->pixel = SS_PIXEL_RGBA16F;
}

/* The extension of the last path component, without the dot, or NULL. */
static const char *path_ext(const char *path)
{
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(slash ? slash + 1 : path, '.');
    return dot && dot[1] ? dot + 1 : NULL;
}

ss_file_format ss_format_from_path(const char *path)
{
    const char *e = path ? path_ext(path) : NULL;
    if (!e)
        return SS_FILE_AUTO;
    if (strcasecmp(e, "ktx2") == 0)
        return SS_FILE_KTX2;
    if (strcasecmp(e, "dds") == 0)
        return SS_FILE_DDS;
    if (strcasecmp(e, "exr") == 0)
        return SS_FILE_EXR;
    if (strcasecmp(e, "hdr") == 0)
        return SS_FILE_HDR;
    if (strcasecmp(e, "png") == 0)
        return SS_FILE_PNG;
    return SS_FILE_AUTO;
}

static ss_file_format resolve_format(const char *path, const ss_save_options *opt)
{
    if (opt && opt->format != SS_FILE_AUTO)
        return opt->format;
    return ss_format_from_path(path);
}

/* Face file names for the per-face formats: "<base>_L<k>_<face>.<ext>" where base is the
 * path without its extension and face is px nx py ny pz nz (no '+' / '-' so the names are
 * safe in shells and URLs). */
static ss_status save_faces(const char *path, const ss_cubemap *cm, ss_file_format fmt, const ss_save_options *opt,
                            ss_error *err)
{
    static const char *face_names[6] = {"px", "nx", "py", "ny", "pz", "nz"};
    const char *ext = fmt == SS_FILE_EXR ? "exr" : "hdr";
    const char *e = path_ext(path);
    size_t base_len = e ? (size_t)(e - 1 - path) : strlen(path);
    if (base_len + 32 >= 4096)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%.200s...: output path too long", path);
    for (int k = 0; k < cm->levels; k++) {
        int w = ss_level_size(cm->size, k);
        for (int f = 0; f < 6; f++) {
            char name[4096];
            snprintf(name, sizeof name, "%.*s_L%d_%s.%s", (int)base_len, path, k, face_names[f], ext);
            ss_image img = {w, w, 4, ss_cubemap_face(cm, k, f)};
            ss_status st = fmt == SS_FILE_EXR ? ss_write_exr(name, &img, opt, err) : ss_write_hdr(name, &img, err);
            if (st != SS_OK)
                return st;
        }
    }
    return SS_OK;
}

ss_status ss_save_cubemap(const char *path, const ss_cubemap *cm, const ss_save_options *opt, ss_error *err)
{
    if (!path || !path[0])
        return ss_error_set(err, SS_ERR_INVALID_ARG, "output: empty file name");
    if (!cm || !cm->data || cm->size < 1 || cm->levels < 1 || cm->levels > ss_full_chain_levels(cm->size))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid cubemap to write", path);
    ss_file_format fmt = resolve_format(path, opt);
    switch (fmt) {
    case SS_FILE_KTX2: return ss_write_ktx2_cube(path, cm, opt, err);
    case SS_FILE_DDS: return ss_write_dds_cube(path, cm, opt, err);
    case SS_FILE_EXR:
    case SS_FILE_HDR: return save_faces(path, cm, fmt, opt, err);
    case SS_FILE_PNG: {
        ss_preview_options po;
        ss_preview_options_default(&po);
        return ss_save_preview(path, cm, &po, err);
    }
    case SS_FILE_AUTO: break;
    }
    return ss_error_set(err, SS_ERR_INVALID_ARG,
                        "%s: cannot tell the output format from the name (use .ktx2 .dds .exr .hdr .png)", path);
}

ss_status ss_save_image(const char *path, const ss_image *img, const ss_save_options *opt, ss_error *err)
{
    if (!path || !path[0])
        return ss_error_set(err, SS_ERR_INVALID_ARG, "output: empty file name");
    if (!img || !img->data || img->width < 1 || img->height < 1 || img->channels < 1 || img->channels > 4)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: invalid image to write", path);
    switch (resolve_format(path, opt)) {
    case SS_FILE_KTX2: return ss_write_ktx2_2d(path, img, opt, err);
    case SS_FILE_EXR: return ss_write_exr(path, img, opt, err);
    case SS_FILE_HDR: return ss_write_hdr(path, img, err);
    case SS_FILE_PNG: return ss_write_png16(path, img, err);
    case SS_FILE_DDS: return ss_error_set(err, SS_ERR_UNSUPPORTED, "%s: DDS output is for cubemaps only", path);
    case SS_FILE_AUTO: break;
    }
    return ss_error_set(err, SS_ERR_INVALID_ARG,
                        "%s: cannot tell the output format from the name (use .ktx2 .exr .hdr .png)", path);
}
