// splitsum's low-band correction (splitsum/lookup.h, docs/shading.md): makes any lookup exact on
// the environment's SH bands 0..2. Read the lookup's taps from the high-pass cubes
// (ggx_high.ktx2, charlie_high.ktx2) instead of the LD cubes, add splitsumL2A and
// splitsumLowBandLobe() to their weighted sum, clamp at 0, then multiply by the FGD factor as
// before.
//
// Bind low_band.ktx2 (64 x 128, RGBA32F) as splitsumMoments, bilinear, clamp to edge; upload
// low_band.json's "a" as splitsumL2A (RGB), "b" as splitsumL2B[3] (x, y, z; each RGB) and "c" as
// splitsumL2C[6] (xx, yy, zz, xy, yz, xz; each RGB).
// Cost: 2-3 extra 2D fetches per pixel, an acos and about 60 ALU; the taps cost what they did.
//
// With the fitted tables (lookup_lb*.ktx2) also bind lookup_lb_lambert.ktx2 (32 x 32, RGBA32F)
// as splitsumLambertWeights and lambert_high.ktx2 as a cube: blend the taps' weighted sum with
// the high-pass Lambert cube at n, mix(taps, lambert_high(n), splitsumLambertBeta(...)), before
// adding splitsumL2A and splitsumLowBandLobe() (one more 2D and one cube fetch where beta > 0;
// beta is 0 below r ~ 0.7).
const float SPLITSUM_PI = 3.14159265358979;

vec3 splitsumL2Linear(vec3 d)
{
    return splitsumL2B[0] * d.x + splitsumL2B[1] * d.y + splitsumL2B[2] * d.z;
}

// x^T C y per RGB channel
vec3 splitsumL2Quad(vec3 x, vec3 y)
{
    return x.x * (splitsumL2C[0] * y.x + splitsumL2C[3] * y.y + splitsumL2C[5] * y.z) +
           x.y * (splitsumL2C[3] * y.x + splitsumL2C[1] * y.y + splitsumL2C[4] * y.z) +
           x.z * (splitsumL2C[5] * y.x + splitsumL2C[4] * y.y + splitsumL2C[2] * y.z);
}

// Block b (0 GGX, 1 its Schlick part, 2 Charlie, 3 the s_nt of all three) at x = acos(n.v) / (pi / 2).
vec4 splitsumMoment(float x, float roughness, int block)
{
    vec2 uv = vec2((0.5 + clamp(x, 0.0, 1.0) * 63.0) / 64.0,
                   (float(block) * 32.0 + 0.5 + clamp(roughness, 0.0, 1.0) * 31.0) / 128.0);
    return textureLod(splitsumMoments, uv, 0.0);
}

// The true lobe's L2 term. lobe 0: GGX, with schlick = (f90 - f0) B / (f0 A + f90 B) per
// channel (A, B the FGD terms); lobe 1: Charlie.
vec3 splitsumLowBandLobe(vec3 n, vec3 v, float roughness, int lobe, vec3 schlick)
{
    float NdotV = clamp(dot(n, v), 0.0, 1.0);
    vec3 t = NdotV * n - v; // towards R
    float len2 = dot(t, t);
    t = len2 > 1e-12 ? t * inversesqrt(len2) : vec3(0.0);
    float x = acos(NdotV) * (2.0 / SPLITSUM_PI);
    vec4 snt = splitsumMoment(x, roughness, 3);
    vec3 trC = splitsumL2C[0] + splitsumL2C[1] + splitsumL2C[2];
    vec3 nCn = splitsumL2Quad(n, n), tCt = splitsumL2Quad(t, t), nCt = splitsumL2Quad(n, t);
    vec3 bn = splitsumL2Linear(n), bt = splitsumL2Linear(t);
    vec4 m = splitsumMoment(x, roughness, lobe == 0 ? 0 : 2);
    float s = lobe == 0 ? snt.x : snt.z;
    vec3 term = m.x * bn + m.y * bt + m.z * nCn + m.w * tCt + (1.0 - m.z - m.w) * (trC - nCn - tCt) + 2.0 * s * nCt;
    if (lobe != 0)
        return term;
    m = splitsumMoment(x, roughness, 1);
    vec3 part = m.x * bn + m.y * bt + m.z * nCn + m.w * tCt + (1.0 - m.z - m.w) * (trC - nCn - tCt) + 2.0 * snt.y * nCt;
    return mix(term, part, schlick);
}

// The fitted lookup's Lambert blend weight: channel 0, 1, 2 for the GGX 1-, 2- and 4-tap tables,
// 3 for the Charlie 1-tap table (the 2-tap sheen has none: use 0).
float splitsumLambertBeta(float NdotV, float roughness, int channel)
{
    vec2 uv = (0.5 + clamp(vec2(NdotV, roughness), 0.0, 1.0) * 31.0) / 32.0;
    return textureLod(splitsumLambertWeights, uv, 0.0)[channel];
}
