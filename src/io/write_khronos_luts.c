/* The Khronos glTF Sample Viewer's look-up tables (docs/engines.md, "khronos/"), named as it
 * loads them (glTF-Sample-Environments and the viewer's assets/images):
 *   lut_ggx.png      R = A, G = B of lut.h (f0 A + f90 B, the karis layout); the viewer reads .rg
 *   lut_charlie.png  the Charlie IBL integral S (Ashikhmin visibility, as the viewer's own
 *                    Charlie LUT filter) in R, G and B; the viewer reads .b
 *   lut_sheen_E.png  grey: E, the directional albedo of the KHR_materials_sheen BRDF (Charlie
 *                    distribution with the Charlie visibility of Estevez & Kulla 2017, the fitted
 *                    Lambda: the BRDF the viewer's punctual sheen evaluates); the viewer reads .r
 *                    for its albedo scaling 1 - max(sheenColor) E(n.v, sheenRoughness)
 * All 16-bit PNG, axes as lut.h: column i has n.v = (i + 0.5) / N, row j (the file's first row is
 * texture coordinate 0, which the viewer uploads without a flip) perceptual roughness
 * (j + 0.5) / N. */
#include <stdio.h>

#include "io/formats.h"
#include "splitsum/engines.h"
#include "splitsum/lut.h"

static ss_status save_png(const char *dir, const char *name, const ss_image *img, ss_error *err)
{
    char path[4096];
    int w = snprintf(path, sizeof path, "%s/%s", dir, name);
    if (w < 0 || (size_t)w >= sizeof path)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: output path too long", dir);
    return ss_write_png16(path, img, err);
}

ss_status ss_save_khronos_luts(const char *dir, int size, int threads, ss_error *err)
{
    if (!dir)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "khronos tables: no output folder");
    ss_lut_options lo;
    ss_lut_options_default(&lo);
    lo.size = size;
    lo.layout = SS_LUT_KARIS;
    lo.channels = SS_LUT_GGX | SS_LUT_CHARLIE; /* A, B, S */
    lo.threads = threads;
    ss_image lut = {0}, rg = {0}, ch = {0}, sheen = {0};
    ss_status st = ss_lut_compute(&lo, &lut, err);
    if (st == SS_OK)
        st = ss_image_alloc(&rg, lut.width, lut.height, 2, err);
    if (st == SS_OK)
        st = ss_image_alloc(&ch, lut.width, lut.height, 3, err);
    if (st == SS_OK) {
        size_t n = (size_t)lut.width * lut.height;
        for (size_t i = 0; i < n; i++) {
            rg.data[2 * i] = lut.data[3 * i];
            rg.data[2 * i + 1] = lut.data[3 * i + 1];
            ch.data[3 * i] = ch.data[3 * i + 1] = ch.data[3 * i + 2] = lut.data[3 * i + 2];
        }
        st = save_png(dir, "lut_ggx.png", &rg, err);
    }
    if (st == SS_OK)
        st = save_png(dir, "lut_charlie.png", &ch, err);
    if (st == SS_OK) {
        lo.channels = SS_LUT_CHARLIE; /* one channel: S under the Charlie visibility = E */
        lo.charlie_visibility = SS_CHARLIE_V_CHARLIE;
        st = ss_lut_compute(&lo, &sheen, err);
    }
    if (st == SS_OK)
        st = save_png(dir, "lut_sheen_E.png", &sheen, err);
    ss_image_free(&lut);
    ss_image_free(&rg);
    ss_image_free(&ch);
    ss_image_free(&sheen);
    return st;
}
