/* Shared by the libFuzzer targets: each writes the input to a private temporary file (the
 * readers take paths, as the CLI does) and runs one reader under tight limits. */
#ifndef SS_FUZZ_COMMON_H
#define SS_FUZZ_COMMON_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/formats.h"
#include "splitsum/io.h"

static const ss_limits fuzz_limits = {.max_face_size = 512, .max_image_side = 4096, .max_bytes = (size_t)64 << 20};

/* Writes data to /tmp/ss-fuzz-<pid>.<ext> and returns the path (static storage). */
static const char *fuzz_write_input(const uint8_t *data, size_t size, const char *ext)
{
    static char path[256];
    snprintf(path, sizeof path, "/tmp/ss-fuzz-%ld.%s", (long)getpid(), ext);
    FILE *fp = fopen(path, "wb");
    if (!fp)
        abort();
    if (size && fwrite(data, 1, size, fp) != size)
        abort();
    fclose(fp);
    return path;
}

#endif
