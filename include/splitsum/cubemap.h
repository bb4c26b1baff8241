/* splitsum/cubemap.h - float RGBA cubemaps with mip chains, cube geometry, seamless sampling.
 *
 * Conventions (see docs/conventions.md):
 *  - Faces in Vulkan/OpenGL order: 0 +X, 1 -X, 2 +Y, 3 -Y, 4 +Z, 5 -Z.
 *  - Texel (x, y) of a face of width W, y counted downward from the top row:
 *        s = 2 (x + 0.5) / W - 1,   t = 2 (y + 0.5) / W - 1
 *    and the (unnormalised) direction through the texel centre is
 *        +X (1, -t, -s)   -X (-1, -t, s)   +Y (s, 1, t)
 *        -Y (s, -1, -t)   +Z (s, -t, 1)    -Z (-s, -t, -1)
 *    Continuous texel coordinates (u, v) run over [0, W]: texel x covers [x, x + 1).
 *  - Texel solid angles are exact (AMD CubeMapGen's formula); the 6 W^2 texels sum to 4 pi.
 *  - Storage: level k has face width max(1, size >> k); each level is 6 faces, face-major,
 *    each face W*W texels in rows top to bottom, each texel 4 floats R, G, B, A (A = 1).
 *    Radiance is linear, scene-referred, never negative or non-finite after loading.
 */
#ifndef SPLITSUM_CUBEMAP_H
#define SPLITSUM_CUBEMAP_H

#include <stddef.h>

#include "splitsum/error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SS_MAX_LEVELS 16 /* a 32768 face has 16 levels */

enum { SS_FACE_PX = 0, SS_FACE_NX, SS_FACE_PY, SS_FACE_NY, SS_FACE_PZ, SS_FACE_NZ };

typedef struct ss_cubemap {
    int size;                    /* face width of level 0 */
    int levels;                  /* number of mip levels, 1..SS_MAX_LEVELS */
    float *level[SS_MAX_LEVELS]; /* level k: 6 * w * w * 4 floats (w = ss_level_size(size, k)) */
    float *data;                 /* the single allocation that level[] points into */
} ss_cubemap;

/* max(1, size >> level). */
int ss_level_size(int size, int level);

/* Levels of a full chain down to 1x1: floor(log2(size)) + 1 (capped at SS_MAX_LEVELS). */
int ss_full_chain_levels(int size);

/* Allocates a zeroed cubemap (alpha set to 1). levels = 0 means the full chain. */
ss_status ss_cubemap_alloc(ss_cubemap *cm, int size, int levels, ss_error *err);
void ss_cubemap_free(ss_cubemap *cm);

/* Bytes the cubemap's data would take, 0 on overflow or invalid arguments. */
size_t ss_cubemap_bytes(int size, int levels);

/* Pointer to a face of a level (w * w * 4 floats) and to one texel. */
float *ss_cubemap_face(const ss_cubemap *cm, int level, int face);
float *ss_cubemap_texel(const ss_cubemap *cm, int level, int face, int x, int y);

/* Copies level 0 from `src` face data at face width src->size into a new cubemap. */
ss_status ss_cubemap_copy(ss_cubemap *dst, const ss_cubemap *src, ss_error *err);

/* A new full-chain cubemap whose level 0 is src's first level of face width <= max_size (its
 * smallest level when none is), mips rebuilt (ss_cubemap_build_mips). */
ss_status ss_cubemap_from_level(const ss_cubemap *src, int max_size, ss_cubemap *out, ss_error *err);

/* ---- geometry ---- */

/* Unnormalised direction of face coordinates (s, t) in [-1, 1] (the table above). */
void ss_face_st_to_dir(int face, double s, double t, double dir[3]);

/* Face and face coordinates (s, t) in [-1, 1] of a direction (need not be normalised, must
 * not be zero). Ties between axes go to X, then Y, then Z. */
int ss_dir_to_face_st(const double dir[3], double *s, double *t);

/* Normalised direction through the centre of texel (x, y) of a face of width w. */
void ss_texel_dir(int face, int x, int y, int w, float dir[3]);

/* Face of a direction and its continuous texel coordinates (u, v) in [0, w]. */
int ss_dir_to_texel(const float dir[3], int w, double *u, double *v);

/* Exact solid angle of the face rectangle [s0, s1] x [t0, t1] (face coordinates in [-1, 1]). */
double ss_face_rect_solid_angle(double s0, double t0, double s1, double t1);

/* Exact solid angle of texel (x, y) of a face of width w (the same on every face). */
double ss_texel_solid_angle(int x, int y, int w);

/* ---- sampling (seamless across the 12 edges and 8 corners) ---- */

/* Texel (x, y) of a face of a level, where x and y may lie one texel outside [0, w): such a
 * texel is taken from the neighbouring face; a corner outside both is the mean of the three
 * texels that meet at that cube corner. */
void ss_cubemap_fetch(const ss_cubemap *cm, int level, int face, int x, int y, float rgba[4]);

/* Bilinear sample of one level in direction dir (need not be normalised). */
void ss_cubemap_sample_bilinear(const ss_cubemap *cm, int level, const float dir[3], float rgba[4]);

/* Trilinear sample: lod is clamped to [0, levels - 1]. */
void ss_cubemap_sample_trilinear(const ss_cubemap *cm, float lod, const float dir[3], float rgba[4]);

/* ---- pyramid ---- */

/* Rebuilds levels first+1 .. levels-1 from level `first` by solid-angle-weighted averaging of
 * the children each parent covers: 2x2 for even widths; for odd widths (25 -> 12) each child
 * contributes the exact solid angle of its overlap with the parent. Children partition their
 * parents either way, so the mean radiance is preserved exactly. */
void ss_cubemap_build_mips(ss_cubemap *cm, int first);

/* The same with a plain 2x2 box average (HDRP's pyramid; slightly biased near face edges). */
void ss_cubemap_build_mips_box(ss_cubemap *cm, int first);

/* Level 0 of src at face width `size` (out: one level, allocated here), each texel the exact
 * solid-angle mean of the source texels it overlaps: up or down by any ratio, no detail lost
 * going up (a piecewise-constant source stays one on the finer grid, up to the texels that
 * straddle a source texel's edge). */
ss_status ss_cubemap_area_resample(const ss_cubemap *src, int size, ss_cubemap *out, ss_error *err);

/* Solid-angle-weighted mean RGB over one level. */
void ss_cubemap_mean(const ss_cubemap *cm, int level, double rgb[3]);

#ifdef __cplusplus
}
#endif
#endif
