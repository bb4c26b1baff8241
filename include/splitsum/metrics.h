/* splitsum/metrics.h - per-level accuracy metrics of a cubemap against a reference.
 *
 * Definitions (docs/metrics.md, NOTES section 4). Y = 0.2126 R + 0.7152 G + 0.0722 B;
 * Omega_t = the exact solid angle of texel t; sums run over the 6 W^2 texels of one level;
 * "out" is the cubemap under test, "ref" the reference (e.g. ss_reference's output).
 *   rel_l1      sum Omega |Y_out - Y_ref| / sum Omega |Y_ref|   (per channel likewise)
 *   rmse        sqrt(sum Omega (Y_out - Y_ref)^2 / sum Omega)
 *   max_abs     max |Y_out - Y_ref|
 *   max_rel     max |Y_out - Y_ref| / |Y_ref| over the texels with |Y_ref| > SS_MAX_REL_FLOOR
 *               |mean Y_ref| (the worst texel: a line a texel wide that rel_l1 averages away)
 *   mean        sum Omega Y / sum Omega (solid-angle-weighted mean luminance)
 *   energy      mean(level k) / mean(level 0), of the same cubemap
 *   seam        on E = Y_out - Y_ref, level width W >= SS_SEAM_MIN_WIDTH (else NaN): for every
 *               face and every interior column boundary x in 1..W-1,
 *                   S_x = mean_y |E(x, y) - E(x - 1, y)|,
 *                   score_x = (S_x + eps) / (median{S_j : j in {x-2, x-1, x+1, x+2} n [1, W-1]} + eps)
 *               (the median of an even count is the mean of the two middle values); rows
 *               likewise; seam = the largest score over all faces and both directions.
 *               eps = 1e-9 |mean Y_ref| + 1e-300 (mean as below) keeps identical images at 1
 *               instead of 0/0.
 *   edge        face-edge continuity of one cubemap (on Y itself, no reference), W >= 2 (else
 *               NaN): for each of the 12 cube edges and each of its W texel pairs (a, b) facing
 *               each other across the edge, with a', b' the next texels inward on their faces,
 *                   across = |Y_a - Y_b|,   inside = (|Y_a - Y_a'| + |Y_b - Y_b'|) / 2;
 *               edge ratio = (mean across + eps) / (mean inside + eps) with
 *               eps = 1e-9 |mean Y| + 1e-300; edge = the largest ratio over
 *               the 12 edges. Smooth content scores about 1; a step at an edge scores >> 1.
 * All accumulators are doubles, summed in a fixed order: results do not depend on threads.
 */
#ifndef SPLITSUM_METRICS_H
#define SPLITSUM_METRICS_H

#include "splitsum/cubemap.h"
#include "splitsum/error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SS_SEAM_MIN_WIDTH 32
#define SS_MAX_REL_FLOOR 1e-6

/* Luminance weights (Rec. 709). */
#define SS_LUMA_R 0.2126
#define SS_LUMA_G 0.7152
#define SS_LUMA_B 0.0722

typedef enum ss_seam_axis {
    SS_SEAM_COLUMNS = 0, /* boundary between columns index-1 and index */
    SS_SEAM_ROWS = 1     /* boundary between rows index-1 and index */
} ss_seam_axis;

typedef struct ss_seam_result {
    double score;                 /* the largest score; NaN when W < SS_SEAM_MIN_WIDTH */
    int face, axis, index;        /* where it came from (face 0..5, ss_seam_axis, boundary 1..W-1) */
    double face_score[6];         /* per face, the largest over both directions */
    double face_axis_score[6][2]; /* per face and direction */
    int face_axis_index[6][2];    /* the boundary of each of those */
} ss_seam_result;

typedef struct ss_edge_result {
    double score;           /* the largest edge ratio; NaN when W < 2 */
    int face_a, face_b;     /* the edge it came from (face_a < face_b) */
    double across, inside;  /* that edge's mean step across and mean step inside */
    double edge_score[12];  /* every edge, in the order of edge_faces[] */
    int edge_faces[12][2];  /* the two faces of each edge (first < second), in the order found:
                               faces ascending, then sides x = -1, x = W, y = -1, y = W */
} ss_edge_result;

typedef struct ss_level_metrics {
    int level, width;
    double rel_l1;        /* luminance */
    double rel_l1_rgb[3]; /* per channel R, G, B */
    double rmse, max_abs; /* luminance */
    double mean, mean_ref;     /* solid-angle-weighted mean luminance of out / ref */
    double energy, energy_ref; /* mean / level-0 mean, of out / ref (NaN if level 0 is black) */
    ss_seam_result seam;       /* of E = Y_out - Y_ref */
    ss_edge_result edge;       /* of out */
    ss_edge_result edge_ref;   /* of ref, for context */
    double max_rel;            /* luminance, the worst texel (above) */
} ss_level_metrics;

/* A stable face name: "+X" "-X" "+Y" "-Y" "+Z" "-Z" ("?" when out of range). */
const char *ss_face_name(int face);

/* Solid-angle-weighted mean luminance of one level. */
double ss_level_mean_luminance(const ss_cubemap *cm, int level);

/* Seam score of level `level` of out against ref (same size and level count required). */
ss_status ss_seam_score(const ss_cubemap *out, const ss_cubemap *ref, int level, ss_seam_result *res,
                        ss_error *err);

/* The same on a ready-made error image: 6 faces of w*w doubles, face-major, rows top to bottom.
 * eps = 1e-9 |scale| + 1e-300 (ss_seam_score passes mean Y_ref). */
ss_status ss_seam_score_image(const double *e, int w, double scale, ss_seam_result *res, ss_error *err);

/* Every boundary's score of that image: scores[(face * 2 + axis) * w + b] for b = 1..w-1
 * (b = 0 is NaN); 12 w doubles, w >= 2. */
ss_status ss_seam_boundary_scores(const double *e, int w, double scale, double *scores, ss_error *err);

/* The same for level `level` of out against ref (E = Y_out - Y_ref, scale mean Y_ref, as
 * ss_seam_score): 12 w doubles for a level w wide, w >= 2. */
ss_status ss_seam_level_scores(const ss_cubemap *out, const ss_cubemap *ref, int level, double *scores,
                               ss_error *err);

/* The fixed-position seam of k error images of the same method on k turned copies of one
 * environment (e.g. turned about +Y by 90 i / k degrees): scores holds k blocks of 12 w boundary
 * scores (ss_seam_boundary_scores); each boundary's median over the k blocks, then the largest,
 * as ss_seam_score_image reports it (NaN when w < SS_SEAM_MIN_WIDTH). An error that follows the
 * content (a bright light's own ring) moves with the turn and drops out of the median; a step
 * the method makes at a place of the cube (a sampling frame that flips sign along a great
 * circle, a table's node boundary) stays at its boundary and keeps its score. */
ss_status ss_seam_fixed(const double *scores, int k, int w, ss_seam_result *res, ss_error *err);

/* Face-edge continuity of one level of one cubemap. */
ss_status ss_edge_continuity(const ss_cubemap *cm, int level, ss_edge_result *res, ss_error *err);

/* Every metric of one level. */
ss_status ss_compare_level(const ss_cubemap *out, const ss_cubemap *ref, int level, ss_level_metrics *m,
                           ss_error *err);

/* Every level: m must hold out->levels entries. Fails with SS_ERR_INVALID_ARG when the sizes or
 * level counts differ. */
ss_status ss_compare_cubemaps(const ss_cubemap *out, const ss_cubemap *ref, ss_level_metrics *m, ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
