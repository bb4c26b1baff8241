/* The fast filter's table cache (fastfilter.h, src/filter/fast_cache.c): a context read from
 * disk filters bit for bit like the one that wrote it, and a file that is damaged, truncated,
 * stale, for other parameters, or whose indices point out of range is refused (and, through
 * ss_fast_filter_create_cached, rebuilt with a warning), never used. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "filter/fast_context.h"
#include "splitsum/splitsum.h"
#include "testutil.h"

static void fill_source(ss_cubemap *src)
{
    uint32_t s = 12345u;
    for (size_t i = 0; i < (size_t)6 * src->size * src->size * 4; i++) {
        s = s * 1664525u + 1013904223u;
        src->data[i] = (float)(s >> 8) / 16777216.0f * ((i % 97) == 0 ? 50.0f : 1.0f);
    }
}

static int filter_equal(ss_fast_filter *a, ss_fast_filter *b, const ss_cubemap *src, int size)
{
    ss_cubemap oa, ob;
    ss_error err;
    if (ss_cubemap_alloc(&oa, size, 0, &err) != SS_OK || ss_cubemap_alloc(&ob, size, 0, &err) != SS_OK)
        return 0;
    int ok = ss_fast_filter_run(a, src, &oa, 1, NULL, &err) == SS_OK &&
             ss_fast_filter_run(b, src, &ob, 2, NULL, &err) == SS_OK &&
             memcmp(oa.data, ob.data, ss_cubemap_bytes(size, oa.levels)) == 0;
    ss_cubemap_free(&oa);
    ss_cubemap_free(&ob);
    return ok;
}

/* XORs one byte of the file at offset `at` with x. */
static void poke(const char *path, long at, unsigned char x)
{
    FILE *fp = fopen(path, "r+b");
    if (!fp)
        return;
    fseek(fp, at, SEEK_SET);
    int c = fgetc(fp);
    fseek(fp, at, SEEK_SET);
    fputc((c ^ x) & 0xFF, fp);
    fclose(fp);
}

static void copy_file(const char *from, const char *to, long bytes)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    for (long i = 0; a && b && i < bytes; i++) {
        int c = fgetc(a);
        if (c == EOF)
            break;
        fputc(c, b);
    }
    if (a)
        fclose(a);
    if (b)
        fclose(b);
}

static ss_status load_code(const ss_fast_filter_desc *d, const char *path, const char *expect)
{
    ss_fast_filter *f = NULL;
    ss_error err;
    ss_error_clear(&err);
    ss_status st = ss_fast_filter_load(d, path, &f, &err);
    CHECK_MSG(st != SS_OK && f == NULL, "%s: loaded", expect);
    CHECK_MSG(strstr(err.message, expect) != NULL, "message '%s' lacks '%s'", err.message, expect);
    ss_fast_filter_destroy(f);
    return st;
}

int main(void)
{
    ss_fast_filter_desc d;
    ss_fast_filter_desc_default(&d, 16);
    d.source_size = 32;
    d.threads = 2;
    ss_error err;
    ss_fast_filter *built = NULL, *read = NULL;
    CHECK(ss_fast_filter_create(&d, &built, &err) == SS_OK);
    char path[1024], bad[1024], dir[1024];
    test_tmp_path("fast_cache.sstables", path, sizeof path);
    test_tmp_path("fast_cache_bad.sstables", bad, sizeof bad);
    CHECK_MSG(ss_fast_filter_save(built, path, &err) == SS_OK, "%s", err.message);
    CHECK_MSG(ss_fast_filter_load(&d, path, &read, &err) == SS_OK, "%s", err.message);
    ss_cubemap src;
    CHECK(ss_cubemap_alloc(&src, 32, 1, &err) == SS_OK);
    fill_source(&src);
    if (built && read) {
        CHECK(ss_fast_filter_weights(read) == ss_fast_filter_weights(built));
        CHECK(ss_fast_filter_bytes(read) == ss_fast_filter_bytes(built));
        CHECK_MSG(filter_equal(built, read, &src, 16), "the cached context filters differently");
    }
    ss_fast_filter_destroy(read);
    read = NULL;

    /* Every damage is refused, with a message that says which. */
    long n = test_file_size(path);
    CHECK(n > 4096);
    copy_file(path, bad, n / 2);
    load_code(&d, bad, "truncated");
    for (long at = 200; at < n; at += n / 7) {
        copy_file(path, bad, n);
        poke(bad, at, 0x10);
        load_code(&d, bad, "table cache");
    }
    copy_file(path, bad, n);
    poke(bad, 0, 0x01);
    load_code(&d, bad, "not a splitsum table cache");
    copy_file(path, bad, n);
    poke(bad, 30, 0x01); /* the build key */
    load_code(&d, bad, "stale");
    ss_fast_filter_desc other = d;
    other.mapping = SS_MAPPING_UE4;
    load_code(&other, path, "other parameters");
    CHECK(load_code(&d, "/nonexistent/x.sstables", "cannot open") == SS_ERR_IO);

    /* An index out of range under a valid checksum (a file written from a tampered context)
     * is refused by the range checks. */
    if (built) {
        ss_fast_level *lv = &built->lv[1];
        uint32_t keep = lv->idx[lv->split[0]];
        lv->idx[lv->split[0]] = 4u * (uint32_t)built->pyr.nu;
        CHECK(ss_fast_filter_save(built, bad, &err) == SS_OK);
        load_code(&d, bad, "out of range");
        lv->idx[lv->split[0]] = keep;
    }

    /* Through a folder: built, then read, then rebuilt (with a warning) when damaged. */
    test_tmp_path("fast_cache_dir/sub", dir, sizeof dir);
    char name[256], cached[2048], warning[SS_ERROR_MESSAGE_MAX];
    CHECK(ss_fast_filter_cache_name(&d, name, sizeof name) > 0);
    snprintf(cached, sizeof cached, "%s/%s", dir, name);
    unlink(cached);
    ss_fast_cache_result r;
    ss_fast_filter *c1 = NULL, *c2 = NULL, *c3 = NULL;
    CHECK(ss_fast_filter_create_cached(&d, dir, &c1, &r, warning, sizeof warning, &err) == SS_OK);
    CHECK_MSG(r == SS_FAST_CACHE_BUILT && warning[0] == '\0', "result %d, warning '%s'", (int)r, warning);
    CHECK(ss_fast_filter_create_cached(&d, dir, &c2, &r, warning, sizeof warning, &err) == SS_OK);
    CHECK_MSG(r == SS_FAST_CACHE_HIT, "result %d", (int)r);
    /* Contexts read from a cache map it: damage it only once they are gone (caches are replaced by
     * a rename, never written in place). */
    if (built && c1 && c2) {
        CHECK(filter_equal(built, c1, &src, 16));
        CHECK(filter_equal(built, c2, &src, 16));
    }
    ss_fast_filter_destroy(c1);
    ss_fast_filter_destroy(c2);
    c1 = c2 = NULL;
    poke(cached, test_file_size(cached) - 9, 0x40);
    CHECK(ss_fast_filter_create_cached(&d, dir, &c3, &r, warning, sizeof warning, &err) == SS_OK);
    CHECK_MSG(r == SS_FAST_CACHE_REBUILT && strstr(warning, "rebuilt"), "result %d, warning '%s'", (int)r, warning);
    if (built && c3)
        CHECK(filter_equal(built, c3, &src, 16));
    ss_fast_filter_destroy(c3);
    CHECK(ss_fast_filter_create_cached(&d, dir, &c1, &r, warning, sizeof warning, &err) == SS_OK);
    CHECK_MSG(r == SS_FAST_CACHE_HIT, "the rebuilt cache is not read: result %d", (int)r);
    ss_fast_filter_destroy(c1);
    CHECK(ss_fast_filter_create_cached(&d, NULL, &c1, &r, NULL, 0, &err) == SS_OK && r == SS_FAST_CACHE_OFF);
    ss_fast_filter_destroy(c1);

    /* A Charlie context (a table for every level, level 0 included): its own name, read back
     * the same, and refused for GGX's description. */
    ss_fast_filter_desc dc = d;
    dc.lobe = SS_LOBE_CHARLIE;
    char cname[256];
    CHECK(ss_fast_filter_cache_name(&dc, cname, sizeof cname) > 0 && strcmp(cname, name) != 0 &&
          strncmp(cname, "charlie-", 8) == 0);
    ss_fast_filter *cb = NULL, *cr = NULL;
    CHECK(ss_fast_filter_create(&dc, &cb, &err) == SS_OK);
    if (cb) {
        CHECK(ss_fast_filter_save(cb, path, &err) == SS_OK);
        CHECK_MSG(ss_fast_filter_load(&dc, path, &cr, &err) == SS_OK, "%s", err.message);
        if (cr) {
            CHECK(ss_fast_filter_weights(cr) == ss_fast_filter_weights(cb));
            CHECK_MSG(filter_equal(cb, cr, &src, 16), "the cached Charlie context filters differently");
        }
        load_code(&d, path, "other parameters");
    }
    ss_fast_filter_destroy(cr);
    ss_fast_filter_destroy(cb);

    ss_cubemap_free(&src);
    ss_fast_filter_destroy(built);
    return test_finish("test_fast_cache");
}
