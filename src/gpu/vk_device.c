/* The GPU filter's Vulkan device (vk.h): the library's own (mode a) or the engine's (mode b). */
#include <stdlib.h>
#include <string.h>

#include "vk.h"

static ss_status load_instance_fns(ss_vk *vk, PFN_vkGetInstanceProcAddr gipa, ss_error *err)
{
    ss_vk_instance_fns *fi = &vk->fi;
#define LOAD(name) (fi->name = (PFN_vk##name)gipa(vk->instance, "vk" #name)) != NULL
    if (!(LOAD(DestroyInstance) && LOAD(EnumeratePhysicalDevices) && LOAD(GetPhysicalDeviceProperties) &&
          LOAD(GetPhysicalDeviceQueueFamilyProperties) && LOAD(GetPhysicalDeviceMemoryProperties) &&
          LOAD(CreateDevice) && LOAD(GetDeviceProcAddr)))
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: the loader lacks Vulkan 1.0 instance functions");
#undef LOAD
    return SS_OK;
}

/* The first queue family with compute, or UINT32_MAX. */
static uint32_t compute_family(const ss_vk *vk, VkPhysicalDevice p)
{
    VkQueueFamilyProperties q[32];
    uint32_t n = 32;
    vk->fi.GetPhysicalDeviceQueueFamilyProperties(p, &n, q);
    for (uint32_t i = 0; i < n; i++)
        if (q[i].queueFlags & VK_QUEUE_COMPUTE_BIT)
            return i;
    return UINT32_MAX;
}

static ss_status finish_device(ss_vk *vk, ss_error *err)
{
    vk->fi.GetPhysicalDeviceProperties(vk->phys, &vk->props);
    vk->fi.GetPhysicalDeviceMemoryProperties(vk->phys, &vk->mem);
    ss_vk_load_device(&vk->d, vk->device, vk->fi.GetDeviceProcAddr);
    if (!vk->d.vkCreateBuffer || !vk->d.vkCmdDispatch || !vk->d.vkCreateComputePipelines)
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: the device lacks Vulkan 1.0 functions");
    return SS_OK;
}

ss_status ss_vk_create(ss_vk *vk, int device_index, ss_error *err)
{
    memset(vk, 0, sizeof *vk);
    vk->own = 1;
    PFN_vkGetInstanceProcAddr gipa = ss_vk_loader();
    if (!gipa)
        return ss_error_set(err, SS_ERR_UNSUPPORTED,
                            "vulkan: no Vulkan loader (libvulkan.so.1; Debian: libvulkan1 and a driver such as "
                            "mesa-vulkan-drivers)");
    PFN_vkCreateInstance create = (PFN_vkCreateInstance)gipa(NULL, "vkCreateInstance");
    if (!create)
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: the loader has no vkCreateInstance");
    VkApplicationInfo app = {.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO, .pApplicationName = "splitsum",
                             .pEngineName = "splitsum", .apiVersion = VK_API_VERSION_1_0};
    VkInstanceCreateInfo ici = {.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, .pApplicationInfo = &app};
    VkResult r = create(&ici, NULL, &vk->instance);
    if (r != VK_SUCCESS)
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: vkCreateInstance failed (%d): no Vulkan driver (ICD) found; install one, e.g. Debian "
                            "mesa-vulkan-drivers (lavapipe)", (int)r);
    ss_status st = load_instance_fns(vk, gipa, err);
    if (st != SS_OK)
        return st;
    VkPhysicalDevice devs[16];
    uint32_t n = 16;
    r = vk->fi.EnumeratePhysicalDevices(vk->instance, &n, devs);
    if ((r != VK_SUCCESS && r != VK_INCOMPLETE) || n == 0)
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: no Vulkan device (install a driver, e.g. "
                                                     "mesa-vulkan-drivers for lavapipe)");
    if (device_index >= (int)n)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "vulkan: device %d asked for, %u present", device_index, n);
    /* The asked-for device, or the first with compute, discrete GPUs before the others. */
    int pick = -1;
    for (int pass = 0; pass < 2 && pick < 0; pass++)
        for (uint32_t i = 0; i < n && pick < 0; i++) {
            if (device_index >= 0 && (int)i != device_index)
                continue;
            VkPhysicalDeviceProperties pr;
            vk->fi.GetPhysicalDeviceProperties(devs[i], &pr);
            if ((pass == 0 && device_index < 0 && pr.deviceType != VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU) ||
                compute_family(vk, devs[i]) == UINT32_MAX)
                continue;
            pick = (int)i;
        }
    if (pick < 0)
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: no device with a compute queue");
    vk->phys = devs[pick];
    vk->family = compute_family(vk, vk->phys);
    float prio = 1.0f;
    VkDeviceQueueCreateInfo qci = {.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO, .queueFamilyIndex = vk->family,
                                   .queueCount = 1, .pQueuePriorities = &prio};
    VkDeviceCreateInfo dci = {.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, .queueCreateInfoCount = 1,
                              .pQueueCreateInfos = &qci};
    if ((r = vk->fi.CreateDevice(vk->phys, &dci, NULL, &vk->device)) != VK_SUCCESS)
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: vkCreateDevice failed (%d)", (int)r);
    if ((st = finish_device(vk, err)) != SS_OK)
        return st;
    vk->d.vkGetDeviceQueue(vk->device, vk->family, 0, &vk->queue);
    return SS_OK;
}

ss_status ss_vk_adopt(ss_vk *vk, void *instance, void *phys, void *device, uint32_t family, void *gipa_p,
                      ss_error *err)
{
    memset(vk, 0, sizeof *vk);
    PFN_vkGetInstanceProcAddr gipa;
    /* A function pointer passed as void * (gpu.h keeps vulkan.h out of its includes). */
    memcpy(&gipa, &gipa_p, sizeof gipa);
    if (!gipa && !(gipa = ss_vk_loader()))
        return ss_error_set(err, SS_ERR_UNSUPPORTED, "vulkan: no Vulkan loader (libvulkan.so.1) and no "
                                                     "get_instance_proc_addr given");
    if (!instance || !phys || !device)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "vulkan: an engine device needs instance, physical device "
                                                     "and device");
    vk->instance = instance;
    vk->phys = phys;
    vk->device = device;
    vk->family = family;
    ss_status st = load_instance_fns(vk, gipa, err);
    return st != SS_OK ? st : finish_device(vk, err);
}

void ss_vk_destroy(ss_vk *vk)
{
    if (!vk->own)
        return;
    if (vk->device && vk->d.vkDestroyDevice)
        vk->d.vkDestroyDevice(vk->device, NULL);
    if (vk->instance && vk->fi.DestroyInstance)
        vk->fi.DestroyInstance(vk->instance, NULL);
    memset(vk, 0, sizeof *vk);
}

static int memory_type(const ss_vk *vk, uint32_t bits, VkMemoryPropertyFlags want)
{
    for (uint32_t i = 0; i < vk->mem.memoryTypeCount; i++)
        if ((bits & (1u << i)) && (vk->mem.memoryTypes[i].propertyFlags & want) == want)
            return (int)i;
    return -1;
}

ss_status ss_vk_buffer_create(ss_vk *vk, VkDeviceSize bytes, int host, ss_vk_buffer *b, ss_error *err)
{
    memset(b, 0, sizeof *b);
    b->bytes = bytes < 4 ? 4 : bytes;
    VkBufferCreateInfo bci = {.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO, .size = b->bytes,
                              .usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                       VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                              .sharingMode = VK_SHARING_MODE_EXCLUSIVE};
    if (vk->d.vkCreateBuffer(vk->device, &bci, NULL, &b->buf) != VK_SUCCESS)
        return ss_error_set(err, SS_ERR_NOMEM, "vulkan: cannot create a buffer of %llu bytes",
                            (unsigned long long)b->bytes);
    VkMemoryRequirements req;
    vk->d.vkGetBufferMemoryRequirements(vk->device, b->buf, &req);
    int t = host ? memory_type(vk, req.memoryTypeBits,
                               VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)
                 : memory_type(vk, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (t < 0 && !host)
        t = memory_type(vk, req.memoryTypeBits, 0);
    VkMemoryAllocateInfo mai = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, .allocationSize = req.size,
                                .memoryTypeIndex = (uint32_t)(t < 0 ? 0 : t)};
    if (t < 0 || vk->d.vkAllocateMemory(vk->device, &mai, NULL, &b->mem) != VK_SUCCESS) {
        ss_vk_buffer_destroy(vk, b);
        return ss_error_set(err, SS_ERR_NOMEM, "vulkan: cannot allocate %llu bytes of %s memory",
                            (unsigned long long)req.size, host ? "host-visible" : "device");
    }
    if (vk->d.vkBindBufferMemory(vk->device, b->buf, b->mem, 0) != VK_SUCCESS ||
        (host && vk->d.vkMapMemory(vk->device, b->mem, 0, VK_WHOLE_SIZE, 0, &b->map) != VK_SUCCESS)) {
        ss_vk_buffer_destroy(vk, b);
        return ss_error_set(err, SS_ERR_NOMEM, "vulkan: cannot bind or map a buffer");
    }
    return SS_OK;
}

void ss_vk_buffer_destroy(ss_vk *vk, ss_vk_buffer *b)
{
    if (b->buf)
        vk->d.vkDestroyBuffer(vk->device, b->buf, NULL);
    if (b->mem)
        vk->d.vkFreeMemory(vk->device, b->mem, NULL);
    memset(b, 0, sizeof *b);
}
