#version 450
#extension GL_GOOGLE_include_directive : require
// Stage 0 of the fast filter on the GPU (docs/gpu.md): one pyramid level >= 1 per dispatch,
// one invocation per node, the same arithmetic in the same order as src/filter/fast_pyramid.c
// (flux_row + merge_row1 for level 1, merge_row for the others, then finish8), so the gather
// records come out bit-identical to the CPU's where the device rounds as IEEE float does.
// Every float is `precise`: no contraction into fma, which the CPU build does not do either.
layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Src { float src[]; };       // level 0, RGBA face-major
#include "split.glsl" // geom(i): binding 2, split when large
layout(std430, binding = 3) buffer Run { float run[]; };                // SoA, 13 fields of nu
layout(std430, binding = 4) writeonly buffer Rec { uint rec[]; };       // 8 words per node

layout(push_constant) uniform P {
    uint level;   // pyramid level >= 1
    uint w;       // its face width
    uint w0;      // level 0's
    uint nu;      // nodes of the levels >= 1 (SoA stride)
    uint g0;      // this level's first node, minus off[1]
    uint c0;      // the child level's first node, minus off[1] (level >= 2)
    uint lev0;    // geom: face 0's unit-flux moments, 9 fields of w0 * w0
    uint geo;     // geom: o (3), D = o - o_parent (3), mo, 7 fields of nu
    uint om0;     // geom: level 0's solid angles (one face)
} pc;

// fast_pyramid.c's field order.
const uint PR = 0u, PG = 1u, PB = 2u, PY = 3u, M1X = 4u, M2XX = 7u;
const uint OX = 0u, DX = 3u, MO = 6u;
const int IA[6] = int[6](0, 1, 2, 0, 0, 1), IB[6] = int[6](0, 1, 2, 1, 2, 2);

// ss_bf16: round to nearest even.
uint bf16(float x)
{
    uint b = floatBitsToUint(x);
    return ((b + 0x7FFFu + ((b >> 16) & 1u)) >> 16) & 0xFFFFu;
}

// finish8 for one node: c, m and the tensor's tangent part a from the moments r[13] (fast_pyramid.c).
void finish(uint g, float r[13])
{
    uint nu = pc.nu;
    precise float y = r[PY];
    precise float o[3] = float[3](geom(pc.geo + OX * nu + g), geom(pc.geo + (OX + 1u) * nu + g),
                                  geom(pc.geo + (OX + 2u) * nu + g));
    precise float mo = geom(pc.geo + MO * nu + g);
    bool lit = y > 0.0;
    precise float inv = lit ? 1.0 / y : 0.0;
    precise float v[3] = float[3](r[M1X] * inv, r[M1X + 1u] * inv, r[M1X + 2u] * inv);
    precise float s = 2.0 * (o[0] * v[0] + o[1] * v[1] + o[2] * v[2]) + v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    precise float nn = sqrt(1.0 + s);
    precise float k = s / (1.0 + nn);
    precise float d[3], c[3], t[6];
    for (int q = 0; q < 3; q++) {
        d[q] = (v[q] - o[q] * k) / nn;
        c[q] = o[q] + d[q];
    }
    precise float h = 0.5 * mo;
    precise float iso[6] = float[6](h * (1.0 - o[0] * o[0]), h * (1.0 - o[1] * o[1]), h * (1.0 - o[2] * o[2]),
                                    -h * o[0] * o[1], -h * o[0] * o[2], -h * o[1] * o[2]);
    for (int q = 0; q < 6; q++) {
        int a = IA[q], b = IB[q];
        precise float tl = r[M2XX + uint(q)] * inv - v[a] * d[b] - d[a] * v[b] + d[a] * d[b];
        t[q] = lit ? tl : iso[q];
    }
    precise float m = t[0] + t[1] + t[2];
    m = lit ? (m > 0.0 ? m : 0.0) : mo;

    precise float ax = abs(c[0]), ay = abs(c[1]), az = abs(c[2]);
    bool sx = ax <= ay && ax <= az, sy = !sx && ay <= az;
    precise float ux = sx ? 1.0 : 0.0, uy = sy ? 1.0 : 0.0;
    precise float uz = 1.0 - ux - uy;
    precise float e1[3] = float[3](c[1] * uz - c[2] * uy, c[2] * ux - c[0] * uz, c[0] * uy - c[1] * ux);
    precise float n1 = 1.0 / sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    e1[0] *= n1;
    e1[1] *= n1;
    e1[2] *= n1;
    precise float e2[3] = float[3](c[1] * e1[2] - c[2] * e1[1], c[2] * e1[0] - c[0] * e1[2], c[0] * e1[1] - c[1] * e1[0]);
    precise float t1[3] = float[3](t[0] * e1[0] + t[3] * e1[1] + t[4] * e1[2], t[3] * e1[0] + t[1] * e1[1] + t[5] * e1[2],
                                   t[4] * e1[0] + t[5] * e1[1] + t[2] * e1[2]);
    precise float t2[3] = float[3](t[0] * e2[0] + t[3] * e2[1] + t[4] * e2[2], t[3] * e2[0] + t[1] * e2[1] + t[5] * e2[2],
                                   t[4] * e2[0] + t[5] * e2[1] + t[2] * e2[2]);
    precise float q11 = e1[0] * t1[0] + e1[1] * t1[1] + e1[2] * t1[2];
    precise float q22 = e2[0] * t2[0] + e2[1] * t2[1] + e2[2] * t2[2];
    precise float alpha = 0.5 * (q11 - q22);
    precise float beta = e1[0] * t2[0] + e1[1] * t2[1] + e1[2] * t2[2];
    precise float lambda = sqrt(alpha * alpha + beta * beta);
    precise float den = 2.0 * (lambda + abs(alpha));
    precise float sc = den > 0.0 ? 1.0 / sqrt(den) : 0.0;
    bool up = alpha >= 0.0;
    precise float p1 = up ? alpha + lambda : beta;
    precise float p2 = up ? beta : lambda - alpha;
    precise float a0 = sc * (p1 * e1[0] + p2 * e2[0]);
    precise float a1 = sc * (p1 * e1[1] + p2 * e2[1]);
    precise float a2 = sc * (p1 * e1[2] + p2 * e2[2]);
    uint base = 8u * g;
    rec[base + 0u] = floatBitsToUint(r[PR]);
    rec[base + 1u] = floatBitsToUint(r[PG]);
    rec[base + 2u] = floatBitsToUint(r[PB]);
    rec[base + 3u] = floatBitsToUint(c[0]);
    rec[base + 4u] = floatBitsToUint(c[1]);
    rec[base + 5u] = floatBitsToUint(c[2]);
    rec[base + 6u] = bf16(m) << 16 | bf16(a0);
    rec[base + 7u] = bf16(a1) << 16 | bf16(a2);
}

// (a0 + a1) + (b0 + b1): sum4's order (children a: the even row, b: the odd one).
float sum4(float a0, float a1, float b0, float b1)
{
    precise float s = (a0 + a1) + (b0 + b1);
    return s;
}

float dot4(float ya0, float ya1, float yb0, float yb1, float ua0, float ua1, float ub0, float ub1)
{
    precise float s = (ya0 * ua0 + ya1 * ua1) + (yb0 * ub0 + yb1 * ub1);
    return s;
}

void main()
{
    uint w = pc.w, i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u; // 2D past 65535 groups
    if (i >= 6u * w * w)
        return;
    uint face = i / (w * w), y = (i / w) % w, x = i % w;
    uint g = pc.g0 + i, nu = pc.nu;
    float r[13];
    if (pc.level == 1u) {
        // flux_row for the four level-0 children, merge_row1's sums.
        uint w0 = pc.w0, nf = w0 * w0;
        float fl[4][4]; // child (a0 a1 b0 b1) x (R G B Y)
        uint ci[4];
        for (uint k = 0u; k < 4u; k++) {
            uint cy = 2u * y + (k >> 1), cx = 2u * x + (k & 1u);
            ci[k] = cy * w0 + cx;
            uint si = ((face * w0 + cy) * w0 + cx) * 4u;
            precise float a = geom(pc.om0 + ci[k]), cr = src[si], cg = src[si + 1u], cb = src[si + 2u];
            precise float fr = cr * a, fg = cg * a, fb = cb * a;
            precise float fy = (0.2126 * cr + 0.7152 * cg + 0.0722 * cb) * a;
            fl[k][0] = fr;
            fl[k][1] = fg;
            fl[k][2] = fb;
            fl[k][3] = fy;
        }
        for (int q = 0; q < 4; q++)
            r[q] = sum4(fl[0][q], fl[1][q], fl[2][q], fl[3][q]);
        for (uint q = 0u; q < 9u; q++) {
            uint field = uint(geom(face * 9u + q)); // src9[face][q] (gpu_layout.h)
            precise float sgn = geom(54u + face * 9u + q);
            uint u = pc.lev0 + field * nf;
            precise float dd = dot4(fl[0][3], fl[1][3], fl[2][3], fl[3][3], geom(u + ci[0]), geom(u + ci[1]),
                                    geom(u + ci[2]), geom(u + ci[3]));
            precise float o = 0.0 + sgn * dd;
            r[4u + q] = o;
        }
    } else {
        uint cw = 2u * w;
        uint ca = pc.c0 + (face * cw + 2u * y) * cw + 2u * x, cb = ca + cw;
        uint ch[4] = uint[4](ca, ca + 1u, cb, cb + 1u);
        float cv[13][4];
        for (uint q = 0u; q < 13u; q++)
            for (uint k = 0u; k < 4u; k++)
                cv[q][k] = run[q * nu + ch[k]];
        for (uint q = 0u; q < 13u; q++)
            r[q] = sum4(cv[q][0], cv[q][1], cv[q][2], cv[q][3]);
        float dd[3][4];
        for (uint q = 0u; q < 3u; q++)
            for (uint k = 0u; k < 4u; k++)
                dd[q][k] = geom(pc.geo + (DX + q) * nu + ch[k]);
        for (uint q = 0u; q < 3u; q++) {
            precise float s = r[M1X + q] + 1.0 * dot4(cv[PY][0], cv[PY][1], cv[PY][2], cv[PY][3], dd[q][0], dd[q][1],
                                                        dd[q][2], dd[q][3]);
            r[M1X + q] = s;
        }
        for (int q = 0; q < 6; q++) {
            int a = IA[q], b = IB[q];
            precise float o = r[M2XX + uint(q)];
            o += 1.0 * dot4(dd[a][0], dd[a][1], dd[a][2], dd[a][3], cv[M1X + uint(b)][0], cv[M1X + uint(b)][1],
                            cv[M1X + uint(b)][2], cv[M1X + uint(b)][3]);
            o += 1.0 * dot4(cv[M1X + uint(a)][0], cv[M1X + uint(a)][1], cv[M1X + uint(a)][2], cv[M1X + uint(a)][3],
                            dd[b][0], dd[b][1], dd[b][2], dd[b][3]);
            precise float tri = (cv[PY][0] * dd[a][0] * dd[b][0] + cv[PY][1] * dd[a][1] * dd[b][1]) +
                                (cv[PY][2] * dd[a][2] * dd[b][2] + cv[PY][3] * dd[a][3] * dd[b][3]);
            o += tri;
            r[M2XX + uint(q)] = o;
        }
    }
    for (uint q = 0u; q < 13u; q++)
        run[q * nu + g] = r[q];
    finish(g, r);
}
