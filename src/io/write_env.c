/* Babylon.js .env environment files (Babylon's Misc/environmentTextureTools: GetEnvInfo,
 * CreateEnvTextureAsync, UploadEnvLevelsAsync; docs/engines.md).
 *
 * Layout: 8 magic bytes 86 16 87 96 F6 D6 96 36 | the JSON manifest, NUL-terminated | the images,
 * each at manifest position (counted from just after the NUL) with its length. Manifest version
 * 2: width (level-0 face size), imageType "image/png", irradiance as the spherical polynomial
 * {x, y, z, xx, yy, zz, yz, zx, xy} (RGB each), specular.mipmaps = one {position, length} per
 * face, level-major, faces +X -X +Y -Y +Z -Z, and specular.lodGenerationScale 0.8. Babylon's
 * loader requires the full chain (6 (log2(width) + 1) images). Each face is an RGBD PNG (8-bit
 * RGBA).
 * Orientation: Babylon's world is left-handed, and glTF's right-handed frame (ours) maps onto it
 * by z -> -z (its glTF loader's root node); a .env is sampled at the left-handed direction (in a
 * right-handed scene Babylon negates z before the lookup, REFLECTIONMAP_OPPOSITEZ). So face f of
 * the file holds our radiance at (x, y, -z): +Z and -Z trade places, the side faces and +-Z are
 * mirrored left-right, +-Y top-bottom. And Babylon writes its faces through readPixels with
 * DumpData's invertY and loads them with invertY, so a PNG's first row is the face's bottom row:
 * rows are stored bottom to top. Both were checked by rendering in Babylon.js
 * (tests/test_engines.sh). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/formats.h"
#include "splitsum/engines.h"

static const unsigned char env_magic[8] = {0x86, 0x16, 0x87, 0x96, 0xF6, 0xD6, 0x96, 0x36};

typedef struct png_blob {
    unsigned char *data;
    size_t size;
} png_blob;

static void free_blobs(png_blob *b, int n)
{
    for (int i = 0; i < n; i++)
        free(b[i].data);
    free(b);
}

/* Face f of a level in Babylon's layout (above) from our cube face of width w into rgba. */
static void babylon_face(const ss_cubemap *cm, int level, int f, float *rgba)
{
    static const int from[6] = {SS_FACE_PX, SS_FACE_NX, SS_FACE_PY, SS_FACE_NY, SS_FACE_NZ, SS_FACE_PZ};
    int w = ss_level_size(cm->size, level);
    int side = f != SS_FACE_PY && f != SS_FACE_NY; /* mirrored left-right by z -> -z */
    const float *src = ss_cubemap_face(cm, level, from[f]);
    for (int y = 0; y < w; y++)
        for (int x = 0; x < w; x++) {
            /* z -> -z flips +-Y top-bottom, which the bottom-to-top rows undo */
            int sx = side ? w - 1 - x : x, sy = side ? w - 1 - y : y;
            memcpy(rgba + 4 * ((size_t)y * w + x), src + 4 * ((size_t)sy * w + sx), 4 * sizeof(float));
        }
}

/* Every face of every level as an RGBD PNG, level-major. */
static ss_status encode_faces(const char *path, const ss_cubemap *cm, png_blob **out, ss_error *err)
{
    int n = cm->levels * 6;
    png_blob *b = calloc((size_t)n, sizeof *b);
    unsigned char *px = malloc((size_t)cm->size * cm->size * 4);
    float *face = malloc((size_t)cm->size * cm->size * 4 * sizeof(float));
    ss_status st = b && px && face ? SS_OK : ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
    for (int k = 0; st == SS_OK && k < cm->levels; k++) {
        int w = ss_level_size(cm->size, k);
        for (int f = 0; st == SS_OK && f < 6; f++) {
            babylon_face(cm, k, f, face);
            ss_rgbd_encode(face, (size_t)w * w, px);
            st = ss_encode_png8(px, w, w, path, &b[k * 6 + f].data, &b[k * 6 + f].size, err);
        }
    }
    free(face);
    free(px);
    if (st != SS_OK && b) {
        free_blobs(b, n);
        b = NULL;
    }
    *out = b;
    return st;
}

static int write_manifest(FILE *fp, const ss_cubemap *cm, const ss_sh *sh, const png_blob *b)
{
    static const char *const keys[9] = {"x", "y", "z", "xx", "yy", "zz", "yz", "zx", "xy"};
    double poly[9][3];
    ss_sh_babylon_polynomial(sh, poly);
    int ok = fprintf(fp, "{\"version\":2,\"width\":%d,\"imageType\":\"image/png\",\"irradiance\":{", cm->size) > 0;
    for (int i = 0; ok && i < 9; i++)
        ok = fprintf(fp, "%s\"%s\":[%.9g,%.9g,%.9g]", i ? "," : "", keys[i], poly[i][0], poly[i][1], poly[i][2]) > 0;
    ok = ok && fprintf(fp, "},\"specular\":{\"mipmaps\":[") > 0;
    size_t pos = 0;
    for (int i = 0; ok && i < cm->levels * 6; i++) {
        ok = fprintf(fp, "%s{\"length\":%zu,\"position\":%zu}", i ? "," : "", b[i].size, pos) > 0;
        pos += b[i].size;
    }
    return ok && fprintf(fp, "],\"lodGenerationScale\":0.8}}") > 0 && fputc('\0', fp) == 0;
}

ss_status ss_save_babylon_env(const char *path, const ss_cubemap *cm, const ss_sh *sh, ss_error *err)
{
    if (!path || !cm || !cm->data || !sh || sh->bands < 3)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: a cubemap and 3-band SH are needed",
                            path ? path : "(null)");
    if ((cm->size & (cm->size - 1)) != 0 || cm->levels != ss_full_chain_levels(cm->size))
        return ss_error_set(err, SS_ERR_INVALID_ARG,
                            "%s: Babylon's .env needs a power-of-two face and the full chain (got %d, %d levels)", path,
                            cm->size, cm->levels);
    png_blob *b;
    ss_status st = encode_faces(path, cm, &b, err);
    if (st != SS_OK)
        return st;
    ss_atomic_file af;
    st = ss_atomic_open(&af, path, err);
    if (st != SS_OK) {
        free_blobs(b, cm->levels * 6);
        return st;
    }
    int ok = fwrite(env_magic, 1, sizeof env_magic, af.fp) == sizeof env_magic && write_manifest(af.fp, cm, sh, b);
    for (int i = 0; ok && i < cm->levels * 6; i++)
        ok = fwrite(b[i].data, 1, b[i].size, af.fp) == b[i].size;
    free_blobs(b, cm->levels * 6);
    if (!ok) {
        ss_atomic_abort(&af);
        return ss_error_set(err, SS_ERR_IO, "%s: write failed", path);
    }
    return ss_atomic_commit(&af, err);
}
