/* Reading a `splitsum bake` folder back into a split-sum set: the cubes with their
 * splitsum.levels metadata, the FGD table with its splitsum.lut description from the manifest,
 * the SH irradiance coefficients, and the source the manifest names. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "render/render_internal.h"

#define RD_MANIFEST_MAX (1u << 20)

static int join(char *out, size_t n, const char *dir, const char *name)
{
    int w = snprintf(out, n, "%s/%s", dir, name);
    return w > 0 && (size_t)w < n;
}

/* A cube with every stored level and its mapping from the splitsum.levels key. */
static ss_status load_cube(const char *dir, const char *name, ss_lobe lobe, const ss_limits *lim, ss_cubemap *out,
                           ss_mapping *mapping, ss_error *err)
{
    char path[4096];
    if (!join(path, sizeof path, dir, name))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: path too long", dir);
    ss_load_options lo;
    ss_load_options_default(&lo);
    if (lim)
        lo.limits = *lim;
    lo.layout = SS_LAYOUT_CUBE;
    lo.all_levels = 1;
    ss_load_report rep;
    ss_status st = ss_load_environment(path, &lo, out, &rep, err);
    if (st != SS_OK)
        return st;
    const char *js = rep.levels_json, *end = js + strlen(js);
    char buf[64];
    const char *p = rd_json_find(js, end, "lobe");
    int ok = p && rd_json_string(p, buf, sizeof buf) && ss_parse_lobe(buf) == (int)lobe;
    p = ok ? rd_json_find(js, end, "mapping") : NULL;
    int m = p && rd_json_string(p, buf, sizeof buf) ? ss_parse_mapping(buf) : -1;
    double r[SS_MAX_LEVELS + 1];
    p = m >= 0 ? rd_json_find(js, end, "roughness") : NULL;
    int nr = p ? rd_json_numbers(p, r, SS_MAX_LEVELS + 1) : -1;
    if (!ok || m < 0 || nr != out->levels) {
        ss_cubemap_free(out);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: missing or inconsistent splitsum.levels metadata (lobe %s)", path,
                            ss_lobe_name(lobe));
    }
    /* The shader computes lod from the mapping; the stored roughness must be that mapping's. */
    for (int k = 0; k < nr; k++)
        if (fabs(r[k] - ss_level_roughness((ss_mapping)m, k, nr)) > 1e-3) {
            ss_cubemap_free(out);
            return ss_error_set(err, SS_ERR_FORMAT, "%s: level %d roughness %g does not follow the %s mapping", path, k,
                                r[k], ss_mapping_name((ss_mapping)m));
        }
    *mapping = (ss_mapping)m;
    return SS_OK;
}

/* The dfg.exr entry of the manifest -> lut options; checks the channel list against them. */
static ss_status lut_meta(const char *mf, const char *path, ss_lut_options *o, ss_error *err)
{
    const char *end = mf + strlen(mf);
    const char *e = strstr(mf, "\"file\": \"dfg.exr\"");
    const char *stop = e ? strchr(e, '\n') : NULL;
    if (!stop)
        stop = end;
    ss_lut_options_default(o);
    o->channels = 0;
    char buf[64];
    const char *p = e ? rd_json_find(e, stop, "layout") : NULL;
    int layout = p && rd_json_string(p, buf, sizeof buf) ? ss_parse_lut_layout(buf) : -1;
    const char *x = e ? rd_json_find(e, stop, "x") : NULL;
    p = x ? rd_json_find(x, stop, "quantity") : NULL;
    int xq = p && rd_json_string(p, buf, sizeof buf) ? (strcmp(buf, "n.v") == 0 ? 0 : strcmp(buf, "sqrt(n.v)") == 0 ? 1 : -1) : -1;
    p = x ? rd_json_find(x, stop, "texel_centres") : NULL;
    int centres = p && rd_json_string(p, buf, sizeof buf) ? (strcmp(buf, "(i + 0.5) / N") == 0 ? 1 : 0) : -1;
    p = e ? rd_json_find(e, stop, "charlie_visibility") : NULL;
    int vis = p && rd_json_string(p, buf, sizeof buf) ? ss_parse_charlie_visibility(buf) : 0;
    p = e ? rd_json_find(e, stop, "size") : NULL;
    int size = p ? atoi(p) : 0;
    if (layout < 0 || xq < 0 || centres < 0 || vis < 0 || size < 2)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: missing or unknown splitsum.lut description of dfg.exr", path);
    o->layout = (ss_lut_layout)layout;
    o->x_axis = (ss_lut_x)xq;
    o->endpoints = !centres;
    o->charlie_visibility = (ss_charlie_visibility)vis;
    o->size = size;
    /* channel names -> groups, then the order must be what the options store */
    char names[4][16];
    int n = 0;
    p = rd_json_find(e, stop, "channels");
    if (p && *p == '[') {
        p++;
        while (n < 4) {
            while (*p == ' ' || *p == ',')
                p++;
            if (*p != '"' || !(p = rd_json_string(p, names[n], sizeof names[n])))
                break;
            if (strcmp(names[n], "A") == 0 || strcmp(names[n], "B") == 0 || strcmp(names[n], "A+B") == 0)
                o->channels |= SS_LUT_GGX;
            else if (strncmp(names[n], "disney", 6) == 0)
                o->channels |= SS_LUT_DISNEY;
            else if (strcmp(names[n], "charlie") == 0)
                o->channels |= SS_LUT_CHARLIE;
            n++;
        }
    }
    int ok = n > 0 && ss_lut_channel_count(o) == n;
    for (int k = 0; ok && k < n; k++)
        ok = ss_lut_channel_name(o, k) && strcmp(ss_lut_channel_name(o, k), names[k]) == 0;
    if (!ok)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: the channel list of dfg.exr does not match its layout", path);
    return SS_OK;
}

static ss_status load_sh(const char *dir, ss_sh *sh, ss_error *err)
{
    char path[4096];
    if (!join(path, sizeof path, dir, "sh.json"))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "%s: path too long", dir);
    char *txt;
    ss_status st = rd_read_text(path, 1u << 16, &txt, err);
    if (st != SS_OK)
        return st;
    const char *end = txt + strlen(txt), *p;
    char q[32];
    int bands = (p = rd_json_find(txt, end, "bands")) ? atoi(p) : 0;
    int irr = (p = rd_json_find(txt, end, "quantity")) && rd_json_string(p, q, sizeof q) ? strcmp(q, "irradiance") == 0 ? 1
                                                                                             : strcmp(q, "radiance") == 0 ? 0 : -1
                                                                                       : -1;
    double c[SS_SH_MAX_COEFFS * 3];
    int n = (p = rd_json_find(txt, end, "coefficients")) ? rd_json_numbers(p, c, SS_SH_MAX_COEFFS * 3) : -1;
    free(txt);
    if (bands < 1 || bands > SS_SH_MAX_BANDS || irr < 0 || n != bands * bands * 3)
        return ss_error_set(err, SS_ERR_FORMAT, "%s: expected bands, quantity and bands^2 RGB coefficients", path);
    memset(sh, 0, sizeof *sh);
    sh->bands = bands;
    for (int i = 0; i < bands * bands; i++)
        for (int k = 0; k < 3; k++) {
            if (!isfinite(c[3 * i + k]))
                return ss_error_set(err, SS_ERR_FORMAT, "%s: coefficient %d is not finite", path, i);
            sh->c[i][k] = c[3 * i + k];
        }
    if (!irr)
        ss_sh_to_irradiance(sh);
    return SS_OK;
}

/* rel_l1 between the source's pyramid level of face width w (if any) and level 0 of `ld`. */
static double source_mismatch(const ss_cubemap *src, const ss_cubemap *ld)
{
    int k = 0;
    while (k + 1 < src->levels && ss_level_size(src->size, k) > ld->size)
        k++;
    if (ss_level_size(src->size, k) != ld->size)
        return INFINITY;
    size_t n = (size_t)6 * ld->size * ld->size;
    double num = 0.0, den = 0.0;
    for (size_t i = 0; i < n; i++) {
        double a = ss_luma(src->level[k] + 4 * i), b = ss_luma(ld->level[0] + 4 * i);
        num += fabs(a - b);
        den += fabs(a);
    }
    return den > 0.0 ? num / den : (num > 0.0 ? INFINITY : 0.0);
}

ss_status ss_render_set_load_bake(const char *dir, const ss_limits *limits, ss_render_set *set, ss_error *err)
{
    memset(set, 0, sizeof *set);
    char path[4096];
    if (!dir || !join(path, sizeof path, dir, "manifest.json"))
        return ss_error_set(err, SS_ERR_INVALID_ARG, "render: bad bake folder name");
    char *mf;
    ss_status st = rd_read_text(path, RD_MANIFEST_MAX, &mf, err);
    if (st != SS_OK)
        return st;
    st = lut_meta(mf, path, &set->lut_opt, err);
    if (st == SS_OK)
        st = load_cube(dir, "ggx.ktx2", SS_LOBE_GGX, limits, &set->ggx, &set->ggx_mapping, err);
    if (st == SS_OK)
        st = load_cube(dir, "charlie.ktx2", SS_LOBE_CHARLIE, limits, &set->charlie, &set->charlie_mapping, err);
    if (st == SS_OK) { /* optional: a bake folder need not have one */
        char lp[4096];
        ss_mapping lm;
        if (join(lp, sizeof lp, dir, "lambert.ktx2") && access(lp, F_OK) == 0)
            st = load_cube(dir, "lambert.ktx2", SS_LOBE_LAMBERT, limits, &set->lambert, &lm, err);
    }
    if (st == SS_OK)
        st = load_sh(dir, &set->sh, err);
    if (st == SS_OK) {
        char lp[4096];
        if (!join(lp, sizeof lp, dir, "dfg.exr"))
            st = ss_error_set(err, SS_ERR_INVALID_ARG, "%s: path too long", dir);
        else
            st = ss_load_image(lp, limits, &set->lut, NULL, err);
        if (st == SS_OK && (set->lut.width != set->lut_opt.size || set->lut.height != set->lut_opt.size))
            st = ss_error_set(err, SS_ERR_FORMAT, "%s: %dx%d, the manifest says %d", lp, set->lut.width, set->lut.height,
                              set->lut_opt.size);
    }
    /* the source: reloaded and checked against the r = 0 level, else that level itself */
    if (st == SS_OK) {
        char input[4096];
        const char *end = mf + strlen(mf), *src = rd_json_find(mf, end, "source");
        const char *p = src ? rd_json_find(src, end, "input") : NULL;
        int have = p && rd_json_string(p, input, sizeof input);
        ss_error e2;
        ss_error_clear(&e2);
        if (have) {
            ss_load_options lo;
            ss_load_options_default(&lo);
            if (limits)
                lo.limits = *limits;
            if (ss_load_environment(input, &lo, &set->source, NULL, &e2) != SS_OK)
                have = 0;
            else if (!(source_mismatch(&set->source, &set->ggx) <= 0.02)) {
                ss_cubemap_free(&set->source);
                have = 0;
            }
        }
        if (!have) {
            if (ss_level_roughness(set->ggx_mapping, 0, set->ggx.levels) != 0.0)
                st = ss_error_set(err, SS_ERR_FORMAT, "%s: the source cannot be reloaded and ggx.ktx2 has no r = 0 level",
                                  path);
            else {
                st = ss_cubemap_alloc(&set->source, set->ggx.size, 1, err);
                if (st == SS_OK)
                    memcpy(set->source.level[0], set->ggx.level[0],
                           (size_t)6 * set->ggx.size * set->ggx.size * 4 * sizeof(float));
                set->source_is_ggx_level0 = 1;
            }
        }
    }
    free(mf);
    if (st != SS_OK)
        ss_render_set_free(set);
    return st;
}
