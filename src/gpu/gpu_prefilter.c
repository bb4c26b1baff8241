/* ss_gpu_prefilter (gpu.h): ss_prefilter's fast method, one shot, on a Vulkan device. */
#include <string.h>

#include "splitsum/gpu.h"

ss_status ss_gpu_prefilter(const ss_cubemap *src, const ss_prefilter_options *opt, int device_index,
                           ss_cubemap *out, char *device_name, size_t name_size, ss_error *err)
{
    memset(out, 0, sizeof *out);
    if (!src || !src->data || src->size < 1)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "prefilter: empty source cubemap");
    if (opt->lobe != SS_LOBE_GGX || opt->weight != SS_WEIGHT_KARIS ||
        (opt->method != SS_METHOD_DEFAULT && opt->method != SS_METHOD_FAST))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "prefilter: the vulkan device runs the fast method only (GGX lobe, "
                                                     "karis weighting)");
    int size = opt->size > 0 ? opt->size : src->size;
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, size);
    d.source_size = src->size;
    d.levels = ss_prefilter_level_count(opt, size);
    d.mapping = opt->mapping;
    d.tolerance = opt->tolerance;
    d.threads = opt->threads;
    d.executor = opt->executor;
    d.cancel = opt->cancel;
    ss_gpu_desc g;
    ss_gpu_desc_default(&g);
    g.device_index = device_index;
    ss_gpu_filter *f = NULL;
    ss_status st = ss_gpu_filter_create(&g, &d, &f, err);
    if (st != SS_OK)
        return st;
    if (device_name && name_size) {
        strncpy(device_name, ss_gpu_filter_device_name(f), name_size - 1);
        device_name[name_size - 1] = '\0';
    }
    if ((st = ss_cubemap_alloc(out, size, ss_gpu_filter_levels(f), err)) == SS_OK &&
        (st = ss_gpu_filter_run(f, src, out, err)) != SS_OK)
        ss_cubemap_free(out);
    ss_gpu_filter_destroy(f);
    if (st == SS_OK && opt->progress)
        opt->progress(opt->progress_user, 1.0);
    return st;
}
