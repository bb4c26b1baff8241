// splitsum's fitted lookup (splitsum/lookup.h, docs/shading.md): where to read an LD cube.
// Written with function calls only for vector arithmetic, so that tests/test_shader_lookup.c
// also compiles it as C and checks it against the library; glslangValidator compiles it as
// GLSL. R = reflect(-v, n); lobe 0 reads the GGX cube's channels, lobe 1 the Charlie cube's.
//
// One tap: bind lookup.ktx2 (32 x 32, RGBA32F or RGBA16F) as splitsumLookup, bilinear, clamp to
// edge. Returns the fetch direction (xyz, unit) and the roughness whose LD level to read (w).
// Cost: one 2D fetch, a mix and a normalize (about 12 ALU) beside the cube fetch.
vec4 splitsumLookup1(vec3 n, vec3 R, float NdotV, float roughness, int lobe)
{
    float size = 32.0;
    vec2 uv = vec2((0.5 + clamp(NdotV, 0.0, 1.0) * (size - 1.0)) / size,
                   (0.5 + clamp(roughness, 0.0, 1.0) * (size - 1.0)) / size);
    vec4 t = textureLod(splitsumLookup, uv, 0.0);
    float lerpFactor = lobe == 0 ? t.x : t.z;
    float rLod = clamp(lobe == 0 ? t.y : t.w, 0.0, 1.0);
    vec3 d = normalize(mix(n, R, lerpFactor));
    return vec4(d.x, d.y, d.z, rLod);
}

// Two taps: bind lookup2.ktx2 (32 x 96: GGX taps, Charlie taps, weights) as splitsumLookup2.
// Tap k (0 or 1) of the pair: direction (xyz) and roughness (w); its weight is
// splitsumLookup2Weight (tap 0) or 1 minus it (tap 1). LD = w0 LD(tap 0) + (1 - w0) LD(tap 1).
// The sheen (lobe 1) blends two kernels: its tap 0 reads the Charlie cube, its tap 1 the GGX
// cube (with the GGX cube's level mapping).
// Cost: two 2D fetches, two mixes and normalizes (about 24 ALU) and a second cube fetch.
vec4 splitsumLookup2Tap(vec3 n, vec3 R, float NdotV, float roughness, int lobe, int k)
{
    float size = 32.0;
    float u = (0.5 + clamp(NdotV, 0.0, 1.0) * (size - 1.0)) / size;
    float y = 0.5 + clamp(roughness, 0.0, 1.0) * (size - 1.0);
    vec4 t = textureLod(splitsumLookup2, vec2(u, ((lobe == 0 ? 0.0 : size) + y) / (3.0 * size)), 0.0);
    float lerpFactor = k == 0 ? t.x : t.z;
    float rLod = clamp(k == 0 ? t.y : t.w, 0.0, 1.0);
    vec3 d = normalize(mix(n, R, lerpFactor));
    return vec4(d.x, d.y, d.z, rLod);
}

float splitsumLookup2Weight(float NdotV, float roughness, int lobe)
{
    float size = 32.0;
    float u = (0.5 + clamp(NdotV, 0.0, 1.0) * (size - 1.0)) / size;
    float y = 0.5 + clamp(roughness, 0.0, 1.0) * (size - 1.0);
    vec4 w = textureLod(splitsumLookup2, vec2(u, (2.0 * size + y) / (3.0 * size)), 0.0);
    return clamp(lobe == 0 ? w.x : w.y, 0.0, 1.0);
}

// Four taps (GGX): bind lookup4.ktx2 (32 x 96: taps 0-1, taps 2-3, weights) as splitsumLookup4.
// Tap k (0 .. 3): direction (xyz) and roughness (w); splitsumLookup4Weights gives the four
// weights (they sum to 1). LD = sum over k of weights[k] LD(tap k). The sheen keeps its 2 taps.
// Cost: three 2D fetches (two tap pairs and the weights), four mixes and normalizes (about
// 48 ALU) and four cube fetches.
vec4 splitsumLookup4Tap(vec3 n, vec3 R, float NdotV, float roughness, int k)
{
    float size = 32.0;
    float u = (0.5 + clamp(NdotV, 0.0, 1.0) * (size - 1.0)) / size;
    float y = 0.5 + clamp(roughness, 0.0, 1.0) * (size - 1.0);
    vec4 t = textureLod(splitsumLookup4, vec2(u, ((k < 2 ? 0.0 : size) + y) / (3.0 * size)), 0.0);
    bool first = k == 0 || k == 2;
    float lerpFactor = first ? t.x : t.z;
    float rLod = clamp(first ? t.y : t.w, 0.0, 1.0);
    vec3 d = normalize(mix(n, R, lerpFactor));
    return vec4(d.x, d.y, d.z, rLod);
}

vec4 splitsumLookup4Weights(float NdotV, float roughness)
{
    float size = 32.0;
    float u = (0.5 + clamp(NdotV, 0.0, 1.0) * (size - 1.0)) / size;
    float y = 0.5 + clamp(roughness, 0.0, 1.0) * (size - 1.0);
    return textureLod(splitsumLookup4, vec2(u, (2.0 * size + y) / (3.0 * size)), 0.0);
}
