/* The Vulkan device the GPU filter runs on (gpu.h): volk-loaded entry points, held per context,
 * and buffers. Internal header.
 *
 * volk keeps one process-wide copy of the loader's vkGetInstanceProcAddr (volkInitialize); the
 * library calls it once per process (pthread_once, vk_loader.c) and loads everything else into
 * each context's own tables: the instance functions below through vkGetInstanceProcAddr, the
 * device functions into a VolkDeviceTable, so two contexts (or an engine using volk itself) never
 * overwrite each other's pointers. volk's global names are renamed to ss_volk_* (the generated
 * ss_volk_rename.h, cmake/volk_rename.cmake) so they never stand in for a loader's symbols. */
#ifndef SS_GPU_VK_H
#define SS_GPU_VK_H

#include <stddef.h>
#include <stdint.h>

#include "ss_volk_rename.h"
#define VK_NO_PROTOTYPES
#include <volk.h>

#include "splitsum/error.h"

typedef struct ss_vk_instance_fns {
    PFN_vkDestroyInstance DestroyInstance;
    PFN_vkEnumeratePhysicalDevices EnumeratePhysicalDevices;
    PFN_vkGetPhysicalDeviceProperties GetPhysicalDeviceProperties;
    PFN_vkGetPhysicalDeviceQueueFamilyProperties GetPhysicalDeviceQueueFamilyProperties;
    PFN_vkGetPhysicalDeviceMemoryProperties GetPhysicalDeviceMemoryProperties;
    PFN_vkCreateDevice CreateDevice;
    PFN_vkGetDeviceProcAddr GetDeviceProcAddr;
} ss_vk_instance_fns;

typedef struct ss_vk {
    int own;                     /* 1: mode (a), the instance and device are ours to destroy */
    VkInstance instance;
    VkPhysicalDevice phys;
    VkDevice device;
    uint32_t family;
    VkQueue queue;               /* mode (a) only */
    ss_vk_instance_fns fi;
    struct VolkDeviceTable d;
    VkPhysicalDeviceProperties props;
    VkPhysicalDeviceMemoryProperties mem;
} ss_vk;

typedef struct ss_vk_buffer {
    VkBuffer buf;
    VkDeviceMemory mem;
    VkDeviceSize bytes;
    void *map;                   /* host-visible buffers: mapped for their lifetime */
} ss_vk_buffer;

/* The process's vkGetInstanceProcAddr (volkInitialize, once), or NULL without a loader. */
PFN_vkGetInstanceProcAddr ss_vk_loader(void);
/* volk's device table for device through gdpa (vk_loader.c). */
void ss_vk_load_device(struct VolkDeviceTable *t, VkDevice device, PFN_vkGetDeviceProcAddr gdpa);

/* Mode (a): instance, device (index, -1 = the first suitable, discrete first) and a compute queue.
 * Mode (b): adopt the engine's handles (the gipa may be NULL: the loader's). */
ss_status ss_vk_create(ss_vk *vk, int device_index, ss_error *err);
ss_status ss_vk_adopt(ss_vk *vk, void *instance, void *phys, void *device, uint32_t family, void *gipa,
                      ss_error *err);
void ss_vk_destroy(ss_vk *vk);

/* A storage buffer (plus TRANSFER usage) of at least 4 bytes; host = 1: host-visible and
 * coherent, mapped; host = 0: device-local where there is such memory. */
ss_status ss_vk_buffer_create(ss_vk *vk, VkDeviceSize bytes, int host, ss_vk_buffer *b, ss_error *err);
void ss_vk_buffer_destroy(ss_vk *vk, ss_vk_buffer *b);

#endif
