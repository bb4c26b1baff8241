#include "splitsum/error.h"

#include <stdarg.h>
#include <stdio.h>

ss_status ss_error_set(ss_error *err, ss_status code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        err->code = code;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return code;
}

void ss_error_clear(ss_error *err)
{
    if (err) {
        err->code = SS_OK;
        err->message[0] = '\0';
    }
}

const char *ss_status_name(ss_status code)
{
    switch (code) {
    case SS_OK: return "ok";
    case SS_ERR_INVALID_ARG: return "invalid-argument";
    case SS_ERR_IO: return "io";
    case SS_ERR_FORMAT: return "format";
    case SS_ERR_UNSUPPORTED: return "unsupported";
    case SS_ERR_LIMIT: return "limit";
    case SS_ERR_NOMEM: return "out-of-memory";
    case SS_ERR_INTERRUPTED: return "interrupted";
    }
    return "unknown";
}
