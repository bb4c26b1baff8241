/* --device cpu|vulkan for the commands that prefilter GGX (prefilter, bake). */
#ifndef SS_CLI_DEVICE_H
#define SS_CLI_DEVICE_H

#include <stddef.h>

#include "splitsum/prefilter.h"

enum { CLI_DEVICE_CPU, CLI_DEVICE_VULKAN };

/* The device named by value, or -1 after printing an error naming the option. */
int cli_parse_device(const char *opt, const char *value);
const char *cli_device_name(int device);

/* ss_prefilter on the CPU, or the fast method on the first Vulkan device (ss_gpu_prefilter); name
 * receives the device's description ("cpu", "vulkan: <device name>"). */
ss_status cli_prefilter_on(int device, const ss_cubemap *src, const ss_prefilter_options *po, ss_cubemap *out,
                           char *name, size_t name_size, ss_error *err);

#endif
