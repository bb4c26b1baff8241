#include "args.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void cli_error(const char *fmt, ...)
{
    va_list ap;
    fputs("splitsum: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

int cli_fail(const ss_error *err)
{
    cli_error("%s", err->message[0] ? err->message : ss_status_name(err->code));
    return err->code == SS_ERR_INVALID_ARG ? CLI_USAGE : CLI_FAIL;
}

int cli_opt(int argc, char **argv, int *i, const char *name, const char **value)
{
    const char *a = argv[*i];
    size_t n = strlen(name);
    if (strncmp(a, name, n) != 0)
        return 0;
    if (a[n] == '=') {
        *value = a + n + 1;
        return 1;
    }
    if (a[n] != '\0')
        return 0;
    if (*i + 1 >= argc) {
        cli_error("option %s needs a value", name);
        return -1;
    }
    *i += 1;
    *value = argv[*i];
    return 1;
}

int cli_flag(char **argv, int i, const char *name)
{
    return strcmp(argv[i], name) == 0;
}

int cli_int(const char *opt, const char *text, long lo, long hi, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (errno || end == text || *end || v < lo || v > hi) {
        cli_error("%s: '%s' is not an integer in [%ld, %ld]", opt, text, lo, hi);
        return 0;
    }
    *out = (int)v;
    return 1;
}

int cli_texel(const char *opt, const char *text, int *endpoints)
{
    if (strcmp(text, "centres") != 0 && strcmp(text, "endpoints") != 0) {
        cli_error("%s: expected centres or endpoints", opt);
        return 0;
    }
    *endpoints = strcmp(text, "endpoints") == 0;
    return 1;
}

int cli_float(const char *opt, const char *text, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (errno || end == text || *end || !isfinite(v) || v < lo || v > hi) {
        cli_error("%s: '%s' is not a number in [%g, %g]", opt, text, lo, hi);
        return 0;
    }
    *out = v;
    return 1;
}

int cli_positional(const char *cmd, const char *arg, const char **in, void (*usage)(FILE *out))
{
    if (arg[0] == '-' && arg[1] != '\0') {
        cli_error("%s: unknown option '%s'", cmd, arg);
        usage(stderr);
        return 0;
    }
    if (*in) {
        cli_error("%s: more than one input ('%s' and '%s')", cmd, *in, arg);
        return 0;
    }
    *in = arg;
    return 1;
}

int cli_is_help(const char *arg)
{
    return strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0;
}

/* The CLI's own process-wide setting (the library has none): the limits given on the command line. */
static ss_limits cli_limits;

static int parse_bytes(const char *text, size_t *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    double scale = 1;
    if (*end == 'K' || *end == 'k')
        scale = 1024.0, end++;
    else if (*end == 'M' || *end == 'm')
        scale = 1024.0 * 1024.0, end++;
    else if (*end == 'G' || *end == 'g')
        scale = 1024.0 * 1024.0 * 1024.0, end++;
    if (errno || end == text || *end || !(v >= 1) || v * scale > 1e18)
        return 0;
    *out = (size_t)(v * scale);
    return 1;
}

int cli_take_limit_options(int *argc, char **argv)
{
    int n = *argc, w = 0;
    for (int i = 0; i < n; i++) {
        const char *v = NULL;
        int r;
        if ((r = cli_opt(n, argv, &i, "--max-face-size", &v)) != 0) {
            int face;
            if (r < 0 || !cli_int("--max-face-size", v, 1, 32768, &face))
                return 0;
            cli_limits.max_face_size = face;
        } else if ((r = cli_opt(n, argv, &i, "--memory-budget", &v)) != 0) {
            if (r < 0)
                return 0;
            if (!parse_bytes(v, &cli_limits.max_bytes)) {
                cli_error("--memory-budget: '%s' is not a size such as 512M or 4G", v);
                return 0;
            }
        } else {
            argv[w++] = argv[i];
        }
    }
    argv[w] = NULL;
    *argc = w;
    return 1;
}

void cli_apply_limits(ss_limits *lim)
{
    if (cli_limits.max_face_size > 0)
        lim->max_face_size = cli_limits.max_face_size;
    if (cli_limits.max_bytes > 0)
        lim->max_bytes = cli_limits.max_bytes;
}

const char *cli_cache_dir(char *buf, size_t n)
{
    const char *own = getenv("SPLITSUM_CACHE_DIR"), *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    int len = -1;
    if (own && *own)
        len = snprintf(buf, n, "%s", own);
    else if (xdg && xdg[0] == '/') /* a relative XDG path is invalid and ignored (the spec) */
        len = snprintf(buf, n, "%s/splitsum", xdg);
    else if (home && *home)
        len = snprintf(buf, n, "%s/.cache/splitsum", home);
    return len > 0 && (size_t)len < n ? buf : NULL;
}

void cli_warning(void *user, const char *message)
{
    (void)user;
    fprintf(stderr, "splitsum: warning: %s\n", message);
}

int cli_output_for(const char *dir, const char *in, const char *ext, char *buf, size_t n)
{
    const char *base = strrchr(in, '/');
    base = base ? base + 1 : in;
    if (strncmp(in, "builtin:", 8) == 0)
        base = in + 8;
    const char *dot = strrchr(base, '.');
    int len = dot && dot != base ? (int)(dot - base) : (int)strlen(base);
    size_t dl = strlen(dir);
    int w = snprintf(buf, n, "%s%s%.*s%s%s", dir, dl && dir[dl - 1] == '/' ? "" : "/", len, base, ext ? "." : "",
                     ext ? ext : "");
    return w > 0 && (size_t)w < n;
}
