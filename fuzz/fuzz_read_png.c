/* libFuzzer target: the .png reader. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write_input(data, size, "png");
    ss_image img;
    ss_error err;
    if (ss_read_png(path, &fuzz_limits, &img, &err) == SS_OK)
        ss_image_free(&img);
    return 0;
}
