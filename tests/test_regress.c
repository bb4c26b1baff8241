/* Regression replay: every file under tests/regress/<format>/ (hdr, exr, png, ktx2, dds, load)
 * goes through every reader and through ss_load_environment, the way the fuzz targets feed
 * them. Files there are small valid seeds plus every input a fuzzer ever crashed on; each must
 * now give either an error with a message or a cube whose texels are finite and non-negative
 * (load-time sanitising). Run under ASan/UBSan (make test-sanitize) and valgrind
 * (make test-valgrind) this is where a fixed crash stays fixed. */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "io/formats.h"
#include "splitsum/io.h"
#include "testutil.h"

/* The same limits as fuzz/fuzz_common.h, so a replay takes the path the fuzzer took. */
static const ss_limits replay_limits = {.max_face_size = 512, .max_image_side = 4096, .max_bytes = (size_t)64 << 20};
static const char *const formats[] = {"hdr", "exr", "png", "ktx2", "dds", "load"};
static int nfiles;

static unsigned char *read_all(const char *path, size_t *n)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return NULL;
    unsigned char *buf = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len == cap) {
            size_t nc = cap ? cap * 2 : 4096;
            unsigned char *nb = realloc(buf, nc);
            if (!nb) {
                free(buf);
                fclose(fp);
                return NULL;
            }
            buf = nb;
            cap = nc;
        }
        size_t got = fread(buf + len, 1, cap - len, fp);
        len += got;
        if (got == 0)
            break;
    }
    fclose(fp);
    *n = len;
    return buf;
}

static int write_all(const char *path, const unsigned char *data, size_t n)
{
    FILE *fp = fopen(path, "wb");
    if (!fp)
        return 0;
    int ok = n == 0 || fwrite(data, 1, n, fp) == n;
    return (fclose(fp) == 0) && ok;
}

/* An error must carry a message; a success must hold only finite, non-negative radiance. */
static void check_status(const char *what, const char *file, ss_status st, const ss_error *err)
{
    CHECK_MSG(st == SS_OK || err->message[0] != '\0', "%s on %s: status %d without a message", what, file,
              (int)st);
}

static void check_cube(const char *what, const char *file, const ss_cubemap *cm)
{
    long long bad = 0;
    for (int k = 0; k < cm->levels; k++) {
        int w = ss_level_size(cm->size, k);
        size_t n = (size_t)w * (size_t)w * 6 * 4;
        for (size_t i = 0; i < n; i++)
            if (!isfinite(cm->level[k][i]) || cm->level[k][i] < 0.0f)
                bad++;
    }
    CHECK_MSG(bad == 0, "%s on %s: %lld non-finite or negative channels reached the cube", what, file, bad);
}

static void load_path(const char *what, const char *file, const char *path, const ss_load_options *opt)
{
    ss_cubemap cm;
    ss_error err;
    ss_error_clear(&err);
    ss_status st = ss_load_environment(path, opt, &cm, NULL, &err);
    check_status(what, file, st, &err);
    if (st == SS_OK) {
        check_cube(what, file, &cm);
        ss_cubemap_free(&cm);
    }
}

/* Every reader on the raw bytes, then ss_load_environment under each extension (the loader
 * dispatches on it), then - for load/ - the fuzz_load transform (first byte picks the layout). */
static void replay(const char *fmt, const char *file, const char *tmpdir)
{
    size_t n = 0;
    unsigned char *data = read_all(file, &n);
    CHECK_MSG(data != NULL, "cannot read %s", file);
    if (!data)
        return;
    nfiles++;
    const char *exts[] = {"hdr", "exr", "png", "ktx2", "dds"};
    char path[2048];
    for (size_t e = 0; e < sizeof exts / sizeof exts[0]; e++) {
        snprintf(path, sizeof path, "%s/replay.%s", tmpdir, exts[e]);
        if (!write_all(path, data, n)) {
            CHECK_MSG(0, "cannot write %s", path);
            continue;
        }
        ss_error err;
        ss_error_clear(&err);
        ss_image img;
        ss_cubemap cm;
        ss_status st;
        if (e == 0)
            st = ss_read_hdr(path, &replay_limits, &img, &err);
        else if (e == 1)
            st = ss_read_exr(path, &replay_limits, &img, &err);
        else if (e == 2)
            st = ss_read_png(path, &replay_limits, &img, &err);
        else
            st = SS_ERR_INVALID_ARG;
        if (e <= 2) {
            check_status(exts[e], file, st, &err);
            if (st == SS_OK)
                ss_image_free(&img);
        } else {
            for (int all = 0; all <= 1; all++) {
                ss_error_clear(&err);
                st = e == 3 ? ss_read_ktx2(path, &replay_limits, all, &cm, NULL, 0, &err)
                            : ss_read_dds(path, &replay_limits, all, &cm, &err);
                check_status(exts[e], file, st, &err);
                if (st == SS_OK)
                    ss_cubemap_free(&cm);
            }
        }
        ss_load_options opt;
        ss_load_options_default(&opt);
        opt.limits = replay_limits;
        load_path("ss_load_environment", file, path, &opt);
    }
    if (strcmp(fmt, "load") == 0 && n >= 1) {
        /* Mirrors fuzz/fuzz_load.c exactly. */
        snprintf(path, sizeof path, "%s/replay.bin", tmpdir);
        if (write_all(path, data + 1, n - 1)) {
            ss_load_options opt;
            ss_load_options_default(&opt);
            opt.limits = replay_limits;
            opt.layout = (ss_layout)(data[0] % 6);
            if (opt.layout == SS_LAYOUT_FACES)
                opt.layout = SS_LAYOUT_AUTO;
            opt.face_size = (data[0] >> 4) ? 4 << (data[0] >> 6) : 0;
            load_path("fuzz_load replay", file, path, &opt);
        }
    }
    free(data);
}

static int cmp_names(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

int main(void)
{
    /* CMake compiles with absolute source paths, so the tree is found from this file's name;
     * SS_SOURCE_DIR overrides (e.g. an out-of-tree copy of the test binary). */
    char root[2048];
    const char *env = getenv("SS_SOURCE_DIR");
    if (env && env[0]) {
        snprintf(root, sizeof root, "%s/tests/regress", env);
    } else {
        snprintf(root, sizeof root, "%s", __FILE__);
        char *slash = strrchr(root, '/');
        if (!slash)
            return test_skip("test_regress", "source tree not known (set SS_SOURCE_DIR)");
        snprintf(slash, sizeof root - (size_t)(slash - root), "/regress");
    }
    struct stat st;
    CHECK_MSG(stat(root, &st) == 0 && S_ISDIR(st.st_mode), "%s is missing", root);
    char tmpdir[1024];
    test_tmp_path("regress", tmpdir, sizeof tmpdir);
    mkdir(SS_TEST_TMP, 0755);
    mkdir(tmpdir, 0755);

    for (size_t f = 0; f < sizeof formats / sizeof formats[0]; f++) {
        char dpath[2200];
        snprintf(dpath, sizeof dpath, "%s/%s", root, formats[f]);
        DIR *d = opendir(dpath);
        if (!d)
            continue;
        char *names[4096];
        int count = 0;
        struct dirent *de;
        while ((de = readdir(d)) != NULL && count < 4096) {
            if (de->d_name[0] == '.')
                continue;
            names[count] = strdup(de->d_name);
            if (names[count])
                count++;
        }
        closedir(d);
        /* Sorted, so failures print in the same order on every machine. */
        qsort(names, (size_t)count, sizeof names[0], cmp_names);
        for (int i = 0; i < count; i++) {
            char file[4400];
            snprintf(file, sizeof file, "%s/%s", dpath, names[i]);
            replay(formats[f], file, tmpdir);
            free(names[i]);
        }
    }
    CHECK_MSG(nfiles > 0, "no regression files under %s", root);
    printf("regress: replayed %d files from %s\n", nfiles, root);
    return test_finish("test_regress");
}
