/* The fast filter's tables on disk (fastfilter.h): a context's pyramid geometry, face
 * rotations and weight tables depend only on its description, so a command line that filters
 * one probe can read them instead of building them (a 128 context: ~150 ms to build, a few ms
 * to read).
 *
 * File: a fixed header, then the arrays in a fixed order, each but the scalars starting on a
 * 64-byte boundary (zero padding), native byte order (a file from a machine of the other order
 * is stale, not misread). It is mapped, and the context uses the arrays in place:
 *   header   "splitsum-fast\0\0\0", u32 0x01020304, u32 SS_FAST_CACHE_REVISION,
 *            char[24] the build's key (SS_FAST_CACHE_KEY: a hash of the sources that build the
 *            tables), i32 source_size size levels mapping plevels lobe weight (pad), f64 tolerance scale,
 *            u64 payload bytes, u64 payload checksum
 *   payload  pyramid: om per level, geo, lev0; perm; per level: u32 has_table, then
 *            f32 k1, u64 n, start (w^2 + 1), split (w^2), idx (n), s (n), inv_den (w^2)
 * Nothing in the file is trusted: the header must match the description and the build, the
 * checksum the payload, and every offset and index must be in range before the context is
 * used (the gathers index memory with them). */
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fast_cache_key.h"
#include "fast_context.h"
#include "io/formats.h"
#include "splitsum/io.h"

/* Bumped with any change of the file's layout. */
#define SS_FAST_CACHE_REVISION 2u /* 2: lobe and weight; a table for level 0 (Charlie, Lambert) */
#define MAGIC "splitsum-fast\0\0"

typedef struct header {
    char magic[16];
    uint32_t order, revision;
    char key[24];
    int32_t source_size, size, levels, mapping, plevels, lobe, weight, pad;
    double tolerance;
    uint64_t payload, checksum;
} header;

/* The checksum of everything after the header, padding included: Fletcher's two running sums
 * (Fletcher 1982) over 32-bit words in 8 lanes (word i to lane i mod 8) with 64-bit sums, mixed
 * at the end. Adds only, so it vectorises and runs at memory speed; it finds a damaged or
 * truncated file, not a forged one (the range checks guard the memory). Streaming: any split of
 * the bytes into calls gives the same sum. */
#define LANES 8
#define BLOCK (4 * LANES)
typedef struct digest {
    uint64_t a[LANES], b[LANES];
    unsigned char tail[BLOCK]; /* a block not yet complete */
    uint64_t bytes;
} digest;

static void digest_init(digest *h) { memset(h, 0, sizeof *h); }

/* nblocks whole blocks into the lane sums (locals, so that the compiler keeps them in vector
 * registers: the 16-200 MB a cache holds are summed on every read). */
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
/* The same sums on AVX2: lanes 0-3 and 4-7 of a block widened to 64 bits, two registers each. */
__attribute__((target("avx2"))) static void digest_blocks_avx2(uint64_t *ha, uint64_t *hb, const unsigned char *p,
                                                               size_t nblocks)
{
    __m256i a0 = _mm256_loadu_si256((const __m256i *)ha), a1 = _mm256_loadu_si256((const __m256i *)(ha + 4));
    __m256i b0 = _mm256_loadu_si256((const __m256i *)hb), b1 = _mm256_loadu_si256((const __m256i *)(hb + 4));
    for (size_t i = 0; i < nblocks; i++, p += BLOCK) {
        __m256i w = _mm256_loadu_si256((const __m256i *)p);
        a0 = _mm256_add_epi64(a0, _mm256_cvtepu32_epi64(_mm256_castsi256_si128(w)));
        a1 = _mm256_add_epi64(a1, _mm256_cvtepu32_epi64(_mm256_extracti128_si256(w, 1)));
        b0 = _mm256_add_epi64(b0, a0);
        b1 = _mm256_add_epi64(b1, a1);
    }
    _mm256_storeu_si256((__m256i *)ha, a0), _mm256_storeu_si256((__m256i *)(ha + 4), a1);
    _mm256_storeu_si256((__m256i *)hb, b0), _mm256_storeu_si256((__m256i *)(hb + 4), b1);
}
#define HAVE_DIGEST_AVX2 1
#endif

static void digest_blocks(uint64_t *ha, uint64_t *hb, const unsigned char *p, size_t nblocks)
{
#ifdef HAVE_DIGEST_AVX2
    if (nblocks >= 64 && __builtin_cpu_supports("avx2")) {
        digest_blocks_avx2(ha, hb, p, nblocks);
        return;
    }
#endif
    uint64_t a[LANES], b[LANES];
    for (int k = 0; k < LANES; k++)
        a[k] = ha[k], b[k] = hb[k];
    for (size_t i = 0; i < nblocks; i++, p += BLOCK)
        for (int k = 0; k < LANES; k++) {
            uint32_t w;
            memcpy(&w, p + 4 * k, sizeof w);
            a[k] += w, b[k] += a[k];
        }
    for (int k = 0; k < LANES; k++)
        ha[k] = a[k], hb[k] = b[k];
}

static void digest_add(digest *h, const void *data, size_t n)
{
    const unsigned char *p = data;
    size_t have = (size_t)(h->bytes % BLOCK);
    h->bytes += n;
    if (have) {
        size_t take = n < BLOCK - have ? n : BLOCK - have;
        memcpy(h->tail + have, p, take);
        p += take, n -= take;
        if (have + take < BLOCK)
            return;
        digest_blocks(h->a, h->b, h->tail, 1);
    }
    digest_blocks(h->a, h->b, p, n / BLOCK);
    memcpy(h->tail, p + n / BLOCK * BLOCK, n % BLOCK);
}

static uint64_t digest_final(const digest *h)
{
    digest t = *h;
    size_t have = (size_t)(t.bytes % BLOCK);
    if (have) {
        memset(t.tail + have, 0, BLOCK - have);
        digest_blocks(t.a, t.b, t.tail, 1);
    }
    uint64_t v = t.bytes;
    for (int k = 0; k < LANES; k++) {
        v = (v ^ t.a[k]) * 0x9E3779B97F4A7C15ull;
        v = (v ^ t.b[k]) * 0xC2B2AE3D27D4EB4Full;
        v ^= v >> 29;
    }
    return v;
}

/* Moves one array of the payload: writes *pp, or reads it (copy: into *pp; else *pp is pointed
 * into the mapped file, the array the context had allocated freed). 0 on failure. */
typedef int (*transfer_fn)(void *ctx, void **pp, size_t bytes, int copy);

#define ALIGN 64 /* every array starts on a cache line (the gathers' records, fast_pyramid.c) */

/* The payload in its one order, for writing and for reading: has, k1 and n per level, then that
 * level's arrays. Returns 0 when a transfer fails, -1 on a level's flag or count out of range. */
static int walk(ss_fast_filter *f, transfer_fn io, void *ctx, uint32_t *has, float *k1, uint64_t *n)
{
    for (int l = 0; l < f->plevels; l++) {
        size_t w = (size_t)ss_level_size(f->pyr.w0, l);
        if (!io(ctx, (void **)&f->pyr.om[l], w * w * sizeof(float), 0))
            return 0;
    }
    if (!io(ctx, (void **)&f->pyr.geo, f->pyr.ngeo * sizeof(float), 0) ||
        !io(ctx, (void **)&f->pyr.lev0, f->pyr.nlev0 * sizeof(float), 0) ||
        !io(ctx, (void **)&f->perm, f->pyr.off[f->plevels] * 8 * sizeof(uint32_t), 0))
        return 0;
    for (int l = 0; l < f->levels; l++) {
        ss_fast_level *lv = &f->lv[l];
        size_t tex = (size_t)lv->w * lv->w;
        void *ph = &has[l], *pk = &k1[l], *pn = &n[l];
        if (!io(ctx, &ph, sizeof has[l], 1))
            return 0;
        if (has[l] != (lv->alpha > 0))
            return -1;
        if (!has[l])
            continue;
        if (!io(ctx, &pk, sizeof k1[l], 1) || !io(ctx, &pn, sizeof n[l], 1))
            return 0;
        if (n[l] > UINT32_MAX)
            return -1;
        if (!io(ctx, (void **)&lv->start, (tex + 1) * sizeof(uint32_t), 0) ||
            !io(ctx, (void **)&lv->split, tex * sizeof(uint32_t), 0) ||
            !io(ctx, (void **)&lv->idx, (size_t)n[l] * sizeof(uint32_t), 0) ||
            !io(ctx, (void **)&lv->s, (size_t)n[l] * sizeof(float), 0) ||
            !io(ctx, (void **)&lv->inv_den, tex * sizeof(float), 0))
            return 0;
    }
    return 1;
}

typedef struct stream {
    FILE *fp; /* writing (NULL: the checksum pass) */
    const unsigned char *map;
    size_t pos, end; /* offset in the file; reading: the map's size */
    digest dg;
} stream;

static int put(void *ctx, void **pp, size_t bytes, int copy)
{
    static const unsigned char zero[ALIGN];
    stream *s = ctx;
    size_t pad = copy ? 0 : (ALIGN - s->pos % ALIGN) % ALIGN;
    digest_add(&s->dg, zero, pad);
    digest_add(&s->dg, *pp, bytes);
    s->pos += pad + bytes;
    return !s->fp || (fwrite(zero, 1, pad, s->fp) == pad && fwrite(*pp, 1, bytes, s->fp) == bytes);
}

static int get(void *ctx, void **pp, size_t bytes, int copy)
{
    stream *s = ctx;
    size_t at = s->pos + (copy ? 0 : (ALIGN - s->pos % ALIGN) % ALIGN);
    if (at > s->end || bytes > s->end - at)
        return 0;
    for (size_t i = s->pos; i < at; i++)
        if (s->map[i])
            return 0; /* padding is zeros: any other byte is damage */
    if (copy) {
        memcpy(*pp, s->map + at, bytes);
    } else {
        free(*pp);
        *pp = (void *)(s->map + at);
    }
    s->pos = at + bytes;
    return 1;
}

static void fill_header(header *h, const ss_fast_filter_desc *d, int levels, int plevels)
{
    memset(h, 0, sizeof *h);
    memcpy(h->magic, MAGIC, sizeof h->magic);
    h->order = 0x01020304u;
    h->revision = SS_FAST_CACHE_REVISION;
    snprintf(h->key, sizeof h->key, "%s", SS_FAST_CACHE_KEY);
    h->source_size = d->source_size, h->size = d->size, h->levels = levels, h->mapping = (int32_t)d->mapping;
    h->plevels = plevels;
    h->lobe = (int32_t)d->lobe, h->weight = (int32_t)d->weight;
    h->tolerance = d->tolerance > 0 ? d->tolerance : SS_FAST_FILTER_TOLERANCE;
}

int ss_fast_filter_cache_name(const ss_fast_filter_desc *d, char *buf, size_t n)
{
    int levels = d->levels ? d->levels : ss_full_chain_levels(d->size);
    double tol = d->tolerance > 0 ? d->tolerance : SS_FAST_FILTER_TOLERANCE;
    int len = snprintf(buf, n, "%s%s-%d-from-%d-%dl-%s-t%g-%s.sstables", ss_lobe_name(d->lobe),
                       d->weight == SS_WEIGHT_HDRP ? "_hdrp" : "", d->size, d->source_size, levels,
                       ss_mapping_name(d->mapping), tol, SS_FAST_CACHE_KEY);
    return len >= 0 && (size_t)len < n ? len : -1;
}

ss_status ss_fast_filter_save(const ss_fast_filter *cf, const char *path, ss_error *err)
{
    ss_fast_filter *f = (ss_fast_filter *)cf; /* walk's writer only reads it */
    uint32_t has[SS_MAX_LEVELS] = {0};
    float k1[SS_MAX_LEVELS] = {0};
    uint64_t n[SS_MAX_LEVELS] = {0};
    for (int l = 0; l < f->levels; l++)
        if (f->lv[l].start) {
            has[l] = 1, k1[l] = f->lv[l].k1;
            n[l] = f->lv[l].start[(size_t)f->lv[l].w * f->lv[l].w];
        }
    /* Two passes: the checksum goes in the header, before the payload. */
    stream s = {0};
    s.pos = sizeof(header);
    digest_init(&s.dg);
    walk(f, put, &s, has, k1, n);
    header h;
    fill_header(&h, &f->d, f->levels, f->plevels);
    h.payload = s.dg.bytes;
    h.checksum = digest_final(&s.dg);
    ss_atomic_file af;
    ss_status st = ss_atomic_open(&af, path, err);
    if (st != SS_OK)
        return st;
    s.fp = af.fp;
    s.pos = sizeof(header);
    digest_init(&s.dg);
    if (fwrite(&h, sizeof h, 1, af.fp) != 1 || walk(f, put, &s, has, k1, n) != 1) {
        ss_atomic_abort(&af);
        return ss_error_set(err, SS_ERR_IO, "%s: cannot write the table cache", path);
    }
    return ss_atomic_commit(&af, err);
}

/* Nonzero when one of v[0..n) is not a multiple of 4 below lim (a word offset of a node record
 * of 4 words): branch-free, so the compiler vectorises the scan of the whole table. */
static uint32_t any_bad(const uint32_t *v, size_t n, uint64_t lim)
{
    uint32_t l = lim > UINT32_MAX ? UINT32_MAX : (uint32_t)lim, bad = 0;
    for (size_t i = 0; i < n; i++)
        bad |= (v[i] & 3u) | (uint32_t)(v[i] >= l);
    return bad;
}

/* Every offset and index the gathers follow, in range. */
static int tables_valid(const ss_fast_filter *f, const uint64_t *n)
{
    size_t nodes = f->pyr.off[f->plevels], n0 = f->pyr.off[1], nu = f->pyr.nu;
    /* 8 words per node: the six faces' offsets, then two zeros */
    if (any_bad(f->perm, 8 * n0, 4 * (uint64_t)n0) || any_bad(f->perm + 8 * n0, 8 * (nodes - n0), 4 * (uint64_t)nu))
        return 0;
    for (int l = 0; l < f->levels; l++) {
        const ss_fast_level *lv = &f->lv[l];
        if (!lv->start)
            continue;
        size_t tex = (size_t)lv->w * lv->w;
        if (lv->start[0] != 0 || lv->start[tex] != n[l])
            return 0;
        uint32_t bad = 0;
        for (size_t t = 0; t < tex; t++) {
            uint32_t a = lv->start[t], b = lv->split[t], e = lv->start[t + 1];
            if (a > b || b > e || (e - b) % SS_FAST_BLOCK)
                return 0;
            bad |= any_bad(lv->idx + a, b - a, 4 * (uint64_t)n0) | any_bad(lv->idx + b, e - b, 4 * (uint64_t)nu);
        }
        if (bad)
            return 0;
    }
    return 1;
}

ss_status ss_fast_filter_load(const ss_fast_filter_desc *d, const char *path, ss_fast_filter **out, ss_error *err)
{
    *out = NULL;
    int fd = open(path, O_RDONLY);
    if (fd < 0)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot open the table cache: %s", path, strerror(errno));
    struct stat sb;
    if (fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode) || (uint64_t)sb.st_size < sizeof(header)) {
        close(fd);
        return ss_error_set(err, SS_ERR_FORMAT, "%s: not a splitsum table cache", path);
    }
    /* Mapped, not read: the arrays are used in place from the page cache. Measured on the
     * 2-core VM, 16 MB: mapped with MAP_POPULATE 3-4 ms; read() or a copy into private memory
     * 25-70 ms. The price: a file changed in place under a live mapping would change checked
     * tables. Caches are only ever replaced whole (a temporary, then a rename: a new file, the
     * mapping keeps the old one), never written in place. */
    size_t bytes = (size_t)sb.st_size;
    unsigned char *map = mmap(NULL, bytes, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    close(fd);
    if (map == MAP_FAILED)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot map the table cache: %s", path, strerror(errno));
    digest dg;
    digest_init(&dg);
    digest_add(&dg, map + sizeof(header), bytes - sizeof(header));
    header h, want;
    memcpy(&h, map, sizeof h);
    ss_status st = SS_OK;
    fill_header(&want, d, d->levels ? d->levels : ss_full_chain_levels(d->size), h.plevels);
    if (memcmp(h.magic, MAGIC, sizeof h.magic) != 0)
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: not a splitsum table cache", path);
    else if (h.order != want.order || h.revision != want.revision || memcmp(h.key, want.key, sizeof h.key) != 0)
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: stale table cache (written by another build of splitsum)", path);
    else if (h.source_size != want.source_size || h.size != want.size || h.levels != want.levels ||
             h.mapping != want.mapping || h.tolerance != want.tolerance || h.lobe != want.lobe ||
             h.weight != want.weight)
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: the table cache is for other parameters", path);
    ss_fast_filter *f = NULL;
    if (st == SS_OK && (st = ss_fast_context_begin(d, h.plevels, &f, err)) != SS_OK)
        st = st == SS_ERR_INVALID_ARG ? ss_error_set(err, SS_ERR_FORMAT, "%s: corrupt table cache", path) : st;
    if (st != SS_OK) {
        munmap(map, bytes);
        return st;
    }
    f->map = map;
    f->map_bytes = bytes;
    uint32_t has[SS_MAX_LEVELS] = {0};
    float k1[SS_MAX_LEVELS] = {0};
    uint64_t n[SS_MAX_LEVELS] = {0};
    stream s = {NULL, map, sizeof h, bytes, {{0}, {0}, {0}, 0}};
    int r = walk(f, get, &s, has, k1, n);
    if (dg.bytes < h.payload)
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: truncated table cache", path);
    else if (dg.bytes != h.payload || digest_final(&dg) != h.checksum)
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: damaged table cache (checksum)", path);
    else if (r == 0)
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: truncated table cache", path);
    else if (r < 0 || s.pos != bytes)
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: corrupt table cache", path);
    else if (!tables_valid(f, n))
        st = ss_error_set(err, SS_ERR_FORMAT, "%s: corrupt table cache (an index out of range)", path);
    if (st != SS_OK) {
        ss_fast_filter_destroy(f);
        return st;
    }
    for (int l = 0; l < f->levels; l++)
        f->lv[l].k1 = k1[l];
    ss_fast_context_finish(f);
    *out = f;
    return SS_OK;
}

/* The folder's tables, at most this many bytes: past it the least recently used files (by
 * modification time, which a read does not change, so: the oldest written) are removed. A 256
 * context from a 512 source is 134 MB, a 1024 one 1.2 GB. */
#define CACHE_MAX_BYTES ((long long)2 << 30)

typedef struct cached_file {
    char name[256];
    long long bytes;
    long long mtime;
} cached_file;

static int older(const void *a, const void *b)
{
    const cached_file *x = a, *y = b;
    return x->mtime < y->mtime ? -1 : x->mtime > y->mtime ? 1 : strcmp(x->name, y->name);
}

/* After `name` was written to dir: removes the same parameters' files of other builds
 * ("NAME-KEY.sstables" with another KEY), which no build will read again, then the oldest files
 * while the folder holds more than CACHE_MAX_BYTES (never `name` itself). */
static void prune(const char *dir, const char *name)
{
    const char *dash = strrchr(name, '-');
    size_t stem = dash ? (size_t)(dash - name) + 1 : 0;
    DIR *dp = opendir(dir);
    if (!dp)
        return;
    cached_file *files = NULL;
    size_t n = 0, cap = 0;
    long long total = 0;
    char path[4096];
    for (struct dirent *e; (e = readdir(dp)) != NULL;) {
        size_t len = strlen(e->d_name);
        if (len < 9 || len >= sizeof files->name || strcmp(e->d_name + len - 9, ".sstables") != 0 ||
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >= (int)sizeof path)
            continue;
        if (stem && strncmp(e->d_name, name, stem) == 0 && strcmp(e->d_name, name) != 0 &&
            !strchr(e->d_name + stem, '-')) {
            unlink(path);
            continue;
        }
        struct stat sb;
        if (stat(path, &sb) != 0 || !S_ISREG(sb.st_mode))
            continue;
        if (n == cap) {
            cached_file *nf = realloc(files, (cap = cap ? 2 * cap : 16) * sizeof *files);
            if (!nf)
                break;
            files = nf;
        }
        snprintf(files[n].name, sizeof files[n].name, "%s", e->d_name);
        files[n].bytes = (long long)sb.st_size;
        files[n].mtime = (long long)sb.st_mtime;
        total += files[n++].bytes;
    }
    closedir(dp);
    if (total > CACHE_MAX_BYTES && files) {
        qsort(files, n, sizeof *files, older);
        for (size_t i = 0; i < n && total > CACHE_MAX_BYTES; i++)
            if (strcmp(files[i].name, name) != 0 &&
                snprintf(path, sizeof path, "%s/%s", dir, files[i].name) < (int)sizeof path && unlink(path) == 0)
                total -= files[i].bytes;
    }
    free(files);
}

ss_status ss_fast_filter_create_cached(const ss_fast_filter_desc *d, const char *dir, ss_fast_filter **out,
                                       ss_fast_cache_result *result, char *warning, size_t wn, ss_error *err)
{
    *result = SS_FAST_CACHE_OFF;
    if (warning && wn)
        warning[0] = '\0';
    if (!dir || !*dir)
        return ss_fast_filter_create(d, out, err);
    char name[256], path[4096];
    if (ss_fast_filter_cache_name(d, name, sizeof name) < 0 ||
        snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path)
        return ss_fast_filter_create(d, out, err);
    ss_error le;
    ss_error_clear(&le);
    if (ss_fast_filter_load(d, path, out, &le) == SS_OK) {
        *result = SS_FAST_CACHE_HIT;
        return SS_OK;
    }
    int absent = le.code == SS_ERR_IO;
    ss_status st = ss_fast_filter_create(d, out, err);
    if (st != SS_OK)
        return st;
    *result = absent ? SS_FAST_CACHE_BUILT : SS_FAST_CACHE_REBUILT;
    if (!absent && warning)
        snprintf(warning, wn, "%s: rebuilt", le.message);
    ss_error se;
    if (ss_make_dirs(dir) != 0) {
        if (warning)
            snprintf(warning, wn, "%s: cannot create the table cache folder: %s", dir, strerror(errno));
    } else if (ss_fast_filter_save(*out, path, &se) != SS_OK) {
        if (warning)
            snprintf(warning, wn, "%s", se.message);
    } else {
        prune(dir, name);
    }
    return SS_OK;
}
