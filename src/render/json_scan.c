/* Just enough JSON reading for the metadata splitsum itself writes (manifest.json, sh.json, the
 * splitsum.levels key): find a key, read a string, read the numbers of an array. Not a general
 * parser: bake folders are splitsum's own output, and anything unexpected is an error. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/render_internal.h"

const char *rd_json_find(const char *from, const char *end, const char *key)
{
    size_t k = strlen(key);
    for (const char *p = from; p && p + k + 2 <= end; p++) {
        p = memchr(p, '"', (size_t)(end - p));
        if (!p || p + k + 2 > end)
            return NULL;
        if (memcmp(p + 1, key, k) == 0 && p[k + 1] == '"') {
            const char *q = p + k + 2;
            while (q < end && (*q == ' ' || *q == '\t' || *q == '\n' || *q == '\r'))
                q++;
            if (q < end && *q == ':') {
                q++;
                while (q < end && (*q == ' ' || *q == '\t' || *q == '\n' || *q == '\r'))
                    q++;
                return q;
            }
        }
    }
    return NULL;
}

const char *rd_json_string(const char *p, char *out, size_t n)
{
    if (!p || *p != '"' || n == 0)
        return NULL;
    size_t o = 0;
    for (p++; *p && *p != '"'; p++) {
        char c = *p;
        if (c == '\\') {
            p++;
            switch (*p) {
            case '"': c = '"'; break;
            case '\\': c = '\\'; break;
            case '/': c = '/'; break;
            case 'n': c = '\n'; break;
            case 't': c = '\t'; break;
            case 'u': {
                char hex[5] = {0};
                for (int i = 0; i < 4; i++) {
                    if (!p[1 + i])
                        return NULL;
                    hex[i] = p[1 + i];
                }
                char *e;
                long v = strtol(hex, &e, 16);
                if (*e || v <= 0 || v >= 128)
                    return NULL;
                c = (char)v;
                p += 4;
                break;
            }
            default: return NULL;
            }
        }
        if (o + 1 >= n)
            return NULL;
        out[o++] = c;
    }
    if (*p != '"')
        return NULL;
    out[o] = '\0';
    return p + 1;
}

int rd_json_numbers(const char *p, double *out, int max)
{
    if (!p || *p != '[')
        return -1;
    int depth = 0, count = 0;
    while (*p) {
        if (*p == '[') {
            depth++;
            p++;
        } else if (*p == ']') {
            depth--;
            p++;
            if (depth == 0)
                return count;
        } else if (*p == ',' || *p == ' ' || *p == '\n' || *p == '\r' || *p == '\t') {
            p++;
        } else {
            char *e;
            errno = 0;
            double v = strtod(p, &e);
            if (e == p || errno == ERANGE || count >= max)
                return -1;
            out[count++] = v;
            p = e;
        }
    }
    return -1;
}

ss_status rd_read_text(const char *path, size_t max, char **out, ss_error *err)
{
    *out = NULL;
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ss_error_set(err, SS_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    char *buf = malloc(max + 1);
    if (!buf) {
        fclose(fp);
        return ss_error_set(err, SS_ERR_NOMEM, "%s: out of memory", path);
    }
    size_t n = fread(buf, 1, max + 1, fp);
    int bad = ferror(fp);
    fclose(fp);
    if (bad || n > max) {
        free(buf);
        return ss_error_set(err, bad ? SS_ERR_IO : SS_ERR_LIMIT, bad ? "%s: read failed" : "%s: larger than expected",
                            path);
    }
    buf[n] = '\0';
    *out = buf;
    return SS_OK;
}
