/* Atomic output files: everything is written to "<path>.tmp-XXXXXX" in the target's folder
 * (so the final rename never crosses file systems) and renamed over the target only after the
 * data has been flushed and fsynced. A failure at any step removes the temporary and leaves
 * the target as it was. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/formats.h"

ss_status ss_atomic_open(ss_atomic_file *f, const char *path, ss_error *err)
{
    memset(f, 0, sizeof *f);
    if (!path || !path[0])
        return ss_error_set(err, SS_ERR_INVALID_ARG, "output: empty file name");
    size_t n = strlen(path);
    if (n + sizeof ".tmp-XXXXXX" > sizeof f->tmp)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%.200s...: output path too long", path);
    memcpy(f->path, path, n + 1);
    memcpy(f->tmp, path, n);
    memcpy(f->tmp + n, ".tmp-XXXXXX", sizeof ".tmp-XXXXXX");
    int fd = mkstemp(f->tmp);
    if (fd < 0) {
        int e = errno;
        f->tmp[0] = '\0';
        return ss_error_set(err, SS_ERR_IO, "%s: cannot create the output file: %s", path, strerror(e));
    }
    /* mkstemp creates 0600; outputs are ordinary files. A fixed mode (not the umask, which can
     * only be read by changing process-wide state) keeps this thread-safe. */
    (void)fchmod(fd, 0644);
    f->fp = fdopen(fd, "wb");
    if (!f->fp) {
        int e = errno;
        close(fd);
        unlink(f->tmp);
        f->tmp[0] = '\0';
        return ss_error_set(err, SS_ERR_IO, "%s: cannot open the output file: %s", path, strerror(e));
    }
    return SS_OK;
}

ss_status ss_atomic_commit(ss_atomic_file *f, ss_error *err)
{
    if (!f->fp || !f->tmp[0])
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: output file is not open", f->path);
    const char *step = NULL;
    int e = 0;
    if (ferror(f->fp)) {
        step = "write";
        e = EIO;
    } else if (fflush(f->fp) != 0) {
        step = "write";
        e = errno;
    } else if (fsync(fileno(f->fp)) != 0 && errno != EINVAL && errno != EROFS) {
        /* EINVAL / EROFS: the file system (a pipe, /dev/shm on some systems) cannot sync. */
        step = "sync";
        e = errno;
    }
    int close_rc = fclose(f->fp);
    f->fp = NULL;
    if (!step && close_rc != 0) {
        step = "close";
        e = errno;
    }
    if (!step && rename(f->tmp, f->path) != 0) {
        step = "rename";
        e = errno;
    }
    if (step) {
        unlink(f->tmp);
        f->tmp[0] = '\0';
        return ss_error_set(err, SS_ERR_IO, "%s: cannot %s the output file: %s", f->path, step, strerror(e));
    }
    f->tmp[0] = '\0';
    return SS_OK;
}

void ss_atomic_abort(ss_atomic_file *f)
{
    if (f->fp) {
        fclose(f->fp);
        f->fp = NULL;
    }
    if (f->tmp[0]) {
        unlink(f->tmp);
        f->tmp[0] = '\0';
    }
}
