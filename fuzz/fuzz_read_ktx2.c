/* libFuzzer target: the KTX2 cubemap reader (every stored level). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write_input(data, size, "ktx2");
    ss_cubemap cm;
    ss_error err;
    char json[256];
    if (ss_read_ktx2(path, &fuzz_limits, 1, &cm, json, sizeof json, &err) == SS_OK)
        ss_cubemap_free(&cm);
    return 0;
}
