/* splitsum bake --target filament|babylon|khronos: each engine's cube re-filtered at the
 * engine's own roughness per level (ss_engine_roughness), written in its layout. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "args.h"
#include "bake_targets.h"
#include "signals.h"
#include "splitsum/io.h"

int bake_parse_targets(const char *list, unsigned *mask)
{
    char buf[256];
    if (snprintf(buf, sizeof buf, "%s", list) >= (int)sizeof buf) {
        cli_error("bake: --target list too long");
        return 0;
    }
    for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        int e = ss_parse_engine(t);
        if (e < 0) {
            cli_error("bake: unknown --target '%s' (expected filament, babylon, khronos or generic)", t);
            return 0;
        }
        *mask |= BAKE_TARGET_BIT(e);
    }
    return 1;
}

int bake_target_phases(unsigned mask)
{
    int n = 0;
    for (int e = SS_ENGINE_FILAMENT; e <= SS_ENGINE_KHRONOS; e++)
        n += (mask & BAKE_TARGET_BIT(e)) != 0;
    return n;
}

static int path_in(char *out, size_t n, const char *dir, const char *name)
{
    int w = snprintf(out, n, "%s/%s", dir, name);
    return w > 0 && (size_t)w < n;
}

static ss_status sub_dir(char *out, size_t n, const char *dir, const char *name, ss_error *err)
{
    if (!path_in(out, n, dir, name))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: output path too long", dir);
    if (mkdir(out, 0777) != 0 && errno != EEXIST)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot create: %s", out, strerror(errno));
    return SS_OK;
}

/* The engine's specular cube: `levels` levels at the engine's roughness (or `rough` itself). */
static ss_status engine_cube(const bake_target_ctx *c, ss_lobe lobe, ss_engine e, int size, int levels,
                             ss_cubemap *out, ss_error *err)
{
    double rough[SS_MAX_LEVELS];
    for (int k = 0; k < levels; k++)
        rough[k] = ss_engine_roughness(e, k, levels, size);
    ss_cubemap small;
    ss_status st = ss_cubemap_from_level(c->src, lobe == SS_LOBE_LAMBERT ? 2 * size : size, &small, err);
    if (st != SS_OK)
        return st;
    ss_prefilter_options po = c->po;
    po.lobe = lobe;
    po.size = size < small.size ? size : small.size;
    po.levels = levels;
    po.roughness = lobe == SS_LOBE_LAMBERT ? NULL : rough;
    st = ss_prefilter(&small, &po, out, err);
    ss_cubemap_free(&small);
    return st;
}

typedef ss_status (*engine_saver)(const char *, const ss_cubemap *, const ss_sh *, ss_error *);

/* DIR/<engine>/<file>: the engine's specular cube at its own schedule (a power-of-two face),
 * written by `save` with the SH; the subfolder's path is left in sub. */
static ss_status save_engine_cube(const bake_target_ctx *c, const char *dir, ss_engine e, const char *file,
                                  engine_saver save, char *sub, size_t n, ss_error *err)
{
    if ((c->size & (c->size - 1)) != 0)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "bake: --target %s needs a power-of-two --size (got %d)",
                            ss_engine_name(e), c->size);
    ss_status st = sub_dir(sub, n, dir, ss_engine_name(e), err);
    if (st != SS_OK)
        return st;
    ss_cubemap cm;
    st = engine_cube(c, SS_LOBE_GGX, e, c->size, ss_engine_levels(e, c->size), &cm, err);
    if (st != SS_OK)
        return st;
    char path[4200];
    path_in(path, sizeof path, sub, file);
    cli_signals_block(); /* the temporary + rename completes before a signal is acted on */
    st = save(path, &cm, c->sh, err);
    cli_signals_unblock();
    ss_cubemap_free(&cm);
    return st;
}

/* filament/: filament_ibl.ktx, filament_skybox.ktx, sh.txt, as cmgen --format=ktx --deploy=filament. */
static ss_status bake_filament(const bake_target_ctx *c, const char *dir, ss_error *err)
{
    char sub[4096], path[4200];
    ss_status st = save_engine_cube(c, dir, SS_ENGINE_FILAMENT, "filament_ibl.ktx", ss_save_filament_ktx, sub,
                                    sizeof sub, err);
    /* the skybox: the source at the output size, one level (cmgen's extractCubemapFaces) */
    ss_cubemap sky;
    if (st == SS_OK)
        st = ss_cubemap_from_level(c->src, c->size, &sky, err);
    if (st == SS_OK) {
        ss_cubemap one = sky;
        one.levels = 1;
        path_in(path, sizeof path, sub, "filament_skybox.ktx");
        cli_signals_block();
        st = ss_save_filament_ktx(path, &one, NULL, err);
        cli_signals_unblock();
        ss_cubemap_free(&sky);
    }
    if (st == SS_OK && path_in(path, sizeof path, sub, "sh.txt"))
        st = ss_save_filament_sh_text(path, c->sh, err);
    return st;
}

/* babylon/environment.env */
static ss_status bake_babylon(const bake_target_ctx *c, const char *dir, ss_error *err)
{
    char sub[4096];
    return save_engine_cube(c, dir, SS_ENGINE_BABYLON, "environment.env", ss_save_babylon_env, sub, sizeof sub, err);
}

static ss_status save_ktx2(const char *dir, const char *folder, const char *file, const ss_cubemap *cm, ss_error *err)
{
    char sub[4096], path[4200];
    ss_status st = sub_dir(sub, sizeof sub, dir, folder, err);
    if (st != SS_OK)
        return st;
    path_in(path, sizeof path, sub, file);
    ss_save_options so;
    ss_save_options_default(&so);
    so.format = SS_FILE_KTX2;
    cli_signals_block();
    st = ss_save_cubemap(path, cm, &so, err);
    cli_signals_unblock();
    return st;
}

/* khronos/: ggx/specular.ktx2, charlie/sheen.ktx2, lambertian/diffuse.ktx2 (the
 * glTF-Sample-Environments layout the sample viewer reads), lut_ggx.png, lut_charlie.png,
 * lut_sheen_E.png (ss_save_khronos_luts), and
 * ext_lights_image_based/ (ibl.gltf + RGBD PNG faces). */
static ss_status bake_khronos(const bake_target_ctx *c, const char *dir, ss_error *err)
{
    char sub[4096], path[4200];
    ss_status st = sub_dir(sub, sizeof sub, dir, "khronos", err);
    if (st != SS_OK)
        return st;
    /* The viewer samples both specular cubes with one u_MipCount (lod = roughness (count - 1)),
     * so the Charlie cube has the GGX cube's level count, at its own smaller face size. */
    int levels = ss_engine_levels(SS_ENGINE_KHRONOS, c->size);
    if (levels > ss_full_chain_levels(c->charlie_size))
        return ss_error_set(err, SS_ERR_INVALID_ARG,
                            "bake: --target khronos: the sample viewer reads the GGX and Charlie cubes with one mip "
                            "count (%d levels at --size %d); --charlie-size %d has only %d (use %d or more)",
                            levels, c->size, c->charlie_size, ss_full_chain_levels(c->charlie_size), 1 << (levels - 1));
    ss_cubemap cm;
    st = engine_cube(c, SS_LOBE_GGX, SS_ENGINE_KHRONOS, c->size, levels, &cm, err);
    if (st == SS_OK) {
        st = save_ktx2(sub, "ggx", "specular.ktx2", &cm, err);
        ss_cubemap_free(&cm);
    }
    if (st == SS_OK)
        st = engine_cube(c, SS_LOBE_CHARLIE, SS_ENGINE_KHRONOS, c->charlie_size, levels, &cm, err);
    if (st == SS_OK) {
        st = save_ktx2(sub, "charlie", "sheen.ktx2", &cm, err);
        ss_cubemap_free(&cm);
    }
    if (st == SS_OK)
        st = engine_cube(c, SS_LOBE_LAMBERT, SS_ENGINE_KHRONOS, c->lambert_size, 1, &cm, err);
    if (st == SS_OK) {
        st = save_ktx2(sub, "lambertian", "diffuse.ktx2", &cm, err);
        ss_cubemap_free(&cm);
    }
    if (st == SS_OK)
        st = ss_save_khronos_luts(sub, c->lut_size, c->threads, err);
    if (st == SS_OK && c->size >= 16)
        st = engine_cube(c, SS_LOBE_GGX, SS_ENGINE_GENERIC, c->size, ss_gltf_ibl_levels(c->size), &cm, err);
    else if (st == SS_OK)
        return ss_error_set(err, SS_ERR_INVALID_ARG, "bake: EXT_lights_image_based needs --size >= 16");
    if (st == SS_OK) {
        if ((st = sub_dir(path, sizeof path, sub, "ext_lights_image_based", err)) == SS_OK)
            st = ss_save_gltf_ibl(path, "ibl", &cm, c->sh, err);
        ss_cubemap_free(&cm);
    }
    return st;
}

ss_status bake_targets(const bake_target_ctx *c, unsigned mask, const char *dir, ss_error *err)
{
    static ss_status (*const bakers[])(const bake_target_ctx *, const char *, ss_error *) = {
        NULL, bake_filament, bake_babylon, bake_khronos};
    ss_status st = SS_OK;
    for (int e = SS_ENGINE_FILAMENT; st == SS_OK && e <= SS_ENGINE_KHRONOS; e++)
        if (mask & BAKE_TARGET_BIT(e)) {
            if (c->phase)
                c->phase(c->phase_user, ss_engine_name((ss_engine)e));
            st = bakers[e](c, dir, err);
            if (st == SS_OK && cli_interrupted())
                st = ss_error_set(err, SS_ERR_INTERRUPTED, "%s: interrupted", dir);
        }
    return st;
}
