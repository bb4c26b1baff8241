#!/bin/bash
# The shader code splitsum ships (src/lookup/shaders: the lookups and the low-band correction) compiles: the GLSL to SPIR-V and the HLSL
# through glslang's HLSL front end, each inside a small compute shader that binds what it reads.
# (tests/test_shader_lookup.c runs the same GLSL as C against the library.)
set -u
: "${SS_SOURCE_DIR:?}" "${SS_TEST_TMP:?}"
command -v glslangValidator > /dev/null || { echo "test_shaders: glslangValidator (Debian glslang-tools) not found; skipped"; exit 77; }
out="$SS_TEST_TMP/test_shaders"
rm -rf "$out" && mkdir -p "$out"
fail=0
sh="$SS_SOURCE_DIR/src/lookup/shaders"
{
  echo '#version 450'
  echo 'layout(binding = 0) uniform sampler2D splitsumLookup;'
  echo 'layout(binding = 2) uniform sampler2D splitsumLookup2;'
  echo 'layout(binding = 3) uniform sampler2D splitsumLookup4;'
  cat "$sh/lookup.glsl"
  echo 'layout(local_size_x = 1) in;'
  echo 'layout(std430, binding = 1) buffer Out { vec4 o[]; };'
  echo 'void main() { vec3 n = vec3(0.6, 0.0, 0.8); vec3 R = reflect(vec3(0.0, 0.0, -1.0), n);'
  echo '  o[0] = splitsumLookup1(n, R, 0.8, 0.5, 0); o[1] = splitsumLookup1(n, R, 0.8, 0.5, 1);'
  echo '  o[2] = splitsumLookup2Tap(n, R, 0.8, 0.5, 0, 1) * splitsumLookup2Weight(0.8, 0.5, 1);'
  echo '  o[3] = splitsumLookup4Tap(n, R, 0.8, 0.5, 3) * splitsumLookup4Weights(0.8, 0.5).w; }'
} > "$out/lookup.comp"
if ! glslangValidator -V "$out/lookup.comp" -o "$out/lookup.spv" > "$out/glsl.log" 2>&1; then
  echo "FAIL: lookup.glsl does not compile"; cat "$out/glsl.log"; fail=1
fi
{
  echo 'Texture2D SplitsumLookup : register(t0);'
  echo 'Texture2D SplitsumLookup2 : register(t1);'
  echo 'Texture2D SplitsumLookup4 : register(t2);'
  echo 'SamplerState LinearClamp : register(s0);'
  cat "$sh/lookup.hlsl"
  echo 'RWStructuredBuffer<float4> Out : register(u0);'
  echo '[numthreads(1, 1, 1)] void main() { float3 n = float3(0.6, 0.0, 0.8); float3 R = reflect(float3(0.0, 0.0, -1.0), n);'
  echo '  Out[0] = SplitsumLookup1(n, R, 0.8, 0.5, 0); Out[1] = SplitsumLookup1(n, R, 0.8, 0.5, 1);'
  echo '  Out[2] = SplitsumLookup2Tap(n, R, 0.8, 0.5, 0, 1) * SplitsumLookup2Weight(0.8, 0.5, 1);'
  echo '  Out[3] = SplitsumLookup4Tap(n, R, 0.8, 0.5, 3) * SplitsumLookup4Weights(0.8, 0.5).w; }'
} > "$out/lookup.hlsl"
if ! glslangValidator -D -V -S comp -e main "$out/lookup.hlsl" -o "$out/lookup_hlsl.spv" > "$out/hlsl.log" 2>&1; then
  echo "FAIL: lookup.hlsl does not compile"; cat "$out/hlsl.log"; fail=1
fi
# the low-band correction, GLSL and HLSL
{
  echo '#version 450'
  echo 'layout(binding = 0) uniform sampler2D splitsumMoments;'
  echo 'layout(std140, binding = 1) uniform LowBand { vec3 splitsumL2A; vec3 splitsumL2B[3]; vec3 splitsumL2C[6]; };'
  echo 'layout(binding = 3) uniform sampler2D splitsumLambertWeights;'
  cat "$sh/low_band.glsl"
  echo 'layout(local_size_x = 1) in;'
  echo 'layout(std430, binding = 2) buffer Out { vec4 o[]; };'
  echo 'void main() { vec3 n = vec3(0.6, 0.0, 0.8), v = vec3(0.0, 0.0, 1.0); vec3 R = reflect(-v, n);'
  echo '  vec3 d = splitsumL2A + splitsumLowBandLobe(n, v, 0.6, 0, vec3(0.1)) + splitsumLowBandLobe(n, R, 0.6, 1, vec3(0.0));'
  echo '  o[0] = vec4(d, splitsumLambertBeta(0.8, 0.9, 2)); }'
} > "$out/low_band.comp"
if ! glslangValidator -V "$out/low_band.comp" -o "$out/low_band.spv" > "$out/lb_glsl.log" 2>&1; then
  echo "FAIL: low_band.glsl does not compile"; cat "$out/lb_glsl.log"; fail=1
fi
{
  echo 'Texture2D SplitsumMoments : register(t0);'
  echo 'SamplerState LinearClamp : register(s0);'
  echo 'cbuffer LowBand : register(b0) { float3 SplitsumL2A; float3 SplitsumL2B[3]; float3 SplitsumL2C[6]; };'
  echo 'Texture2D SplitsumLambertWeights : register(t1);'
  cat "$sh/low_band.hlsl"
  echo 'RWStructuredBuffer<float4> Out : register(u0);'
  echo '[numthreads(1, 1, 1)] void main() { float3 n = float3(0.6, 0.0, 0.8), v = float3(0.0, 0.0, 1.0); float3 R = reflect(-v, n);'
  echo '  float3 d = SplitsumL2A + SplitsumLowBandLobe(n, v, 0.6, 0, float3(0.1, 0.1, 0.1)) + SplitsumLowBandLobe(n, R, 0.6, 1, float3(0.0, 0.0, 0.0));'
  echo '  Out[0] = float4(d, SplitsumLambertBeta(0.8, 0.9, 2)); }'
} > "$out/low_band.hlsl"
if ! glslangValidator -D -V -S comp -e main "$out/low_band.hlsl" -o "$out/low_band_hlsl.spv" > "$out/lb_hlsl.log" 2>&1; then
  echo "FAIL: low_band.hlsl does not compile"; cat "$out/lb_hlsl.log"; fail=1
fi
# a broken shader must fail (the check can fail)
sed 's/normalize(mix(n, R, lerpFactor))/normalize(mix(n, R))/' "$out/lookup.comp" > "$out/broken.comp"
glslangValidator -V "$out/broken.comp" -o "$out/broken.spv" > /dev/null 2>&1 && { echo "FAIL: a broken shader compiled"; fail=1; }
[ $fail -eq 0 ] && echo "test_shaders: lookup.glsl, lookup.hlsl, low_band.glsl and low_band.hlsl compile"
exit $fail
