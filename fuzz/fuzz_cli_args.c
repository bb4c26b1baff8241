/* libFuzzer target: the CLI's argument parsing, in-process. The input is a NUL-separated
 * argument vector; the first byte picks the command (so every command's parser is reached).
 *
 * Crash-only and sandboxed: the process works inside a private directory ($FUZZ_CLI_SANDBOX/<pid>
 * or /tmp/ss-fuzz-cli-<pid>) holding two seed inputs, sky.ktx2 and eq.hdr, copied from the
 * folder FUZZ_CLI_SEEDS names. Every argument is rewritten so no path can leave it: '/' becomes
 * '_' everywhere and a bare "." or ".." becomes a plain name, so all reads and writes are
 * relative names in the sandbox. Numbers are clamped to 16 in magnitude so no run asks for a
 * huge face size or sample count (timeouts are not what this target looks for). */
#include <ctype.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int ss_cli_main(int argc, char **argv);
int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MAX_ARGS 24
#define MAX_ARG_LEN 256

static const char *const commands[] = {"convert", "info", "preview", "prefilter", "reference", "compare",
                                       "lut", "sh", "bake", "render", "--version", "help", "nosuch"};

static int copy_file(const char *from, const char *to)
{
    FILE *in = fopen(from, "rb");
    if (!in)
        return 0;
    FILE *out = fopen(to, "wb");
    if (!out) {
        fclose(in);
        return 0;
    }
    char buf[65536];
    size_t n;
    int ok = 1;
    while ((n = fread(buf, 1, sizeof buf, in)) > 0)
        ok &= fwrite(buf, 1, n, out) == n;
    fclose(in);
    return (fclose(out) == 0) && ok;
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    /* FUZZ_CLI_SANDBOX (scripts/fuzz.sh sets it inside the build folder) or /tmp. */
    char dir[512];
    const char *base = getenv("FUZZ_CLI_SANDBOX");
    if (base && base[0]) {
        mkdir(base, 0700);
        snprintf(dir, sizeof dir, "%s/%ld", base, (long)getpid());
    } else {
        snprintf(dir, sizeof dir, "/tmp/ss-fuzz-cli-%ld", (long)getpid());
    }
    if (mkdir(dir, 0700) != 0 && access(dir, W_OK) != 0)
        abort();
    const char *seeds = getenv("FUZZ_CLI_SEEDS");
    if (seeds) {
        char from[1024], to[512];
        const char *names[] = {"sky.ktx2", "eq.hdr"};
        for (int i = 0; i < 2; i++) {
            snprintf(from, sizeof from, "%s/%s", seeds, names[i]);
            snprintf(to, sizeof to, "%s/%s", dir, names[i]);
            copy_file(from, to);
        }
    }
    if (chdir(dir) != 0)
        abort();
    return 0;
}

/* A number (integer or float text) above 16 in magnitude becomes "16" (sign kept). */
static void clamp_number(char *s, size_t cap)
{
    char *end = NULL;
    if (!*s || !(isdigit((unsigned char)s[0]) || s[0] == '-' || s[0] == '+' || s[0] == '.'))
        return;
    double v = strtod(s, &end);
    if (end == s || *end != '\0')
        return;
    if (v > 16.0 || v < -16.0 || v != v)
        snprintf(s, cap, "%s", v < 0 ? "-16" : "16");
}

/* Keeps a value inside the sandbox: no '/', and never the parent or current directory. */
static void confine(char *s, size_t cap)
{
    for (char *p = s; *p; p++)
        if (*p == '/')
            *p = '_';
    if (strcmp(s, "..") == 0 || strcmp(s, ".") == 0 || s[0] == '\0')
        snprintf(s, cap, "%s", "x");
    clamp_number(s, cap);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1 || size > 4096)
        return 0;
    static char storage[MAX_ARGS][MAX_ARG_LEN];
    char *argv[MAX_ARGS + 8];
    int argc = 0;
    argv[argc++] = "splitsum";
    const char *cmd = commands[data[0] % (sizeof commands / sizeof commands[0])];
    argv[argc++] = (char *)cmd;
    /* The defaults of lut (128 x 128), bake (256 faces, a 128 table) and render take seconds
     * under ASan; smaller sizes come first so one input costs milliseconds (a later --size from
     * the input still wins, clamped to 16). */
    if (strcmp(cmd, "lut") == 0) {
        argv[argc++] = "--size";
        argv[argc++] = "8";
    } else if (strcmp(cmd, "bake") == 0) {
        argv[argc++] = "--size";
        argv[argc++] = "4";
        argv[argc++] = "--lut-size";
        argv[argc++] = "8";
    } else if (strcmp(cmd, "render") == 0) {
        /* its defaults (288-pixel panels, a Monte Carlo truth per pixel) took over 20 s, the
         * fuzzer's timeout, on a seed map under ASan */
        argv[argc++] = "--size";
        argv[argc++] = "16";
        argv[argc++] = "--samples";
        argv[argc++] = "4";
        argv[argc++] = "--lut-size";
        argv[argc++] = "8";
    }
    size_t pos = 1;
    int slot = 0;
    while (pos < size && slot < MAX_ARGS - 2) {
        size_t len = 0;
        while (pos + len < size && data[pos + len] != 0)
            len++;
        char *a = storage[slot++];
        size_t keep = len < MAX_ARG_LEN - 1 ? len : MAX_ARG_LEN - 1;
        memcpy(a, data + pos, keep);
        a[keep] = '\0';
        pos += len + 1;
        /* No '/' anywhere, options included: a value may start with '-' ("-o -x/../.."). */
        for (char *c = a; *c; c++)
            if (*c == '/')
                *c = '_';
        /* "--opt=value": confine the value part; an option name itself is harmless. */
        char *eq = a[0] == '-' ? strchr(a, '=') : NULL;
        if (eq)
            confine(eq + 1, MAX_ARG_LEN - (size_t)(eq + 1 - a));
        else if (a[0] != '-' || isdigit((unsigned char)a[1]) || a[1] == '.')
            confine(a, MAX_ARG_LEN);
        argv[argc++] = a;
    }
    argv[argc] = NULL;
    ss_cli_main(argc, argv);
    return 0;
}
