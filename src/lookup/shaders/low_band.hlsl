// splitsum's low-band correction in HLSL: the same functions as low_band.glsl (read its comment);
// bind low_band.ktx2 as SplitsumMoments with a bilinear clamp sampler LinearClamp, and the
// constants SplitsumL2A, SplitsumL2B[3], SplitsumL2C[6]; with the fitted tables also
// lookup_lb_lambert.ktx2 as SplitsumLambertWeights.
static const float SPLITSUM_PI = 3.14159265358979;

float3 SplitsumL2Linear(float3 d)
{
    return SplitsumL2B[0] * d.x + SplitsumL2B[1] * d.y + SplitsumL2B[2] * d.z;
}

float3 SplitsumL2Quad(float3 x, float3 y)
{
    return x.x * (SplitsumL2C[0] * y.x + SplitsumL2C[3] * y.y + SplitsumL2C[5] * y.z) +
           x.y * (SplitsumL2C[3] * y.x + SplitsumL2C[1] * y.y + SplitsumL2C[4] * y.z) +
           x.z * (SplitsumL2C[5] * y.x + SplitsumL2C[4] * y.y + SplitsumL2C[2] * y.z);
}

float4 SplitsumMoment(float x, float roughness, int block)
{
    float2 uv = float2((0.5 + saturate(x) * 63.0) / 64.0, (float(block) * 32.0 + 0.5 + saturate(roughness) * 31.0) / 128.0);
    return SplitsumMoments.SampleLevel(LinearClamp, uv, 0.0);
}

float3 SplitsumLowBandLobe(float3 n, float3 v, float roughness, int lobe, float3 schlick)
{
    float NdotV = saturate(dot(n, v));
    float3 t = NdotV * n - v;
    float len2 = dot(t, t);
    t = len2 > 1e-12 ? t * rsqrt(len2) : float3(0.0, 0.0, 0.0);
    float x = acos(NdotV) * (2.0 / SPLITSUM_PI);
    float4 snt = SplitsumMoment(x, roughness, 3);
    float3 trC = SplitsumL2C[0] + SplitsumL2C[1] + SplitsumL2C[2];
    float3 nCn = SplitsumL2Quad(n, n), tCt = SplitsumL2Quad(t, t), nCt = SplitsumL2Quad(n, t);
    float3 bn = SplitsumL2Linear(n), bt = SplitsumL2Linear(t);
    float4 m = SplitsumMoment(x, roughness, lobe == 0 ? 0 : 2);
    float s = lobe == 0 ? snt.x : snt.z;
    float3 term = m.x * bn + m.y * bt + m.z * nCn + m.w * tCt + (1.0 - m.z - m.w) * (trC - nCn - tCt) + 2.0 * s * nCt;
    if (lobe != 0)
        return term;
    m = SplitsumMoment(x, roughness, 1);
    float3 part = m.x * bn + m.y * bt + m.z * nCn + m.w * tCt + (1.0 - m.z - m.w) * (trC - nCn - tCt) + 2.0 * snt.y * nCt;
    return lerp(term, part, schlick);
}

float SplitsumLambertBeta(float NdotV, float roughness, int channel)
{
    float2 uv = (0.5 + saturate(float2(NdotV, roughness)) * 31.0) / 32.0;
    return SplitsumLambertWeights.SampleLevel(LinearClamp, uv, 0.0)[channel];
}
