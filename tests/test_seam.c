/* The seed's seam (issue 3): HDRP's configuration (one golden-spiral pattern for every texel and
 * the signed pixar frame) leaves a seam down the centre of X+ / X- on the built-in sky and on a
 * real map (when the shared data is there); the default method and decorrelated sampling do
 * not. Seam metric: NOTES section 4 (ss_seam_score). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "filter/methods.h"
#include "splitsum/io.h"
#include "splitsum/metrics.h"
#include "splitsum/prefilter.h"
#include "testutil.h"

typedef ss_status (*method_fn)(const ss_run *run, int level, ss_error *err);

/* One method on the given levels only (the exact reference costs O(N_out N_in) per level, and
 * the seam is checked where it shows: level 2, the seed's mip 2). */
static int method_levels(method_fn fn, const ss_cubemap *src, const ss_prefilter_options *opt, const int *levels,
                         int nlev, ss_cubemap *ref)
{
    int size = src->size, count = ss_prefilter_level_count(opt, size);
    ss_cubemap pyr;
    if (ss_cubemap_copy(&pyr, src, NULL) != SS_OK)
        return 0;
    if (opt->pyramid == SS_PYRAMID_BOX)
        ss_cubemap_build_mips_box(&pyr, 0);
    else
        ss_cubemap_build_mips(&pyr, 0);
    if (ss_cubemap_alloc(ref, size, count, NULL) != SS_OK) {
        ss_cubemap_free(&pyr);
        return 0;
    }
    ss_run run = {.src = &pyr, .opt = opt, .out = ref};
    for (int k = 0; k < count; k++)
        run.roughness[k] = ss_level_roughness(opt->mapping, k, count);
    int ok = 1;
    for (int i = 0; i < nlev && ok; i++) {
        ss_error err;
        ok = fn(&run, levels[i], &err) == SS_OK;
        if (!ok)
            fprintf(stderr, "level %d: %s\n", levels[i], err.message);
    }
    ss_cubemap_free(&pyr);
    return ok;
}

static double seam_of(const ss_cubemap *out, const ss_cubemap *ref, int level, double *x_faces)
{
    ss_seam_result r;
    ss_error err;
    if (ss_seam_score(out, ref, level, &r, &err) != SS_OK) {
        fprintf(stderr, "seam: %s\n", err.message);
        return NAN;
    }
    if (x_faces)
        *x_faces = fmax(r.face_score[SS_FACE_PX], r.face_score[SS_FACE_NX]);
    return r.score;
}

/* The seam checks on one source at face 128: HDRP's preset shows the seam on X+ / X- at level
 * 2 (the seed's mip 2), the fixes do not. */
static void check_seams(const char *name, const ss_cubemap *src)
{
    /* Every run uses HDRP's roughness per level and weight so that one reference serves all. */
    ss_prefilter_options base;
    ss_prefilter_options_default(&base);
    base.mapping = SS_MAPPING_HDRP;
    base.weight = SS_WEIGHT_HDRP;
    base.levels = 7;
    /* Level 2 only: the reference of level 1 (64^2 texels) alone takes ~20 s. Level 1 and the
     * other maps are measured by the h2b report's driver. */
    const int lv[] = {2};
    const int nlv = 1;
    ss_cubemap ref, out;
    ss_error err;
    if (!method_levels(ss_method_reference, src, &base, lv, nlv, &ref)) {
        CHECK_MSG(0, "%s: reference failed", name);
        return;
    }

    /* HDRP's configuration: the seam on X+ / X- at level 2. */
    ss_prefilter_options hdrp;
    ss_prefilter_options_default(&hdrp);
    CHECK(ss_prefilter_preset(&hdrp, "hdrp", NULL) == SS_OK);
    if (ss_prefilter(src, &hdrp, &out, &err) == SS_OK) {
        double xs = NAN;
        double s = seam_of(&out, &ref, 2, &xs);
        printf("%s: hdrp preset: level 2 seam %.2f, X faces %.2f\n", name, s, xs);
        CHECK_MSG(xs >= 4.5, "%s: hdrp preset X+/X- seam at level 2 is only %.2f", name, xs);
        ss_cubemap_free(&out);
    } else {
        CHECK_MSG(0, "%s: hdrp preset: %s", name, err.message);
    }

    /* The fixes: the default method, and sampling with per-texel decorrelation or no frame. */
    struct {
        const char *name;
        ss_method method;
        ss_decorrelation dec;
        ss_frame frame;
        ss_sequence seq;
        int samples;
    } runs[] = {
        {"default", SS_METHOD_DEFAULT, SS_DECORRELATE_OWEN, SS_FRAME_DUFF, SS_SEQUENCE_SOBOL, 0},
        {"brdf owen", SS_METHOD_BRDF, SS_DECORRELATE_OWEN, SS_FRAME_DUFF, SS_SEQUENCE_SOBOL, 64},
        {"brdf rotation (hdrp frame)", SS_METHOD_BRDF, SS_DECORRELATE_ROTATION, SS_FRAME_PIXAR_SIGNED,
         SS_SEQUENCE_FIBONACCI, 64},
        {"brdf owen, frame-free", SS_METHOD_BRDF, SS_DECORRELATE_OWEN, SS_FRAME_NONE, SS_SEQUENCE_SOBOL, 64},
    };
    for (size_t i = 0; i < sizeof runs / sizeof runs[0]; i++) {
        ss_prefilter_options o = base;
        o.method = runs[i].method;
        o.decorrelation = runs[i].dec;
        o.frame = runs[i].frame;
        o.sequence = runs[i].seq;
        o.samples = runs[i].samples;
        /* the default (convolve) on level 2 alone; the sampling methods are cheap */
        int ok = o.method == SS_METHOD_DEFAULT ? method_levels(ss_method_convolve, src, &o, lv, nlv, &out)
                                               : ss_prefilter(src, &o, &out, &err) == SS_OK;
        if (!ok) {
            CHECK_MSG(0, "%s: %s failed", name, runs[i].name);
            continue;
        }
        for (int j = 0; j < nlv; j++) {
            double s = seam_of(&out, &ref, lv[j], NULL);
            printf("%s: %s: level %d seam %.2f\n", name, runs[i].name, lv[j], s);
            CHECK_MSG(s <= 3.5, "%s: %s: seam %.2f at level %d", name, runs[i].name, s, lv[j]);
        }
        ss_cubemap_free(&out);
    }
    ss_cubemap_free(&ref);
}

/* Under the sanitizers and valgrind (SS_SANITIZED, SS_VALGRIND) one source is enough: the real
 * map when it is there, else the built-in sky. */
int main(void)
{
    const char *san = getenv("SS_SANITIZED");
    int one_source = (san && *san && strcmp(san, "0") != 0) || getenv("SS_VALGRIND");
    char path[1024];
    const char *real = test_data_path("env/rgbe/blender_sunrise_1k.hdr", path, sizeof path);
    ss_cubemap src;
    ss_error err;
    if (!(real && one_source)) {
        if (ss_builtin_sky(128, &src, &err) == SS_OK) {
            check_seams(SS_BUILTIN_SKY, &src);
            ss_cubemap_free(&src);
        } else {
            CHECK_MSG(0, "%s", err.message);
        }
    }
    if (real) {
        ss_load_options lo;
        ss_load_options_default(&lo);
        lo.face_size = 128;
        if (ss_load_environment(real, &lo, &src, NULL, &err) == SS_OK) {
            check_seams("blender_sunrise", &src);
            ss_cubemap_free(&src);
        } else {
            CHECK_MSG(0, "%s", err.message);
        }
    }
    return test_finish("test_seam");
}
