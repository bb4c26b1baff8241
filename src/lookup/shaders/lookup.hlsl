// splitsum's fitted lookup in HLSL (the same function as lookup.glsl; docs/shading.md).
// SplitsumLookup: lookup.ktx2 as a 32 x 32 RGBA float texture; LinearClamp: MIN_MAG_MIP_LINEAR,
// clamp. R = reflect(-v, n). Returns the fetch direction (xyz) and the roughness whose LD level
// to read (w); lobe 0 GGX, lobe 1 Charlie.
float4 SplitsumLookup1(float3 n, float3 R, float NdotV, float roughness, int lobe)
{
    const float size = 32.0;
    float2 uv = (0.5 + saturate(float2(NdotV, roughness)) * (size - 1.0)) / size;
    float4 t = SplitsumLookup.SampleLevel(LinearClamp, uv, 0);
    float lerpFactor = lobe == 0 ? t.x : t.z;
    float rLod = saturate(lobe == 0 ? t.y : t.w);
    return float4(normalize(lerp(n, R, lerpFactor)), rLod);
}
