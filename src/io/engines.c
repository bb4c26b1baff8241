/* Engine conventions shared by the engine writers: names, roughness schedules, SH conversions,
 * RGBD. Sources for each convention are in docs/engines.md. */
#include <math.h>
#include <string.h>

#include "splitsum/engines.h"
#include "splitsum/prefilter.h"

static const char *const engine_names[] = {"generic", "filament", "babylon", "khronos"};

const char *ss_engine_name(ss_engine e)
{
    return (unsigned)e < sizeof engine_names / sizeof engine_names[0] ? engine_names[e] : "unknown";
}

int ss_parse_engine(const char *s)
{
    for (int i = 0; s && i < (int)(sizeof engine_names / sizeof engine_names[0]); i++)
        if (strcmp(s, engine_names[i]) == 0)
            return i;
    return -1;
}

/* Levels from `size` down to `smallest` (cmgen's default --ibl-min-lod-size is 16; the
 * EXT_lights_image_based spec asks for a last mip "say, 16x16"). */
static int levels_down_to(int size, int smallest)
{
    int n = 1;
    while (size > smallest && n < SS_MAX_LEVELS) {
        size /= 2;
        n++;
    }
    return n;
}

int ss_gltf_ibl_levels(int size)
{
    return levels_down_to(size, 16);
}

int ss_engine_levels(ss_engine e, int size)
{
    switch (e) {
    case SS_ENGINE_FILAMENT:
        return levels_down_to(size, 16);
    case SS_ENGINE_KHRONOS:
        /* the sample viewer reads lod = r (mipCount - 1) over whatever is stored; 4 x 4 is the
         * smallest face that still resolves r = 1 without visible faceting */
        return levels_down_to(size, 4);
    case SS_ENGINE_BABYLON: /* its loader requires the full chain: 6 (log2(width) + 1) images */
    case SS_ENGINE_GENERIC:
        break;
    }
    return ss_full_chain_levels(size);
}

double ss_engine_roughness(ss_engine e, int k, int levels, int size)
{
    switch (e) {
    case SS_ENGINE_FILAMENT:
        /* cmgen: r = lodToPerceptualRoughness(k / (L - 1)), the inverse of Filament's
         * lod = (L - 1) r (2 - r) (perceptualRoughnessToLod) */
        return ss_level_roughness(SS_MAPPING_FILAMENT, k, levels);
    case SS_ENGINE_BABYLON: {
        /* Babylon HDRFiltering: alphaG = 2^((k - offset) / scale) / width, offset 0, scale 0.8,
         * level 0 unfiltered; its shader reads lod = log2(width alphaG) 0.8 */
        if (k == 0 || size < 1)
            return 0.0;
        double alpha = pow(2.0, k / 0.8) / size;
        return alpha >= 1.0 ? 1.0 : sqrt(alpha);
    }
    case SS_ENGINE_KHRONOS:
    case SS_ENGINE_GENERIC:
        break;
    }
    return ss_level_roughness(SS_MAPPING_LINEAR, k, levels);
}

/* The basis constants of sh.h in coefficient order: K00, K1 (x3), K2 (xy, yz), K20, K2 (xz), K22. */
static void basis_constants(double k[9])
{
    double k1 = sqrt(3.0 / (4.0 * M_PI)), k2 = sqrt(15.0 / (4.0 * M_PI));
    k[0] = 0.5 / sqrt(M_PI);
    k[1] = k[2] = k[3] = k1;
    k[4] = k[5] = k[7] = k2;
    k[6] = sqrt(5.0 / (16.0 * M_PI));
    k[8] = sqrt(15.0 / (16.0 * M_PI));
}

void ss_sh_filament(const ss_sh *sh, double out[9][3])
{
    /* cmgen computeIrradianceSH3Bands: A_i = K_i^2 A_l / pi per coefficient of the bare
     * polynomials, i.e. K_i (A_l c_i) / pi = K_i E_i / pi */
    double k[9];
    basis_constants(k);
    for (int i = 0; i < 9; i++)
        for (int c = 0; c < 3; c++)
            out[i][c] = sh->c[i][c] * k[i] / M_PI;
}

void ss_sh_babylon_polynomial(const ss_sh *sh, double out[9][3])
{
    /* What Babylon's own CubeMapToSphericalPolynomialTools computes from a cube: E(n) / pi as a
     * quadratic form with bands 1 and 2 scaled once more by their clamped-cosine factor over pi
     * (A_1 / pi = 2 / 3, A_2 / pi = 1 / 4: its SphericalPolynomial.updateFromHarmonics multiplies
     * irradiance harmonics by K_l A_l; measured on our own cube in Babylon 9: exactly these
     * ratios), in Babylon's left-handed frame (x, y, -z of ours: the z-odd terms z, yz, zx change
     * sign; write_env.c). The constant K00 E00 - K20 E20 rides on x^2 + y^2 + z^2 = 1: the
     * polynomial has no constant term. Order x y z xx yy zz yz zx xy. */
    double k[9];
    basis_constants(k);
    static const int band[9] = {0, 1, 1, 1, 2, 2, 2, 2, 2};
    for (int c = 0; c < 3; c++) {
        double e[9];
        for (int i = 0; i < 9; i++)
            e[i] = sh->c[i][c] / M_PI * (band[i] ? ss_sh_cosine_factor(band[i]) / M_PI : 1.0);
        double dc = k[0] * e[0] - k[6] * e[6];
        out[0][c] = k[1] * e[3];
        out[1][c] = k[1] * e[1];
        out[2][c] = -k[1] * e[2];
        out[3][c] = dc + k[8] * e[8];
        out[4][c] = dc - k[8] * e[8];
        out[5][c] = dc + 3.0 * k[6] * e[6];
        out[6][c] = -k[5] * e[5];
        out[7][c] = -k[7] * e[7];
        out[8][c] = k[4] * e[4];
    }
}

void ss_sh_condon_shortley(const ss_sh *sh, double out[9][3])
{
    /* (-1)^m: the m = +-1 coefficients (L1-1, L11, L2-1, L21) change sign */
    static const double sign[9] = {1, -1, 1, -1, 1, -1, 1, -1, 1};
    for (int i = 0; i < 9; i++)
        for (int c = 0; c < 3; c++)
            out[i][c] = sh->c[i][c] * sign[i];
}

static unsigned char to_byte(double v)
{
    v = v < 0.0 ? 0.0 : v > 1.0 ? 1.0 : v;
    return (unsigned char)floor(v * 255.0 + 0.5);
}

void ss_rgbd_encode(const float *rgba, size_t n, unsigned char *out)
{
    for (size_t i = 0; i < n; i++) {
        const float *p = rgba + 4 * i;
        double m = p[0] > p[1] ? p[0] : p[1];
        m = m > p[2] ? m : p[2];
        if (!(m > 1e-6))
            m = 1e-6; /* Babylon's maxEps */
        double d = 255.0 / m;
        d = d < 1.0 ? 1.0 : d;
        d = floor(d) / 255.0;
        d = d > 1.0 ? 1.0 : d;
        for (int c = 0; c < 3; c++) {
            double v = p[c] > 0.0f ? p[c] * d : 0.0;
            out[4 * i + c] = to_byte(pow(v, 1.0 / 2.2));
        }
        out[4 * i + 3] = to_byte(d);
    }
}
