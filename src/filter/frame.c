/* Orthonormal bases about a normal: a continuous one and HDRP's signed one. */
#include "frame.h"

#include <math.h>

static void frame_duff_positive(const double n[3], double t[3], double b[3])
{
    double x = n[0], y = n[1], z = n[2];
    /* 1 + z loses its digits as z -> -1; for unit n it equals (x^2 + y^2) / (1 - z). */
    double opz = z >= 0.0 ? 1.0 + z : (x * x + y * y) / (1.0 - z);
    if (!(opz > 1e-300)) {
        /* The pole: any right-handed frame about (0, 0, -1). */
        t[0] = 1.0, t[1] = 0.0, t[2] = 0.0;
        b[0] = 0.0, b[1] = -1.0, b[2] = 0.0;
        return;
    }
    double a = -1.0 / opz, c = x * y * a;
    t[0] = 1.0 + x * x * a, t[1] = c, t[2] = -x;
    b[0] = c, b[1] = 1.0 + y * y * a, b[2] = -y;
}

static void frame_pixar_signed(const double n[3], double t[3], double b[3])
{
    /* HDRP ImageBasedLighting.hlsl / CommonLighting.hlsl GetLocalFrame: the sign of z picks one
     * of two constructions, each singular only at its own far pole. (HLSL's sign(0) is 0, which
     * is singular; z = 0 is assigned to the positive side here.) */
    double x = n[0], y = n[1], z = n[2];
    double sz = z >= 0.0 ? 1.0 : -1.0;
    double a = 1.0 / (sz + z), ya = y * a, bb = x * ya, c = x * sz;
    t[0] = c * x * a - 1.0, t[1] = sz * bb, t[2] = c;
    b[0] = bb, b[1] = y * ya - sz, b[2] = y;
}

void ss_frame_build(ss_frame kind, const double n[3], double t[3], double b[3])
{
    if (kind == SS_FRAME_PIXAR_SIGNED)
        frame_pixar_signed(n, t, b);
    else
        frame_duff_positive(n, t, b);
}

void ss_frame_rotate(double t[3], double b[3], double angle)
{
    double c = cos(angle), s = sin(angle);
    for (int i = 0; i < 3; i++) {
        double ti = t[i], bi = b[i];
        t[i] = c * ti + s * bi;
        b[i] = c * bi - s * ti;
    }
}
