/* Gauss-Legendre nodes for the deterministic table integrals. Internal header. */
#ifndef SS_LUT_QUADRATURE_H
#define SS_LUT_QUADRATURE_H

#define SS_GL_MAX 256

/* n-point Gauss-Legendre rule mapped to [0, 1]: nodes x[i], weights w[i] (sum 1).
 * n in [1, SS_GL_MAX]; computed by Newton iteration on P_n, accurate to ~1e-15. */
void ss_gauss_legendre01(int n, double *x, double *w);

#endif
