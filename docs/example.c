/* docs/example.c - the library in an engine's tool: bake a probe's split-sum set.
 * Built and run by ctest (docs_example), so it stays correct.
 *
 *   cc example.c $(pkg-config --cflags --libs splitsum) -o example
 *   ./example [environment.hdr|.exr|.ktx2] [outdir]
 */
#include <stdio.h>

#include <splitsum/splitsum.h>

int main(int argc, char **argv)
{
    const char *outdir = argc > 2 ? argv[2] : ".";
    ss_error err;
    ss_cubemap env, ld, ref;
    char path[1024];

    /* 1. An environment: a file, or the built-in sky. */
    if (argc > 1 && argv[1][0]) {
        ss_load_options lo;
        ss_load_options_default(&lo);
        if (ss_load_environment(argv[1], &lo, &env, NULL, &err) != SS_OK) {
            fprintf(stderr, "example: %s\n", err.message);
            return 1;
        }
    } else if (ss_builtin_sky(64, &env, &err) != SS_OK) {
        fprintf(stderr, "example: %s\n", err.message);
        return 1;
    }

    /* 2. The GGX LD cubemap: defaults are GGX, linear roughness per level, full chain. */
    ss_prefilter_options po;
    ss_prefilter_options_default(&po);
    po.size = env.size < 32 ? env.size : 32;
    if (ss_prefilter(&env, &po, &ld, &err) != SS_OK) {
        fprintf(stderr, "example: %s\n", err.message);
        ss_cubemap_free(&env);
        return 1;
    }

    /* 3. How close is it to the exact convolution? */
    if (ss_reference(&env, &po, &ref, &err) == SS_OK) {
        for (int k = 1; k < ld.levels; k++) {
            ss_level_metrics m;
            if (ss_compare_level(&ld, &ref, k, &m, &err) == SS_OK)
                printf("level %d (%2dx%-2d) r = %.3f  rel_l1 = %.2e\n", k, m.width, m.width,
                       ss_level_roughness(po.mapping, k, ld.levels), m.rel_l1);
        }
        ss_cubemap_free(&ref);
    }

    /* 4. Save it with the roughness of every level in the KTX2 metadata. */
    char json[1024];
    ss_levels_json(&po, ld.levels, json, sizeof json);
    ss_kv kv = {"splitsum.levels", json};
    ss_save_options so;
    ss_save_options_default(&so);
    so.kv = &kv;
    so.kv_count = 1;
    snprintf(path, sizeof path, "%s/example_ggx.ktx2", outdir);
    ss_status st = ss_save_cubemap(path, &ld, &so, &err);

    /* 5. Diffuse: L2 spherical harmonics of the irradiance. */
    ss_sh sh;
    if (st == SS_OK && ss_sh_project(&env, 0, 3, 0, NULL, &sh, &err) == SS_OK) {
        ss_sh_to_irradiance(&sh);
        printf("irradiance SH L00 = %.4f %.4f %.4f\n", sh.c[0][0], sh.c[0][1], sh.c[0][2]);
    }
    ss_cubemap_free(&ld);
    ss_cubemap_free(&env);
    if (st != SS_OK) {
        fprintf(stderr, "example: %s\n", err.message);
        return 1;
    }
    printf("wrote %s\n", path);
    return 0;
}
