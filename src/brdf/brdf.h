/* The full BRDFs of the render's ground truth and of the lookup fitter, in the frame of the
 * normal (n = +z), with their sampling strategies and densities (src/brdf/brdf.c). */
#ifndef SS_BRDF_H
#define SS_BRDF_H

#include "splitsum/lut.h"

/* v and l are unit vectors in the local frame, v.z > 0. Material kinds are SS_RENDER_* of
 * splitsum/render.h (1 metal, 2 dielectric, 4 sheen). */
typedef struct rd_material {
    int kind;              /* SS_RENDER_* */
    double alpha;          /* GGX alpha (floored) or Charlie alpha (floored) */
    double f0[3], f90;     /* specular (metal, dielectric) */
    double albedo[3];      /* dielectric diffuse */
    double sheen[3];       /* sheen colour */
    ss_charlie_visibility vis;
} rd_material;

/* The fixed material parameters of render.h for a row kind and perceptual roughness. */
void rd_material_init(rd_material *m, int kind, double roughness, ss_charlie_visibility vis);

/* f(v, l) (n.l) per channel (0 when l.z <= 0). */
void rd_brdf_cos(const rd_material *m, const double v[3], const double l[3], double out[3]);

/* BRDF sampling strategies: 0 = the specular lobe (GGX visible normals / Charlie half
 * vectors), 1 = cosine (diffuse and sheen only). rd_strategy_count: 1 or 2. */
int rd_strategy_count(const rd_material *m);
/* Samples strategy s; returns 0 when the direction falls below the horizon (a wasted sample). */
int rd_brdf_sample(const rd_material *m, int s, const double v[3], double u1, double u2, double l[3]);
/* Solid-angle density of strategy s at l (0 below the horizon). */
double rd_brdf_pdf(const rd_material *m, int s, const double v[3], const double l[3]);

#endif
