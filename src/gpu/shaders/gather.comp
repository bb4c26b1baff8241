#version 450
#extension GL_GOOGLE_include_directive : require
// Stage 1 of the fast filter on the GPU (docs/gpu.md): one output level per dispatch, one
// invocation per output texel (all six faces). The sums of src/filter/fast_gather.c (the
// portable gather, ss_fast_gather_row) in the same order: fixed entries (level-0 texels of the
// probe, final weights), then kernel entries in blocks of 8 evaluated from the gather records
// (ss_fast_node_weight's float form), then the tabulated normalisation. Levels with r = 0 are
// copies of the probe or of a pyramid level's area average (fast_filter.c's copy_band).
layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Src { float src[]; };     // level 0, RGBA face-major
layout(std430, binding = 1) writeonly buffer Out { float dst[]; };    // all levels, RGBA face-major
#include "split.glsl" // geom(i): binding 2, split when large
layout(std430, binding = 3) readonly buffer Run { float run[]; };     // stage 0's SoA sums
layout(std430, binding = 4) readonly buffer Rec { uint rec[]; };      // stage 0's records
SS_SPLIT_BUFFER(uint, perm, 5, 12, 13, 14)  // 8 words per node
layout(std430, binding = 6) readonly buffer Tab { uint tab[]; };      // start (w^2 + 1), split (w^2)
SS_SPLIT_BUFFER(uint, idx, 7, 15, 16, 17)   // entries: table index
SS_SPLIT_BUFFER(float, sw, 8, 18, 19, 20)   // entries: weight share

layout(push_constant) uniform P {
    uint mode;     // 0: copy the probe, 1: copy pyramid level, 2: gather
    uint w;        // output face width
    uint out0;     // dst: this level's first float
    uint dir0;     // geom: this level's directions (3 floats per texel, face-major)
    uint tab0;     // tab: this level's start; split follows at tab0 + w^2 + 1
    uint ent0;     // idx / sw: this level's first entry
    uint inv0;     // geom: this level's inv_den (w^2, face 0)
    float k1;      // the level's GGX constant (fast_table.h)
    uint node0;    // mode 1: the pyramid level's first node, minus off[1]
    uint om0;      // mode 1: geom: its solid angles (one face)
    uint nu;       // nodes of the levels >= 1
    uint perm1;    // perm: 8 off[1], the first node of level 1
} pc;

// ggx_node_weight8 of fast_gather.c, one lane.
float node_weight(float k1, float e, float m, float q, bool horizon)
{
    precise float c = 1.0 - 0.5 * e;
    precise float iu = 1.0 / (1.0 + k1 * e);
    precise float iu2 = iu * iu, iu3 = iu2 * iu;
    precise float we = -0.5 * iu2 - 2.0 * k1 * c * iu3;
    precise float wee = 2.0 * k1 * iu3 + 6.0 * k1 * k1 * c * iu2 * iu2;
    precise float w = c * iu2 + m * c * we + 2.0 * q * wee;
    // The horizon ramp (kernel_node.h's ss_horizon_ramp) where the node's flux straddles the
    // horizon: the mean of max(c, 0) over c +- a, a^2 = 1.5 m (1 - c^2).
    precise float a2 = 1.5 * m * max(1.0 - c * c, 0.0) + 1e-30;
    if (!horizon || (c > 0.0 && c * c >= a2))
        return w > 0.0 && c > 0.0 ? w : 0.0;
    precise float a = sqrt(a2);
    precise float rho = clamp(0.5 * ((c + a) / a), 0.0, 1.0), rr = rho * rho;
    precise float cm = a * rr * iu2, h = (w - c * iu2) * rr;
    return cm + clamp(h, -cm, cm);
}

void main()
{
    uint w = pc.w, n = w * w, i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u; // 2D past 65535 groups
    if (i >= 6u * n)
        return;
    uint face = i / n, t = i % n, o = pc.out0 + 4u * i;
    if (pc.mode == 0u) {
        for (uint c = 0u; c < 4u; c++)
            dst[o + c] = src[4u * i + c];
        return;
    }
    if (pc.mode == 1u) {
        precise float inv = 1.0 / geom(pc.om0 + t);
        uint g = pc.node0 + i;
        dst[o] = run[g] * inv;
        dst[o + 1u] = run[pc.nu + g] * inv;
        dst[o + 2u] = run[2u * pc.nu + g] * inv;
        dst[o + 3u] = 1.0;
        return;
    }
    float d[3] = float[3](geom(pc.dir0 + 3u * i), geom(pc.dir0 + 3u * i + 1u), geom(pc.dir0 + 3u * i + 2u));
    uint e = tab[pc.tab0 + t], e1 = tab[pc.tab0 + n + 1u + t], e2 = tab[pc.tab0 + t + 1u];
    precise vec3 acc = vec3(0.0);
    for (; e < e1; e++) {
        uint k = perm(face + 2u * idx(pc.ent0 + e)); // 4 x the level-0 texel: its first float
        precise vec3 L = vec3(src[k], src[k + 1u], src[k + 2u]);
        acc += sw(pc.ent0 + e) * L;
    }
    for (; e < e2; e += 8u) {
        vec3 fl[8];
        float wt[8];
        for (uint j = 0u; j < 8u; j++) {
            uint b = 2u * perm(pc.perm1 + face + 2u * idx(pc.ent0 + e + j)); // the record's first word
            precise float v0 = uintBitsToFloat(rec[b]), v1 = uintBitsToFloat(rec[b + 1u]),
                          v2 = uintBitsToFloat(rec[b + 2u]), v3 = uintBitsToFloat(rec[b + 3u]),
                          v4 = uintBitsToFloat(rec[b + 4u]), v5 = uintBitsToFloat(rec[b + 5u]);
            uint n6 = rec[b + 6u], n7 = rec[b + 7u];
            precise float rx = d[0] - v3, ry = d[1] - v4, rz = d[2] - v5;
            precise float a0 = uintBitsToFloat(n6 << 16), a1 = uintBitsToFloat(n7 & 0xFFFF0000u),
                          a2 = uintBitsToFloat(n7 << 16);
            precise float g0 = v4 * a2 - v5 * a1, g1 = v5 * a0 - v3 * a2, g2 = v3 * a1 - v4 * a0;
            precise float da = rx * a0 + ry * a1 + rz * a2, dg = rx * g0 + ry * g1 + rz * g2;
            precise float m = uintBitsToFloat(n6 & 0xFFFF0000u);
            precise float ee = rx * rx + ry * ry + rz * rz;
            precise float q = 0.5 * m * ee * (1.0 - 0.25 * ee) + da * da - dg * dg;
            precise float sj = sw(pc.ent0 + e + j); // negative: a node across the horizon
            precise float wj = node_weight(pc.k1, ee, m, q, sj < 0.0) * abs(sj);
            wt[j] = wj;
            fl[j] = vec3(v0, v1, v2);
        }
        for (uint j = 0u; j < 8u; j++)
            acc += wt[j] * fl[j];
    }
    precise float inv = geom(pc.inv0 + t);
    dst[o] = acc.x * inv;
    dst[o + 1u] = acc.y * inv;
    dst[o + 2u] = acc.z * inv;
    dst[o + 3u] = 1.0;
}
