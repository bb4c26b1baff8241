/* Face-edge continuity: classic cube filters that treat each face as a separate 2D image leave
 * a step where two faces meet. Compare the step across each of the 12 edges with the steps just
 * inside the two faces; for content that is smooth over the sphere the two are about equal. */
#include <math.h>

#include "luminance.h"

/* The texel of the neighbouring face facing edge texel (x, y) of `face` across the edge, where
 * (vx, vy) is the virtual texel one step outside. The virtual texel centre, extended on the
 * face plane and projected onto the cube, lands in the neighbour's edge texel; its coordinate
 * across the edge has the larger magnitude there, which tells which side of the neighbour it is. */
static int across(int face, int vx, int vy, int w, int *nx, int *ny, int *ix, int *iy)
{
    double d[3], s, t;
    ss_face_st_to_dir(face, 2.0 * (vx + 0.5) / w - 1.0, 2.0 * (vy + 0.5) / w - 1.0, d);
    int g = ss_dir_to_face_st(d, &s, &t);
    int x = (int)floor((s + 1.0) * 0.5 * w), y = (int)floor((t + 1.0) * 0.5 * w);
    x = x < 0 ? 0 : x >= w ? w - 1 : x;
    y = y < 0 ? 0 : y >= w ? w - 1 : y;
    *nx = *ix = x;
    *ny = *iy = y;
    if (fabs(s) > fabs(t))
        *ix = x == 0 ? 1 : w - 2;
    else
        *iy = y == 0 ? 1 : w - 2;
    return g;
}

ss_status ss_edge_continuity(const ss_cubemap *cm, int level, ss_edge_result *res, ss_error *err)
{
    if (!cm || !cm->data || !res || level < 0 || level >= cm->levels)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "edge: invalid cubemap or level %d", level);
    int w = ss_level_size(cm->size, level);
    res->score = res->across = res->inside = NAN;
    res->face_a = res->face_b = -1;
    for (int i = 0; i < 12; i++) {
        res->edge_score[i] = NAN;
        res->edge_faces[i][0] = res->edge_faces[i][1] = -1;
    }
    if (w < 2)
        return SS_OK;
    double eps = 1e-9 * fabs(ss_level_mean_luminance(cm, level)) + 1e-300;
    int found = 0;
    for (int f = 0; f < 6; f++)
        for (int side = 0; side < 4; side++) {
            double sum_across = 0.0, sum_inside = 0.0;
            int g = -1;
            for (int k = 0; k < w; k++) {
                /* edge texel a, its inward neighbour a', and the virtual texel beyond the edge */
                int ax, ay, aix, aiy, vx, vy;
                switch (side) {
                case 0: ax = 0, ay = k, aix = 1, aiy = k, vx = -1, vy = k; break;
                case 1: ax = w - 1, ay = k, aix = w - 2, aiy = k, vx = w, vy = k; break;
                case 2: ax = k, ay = 0, aix = k, aiy = 1, vx = k, vy = -1; break;
                default: ax = k, ay = w - 1, aix = k, aiy = w - 2, vx = k, vy = w; break;
                }
                int bx, by, bix, biy;
                g = across(f, vx, vy, w, &bx, &by, &bix, &biy);
                if (g < f)
                    break; /* this edge was measured from face g */
                double ya = ss_luma(ss_cubemap_texel(cm, level, f, ax, ay));
                double yai = ss_luma(ss_cubemap_texel(cm, level, f, aix, aiy));
                double yb = ss_luma(ss_cubemap_texel(cm, level, g, bx, by));
                double ybi = ss_luma(ss_cubemap_texel(cm, level, g, bix, biy));
                sum_across += fabs(ya - yb);
                sum_inside += 0.5 * (fabs(ya - yai) + fabs(yb - ybi));
            }
            if (g < f || found >= 12)
                continue;
            double ratio = (sum_across / w + eps) / (sum_inside / w + eps);
            res->edge_faces[found][0] = f;
            res->edge_faces[found][1] = g;
            res->edge_score[found] = ratio;
            found++;
            if (!(res->score >= ratio)) {
                res->score = ratio;
                res->face_a = f;
                res->face_b = g;
                res->across = sum_across / w;
                res->inside = sum_inside / w;
            }
        }
    return SS_OK;
}
