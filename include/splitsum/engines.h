/* splitsum/engines.h - outputs in the layouts the engines people use read (docs/engines.md).
 *
 * Each engine expects its own roughness per level, level count, SH convention and encoding:
 *   filament  KTX1 cubemap R11F_G11F_B10F, levels down to 16 x 16, r_k = 1 - sqrt(1 - k / (L - 1))
 *             (cmgen's lodToPerceptualRoughness), SH as the "sh" key and sh.txt: Filament's
 *             pre-scaled irradiance bands (E_lm K_lm / pi, evaluated with the bare polynomials)
 *   babylon   .env: magic, JSON manifest, RGBD PNG faces, the full chain; level k has
 *             alpha = 2^(k / 0.8) / size (Babylon's HDRFiltering, lodGenerationScale 0.8),
 *             r_k = sqrt(alpha) capped at 1, r_0 = 0; irradiance as Babylon's spherical
 *             polynomial; faces in its left-handed frame, rows bottom to top (write_env.c)
 *   khronos   the glTF-IBL-Sampler's set for the Khronos sample viewer (ggx / charlie / lambertian
 *             KTX2, LUT PNGs with the sheen albedo E), linear roughness over the stored levels; and glTF
 *             EXT_lights_image_based (RGBD PNG faces, levels down to 16 x 16, linear roughness,
 *             irradiance SH in Babylon's basis signs, cube and SH in the frame Babylon's glTF
 *             loader gives them: mirrored in x, faces turned 180 degrees; write_gltf_ibl.c)
 * Every direction convention is the library's (cubemap.h), which is each engine's cube lookup
 * frame; docs/engines.md says where each convention was taken from.
 */
#ifndef SPLITSUM_ENGINES_H
#define SPLITSUM_ENGINES_H

#include <stddef.h>

#include "splitsum/cubemap.h"
#include "splitsum/error.h"
#include "splitsum/sh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ss_engine { SS_ENGINE_GENERIC = 0, SS_ENGINE_FILAMENT, SS_ENGINE_BABYLON, SS_ENGINE_KHRONOS } ss_engine;

const char *ss_engine_name(ss_engine e);
/* -1 for an unknown name. */
int ss_parse_engine(const char *s);

/* The specular cube's level count an engine expects for face size `size` (a power of two), and
 * the perceptual roughness of level k of it. EXT_lights_image_based: ss_gltf_ibl_levels. */
int ss_engine_levels(ss_engine e, int size);
double ss_engine_roughness(ss_engine e, int level, int levels, int size);
int ss_gltf_ibl_levels(int size);

/* SH conversions from irradiance coefficients E_lm (sh.h, bands >= 3; the first 9 are used):
 * Filament's pre-scaled bands f_i = E_i K_i / pi (K_i the basis constant, so that
 * sum f_i P_i(n) = E(n) / pi with P = 1, y, z, x, xy, yz, 3z^2 - 1, xz, x^2 - y^2); Babylon's
 * polynomial {x, y, z, xx, yy, zz, yz, zx, xy}, each RGB, with E(n) / pi = x n.x + ... + xy n.x n.y;
 * and the coefficients with the Condon-Shortley phase (m = +-1 negated), as Babylon's
 * SphericalHarmonics and EXT_lights_image_based read them. */
void ss_sh_filament(const ss_sh *irradiance, double out[9][3]);
void ss_sh_babylon_polynomial(const ss_sh *irradiance, double out[9][3]);
void ss_sh_condon_shortley(const ss_sh *irradiance, double out[9][3]);

/* Writes a KTX1 cubemap (R11F_G11F_B10F, every level of cm) as cmgen --format=ktx does; with sh
 * non-NULL, the "sh" key holds Filament's pre-scaled bands as text. Atomic. */
ss_status ss_save_filament_ktx(const char *path, const ss_cubemap *cm, const ss_sh *irradiance, ss_error *err);
/* sh.txt as cmgen --deploy writes it: one "(r, g, b); // Llm, irradiance, pre-scaled base" line per
 * band coefficient. Atomic. */
ss_status ss_save_filament_sh_text(const char *path, const ss_sh *irradiance, ss_error *err);

/* Writes a Babylon.js .env: every level of cm (face size a power of two, full chain) as RGBD PNGs,
 * the spherical polynomial of `irradiance`. Atomic. */
ss_status ss_save_babylon_env(const char *path, const ss_cubemap *cm, const ss_sh *irradiance, ss_error *err);

/* Writes glTF EXT_lights_image_based: DIR/NAME.gltf and DIR/NAME_<level>_<face>.png (RGBD),
 * every level of cm, the irradiance SH with the Condon-Shortley phase, both in Babylon's
 * left-handed glTF frame (x -> -x; the faces turned 180 degrees for its upload). Each file
 * atomic. */
ss_status ss_save_gltf_ibl(const char *dir, const char *name, const ss_cubemap *cm, const ss_sh *irradiance,
                           ss_error *err);

/* Writes the Khronos sample viewer's tables into DIR, N x N (write_khronos_luts.c, lut.h axes:
 * column n.v, row 0 = the lowest roughness, 16-bit PNG): lut_ggx.png (R = A, G = B),
 * lut_charlie.png (the Charlie IBL integral, Ashikhmin visibility, in R, G and B) and
 * lut_sheen_E.png (grey: E, the directional albedo of the KHR_materials_sheen BRDF, Charlie
 * visibility). threads <= 0: all CPUs. Each file atomic. */
ss_status ss_save_khronos_luts(const char *dir, int size, int threads, ss_error *err);

/* RGBD (Babylon's toRGBD, range 255): D = clamp(floor(max(255 / max(r, g, b), 1)) / 255, 0, 1),
 * rgb' = (rgb D)^(1 / 2.2), alpha = D; decoded as rgb'^2.2 / D. n texels of RGBA floats to
 * 8-bit RGBA. */
void ss_rgbd_encode(const float *rgba, size_t n, unsigned char *out);

#ifdef __cplusplus
}
#endif
#endif
