/* Writes the fuzzers' seed corpus: small valid files of every readable format, made with the
 * library's own writers so the seeds follow whatever the writers currently emit.
 *   usage: ss_fuzz_seedgen DIR   -> DIR/{hdr,exr,png,ktx2,dds,load,cli}/...
 * Not a test and not part of the library: exits non-zero on the first failure. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "io/formats.h"
#include "splitsum/io.h"

static int fail(const char *what, const ss_error *err)
{
    fprintf(stderr, "seedgen: %s: %s\n", what, err ? err->message : "failed");
    return 1;
}

/* A small equirect with a bright spot, so sanitising and resampling paths see real values. */
static int make_equirect(int w, int h, float scale, ss_image *img, ss_error *err)
{
    if (ss_image_alloc(img, w, h, 4, err) != SS_OK)
        return 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float *p = img->data + ((size_t)y * (size_t)w + (size_t)x) * 4;
            p[0] = scale * (float)x / (float)w;
            p[1] = scale * (float)y / (float)h;
            p[2] = scale * 0.5f;
            p[3] = 1.0f;
        }
    img->data[((size_t)(h / 3) * (size_t)w + (size_t)(w / 2)) * 4] = scale * 50.0f;
    return 1;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: ss_fuzz_seedgen DIR\n");
        return 2;
    }
    const char *dir = argv[1];
    const char *subs[] = {"", "/hdr", "/exr", "/png", "/ktx2", "/dds", "/load", "/cli"};
    char p[4096];
    for (size_t i = 0; i < sizeof subs / sizeof subs[0]; i++) {
        snprintf(p, sizeof p, "%s%s", dir, subs[i]);
        mkdir(p, 0755);
    }
    ss_error err;
    ss_cubemap sky;
    if (ss_builtin_sky(8, &sky, &err) != SS_OK)
        return fail("builtin sky", &err);
    ss_save_options so;
    ss_save_options_default(&so);
    struct { const char *rel; ss_pixel_format pixel; } cubes[] = {
        {"ktx2/sky16.ktx2", SS_PIXEL_RGBA16F}, {"ktx2/sky32.ktx2", SS_PIXEL_RGBA32F},
        {"dds/sky16.dds", SS_PIXEL_RGBA16F},   {"dds/sky32.dds", SS_PIXEL_RGBA32F},
        {"load/sky.ktx2", SS_PIXEL_RGBA16F},   {"load/sky.dds", SS_PIXEL_RGBA16F},
        {"cli/sky.ktx2", SS_PIXEL_RGBA16F},
    };
    for (size_t i = 0; i < sizeof cubes / sizeof cubes[0]; i++) {
        snprintf(p, sizeof p, "%s/%s", dir, cubes[i].rel);
        so.pixel = cubes[i].pixel;
        if (ss_save_cubemap(p, &sky, &so, &err) != SS_OK)
            return fail(p, &err);
    }
    ss_cubemap_free(&sky);

    ss_image eq, cross, unit;
    if (!make_equirect(16, 8, 4.0f, &eq, &err) || !make_equirect(16, 12, 2.0f, &cross, &err) ||
        !make_equirect(8, 4, 1.0f, &unit, &err))
        return fail("image", &err);
    for (size_t i = 0; i < (size_t)unit.width * (size_t)unit.height * 4; i++)
        unit.data[i] = unit.data[i] > 1.0f ? 1.0f : unit.data[i];
    struct { const char *rel; const ss_image *img; ss_pixel_format pixel; } flats[] = {
        {"hdr/eq.hdr", &eq, SS_PIXEL_RGBA32F},     {"exr/eq16.exr", &eq, SS_PIXEL_RGBA16F},
        {"exr/eq32.exr", &eq, SS_PIXEL_RGBA32F},   {"png/eq.png", &unit, SS_PIXEL_RGBA16F},
        {"load/eq.hdr", &eq, SS_PIXEL_RGBA32F},    {"load/eq.exr", &eq, SS_PIXEL_RGBA16F},
        {"load/cross.hdr", &cross, SS_PIXEL_RGBA32F}, {"load/eq.png", &unit, SS_PIXEL_RGBA16F},
        {"cli/eq.hdr", &eq, SS_PIXEL_RGBA32F},
    };
    for (size_t i = 0; i < sizeof flats / sizeof flats[0]; i++) {
        snprintf(p, sizeof p, "%s/%s", dir, flats[i].rel);
        so.pixel = flats[i].pixel;
        if (ss_save_image(p, flats[i].img, &so, &err) != SS_OK)
            return fail(p, &err);
    }
    ss_image_free(&eq);
    ss_image_free(&cross);
    ss_image_free(&unit);
    return 0;
}
