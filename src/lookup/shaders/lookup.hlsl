// splitsum's fitted lookup in HLSL (the same functions as lookup.glsl; docs/shading.md).
// SplitsumLookup: lookup.ktx2 (32 x 32); SplitsumLookup2: lookup2.ktx2 (32 x 96); SplitsumLookup4:
// lookup4.ktx2 (32 x 96); LinearClamp:
// MIN_MAG_MIP_LINEAR, clamp. R = reflect(-v, n); lobe 0 GGX, lobe 1 Charlie.

// One tap: the fetch direction (xyz) and the roughness whose LD level to read (w).
float4 SplitsumLookup1(float3 n, float3 R, float NdotV, float roughness, int lobe)
{
    const float size = 32.0;
    float2 uv = (0.5 + saturate(float2(NdotV, roughness)) * (size - 1.0)) / size;
    float4 t = SplitsumLookup.SampleLevel(LinearClamp, uv, 0);
    float lerpFactor = lobe == 0 ? t.x : t.z;
    float rLod = saturate(lobe == 0 ? t.y : t.w);
    return float4(normalize(lerp(n, R, lerpFactor)), rLod);
}

// Two taps: tap k's direction and roughness; LD = w0 LD(tap 0) + (1 - w0) LD(tap 1) with
// w0 = SplitsumLookup2Weight. The sheen (lobe 1): tap 0 reads the Charlie cube, tap 1 the GGX cube.
float4 SplitsumLookup2Tap(float3 n, float3 R, float NdotV, float roughness, int lobe, int k)
{
    const float size = 32.0;
    float u = (0.5 + saturate(NdotV) * (size - 1.0)) / size;
    float y = 0.5 + saturate(roughness) * (size - 1.0);
    float4 t = SplitsumLookup2.SampleLevel(LinearClamp, float2(u, (lobe * size + y) / (3.0 * size)), 0);
    float lerpFactor = k == 0 ? t.x : t.z;
    float rLod = saturate(k == 0 ? t.y : t.w);
    return float4(normalize(lerp(n, R, lerpFactor)), rLod);
}

float SplitsumLookup2Weight(float NdotV, float roughness, int lobe)
{
    const float size = 32.0;
    float u = (0.5 + saturate(NdotV) * (size - 1.0)) / size;
    float y = 0.5 + saturate(roughness) * (size - 1.0);
    float4 w = SplitsumLookup2.SampleLevel(LinearClamp, float2(u, (2.0 * size + y) / (3.0 * size)), 0);
    return saturate(lobe == 0 ? w.x : w.y);
}

// Four taps (GGX), SplitsumLookup4: lookup4.ktx2 (32 x 96). Tap k (0 .. 3): direction and
// roughness; LD = sum over k of SplitsumLookup4Weights()[k] LD(tap k) (the weights sum to 1).
float4 SplitsumLookup4Tap(float3 n, float3 R, float NdotV, float roughness, int k)
{
    const float size = 32.0;
    float u = (0.5 + saturate(NdotV) * (size - 1.0)) / size;
    float y = 0.5 + saturate(roughness) * (size - 1.0);
    float4 t = SplitsumLookup4.SampleLevel(LinearClamp, float2(u, ((k < 2 ? 0.0 : size) + y) / (3.0 * size)), 0);
    bool first = k == 0 || k == 2;
    float lerpFactor = first ? t.x : t.z;
    float rLod = saturate(first ? t.y : t.w);
    return float4(normalize(lerp(n, R, lerpFactor)), rLod);
}

float4 SplitsumLookup4Weights(float NdotV, float roughness)
{
    const float size = 32.0;
    float u = (0.5 + saturate(NdotV) * (size - 1.0)) / size;
    float y = 0.5 + saturate(roughness) * (size - 1.0);
    return SplitsumLookup4.SampleLevel(LinearClamp, float2(u, (2.0 * size + y) / (3.0 * size)), 0);
}
