/* glTF EXT_lights_image_based (KhronosGroup/glTF extensions/2.0/Vendor/EXT_lights_image_based):
 * one light in NAME.gltf with intensity 1, identity rotation, irradianceCoefficients (9 x RGB,
 * l <= 2), specularImageSize (level-0 face size) and specularImages (levels x 6 indices into
 * "images", faces +X -X +Y -Y +Z -Z), each image a 4-channel PNG, which the extension defines as
 * RGBD. The levels map evenly onto roughness 0..1 and stop at 16 x 16 (the spec's "say, 16x16");
 * the caller filters them so (ss_gltf_ibl_levels). The scene references the light (the
 * extension's scene property; no nodes: glTF requires a scene's node list to be non-empty when
 * present).
 *
 * Orientation, measured in Babylon.js 9.28, the extension's reference loader (docs/engines.md):
 * its glTF loader maps glTF into Babylon's left-handed frame by x -> -x (the __root__ node: 180
 * degrees about +Y, z scaled by -1), and the light's cube and SH are not under that node, so the
 * file holds the environment as that frame sees it: our radiance at (-x, y, z). And Babylon
 * uploads the faces as it does a .env's, a PNG's first row being the face's bottom row. Together:
 * +X and -X exchanged, every face turned 180 degrees, and the SH terms odd in x (x, xy, xz)
 * negated on top of the Condon-Shortley phase that Babylon's SphericalHarmonics reads. (The
 * spec's note that each image is "flipped about its vertical axis" names no frame; this is the
 * one its loader renders right.) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/formats.h"
#include "splitsum/engines.h"

static const char *const face_names[6] = {"px", "nx", "py", "ny", "pz", "nz"};

static int face_file(char *buf, size_t n, const char *dir, const char *name, int level, int face)
{
    int w = dir ? snprintf(buf, n, "%s/%s_L%d_%s.png", dir, name, level, face_names[face])
                : snprintf(buf, n, "%s_L%d_%s.png", name, level, face_names[face]);
    return w > 0 && (size_t)w < n;
}

/* Face f of the file from our cube (above): the x-mirrored face, turned 180 degrees. */
static void file_face(const ss_cubemap *cm, int level, int f, float *rgba)
{
    static const int from[6] = {SS_FACE_NX, SS_FACE_PX, SS_FACE_PY, SS_FACE_NY, SS_FACE_PZ, SS_FACE_NZ};
    int w = ss_level_size(cm->size, level);
    const float *src = ss_cubemap_face(cm, level, from[f]);
    size_t n = (size_t)w * w;
    for (size_t i = 0; i < n; i++)
        memcpy(rgba + 4 * i, src + 4 * (n - 1 - i), 4 * sizeof(float));
}

static ss_status write_faces(const char *dir, const char *name, const ss_cubemap *cm, ss_error *err)
{
    unsigned char *px = malloc((size_t)cm->size * cm->size * 4);
    float *face = malloc((size_t)cm->size * cm->size * 4 * sizeof(float));
    if (!px || !face) {
        free(px);
        free(face);
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", dir);
    }
    ss_status st = SS_OK;
    char path[4096];
    for (int k = 0; st == SS_OK && k < cm->levels; k++) {
        int w = ss_level_size(cm->size, k);
        for (int f = 0; st == SS_OK && f < 6; f++) {
            if (!face_file(path, sizeof path, dir, name, k, f)) {
                st = ss_error_set(err, SS_ERR_INVALID_ARG, "%s: output path too long", dir);
                break;
            }
            file_face(cm, k, f, face);
            ss_rgbd_encode(face, (size_t)w * w, px);
            st = ss_write_png8(path, px, w, w, err);
        }
    }
    free(px);
    free(face);
    return st;
}

static int write_json(FILE *fp, const char *name, const ss_cubemap *cm, const ss_sh *sh)
{
    double c[9][3];
    ss_sh_condon_shortley(sh, c);
    static const int x_odd[3] = {3, 4, 7}; /* x, xy, xz in the order l(l+1)+m: x -> -x */
    for (int i = 0; i < 3; i++)
        for (int ch = 0; ch < 3; ch++)
            c[x_odd[i]][ch] = -c[x_odd[i]][ch];
    int ok = fprintf(fp,
                     "{\n  \"asset\": {\"version\": \"2.0\", \"generator\": \"splitsum\"},\n"
                     "  \"extensionsUsed\": [\"EXT_lights_image_based\"],\n"
                     "  \"extensions\": {\"EXT_lights_image_based\": {\"lights\": [{\n"
                     "    \"name\": \"%s\", \"intensity\": 1.0, \"rotation\": [0, 0, 0, 1],\n"
                     "    \"irradianceCoefficients\": [",
                     name) > 0;
    for (int i = 0; ok && i < 9; i++)
        ok = fprintf(fp, "%s[%.9g, %.9g, %.9g]", i ? ", " : "", c[i][0], c[i][1], c[i][2]) > 0;
    ok = ok && fprintf(fp, "],\n    \"specularImageSize\": %d,\n    \"specularImages\": [", cm->size) > 0;
    for (int k = 0; ok && k < cm->levels; k++)
        ok = fprintf(fp, "%s[%d, %d, %d, %d, %d, %d]", k ? ", " : "", 6 * k, 6 * k + 1, 6 * k + 2, 6 * k + 3, 6 * k + 4,
                     6 * k + 5) > 0;
    ok = ok && fprintf(fp, "]\n  }]}},\n  \"images\": [") > 0;
    char uri[1024];
    for (int k = 0; ok && k < cm->levels; k++)
        for (int f = 0; ok && f < 6; f++)
            ok = face_file(uri, sizeof uri, NULL, name, k, f) &&
                 fprintf(fp, "%s{\"uri\": \"%s\", \"mimeType\": \"image/png\"}", k || f ? ", " : "", uri) > 0;
    return ok && fprintf(fp, "],\n  \"scenes\": [{\"extensions\": {\"EXT_lights_image_based\": {\"light\": 0}}}],\n"
                             "  \"scene\": 0\n}\n") > 0;
}

ss_status ss_save_gltf_ibl(const char *dir, const char *name, const ss_cubemap *cm, const ss_sh *sh, ss_error *err)
{
    if (!dir || !name || !cm || !cm->data || !sh || sh->bands < 3)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: a cubemap and 3-band SH are needed", dir ? dir : "(null)");
    for (const char *p = name; *p; p++)
        if (*p == '"' || *p == '\\' || *p == '/' || (unsigned char)*p < 32)
            return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: unsupported character in the light name", name);
    ss_status st = write_faces(dir, name, cm, err);
    if (st != SS_OK)
        return st;
    char path[4096];
    int w = snprintf(path, sizeof path, "%s/%s.gltf", dir, name);
    if (w < 0 || (size_t)w >= sizeof path)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: output path too long", dir);
    ss_atomic_file af;
    st = ss_atomic_open(&af, path, err);
    if (st != SS_OK)
        return st;
    if (!write_json(af.fp, name, cm, sh)) {
        ss_atomic_abort(&af);
        return ss_error_set(err, SS_ERR_IO, "%s: write failed", path);
    }
    return ss_atomic_commit(&af, err);
}
