/* Six face images -> cube, and the "{face}" pattern expansion. */
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "io/formats.h"
#include "io/layouts.h"
#include "io/limits.h"

static const char *const face_sets[][6] = {
    {"+x", "-x", "+y", "-y", "+z", "-z"},
    {"px", "nx", "py", "ny", "pz", "nz"},
    {"posx", "negx", "posy", "negy", "posz", "negz"},
};

static int expand(const char *pattern, const char *name, char *out, size_t n)
{
    const char *at = strstr(pattern, "{face}");
    if (!at)
        return 0;
    int len = snprintf(out, n, "%.*s%s%s", (int)(at - pattern), pattern, name, at + 6);
    return len > 0 && (size_t)len < n;
}

static int is_file(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

ss_status ss_find_faces(const char *pattern, char paths[6][1024], ss_error *err)
{
    if (!pattern || !strstr(pattern, "{face}"))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: a face pattern must contain {face}",
                            pattern ? pattern : "(null)");
    char first_missing[1024] = "";
    for (size_t s = 0; s < sizeof face_sets / sizeof face_sets[0]; s++) {
        int ok = 1;
        for (int f = 0; f < 6 && ok; f++) {
            if (!expand(pattern, face_sets[s][f], paths[f], 1024))
                return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: face pattern too long", pattern);
            if (!is_file(paths[f])) {
                ok = 0;
                if (!first_missing[0])
                    snprintf(first_missing, sizeof first_missing, "%s", paths[f]);
            }
        }
        if (ok)
            return SS_OK;
    }
    return ss_error_set(err, SS_ERR_IO, "%s: face file missing (pattern %s; tried +x.., px.., posx.. names)",
                        first_missing, pattern);
}

ss_status ss_load_faces(const char *const paths[6], const ss_load_options *opt, ss_cubemap *out,
                        ss_load_report *rep, ss_error *err)
{
    ss_load_options defaults;
    ss_limits lim;
    ss_status st;
    memset(out, 0, sizeof *out);
    if (rep)
        memset(rep, 0, sizeof *rep);
    if (!opt) {
        ss_load_options_default(&defaults);
        opt = &defaults;
    }
    ss_limits_resolve(&opt->limits, &lim);
    ss_cubemap cube;
    memset(&cube, 0, sizeof cube);
    for (int f = 0; f < 6; f++) {
        ss_image img;
        if ((st = ss_load_image_into(paths[f], &lim, &img, rep, err)) != SS_OK) {
            ss_cubemap_free(&cube);
            return st;
        }
        if (img.width != img.height) {
            ss_error_set(err, SS_ERR_FORMAT, "%s: face image is %dx%d, not square", paths[f], img.width, img.height);
            ss_image_free(&img);
            ss_cubemap_free(&cube);
            return SS_ERR_FORMAT;
        }
        if (f == 0) {
            st = ss_check_cube_limits(paths[f], img.width, 0, &lim, err);
            if (st == SS_OK)
                st = ss_cubemap_alloc(&cube, img.width, 0, err);
            if (st != SS_OK) {
                ss_image_free(&img);
                return st;
            }
        } else if (img.width != cube.size) {
            ss_error_set(err, SS_ERR_FORMAT, "%s: face is %dx%d but %s is %dx%d", paths[f], img.width, img.height,
                         paths[0], cube.size, cube.size);
            ss_image_free(&img);
            ss_cubemap_free(&cube);
            return SS_ERR_FORMAT;
        }
        float *dst = ss_cubemap_face(&cube, 0, f);
        size_t n = (size_t)cube.size * (size_t)cube.size;
        for (size_t i = 0; i < n; i++) {
            memcpy(dst + i * 4, img.data + i * 4, 3 * sizeof(float));
            dst[i * 4 + 3] = 1.0f;
        }
        ss_image_free(&img);
    }
    if (rep) {
        rep->layout = SS_LAYOUT_FACES;
        rep->source_width = rep->source_height = cube.size;
    }
    ss_cubemap_build_mips(&cube, 0);
    if (opt->face_size > 0 && opt->face_size != cube.size) {
        if ((st = ss_check_cube_limits(paths[0], opt->face_size, 0, &lim, err)) == SS_OK)
            st = ss_cube_resample(&cube, opt->face_size, out, err);
        ss_cubemap_free(&cube);
        return st;
    }
    *out = cube;
    return SS_OK;
}
