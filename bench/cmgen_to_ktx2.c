/* cmgen_to_ktx2: assembles Filament cmgen's prefiltered output into one RGBA32F KTX2 cubemap
 * that `splitsum compare` reads, so that cmgen can be measured against `splitsum reference`.
 *
 *   cmgen_to_ktx2 DIR LEVELS -o OUT.ktx2 [--mapping filament] [--mirror-x]
 *
 * `cmgen --ibl-ld=D IN` writes D/<input name>/m<k>_<face>.<ext>, face in px nx py ny pz nz,
 * level k of face width size >> k, one file per level and face. DIR is that inner folder; the
 * extension is found per level (exr, hdr). LEVELS is cmgen's level count (its minimum LOD size is
 * 16, so log2(size / 16) + 1 for sizes above 16). The KTX2 carries splitsum.levels for the given
 * mapping, so the file says which roughness each level holds.
 *
 * --mirror-x undoes cmgen's default x mirror (without --no-mirror): +X and -X swap, and every
 * face is flipped left to right (the mirror of the direction field about the x = 0 plane).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "splitsum/io.h"
#include "splitsum/prefilter.h"

static void usage(void)
{
    fprintf(stderr, "usage: cmgen_to_ktx2 DIR LEVELS -o OUT.ktx2 [--mapping filament] [--mirror-x]\n");
}

/* Loads level k's six faces; returns 0 and prints why on failure. */
static int load_level(const char *dir, int k, ss_cubemap *face_set)
{
    static const char *const exts[] = {"exr", "hdr"};
    ss_load_options lo;
    ss_load_options_default(&lo);
    lo.layout = SS_LAYOUT_FACES;
    ss_error err;
    err.message[0] = '\0';
    for (size_t e = 0; e < sizeof exts / sizeof exts[0]; e++) {
        char pattern[1200];
        snprintf(pattern, sizeof pattern, "%s/m%d_{face}.%s", dir, k, exts[e]);
        char paths[6][1024];
        if (ss_find_faces(pattern, paths, &err) != SS_OK)
            continue;
        if (ss_load_environment(pattern, &lo, face_set, NULL, &err) == SS_OK)
            return 1;
        break;
    }
    fprintf(stderr, "cmgen_to_ktx2: level %d in %s: %s\n", k, dir, err.message[0] ? err.message : "no faces");
    return 0;
}

/* The mirror of a direction field about x = 0: with the face table of cubemap.h, texel (x, y) of
 * +X shows the same as texel (W-1-x, y) of -X after the mirror, and every other face keeps its
 * slot but flips left to right. */
static void copy_level(const ss_cubemap *from, ss_cubemap *to, int k, int mirror_x)
{
    int w = from->size;
    for (int f = 0; f < 6; f++) {
        int g = f;
        if (mirror_x && (f == SS_FACE_PX || f == SS_FACE_NX))
            g = f == SS_FACE_PX ? SS_FACE_NX : SS_FACE_PX;
        const float *src = ss_cubemap_face(from, 0, g);
        float *dst = ss_cubemap_face(to, k, f);
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                int sx = mirror_x ? w - 1 - x : x;
                memcpy(dst + 4 * ((size_t)y * w + x), src + 4 * ((size_t)y * w + sx), 4 * sizeof(float));
            }
    }
}

int main(int argc, char **argv)
{
    const char *dir = NULL, *out_path = NULL, *mapping = "filament";
    int levels = 0, mirror_x = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-o") == 0 && i + 1 < argc)
            out_path = argv[++i];
        else if (strcmp(argv[i], "--mapping") == 0 && i + 1 < argc)
            mapping = argv[++i];
        else if (strcmp(argv[i], "--mirror-x") == 0)
            mirror_x = 1;
        else if (!dir)
            dir = argv[i];
        else if (!levels)
            levels = atoi(argv[i]);
        else {
            usage();
            return 2;
        }
    }
    int m = ss_parse_mapping(mapping);
    if (!dir || !out_path || levels < 1 || levels > SS_MAX_LEVELS || m < 0) {
        usage();
        return 2;
    }

    ss_cubemap out;
    memset(&out, 0, sizeof out);
    ss_error err;
    int size = 0;
    for (int k = 0; k < levels; k++) {
        ss_cubemap face_set;
        if (!load_level(dir, k, &face_set)) {
            if (size)
                ss_cubemap_free(&out);
            return 1;
        }
        if (k == 0) {
            size = face_set.size;
            if (ss_cubemap_alloc(&out, size, levels, &err) != SS_OK) {
                fprintf(stderr, "cmgen_to_ktx2: %s\n", err.message);
                ss_cubemap_free(&face_set);
                return 1;
            }
        }
        if (face_set.size != ss_level_size(size, k)) {
            fprintf(stderr, "cmgen_to_ktx2: level %d is %d wide, expected %d\n", k, face_set.size,
                    ss_level_size(size, k));
            ss_cubemap_free(&face_set);
            ss_cubemap_free(&out);
            return 1;
        }
        copy_level(&face_set, &out, k, mirror_x);
        ss_cubemap_free(&face_set);
    }

    ss_prefilter_options po;
    ss_prefilter_options_default(&po);
    po.mapping = (ss_mapping)m;
    po.levels = levels;
    char json[2048];
    ss_kv kv = {"splitsum.levels", json};
    ss_save_options so;
    ss_save_options_default(&so);
    so.format = SS_FILE_KTX2;
    so.pixel = SS_PIXEL_RGBA32F;
    if (ss_levels_json(&po, levels, json, sizeof json) > 0) {
        so.kv = &kv;
        so.kv_count = 1;
    }
    ss_status st = ss_save_cubemap(out_path, &out, &so, &err);
    ss_cubemap_free(&out);
    if (st != SS_OK) {
        fprintf(stderr, "cmgen_to_ktx2: %s\n", err.message);
        return 1;
    }
    return 0;
}
