/* Minimal test harness: CHECK records a failure and continues; test_finish prints the
 * closing line and returns the exit code (0 pass, 1 fail, 77 skip). */
#ifndef SS_TESTUTIL_H
#define SS_TESTUTIL_H

#include <stddef.h>
#include <stdio.h>

extern int ss_test_failures;
extern int ss_test_checks;

#define CHECK(cond)                                                                                    \
    do {                                                                                               \
        ss_test_checks++;                                                                              \
        if (!(cond)) {                                                                                 \
            ss_test_failures++;                                                                        \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);                   \
        }                                                                                              \
    } while (0)

#define CHECK_MSG(cond, ...)                                                                           \
    do {                                                                                               \
        ss_test_checks++;                                                                              \
        if (!(cond)) {                                                                                 \
            ss_test_failures++;                                                                        \
            fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__, #cond);                   \
            fprintf(stderr, __VA_ARGS__);                                                              \
            fputc('\n', stderr);                                                                       \
        }                                                                                              \
    } while (0)

#define CHECK_NEAR(a, b, tol) CHECK_MSG(fabs((double)(a) - (double)(b)) <= (tol), "%.9g vs %.9g (tol %g)", \
                                        (double)(a), (double)(b), (double)(tol))

/* The shared data folder (real maps, peer LUTs), or NULL when it is absent. */
const char *test_data_dir(void);
/* test_data_dir()/rel, or NULL when that file is absent (prints a skip note). */
const char *test_data_path(const char *rel, char *buf, size_t n);
/* The whole file, malloc'd (free it) with a NUL after its bytes; *n its size, 0 when it could not
 * be read whole. NULL when it cannot be opened. */
unsigned char *test_read_file(const char *path, size_t *n);
/* The file's size in bytes, -1 when it cannot be stat'ed. */
long test_file_size(const char *path);
/* A path in the build's scratch folder. */
const char *test_tmp_path(const char *name, char *buf, size_t n);
int test_finish(const char *name);
/* For tests that need the shared data and cannot run without it. */
int test_skip(const char *name, const char *why);

#endif
