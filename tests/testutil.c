#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>

int ss_test_failures = 0;
int ss_test_checks = 0;

const char *test_data_dir(void)
{
    const char *env = getenv("SS_SHARED_DATA");
    const char *dir = env && *env ? env : SS_SHARED_DATA;
    struct stat st;
    return stat(dir, &st) == 0 && S_ISDIR(st.st_mode) ? dir : NULL;
}

const char *test_data_path(const char *rel, char *buf, size_t n)
{
    const char *dir = test_data_dir();
    struct stat st;
    if (!dir)
        return NULL;
    snprintf(buf, n, "%s/%s", dir, rel);
    if (stat(buf, &st) != 0) {
        printf("note: %s absent, skipping the checks that need it\n", buf);
        return NULL;
    }
    return buf;
}

const char *test_tmp_path(const char *name, char *buf, size_t n)
{
    snprintf(buf, n, "%s/%s", SS_TEST_TMP, name);
    return buf;
}

int test_finish(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, ss_test_checks, ss_test_failures);
    return ss_test_failures ? 1 : 0;
}

int test_skip(const char *name, const char *why)
{
    printf("%s: skipped: %s\n", name, why);
    return 77;
}

unsigned char *test_read_file(const char *path, size_t *n)
{
    FILE *fp = fopen(path, "rb");
    *n = 0;
    if (!fp)
        return NULL;
    fseek(fp, 0, SEEK_END);
    long len = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    unsigned char *buf = malloc(len > 0 ? (size_t)len + 1 : 1);
    *n = buf && len > 0 && fread(buf, 1, (size_t)len, fp) == (size_t)len ? (size_t)len : 0;
    if (buf)
        buf[*n] = 0; /* a NUL after the bytes: text files can go to strstr */
    fclose(fp);
    return buf;
}

long test_file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}
