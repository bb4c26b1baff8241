/* cube_to_cross: writes level 0 of a cubemap as a horizontal-cross RGB float EXR, so that a peer
 * tool that reads crosses (Filament cmgen) filters exactly the cube splitsum filters, with no
 * resampling of its own in between.
 *
 *   cube_to_cross IN OUT.exr
 *
 * IN: anything ss_load_environment reads (a KTX2 cube from `splitsum convert --pixel rgba32f`).
 * Layout (4 x 3 cells of the face width, no face rotated; the one the PNG preview uses):
 * row 0: +Y above +Z; row 1: -X +Z +X -Z; row 2: -Y below +Z. Empty cells are black.
 * Three channels because cmgen rejects any other count.
 */
#include <stdio.h>
#include <string.h>

#include "splitsum/io.h"

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: cube_to_cross IN OUT.exr\n");
        return 2;
    }
    ss_error err;
    ss_cubemap cm;
    ss_load_options lo;
    ss_load_options_default(&lo);
    if (ss_load_environment(argv[1], &lo, &cm, NULL, &err) != SS_OK) {
        fprintf(stderr, "cube_to_cross: %s\n", err.message);
        return 1;
    }
    int w = cm.size;
    ss_image img;
    if (ss_image_alloc(&img, 4 * w, 3 * w, 3, &err) != SS_OK) {
        fprintf(stderr, "cube_to_cross: %s\n", err.message);
        ss_cubemap_free(&cm);
        return 1;
    }
    static const int cell[6][2] = {
        /* column, row of each face in the order +X -X +Y -Y +Z -Z */
        {2, 1}, {0, 1}, {1, 0}, {1, 2}, {1, 1}, {3, 1}};
    for (int f = 0; f < 6; f++) {
        const float *face = ss_cubemap_face(&cm, 0, f);
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                const float *t = face + 4 * ((size_t)y * w + x);
                size_t px = (size_t)(cell[f][1] * w + y) * (size_t)(4 * w) + (size_t)(cell[f][0] * w + x);
                memcpy(img.data + 3 * px, t, 3 * sizeof(float));
            }
    }
    ss_save_options so;
    ss_save_options_default(&so);
    so.format = SS_FILE_EXR;
    so.pixel = SS_PIXEL_RGBA32F;
    ss_status st = ss_save_image(argv[2], &img, &so, &err);
    ss_image_free(&img);
    ss_cubemap_free(&cm);
    if (st != SS_OK) {
        fprintf(stderr, "cube_to_cross: %s\n", err.message);
        return 1;
    }
    return 0;
}
