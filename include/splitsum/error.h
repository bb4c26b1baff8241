/* splitsum/error.h - status codes and the error record every fallible call fills.
 *
 * Conventions: every function that can fail returns an ss_status and takes an
 * `ss_error *err` as its last argument (which may be NULL). On failure it writes a
 * human-readable message into err->message that names the file (when there is one)
 * and the problem. The library never prints, never calls exit() or abort().
 */
#ifndef SPLITSUM_ERROR_H
#define SPLITSUM_ERROR_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ss_status {
    SS_OK = 0,
    SS_ERR_INVALID_ARG = 1, /* a caller-supplied parameter is out of range */
    SS_ERR_IO = 2,          /* a file cannot be opened, read, written or renamed */
    SS_ERR_FORMAT = 3,      /* malformed file: bad magic, truncated, lying header */
    SS_ERR_UNSUPPORTED = 4, /* well-formed, but a feature we do not decode (e.g. DWAB) */
    SS_ERR_LIMIT = 5,       /* exceeds the face-size limit or the memory budget */
    SS_ERR_NOMEM = 6,       /* an allocation failed */
    SS_ERR_INTERRUPTED = 7  /* cancelled through a cancel flag */
} ss_status;

#define SS_ERROR_MESSAGE_MAX 512

typedef struct ss_error {
    ss_status code;
    char message[SS_ERROR_MESSAGE_MAX];
} ss_error;

/* Records `code` and a printf-style message into err (if err is not NULL), returns code. */
ss_status ss_error_set(ss_error *err, ss_status code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Clears err to SS_OK with an empty message. */
void ss_error_clear(ss_error *err);

/* A stable short name for a status ("ok", "invalid-argument", "io", ...). */
const char *ss_status_name(ss_status code);

#ifdef __cplusplus
}
#endif
#endif
