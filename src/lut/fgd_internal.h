/* Quadrature rules shared by the table rows, so each row does not rebuild them. Internal. */
#ifndef SS_LUT_FGD_INTERNAL_H
#define SS_LUT_FGD_INTERNAL_H

#include "splitsum/lut.h"

typedef struct ss_fgd_rules {
    double ggx_u[32], ggx_w[32], ggx_p[24], ggx_pw[24];
    double dis_u[24], dis_w[24], dis_cos[16];
    double ch_t[32], ch_tw[32], ch_w[16], ch_ww[16], ch_p[24], ch_pw[24];
} ss_fgd_rules;

void ss_fgd_rules_init(ss_fgd_rules *q);
void ss_fgd_ggx_q(const ss_fgd_rules *q, double nov, double r, double *a, double *b);
double ss_fgd_disney_q(const ss_fgd_rules *q, double nov, double r);
double ss_fgd_charlie_q(const ss_fgd_rules *q, double nov, double r, ss_charlie_visibility vis);

#endif
