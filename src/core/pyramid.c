/* Mip pyramid by solid-angle-weighted 2x2 averaging. */
#include "splitsum/cubemap.h"

static void build(ss_cubemap *cm, int first, int box)
{
    for (int k = first + 1; k < cm->levels; k++) {
        int w = ss_level_size(cm->size, k), pw = ss_level_size(cm->size, k - 1);
        if (pw == 1) { /* nothing left to halve: copy */
            for (int f = 0; f < 6; f++)
                for (int i = 0; i < 4; i++)
                    ss_cubemap_face(cm, k, f)[i] = ss_cubemap_face(cm, k - 1, f)[i];
            continue;
        }
        for (int y = 0; y < w; y++)
            for (int x = 0; x < w; x++) {
                double om[4] = {1, 1, 1, 1};
                if (!box) {
                    om[0] = ss_texel_solid_angle(2 * x, 2 * y, pw);
                    om[1] = ss_texel_solid_angle(2 * x + 1, 2 * y, pw);
                    om[2] = ss_texel_solid_angle(2 * x, 2 * y + 1, pw);
                    om[3] = ss_texel_solid_angle(2 * x + 1, 2 * y + 1, pw);
                }
                double inv = 1.0 / (om[0] + om[1] + om[2] + om[3]);
                for (int f = 0; f < 6; f++) {
                    const float *c[4] = {ss_cubemap_texel(cm, k - 1, f, 2 * x, 2 * y),
                                         ss_cubemap_texel(cm, k - 1, f, 2 * x + 1, 2 * y),
                                         ss_cubemap_texel(cm, k - 1, f, 2 * x, 2 * y + 1),
                                         ss_cubemap_texel(cm, k - 1, f, 2 * x + 1, 2 * y + 1)};
                    float *o = ss_cubemap_texel(cm, k, f, x, y);
                    for (int i = 0; i < 3; i++)
                        o[i] = (float)((om[0] * c[0][i] + om[1] * c[1][i] + om[2] * c[2][i] + om[3] * c[3][i]) *
                                       inv);
                    o[3] = 1.0f;
                }
            }
    }
}

void ss_cubemap_build_mips(ss_cubemap *cm, int first)
{
    build(cm, first, 0);
}

void ss_cubemap_build_mips_box(ss_cubemap *cm, int first)
{
    build(cm, first, 1);
}
