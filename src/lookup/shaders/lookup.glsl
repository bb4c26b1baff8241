// splitsum's fitted lookup (splitsum/lookup.h, docs/shading.md): where to read an LD cube.
// Written with function calls only for vector arithmetic, so that tests/test_shader_lookup.c
// also compiles it as C and checks it against the library; glslangValidator compiles it as
// GLSL. Bind lookup.ktx2 (RGBA32F or RGBA16F, 32 x 32) as splitsumLookup: bilinear, clamp to
// edge. R = reflect(-v, n).
//
// Returns the fetch direction (xyz, unit) and the roughness whose LD level to read (w);
// lobe 0 reads the GGX cube's channels, lobe 1 the Charlie cube's. Cost: one 2D fetch, a mix
// and a normalize (about 12 ALU) on top of the usual cube fetch.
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
