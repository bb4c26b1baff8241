// splitsum's low-band correction (splitsum/lookup.h, docs/shading.md): makes any lookup exact on
// the environment's SH bands 0..2. Add splitsumLowBandLobe() minus the weighted
// splitsumLowBandTap() of every tap to the taps' weighted LD, then clamp at 0, then multiply by
// the FGD factor as before.
//
// Bind low_band.ktx2 (64 x 128, RGBA32F) as splitsumMoments, bilinear, clamp to edge; upload
// low_band.json's "b" as splitsumL2B[3] (x, y, z; each RGB), "c" as splitsumL2C[6] (xx, yy, zz,
// xy, yz, xz; each RGB) and a cube's "*_level_moments" as splitsumLevelMoment[] (E[c], E[c^2]
// per LD level; splitsumLevelCount of them).
// Cost: 2-3 extra 2D fetches per pixel, an acos, and about 60 ALU for the lobe and 25 per tap.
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

// E[c], E[c^2] of the LD kernel at a (fractional) level, blended as the trilinear fetch blends.
vec2 splitsumLevelMoments(float lod)
{
    float l = clamp(lod, 0.0, float(splitsumLevelCount - 1));
    int l0 = int(floor(l));
    int l1 = min(l0 + 1, splitsumLevelCount - 1);
    return mix(splitsumLevelMoment[l0], splitsumLevelMoment[l1], l - float(l0));
}

// One tap's own L2 term: its zonal kernel at unit direction d with level moments e.
vec3 splitsumLowBandTap(vec3 d, vec2 e)
{
    vec3 trC = splitsumL2C[0] + splitsumL2C[1] + splitsumL2C[2];
    vec3 dCd = splitsumL2Quad(d, d);
    return e.x * splitsumL2Linear(d) + e.y * dCd + 0.5 * (1.0 - e.y) * (trC - dCd);
}
