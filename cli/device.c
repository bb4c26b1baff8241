/* --device (device.h). */
#include <stdio.h>
#include <string.h>

#include "args.h"
#include "device.h"
#include "splitsum/gpu.h"

static const char *const names[] = {"cpu", "vulkan"};

int cli_parse_device(const char *opt, const char *value)
{
    for (int i = 0; i < 2; i++)
        if (strcmp(value, names[i]) == 0)
            return i;
    cli_error("%s: unknown device '%s' (cpu | vulkan)", opt, value);
    return -1;
}

const char *cli_device_name(int device) { return names[device == CLI_DEVICE_VULKAN]; }

ss_status cli_prefilter_on(int device, const ss_cubemap *src, const ss_prefilter_options *po, ss_cubemap *out,
                           char *name, size_t name_size, ss_error *err)
{
    if (device != CLI_DEVICE_VULKAN) {
        snprintf(name, name_size, "cpu");
        return ss_prefilter(src, po, out, err);
    }
    char dev[256] = "";
    ss_status st = ss_gpu_prefilter(src, po, -1, out, dev, sizeof dev, err);
    snprintf(name, name_size, "vulkan: %s", dev);
    return st;
}
