/* volk's implementation, built into the library (vk.h), and the once-per-process loader entry. */
#include <pthread.h>

#include "vk.h"

/* volk.c is not written for -Wpedantic -Wmissing-prototypes; CMakeLists.txt compiles this file
 * without the project's warning flags. */
#include <volk.c>

static pthread_once_t once = PTHREAD_ONCE_INIT;
static PFN_vkGetInstanceProcAddr loaded;

/* volkInitialize dlopens libvulkan.so.1 and sets volk's global vkGetInstanceProcAddr: process-wide
 * state, so it runs once (pthread_once makes concurrent first calls safe) and is read only
 * through `loaded` afterwards. */
static void init_once(void)
{
    if (volkInitialize() == VK_SUCCESS)
        loaded = vkGetInstanceProcAddr;
}

PFN_vkGetInstanceProcAddr ss_vk_loader(void)
{
    pthread_once(&once, init_once);
    return loaded;
}

typedef struct dev_loader {
    VkDevice device;
    PFN_vkGetDeviceProcAddr gdpa;
} dev_loader;

static PFN_vkVoidFunction load_dev(void *ctx, const char *name)
{
    const dev_loader *l = ctx;
    return l->gdpa(l->device, name);
}

/* volkLoadDeviceTable goes through volk's global vkGetDeviceProcAddr; this takes the context's. */
void ss_vk_load_device(struct VolkDeviceTable *t, VkDevice device, PFN_vkGetDeviceProcAddr gdpa)
{
    dev_loader l = {device, gdpa};
    volkGenLoadDeviceTable(t, &l, load_dev);
}
