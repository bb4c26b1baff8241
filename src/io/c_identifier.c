/* C identifiers for the arrays of generated headers (FGD and lookup tables). */
#include <ctype.h>

#include "io/formats.h"

void ss_c_identifier(const char *name, const char *fallback, char *out, size_t n)
{
    size_t k = 0;
    for (const char *p = name && *name ? name : fallback; *p && k + 1 < n; p++)
        out[k++] = (isalnum((unsigned char)*p) || *p == '_') ? *p : '_';
    out[k] = '\0';
    if (isdigit((unsigned char)out[0]))
        out[0] = '_';
}
