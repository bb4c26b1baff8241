/* The split-sum set built in memory from an environment, with the choices `splitsum bake`
 * makes, and its release. */
#include <string.h>

#include "render/render_internal.h"

void ss_render_set_free(ss_render_set *set)
{
    if (!set)
        return;
    ss_cubemap_free(&set->source);
    ss_cubemap_free(&set->ggx);
    ss_cubemap_free(&set->charlie);
    ss_cubemap_free(&set->lambert);
    ss_image_free(&set->lut);
    memset(set, 0, sizeof *set);
}

ss_status ss_render_set_from_environment(const ss_cubemap *env, int size, int lut_size, int threads,
                                         const ss_executor *ex, ss_render_set *set, ss_error *err)
{
    memset(set, 0, sizeof *set);
    if (!env || !env->data || env->size < 1)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: invalid environment");
    if (lut_size > 4096)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: table size %d above 4096", lut_size);
    if (size <= 0)
        size = env->size < 64 ? env->size : 64;
    ss_status st = ss_cubemap_from_level(env, size, &set->source, err);
    ss_prefilter_options po;
    ss_prefilter_options_default(&po);
    po.threads = threads;
    po.executor = ex;
    if (st == SS_OK) {
        po.size = set->source.size;
        st = ss_prefilter(&set->source, &po, &set->ggx, err);
        set->ggx_mapping = po.mapping;
    }
    if (st == SS_OK) {
        ss_cubemap small = {0};
        st = ss_cubemap_from_level(&set->source, set->source.size < 32 ? set->source.size : 32, &small, err);
        if (st == SS_OK) {
            po.lobe = SS_LOBE_CHARLIE;
            po.size = small.size;
            st = ss_prefilter(&small, &po, &set->charlie, err);
            set->charlie_mapping = po.mapping;
            ss_cubemap_free(&small);
        }
    }
    if (st == SS_OK) { /* Lambert irradiance, one level, from the level of twice its size (as bake) */
        ss_cubemap small = {0};
        int ls = set->source.size < 32 ? set->source.size : 32;
        st = ss_cubemap_from_level(&set->source, 2 * ls, &small, err);
        if (st == SS_OK) {
            ss_prefilter_options lp;
            ss_prefilter_options_default(&lp);
            lp.threads = threads;
            lp.executor = ex;
            lp.lobe = SS_LOBE_LAMBERT;
            lp.size = ls < small.size ? ls : small.size;
            lp.levels = 1;
            st = ss_prefilter(&small, &lp, &set->lambert, err);
            ss_cubemap_free(&small);
        }
    }
    if (st == SS_OK) {
        st = ss_sh_project(&set->source, 0, 3, threads, ex, &set->sh, err);
        if (st == SS_OK) {
            ss_sh_to_irradiance(&set->sh);
            ss_sh_auto_window(&set->sh);
        }
    }
    if (st == SS_OK) {
        ss_lut_options_default(&set->lut_opt);
        set->lut_opt.size = lut_size > 0 ? lut_size : 128;
        set->lut_opt.layout = SS_LUT_MULTISCATTER;
        set->lut_opt.channels = SS_LUT_GGX | SS_LUT_CHARLIE;
        set->lut_opt.endpoints = 1; /* as bake's dfg: exact at r = 1 */
        set->lut_opt.threads = threads;
        set->lut_opt.executor = ex;
        st = ss_lut_compute(&set->lut_opt, &set->lut, err);
        set->lut_opt.executor = NULL;
    }
    if (st != SS_OK)
        ss_render_set_free(set);
    return st;
}
