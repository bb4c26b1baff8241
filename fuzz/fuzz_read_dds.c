/* libFuzzer target: the DDS cubemap reader (every stored level). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write_input(data, size, "dds");
    ss_cubemap cm;
    ss_error err;
    if (ss_read_dds(path, &fuzz_limits, 1, &cm, &err) == SS_OK)
        ss_cubemap_free(&cm);
    return 0;
}
