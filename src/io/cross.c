/* Cross layouts -> cube, the arrangement used by cmft and AMD CubeMapGen.
 *
 * Horizontal cross, 4 x 3 cells of W x W:        Vertical cross, 3 x 4 cells:
 *
 *           +Y                                             +Y
 *      -X   +Z   +X   -Z                              -X   +Z   +X
 *           -Y                                             -Y
 *                                                          -Z (rotated 180 degrees)
 *
 * Every cell except the vertical cross's -Z holds its face exactly as stored (cubemap.h:
 * texel (x, y), y down), so the shared edges line up: the right column of -X meets the left
 * column of +Z, the bottom row of +Y meets the top row of +Z, and so on. In the vertical cross
 * the -Z cell is the face turned by 180 degrees, cell(x, y) = face(W-1-x, W-1-y), so that its
 * top row meets the bottom row of -Y. Unused cells are ignored on input.
 */
#include <string.h>

#include "io/layouts.h"

typedef struct cell {
    int face, cx, cy, rot180;
} cell;

static const cell hcross[6] = {
    {SS_FACE_PX, 2, 1, 0}, {SS_FACE_NX, 0, 1, 0}, {SS_FACE_PY, 1, 0, 0},
    {SS_FACE_NY, 1, 2, 0}, {SS_FACE_PZ, 1, 1, 0}, {SS_FACE_NZ, 3, 1, 0},
};
static const cell vcross[6] = {
    {SS_FACE_PX, 2, 1, 0}, {SS_FACE_NX, 0, 1, 0}, {SS_FACE_PY, 1, 0, 0},
    {SS_FACE_NY, 1, 2, 0}, {SS_FACE_PZ, 1, 1, 0}, {SS_FACE_NZ, 1, 3, 1},
};

ss_status ss_cross_to_cube(const ss_image *img, ss_layout layout, const char *path, ss_cubemap *out,
                           ss_error *err)
{
    memset(out, 0, sizeof *out);
    int hor = layout == SS_LAYOUT_HCROSS;
    if (!hor && layout != SS_LAYOUT_VCROSS)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: not a cross layout", path);
    int cols = hor ? 4 : 3, rows = hor ? 3 : 4;
    int w = img->width / cols;
    if (w < 1 || img->width != w * cols || img->height != w * rows)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: a %s cross needs a %d:%d image of square cells, got %dx%d",
                            path, hor ? "horizontal" : "vertical", cols, rows, img->width, img->height);
    ss_status st = ss_cubemap_alloc(out, w, 0, err);
    if (st != SS_OK)
        return st;
    const cell *cells = hor ? hcross : vcross;
    int ch = img->channels;
    for (int i = 0; i < 6; i++) {
        const cell *c = &cells[i];
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                int sx = c->rot180 ? w - 1 - x : x, sy = c->rot180 ? w - 1 - y : y;
                size_t ix = (size_t)c->cx * (size_t)w + (size_t)sx, iy = (size_t)c->cy * (size_t)w + (size_t)sy;
                const float *p = img->data + (iy * (size_t)img->width + ix) * (size_t)ch;
                float *o = ss_cubemap_texel(out, 0, c->face, x, y);
                for (int k = 0; k < 3; k++)
                    o[k] = p[ch >= 3 ? k : 0];
                o[3] = 1.0f;
            }
    }
    return SS_OK;
}
