/* splitsum/io.h - reading environments and writing cubemaps, 2D tables and previews.
 *
 * Readers turn any supported input into a float RGBA cubemap (conventions in cubemap.h):
 *   - equirectangular Radiance .hdr (stb_image) or OpenEXR .exr (OpenEXR's C API), any size;
 *   - six face images (explicit paths, or a pattern with +x/-x/.. or px/nx/.. names);
 *   - horizontal (4x3) and vertical (3x4) cross layouts;
 *   - KTX2 cubemaps (RGBA16F / RGBA32F, all stored levels) and DDS (DX10) cubemaps.
 * Equirect mapping: +Y is up; u = 0.5 (the image centre) looks along +Z, u = 0.25 along +X,
 * u = 0.75 along -X, u = 0 and 1 along -Z; v = 0 is the zenith. rotate_deg turns the
 * environment about +Y (positive: counter-clockwise seen from above, +Z towards +X).
 * Every loaded texel is sanitised: negative, NaN and Inf channels become 0 and are counted.
 *
 * Writers are atomic: they write a temporary file beside the target and rename it into place,
 * so a failure never leaves a truncated file and never replaces an existing one.
 */
#ifndef SPLITSUM_IO_H
#define SPLITSUM_IO_H

#include <stddef.h>

#include "splitsum/cubemap.h"
#include "splitsum/error.h"
#include "splitsum/image.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ss_layout {
    SS_LAYOUT_AUTO = 0, /* from the file type and the aspect ratio (2:1 equirect, 4:3 / 3:4 cross) */
    SS_LAYOUT_EQUIRECT,
    SS_LAYOUT_FACES,    /* six files */
    SS_LAYOUT_HCROSS,
    SS_LAYOUT_VCROSS,
    SS_LAYOUT_CUBE      /* a KTX2 / DDS cubemap */
} ss_layout;

/* Checked before any allocation. Zero fields take the defaults. */
typedef struct ss_limits {
    int max_face_size;   /* default 8192 (and at most 32768) */
    int max_image_side;  /* default 65536: width or height of a 2D input */
    size_t max_bytes;    /* memory budget for one decoded image or cube, default 4 GiB */
} ss_limits;

#define SS_DEFAULT_MAX_FACE_SIZE 8192
#define SS_DEFAULT_MAX_IMAGE_SIDE 65536
#define SS_DEFAULT_MAX_BYTES ((size_t)4 << 30)

typedef struct ss_load_options {
    ss_layout layout;  /* SS_LAYOUT_AUTO by default */
    int face_size;     /* 0: keep a cube's face size; an equirect of width W becomes the power of
                          two nearest W / 4. SS_FACE_SIZE_DETAIL: a cube keeps its size, an
                          equirect gets its detail face (ss_equirect_face_size) */
    double rotate_deg; /* equirect rotation about +Y */
    int all_levels;    /* KTX2 / DDS: load every stored level (else level 0 and rebuild mips) */
    int level0_only;   /* 1: level 0 alone (levels = 1), no mips built, for a caller that reads
                          level 0 only (ss_prefilter, ss_reference, the GPU filter); a face_size
                          resample still builds its own. 0 (default): a full chain */
    ss_limits limits;
} ss_load_options;

typedef struct ss_load_report {
    char format[8];            /* "hdr", "exr", "ktx2", "dds", "png" */
    ss_layout layout;          /* the layout actually used */
    int source_width, source_height;
    long long negative, nan, inf; /* channels sanitised to 0 */
    char levels_json[2048];    /* KTX2 splitsum.levels value, or "" */
} ss_load_report;

void ss_load_options_default(ss_load_options *opt);

/* Creates the folder dir and its missing parents (mkdir -p). 0 when dir is then a folder, -1
 * (errno set) otherwise. */
int ss_make_dirs(const char *dir);

/* ss_load_options.face_size for integrating an equirect at its own detail: the face of the
 * smallest power of two whose face-centre texels (2 / F radians) are no wider than the map's
 * pixels (2 pi / W), F = 2^ceil(log2(W / pi)): W/2 for a power-of-two W. A cube whose texels are
 * 27 % wider than the pixels (W/4) loses detail that the narrow lobes see (docs/prefilter.md). */
#define SS_FACE_SIZE_DETAIL (-1)

/* An equirect of width W: its detail face size (detail = 1, above), or the power of two nearest
 * W / 4 (detail = 0: the default cube and output size). */
int ss_equirect_face_size(int width, int detail);

/* The input name of the built-in sky (ss_builtin_sky), accepted wherever a path is, and its
 * face size when none is asked for. */
#define SS_BUILTIN_SKY "builtin:sky"
#define SS_BUILTIN_SKY_SIZE 256

/* Loads an environment into `out` (allocated here; free with ss_cubemap_free). Unless
 * all_levels is set, level 0 holds the loaded cube and the mip chain is rebuilt from it.
 * `path` may be a face pattern (see ss_find_faces) or SS_BUILTIN_SKY. rep may be NULL. */
ss_status ss_load_environment(const char *path, const ss_load_options *opt, ss_cubemap *out,
                              ss_load_report *rep, ss_error *err);

/* Six faces in the order +X -X +Y -Y +Z -Z. */
ss_status ss_load_faces(const char *const paths[6], const ss_load_options *opt, ss_cubemap *out,
                        ss_load_report *rep, ss_error *err);

/* Expands a pattern containing "{face}" (replaced by +x -x +y -y +z -z, or px nx py ny pz nz,
 * whichever set exists) into six paths. Returns SS_ERR_IO naming the first missing file. */
ss_status ss_find_faces(const char *pattern, char paths[6][1024], ss_error *err);

/* Loads a 2D image (.hdr, .exr, .png) as float RGBA (PNG: sRGB decoded to linear). */
ss_status ss_load_image(const char *path, const ss_limits *limits, ss_image *out, ss_load_report *rep,
                        ss_error *err);

/* Anti-aliased equirect -> cube resampling: each cube texel averages the equirect over its
 * footprint (supersampled), so a small sun keeps its energy. Allocates `out` with full mips. */
ss_status ss_equirect_to_cube(const ss_image *eq, int face_size, double rotate_deg, ss_cubemap *out,
                              ss_error *err);

/* The built-in procedural sky: a ~0.5 degree sun of radiance in the tens of thousands, a blue
 * sky gradient and a ground. Full mip chain. */
ss_status ss_builtin_sky(int face_size, ss_cubemap *out, ss_error *err);

/* Sanitises RGB(A) floats in place: negative, NaN and Inf channels become 0 (counted in rep). */
void ss_sanitize(float *rgba, size_t texels, ss_load_report *rep);

typedef enum ss_file_format {
    SS_FILE_AUTO = 0, /* from the path's extension */
    SS_FILE_KTX2,
    SS_FILE_DDS,
    SS_FILE_EXR,      /* cubemaps: one file per face and level */
    SS_FILE_HDR,      /* cubemaps: one file per face and level */
    SS_FILE_PNG       /* 2D tables as 16-bit; cubemaps as a tonemapped preview */
} ss_file_format;

typedef enum ss_pixel_format {
    SS_PIXEL_RGBA16F = 0,  /* VK_FORMAT_R16G16B16A16_SFLOAT (default) */
    SS_PIXEL_RGBA32F,      /* VK_FORMAT_R32G32B32A32_SFLOAT */
    SS_PIXEL_B10G11R11,    /* VK_FORMAT_B10G11R11_UFLOAT_PACK32 */
    SS_PIXEL_E5B9G9R9,     /* VK_FORMAT_E5B9G9R9_UFLOAT_PACK32 */
    SS_PIXEL_RG16F,        /* 2D tables with two channels */
    SS_PIXEL_RG32F
} ss_pixel_format;

typedef struct ss_kv {
    const char *key, *value; /* KTX2 key/value data (value written with its NUL) */
} ss_kv;

typedef struct ss_save_options {
    ss_file_format format; /* SS_FILE_AUTO by default */
    ss_pixel_format pixel; /* SS_PIXEL_RGBA16F by default */
    const ss_kv *kv;       /* extra key/value pairs, e.g. {"splitsum.levels", json} */
    int kv_count;
} ss_save_options;

void ss_save_options_default(ss_save_options *opt);

/* File format named by a path's extension (.ktx2 .dds .exr .hdr .png), SS_FILE_AUTO if none. */
ss_file_format ss_format_from_path(const char *path);

/* Writes every level of the cubemap. KTX2 and DDS hold the whole chain in one file. For EXR and
 * HDR the path is a base: "sky.exr" writes "sky_L0_px.exr" ... "sky_L<k>_<face>.exr", face in
 * px nx py ny pz nz, one file per level and face (each file atomic, the set is not). PNG writes
 * the default preview. Half and packed-float outputs saturate at the format's largest finite
 * value (65504 for half) instead of turning a bright sun into Inf. KTX2 files carry
 * KTXorientation "rd", KTXwriter and the opt->kv pairs (sorted by key). */
ss_status ss_save_cubemap(const char *path, const ss_cubemap *cm, const ss_save_options *opt, ss_error *err);

/* Writes a 2D table or image: KTX2 (2D texture), EXR, HDR, or 16-bit PNG (values clamped to [0,1]). */
ss_status ss_save_image(const char *path, const ss_image *img, const ss_save_options *opt, ss_error *err);

/* Preview tonemapping: linear * 2^exposure, then the operator per channel, then the sRGB
 * transfer. ACES: Narkowicz 2015 fit x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14);
 * Reinhard: x / (1 + x); clamp: min(x, 1). Cross layout (4 x 3 cells, no face rotated):
 * row 1 = -X +Z +X -Z, +Y above +Z, -Y below +Z; empty cells opaque black. */
typedef enum ss_tonemap { SS_TONEMAP_ACES = 0, SS_TONEMAP_REINHARD, SS_TONEMAP_CLAMP } ss_tonemap;

typedef struct ss_preview_options {
    float exposure;   /* stops, default 0 */
    ss_tonemap tonemap;
    int level;        /* -1: all levels side by side; else one level as a horizontal cross */
    int face;         /* >= 0: only this face of `level`, magnified by zoom */
    int zoom;         /* nearest-neighbour magnification, default 1 */
} ss_preview_options;

void ss_preview_options_default(ss_preview_options *opt);

/* Tonemapped 8-bit sRGB PNG of a cubemap: a horizontal cross of one level, all levels side by
 * side (each as a cross scaled to the level-0 size), or one face magnified. */
ss_status ss_save_preview(const char *path, const ss_cubemap *cm, const ss_preview_options *opt, ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
