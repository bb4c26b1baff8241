/* The GPU buffers' layout and contents (gpu_layout.h). */
#include <string.h>

#include "gpu_layout.h"

void ss_gpu_layout_init(ss_gpu_layout *L, const ss_fast_filter *f)
{
    const ss_fast_pyramid *p = ss_fast_filter_pyramid(f);
    const ss_fast_filter_desc *d = ss_fast_filter_desc_of(f);
    memset(L, 0, sizeof *L);
    L->levels = ss_fast_filter_levels(f);
    L->plevels = ss_fast_filter_pyramid_levels(f);
    L->shift = ss_fast_filter_source_shift(f);
    L->w0 = d->source_size;
    L->size = d->size;
    L->nu = p->nu;
    L->nodes = p->off[L->plevels];
    L->perm1 = 8 * p->off[1];
    size_t nf = (size_t)L->w0 * L->w0, g = 108;
    L->lev0 = g, g += SS_FAST_PYR_LEV0 * nf;
    L->geo = g, g += SS_FAST_PYR_GEO * L->nu;
    for (int l = 0; l < L->plevels; l++) {
        size_t w = (size_t)ss_level_size(L->w0, l);
        L->om[l] = g, g += w * w;
        L->node[l] = l ? p->off[l] - p->off[1] : 0;
    }
    size_t tab = 0, ent = 0, out = 0;
    for (int l = 0; l < L->levels; l++) {
        const ss_fast_level *lv = ss_fast_filter_level(f, l);
        size_t w = (size_t)ss_level_size(L->size, l);
        L->dir[l] = g, g += 18 * w * w;
        L->inv[l] = g, g += w * w;
        L->tab[l] = tab, L->ent[l] = ent;
        L->out[l] = out, out += 24 * w * w;
        if (lv->start)
            tab += 2 * w * w + 1, ent += lv->start[w * w];
    }
    L->words[SS_GPU_SRC] = 24 * nf;
    L->words[SS_GPU_OUT] = out;
    L->words[SS_GPU_GEOM] = g;
    L->words[SS_GPU_RUN] = SS_FAST_PYR_RUN * L->nu;
    L->words[SS_GPU_REC] = SS_FAST_GNODE * L->nu;
    L->words[SS_GPU_PERM] = 8 * L->nodes;
    L->words[SS_GPU_TAB] = tab;
    L->words[SS_GPU_IDX] = ent;
    L->words[SS_GPU_S] = ent;
}

void ss_gpu_layout_fill(const ss_gpu_layout *L, const ss_fast_filter *f, void *const mem[SS_GPU_BINDINGS])
{
    const ss_fast_pyramid *p = ss_fast_filter_pyramid(f);
    float *geom = mem[SS_GPU_GEOM];
    size_t nf = (size_t)L->w0 * L->w0;
    for (int face = 0; face < 6; face++)
        for (int q = 0; q < 9; q++) {
            geom[face * 9 + q] = (float)p->src9[face][q];
            geom[54 + face * 9 + q] = p->sgn9[face][q];
        }
    memcpy(geom + L->lev0, p->lev0, SS_FAST_PYR_LEV0 * nf * sizeof(float));
    if (L->nu)
        memcpy(geom + L->geo, p->geo, SS_FAST_PYR_GEO * L->nu * sizeof(float));
    for (int l = 0; l < L->plevels; l++) {
        size_t w = (size_t)ss_level_size(L->w0, l);
        memcpy(geom + L->om[l], p->om[l], w * w * sizeof(float));
    }
    uint32_t *tab = mem[SS_GPU_TAB], *idx = mem[SS_GPU_IDX];
    float *s = mem[SS_GPU_S];
    for (int l = 0; l < L->levels; l++) {
        const ss_fast_level *lv = ss_fast_filter_level(f, l);
        int w = ss_level_size(L->size, l);
        size_t n = (size_t)w * w;
        /* ss_texel_dir per face, as the CPU gather computes it (in double, then rounded). */
        for (int face = 0; face < 6; face++)
            for (int y = 0; y < w; y++)
                for (int x = 0; x < w; x++)
                    ss_texel_dir(face, x, y, w, geom + L->dir[l] + 3 * (((size_t)face * w + y) * w + x));
        if (!lv->start) {
            memset(geom + L->inv[l], 0, n * sizeof(float));
            continue;
        }
        memcpy(geom + L->inv[l], lv->inv_den, n * sizeof(float));
        memcpy(tab + L->tab[l], lv->start, (n + 1) * sizeof(uint32_t));
        memcpy(tab + L->tab[l] + n + 1, lv->split, n * sizeof(uint32_t));
        memcpy(idx + L->ent[l], lv->idx, lv->start[n] * sizeof(uint32_t));
        memcpy(s + L->ent[l], lv->s, lv->start[n] * sizeof(float));
    }
    memcpy(mem[SS_GPU_PERM], ss_fast_filter_perm(f), 8 * L->nodes * sizeof(uint32_t));
}

void ss_gpu_layout_traffic(const ss_gpu_layout *L, const ss_fast_filter *f, double *stage0, double *stage1)
{
    double s0 = 0, s1 = 0;
    for (int p = 1; p < L->plevels; p++) {
        double w = ss_level_size(L->w0, p), nodes = 6 * w * w;
        s0 += nodes * (p == 1 ? 4 * (16 + 4 + 36) : 4 * 64 + 28) + nodes * (52 + 32);
    }
    for (int l = 0; l < L->levels; l++) {
        const ss_fast_level *lv = ss_fast_filter_level(f, l);
        double w = ss_level_size(L->size, l), texels = 6 * w * w;
        if (!lv->start) {
            s1 += texels * 32;
            continue;
        }
        double fixed = 0, kernel = 0;
        for (size_t t = 0; t < (size_t)w * w; t++) {
            fixed += lv->split[t] - lv->start[t];
            kernel += lv->start[t + 1] - lv->split[t];
        }
        s1 += texels * (12 + 12 + 4 + 16) + 6 * (fixed * 28 + kernel * 44);
    }
    *stage0 = s0;
    *stage1 = s1;
}
