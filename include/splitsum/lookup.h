/* splitsum/lookup.h - where a real-time shader reads the prefiltered (LD) cube.
 *
 * The LD cube holds the environment convolved with the lobe of n = v = R (Karis 2013). For a
 * real view v the true lobe is clipped by the horizon and leans towards n (GGX) or lies on the
 * view side of n (Charlie sheen), so the shader must choose a fetch direction and a level. A
 * lookup maps (n, v, perceptual roughness r) to that choice; the split-sum result is then
 *     specular = LD(dir, lod(r_lod)) * FGD(n.v, r)
 * with lod() the LD cube's roughness-per-level mapping (ss_mapping) and FGD the pre-integrated
 * table. Every lookup keeps the white furnace exact (a constant environment gives LD = const).
 *
 * Conventions: n, v unit vectors in world space with n.v > 0; R = reflect(-v, n) = 2 (n.v) n - v;
 * alpha = r^2; mix(a, b, t) = a + t (b - a); directions are normalised.
 *   karis      dir = R, r_lod = r                                      (Karis 2013, glTF viewers)
 *   filament   dir = mix(R, n, alpha^2), r_lod = r                     (Filament's
 *              getSpecularDominantDirection)
 *   frostbite  s = 1 - alpha, t = s (sqrt(s) + alpha), dir = mix(n, R, t), r_lod = r
 *              (Lagarde & de Rousiers 2014, "Moving Frostbite to PBR", listing 22)
 *   hdrp       a = 1 - alpha, t = (sqrt(a) + alpha) saturate(a^2 + a (n.v)^2), dir = mix(n, R, t),
 *              r_lod = r (HDRP's GetSpecularDominantDir)
 *   fitted     (t, r_lod) = bilinear fetch of the fitted table at (n.v, r), dir = mix(n, R, t):
 *              t < 0 leans to the view side of n, as sheen needs. The table was fitted to
 *              minimise the shaded error against the exact integral of the BRDF over generated
 *              environments (docs/render.md, tools/fit_lookup.c).
 *   fitted, 2 taps: two fetches in the plane of incidence, (t0, r_lod0) weighing w and
 *              (t1, r_lod1) weighing 1 - w, fitted together: a stretched, clipped lobe is not
 *              one zonal lobe (Cocco, Zanni & Chermain 2024 sample along its major axis).
 *   fitted, 4 taps (GGX only): four such fetches (t_k, r_lod_k) weighing w_k, sum w_k = 1, fitted
 *              together starting from the 2-tap optimum; the sheen reads its 2-tap table.
 *   fitted sheen, 2 taps: two kernels, a Charlie tap (t0, r_lod0) weighing w and a GGX tap
 *              (t1, r_lod1, read from the GGX cube with its mapping) weighing 1 - w: one Charlie
 *              level has the wrong shape for the grazing sheen lobe, a blend with the GGX lobe
 *              fits it better (docs/render.md). Both kernels are normalised: the furnace holds.
 * For Charlie sheen the peers' lookups read the Charlie cube at R (the Khronos sample viewer);
 * only the fitted lookup has its own sheen table.
 *
 * The fitted table: SS_LOOKUP_TABLE_SIZE x SS_LOOKUP_TABLE_SIZE texels, 4 floats each:
 *     (t_ggx, r_lod_ggx, t_charlie, r_lod_charlie)
 * texel (i, j) at n.v = i / (N - 1) (column, x), r = j / (N - 1) (row, y): sample it bilinearly
 * with clamp-to-edge at uv = (x (N - 1) + 0.5) / N ("endpoints" axes, as splitsum's FGD tables).
 * The 2-tap table: N x 3N texels, three N x N blocks stacked in rows: block 0 the GGX taps
 * (t0, r_lod0, t1, r_lod1), block 1 the sheen taps (tap 1 reads the GGX cube), block 2 the weights (w_ggx, w_charlie, 0, 0);
 * within block b sample at v = (b N + 0.5 + r (N - 1)) / (3 N), which never reads another block.
 * The 4-tap table (GGX): N x 3N texels, the same three-block layout: block 0 (t0, r_lod0, t1,
 * r_lod1), block 1 (t2, r_lod2, t3, r_lod3), block 2 the weights (w0, w1, w2, w3).
 *
 * Low-band correction (any lookup, any taps; src/lookup/low_band.c). Write the radiance's raw
 * (unwindowed) SH bands 0..2 as L2(l) = a + b.l + l^T C l. The L2 part of the true shaded
 * integral needs only the lobe's moments m = E[l], S = E[l l^T]: a + b.m + tr(C S). The taps
 * then read *high-pass* cubes, the LD cubes minus the L2 part of their own zonal convolution
 * (ss_low_band_high_pass: at a texel of direction d, a + E[c] b.d + E[c^2] d^T C d
 * + (1 - E[c^2]) / 2 (tr C - d^T C d), c = d.l, E over the level's kernel; Funk-Hecke), and
 * the shader computes
 *     LD = sum_k w_k HP(d_k, lod_k) + a + b.m + tr(C S)
 * before the FGD factor: exact on any L2 environment whatever the taps, a constant environment
 * untouched, and the bilinear reads of the coarse levels interpolate only the small high-pass
 * part. m and S are exact integrals of the lobe (not fitted), tabulated over (n.v, r) in the
 * frame (n, t), t the unit tangent towards R (t = 0 at n = v):
 *     m = m_n n + m_t t,  S = s_nn n n^T + s_tt t t^T + s_bb b b^T + s_nt (n t^T + t n^T),
 *     s_bb = 1 - s_nn - s_tt, so tr(C S) = s_nn n^T C n + s_tt t^T C t
 *                                          + s_bb (tr C - n^T C n - t^T C t) + 2 s_nt n^T C t.
 * Three kernels: GGX with F = 1, GGX's Schlick part (F = (1 - v.h)^5) and Charlie; a metal of
 * Schlick f0, f90 takes (1 - w) GGX + w Schlick part with w = (f90 - f0) B / (f0 A + f90 B) per
 * channel (A, B the FGD terms). The moment table: W x 4H texels (W = SS_LOOKUP_MOMENT_COLS,
 * H = SS_LOOKUP_MOMENT_ROWS), four W x H blocks stacked in rows: blocks 0, 1, 2 (m_n, m_t, s_nn,
 * s_tt) of GGX, the Schlick part and Charlie, block 3 their s_nt (s_nt_ggx, s_nt_schlick,
 * s_nt_charlie, 0). Texel (i, j) of a block: theta_v = acos(n.v) = (i / (W - 1)) pi / 2 (n.v
 * floored at 0.01), r = j / (H - 1); sample bilinearly with clamp-to-edge at
 * x = acos(n.v) / (pi / 2), y = r ("endpoints" axes). The angle, not n.v, is the axis because the
 * moments of a sharp lobe are cos and sin of it (linear in n.v they have an infinite slope at
 * n = v).
 */
#ifndef SPLITSUM_LOOKUP_H
#define SPLITSUM_LOOKUP_H

#include <stddef.h>

#include "splitsum/error.h"
#include "splitsum/image.h"
#include "splitsum/lut.h"
#include "splitsum/parallel.h"
#include "splitsum/prefilter.h"
#include "splitsum/sh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ss_lookup {
    SS_LOOKUP_KARIS = 0,
    SS_LOOKUP_FILAMENT,
    SS_LOOKUP_FROSTBITE,
    SS_LOOKUP_HDRP,
    SS_LOOKUP_FITTED,
    SS_LOOKUP_COUNT
} ss_lookup;

#define SS_LOOKUP_TABLE_SIZE 32

/* Which LD cube a lookup is for. */
typedef enum ss_lookup_lobe { SS_LOOKUP_GGX = 0, SS_LOOKUP_CHARLIE = 1 } ss_lookup_lobe;

/* One LD fetch: unit direction, the perceptual roughness whose level to read (with that cube's
 * mapping), its weight, and which LD cube it reads (the fitted sheen's 2-tap variant reads its
 * second tap from the GGX cube). */
typedef struct ss_lookup_tap {
    float dir[3];
    float r_lod;
    float weight;
    ss_lookup_lobe cube;
} ss_lookup_tap;

#define SS_LOOKUP_MAX_TAPS 4

/* The fetch of lookup `kind` for lobe `lobe` at (n, v, r); `taps` (1, 2 or 4) picks the fitted
 * lookup's variant (4 taps for GGX; Charlie then reads its 2 taps), the peers' lookups have one.
 * Returns the number of taps written to `tap` (at most SS_LOOKUP_MAX_TAPS; their weights sum to
 * 1). */
int ss_lookup_eval(ss_lookup kind, ss_lookup_lobe lobe, int taps, const float n[3], const float v[3], float r,
                   ss_lookup_tap *tap);

/* ss_lookup_eval with the fitted tables fitted for the low-band correction (the peers' lookups
 * are the same): the fetch to read from the high-pass cubes (ss_low_band_high_pass). */
int ss_lookup_eval_low_band(ss_lookup kind, ss_lookup_lobe lobe, int taps, const float n[3], const float v[3], float r,
                            ss_lookup_tap *tap);

/* The committed fitted tables (layouts above): 1 tap, SS_LOOKUP_TABLE_SIZE^2 * 4 floats;
 * 2 and 4 taps, 3 SS_LOOKUP_TABLE_SIZE^2 * 4 floats each. */
const float *ss_lookup_fitted_table(void);
const float *ss_lookup_fitted_table2(void);
const float *ss_lookup_fitted_table4(void);
/* The 1-, 2- or 4-tap table fitted for the low-band correction (the same layouts; fitted with
 * the correction in the fit's objective, docs/render.md). */
const float *ss_lookup_fitted_table_low_band(int taps);

/* Bilinear fetch of the 1-tap table, or of block `block` of the 2- or 4-tap table, at (n.v, r)
 * clamped to [0, 1]: out = 4 channels. */
void ss_lookup_fitted_sample(float nov, float r, float out[4]);
void ss_lookup_fitted_sample2(int block, float nov, float r, float out[4]);
void ss_lookup_fitted_sample4(int block, float nov, float r, float out[4]);

/* 1 when the fitted lookup has a `taps`-tap variant (1, 2, 4). */
int ss_lookup_taps_valid(int taps);

/* The fitted table of 1, 2 or 4 taps as a 4-channel image (row 0 = r = 0), for KTX2 / EXR output. */
ss_status ss_lookup_table_image(int taps, ss_image *out, ss_error *err);
/* The same for the tables fitted for the low-band correction. */
ss_status ss_lookup_table_image_low_band(int taps, ss_image *out, ss_error *err);

/* A table's description (1, 2 or 4 taps), stored as KTX2 key "splitsum.lookup" and in a bake's
 * manifest: axes, channels and how a shader uses them. Returns the length, -1 if it does not fit. */
int ss_lookup_json(int taps, char *buf, size_t n);

/* The three tables as a C header: `static const float NAME[32 * 32 * 4]`, NAME_2tap[3 * 32 * 32 * 4]
 * and NAME_4tap[3 * 32 * 32 * 4], with the layouts in a comment; then NAME_lb, NAME_lb_2tap and
 * NAME_lb_4tap, the tables fitted for the low-band correction. */
ss_status ss_lookup_write_header(const char *path, const char *name, ss_error *err);

/* ---- low-band correction (above) ---- */

#define SS_LOOKUP_MOMENT_COLS 64
#define SS_LOOKUP_MOMENT_ROWS 32

/* The L2 radiance as a quadratic form, per channel: a[rgb], b[axis][rgb], and C as cm[k][rgb]
 * with k = xx, yy, zz, xy, yz, xz. */
typedef struct ss_low_band {
    float a[3];
    float b[3][3];
    float cm[6][3];
} ss_low_band;

/* From radiance SH coefficients (splitsum/sh.h basis; not irradiance, not windowed; bands >= 3
 * for the full correction, band 1 alone with bands = 2). */
void ss_low_band_from_sh(const ss_sh *radiance, ss_low_band *out);

/* The moment table, 4 * SS_LOOKUP_MOMENT_COLS * SS_LOOKUP_MOMENT_ROWS * 4 floats (layout above): deterministic, any
 * thread count gives the same bits. */
ss_status ss_lookup_moments_compute(ss_charlie_visibility vis, int threads, const ss_executor *ex, float *table,
                                    ss_error *err);

/* E[c] and E[c^2] of the normalised LD kernel of a level of perceptual roughness r (the GGX
 * lobe with the karis weight, or hdrp_weight, or Charlie): what ss_low_band_high_pass removes
 * from each level. */
void ss_lookup_level_moments(ss_lookup_lobe lobe, int hdrp_weight, double roughness, float out[2]);

/* The true lobe's L2 term b.m + tr(C S) per channel at (n, v, r), from the moment table;
 * schlick[c] the weight w of the Schlick part (GGX; ignored for Charlie). */
void ss_lookup_low_band(const float *moments, const ss_low_band *env, ss_lookup_lobe lobe, const float n[3],
                        const float v[3], float r, const float schlick[3], float out[3]);

/* The high-pass LD cube (in place): every texel of every level minus the L2 part of its zonal
 * convolution, a + E[c] b.d + E[c^2] d^T C d + (1 - E[c^2]) / 2 (tr C - d^T C d) at its
 * direction d. Read at the taps instead of the LD, plus a and the true lobe's L2 term
 * (ss_lookup_low_band with no taps), it corrects the low band as the tap moments do, and the
 * bilinear reads of the coarse levels then interpolate only the small high-pass part. */
ss_status ss_low_band_high_pass(ss_cubemap *ld, ss_lookup_lobe lobe, ss_mapping mapping, int hdrp_weight,
                                const ss_low_band *env, ss_error *err);

/* The same for a Lambert irradiance cube (E / pi: the normalised cosine kernel, E[c] = 2/3,
 * E[c^2] = 1/2): what the fitted lookup blends in at high roughness (below). */
ss_status ss_low_band_high_pass_lambert(ss_cubemap *irr, const ss_low_band *env, ss_error *err);

/* The Lambert blend of the fitted lookup with the low-band correction. Near r = 1 the true lobe
 * is close to a clipped cosine about n, while the GGX chain's levels there are 1 x 1 to 4 x 4
 * texels: too coarse to hold what the lobe sees beyond the L2 bands. So the fitted lookup's
 * high-pass taps are blended with the high-pass Lambert cube at n (lambert_high.ktx2, 32 x 32):
 *     HP = (1 - beta) sum_k w_k HP_lobe(d_k) + beta HP_lambert(n),
 * beta fitted per (n.v, r) on the training set like the tables (fit_lookup --lambert-weight,
 * lookup_lambert_lb.c). Both kernels are normalised and their high-pass parts vanish on a
 * constant or an L2 environment, so the furnace and the L2 exactness hold for any beta. The
 * table: 32 x 32 RGBA, axes as the 1-tap table's (x = n.v, y = r, end points), channels beta of
 * GGX 1 tap, GGX 2 taps, GGX 4 taps, Charlie 1 tap. ss_lookup_lambert_weight returns 0 for the
 * other variants (Charlie 2 taps). */
const float *ss_lookup_lambert_weight_table(void);
float ss_lookup_lambert_weight(ss_lookup_lobe lobe, int taps, float nov, float r);
/* The table as a 32 x 32 RGBA32F image (for bake's lookup_lb_lambert.ktx2). */
ss_status ss_lookup_lambert_weight_image(ss_image *out, ss_error *err);

const char *ss_lookup_name(ss_lookup kind);
/* -1 when `s` names no lookup. */
int ss_parse_lookup(const char *s);

#ifdef __cplusplus
}
#endif
#endif
