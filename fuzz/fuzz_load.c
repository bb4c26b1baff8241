/* libFuzzer target: ss_load_environment with automatic format and layout detection, the path
 * every command takes; the first byte picks the layout so crosses and equirects both get hit. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    const char *path = fuzz_write_input(data + 1, size - 1, "bin");
    ss_load_options opt;
    ss_load_options_default(&opt);
    opt.limits = fuzz_limits;
    opt.layout = (ss_layout)(data[0] % 6);
    if (opt.layout == SS_LAYOUT_FACES)
        opt.layout = SS_LAYOUT_AUTO;
    opt.face_size = (data[0] >> 4) ? 4 << (data[0] >> 6) : 0;
    ss_cubemap cm;
    ss_error err;
    if (ss_load_environment(path, &opt, &cm, NULL, &err) == SS_OK)
        ss_cubemap_free(&cm);
    return 0;
}
