/* Hostile inputs: a generator of malformed files (truncations, wrong magic, lying headers,
 * zero / huge / overflowing dimensions, RLE runs past the end, bad level and face counts,
 * unsupported formats) and every command run on each of them. Each run must exit with 1 or 2
 * (not a signal), print a message naming the file on stderr, and leave no output file. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "splitsum/io.h"
#include "testutil.h"

static char dir[1024];
static int ncases;

static int write_bytes(const char *path, const void *data, size_t n)
{
    FILE *fp = fopen(path, "wb");
    if (!fp)
        return 0;
    int ok = fwrite(data, 1, n, fp) == n;
    return fclose(fp) == 0 && ok;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static int is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* Atomic writers leave "<name>.tmp-XXXXXX" only when they fail to clean up. */
static int count_temporaries(const char *path)
{
    DIR *d = opendir(path);
    if (!d)
        return 0;
    int n = 0;
    struct dirent *de;
    while ((de = readdir(d)) != NULL)
        if (strstr(de->d_name, ".tmp-"))
            n++;
    closedir(d);
    return n;
}

/* Runs the CLI with argv, stderr to a file; returns the wait status. */
static int run_cli(char *const argv[], const char *errfile)
{
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(errfile, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int nul = open("/dev/null", O_WRONLY);
        if (fd < 0 || nul < 0)
            _exit(127);
        dup2(fd, 2);
        dup2(nul, 1);
        execv(argv[0], argv);
        _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    return status;
}

static void put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)v; p[1] = (unsigned char)(v >> 8); p[2] = (unsigned char)(v >> 16); p[3] = (unsigned char)(v >> 24);
}

/* Every command on one malformed input. */
static void attack(const char *name, const void *data, size_t n, const char *ext)
{
    char in[1200], out[1200], errf[1200];
    snprintf(in, sizeof in, "%s/%s.%s", dir, name, ext);
    if (!write_bytes(in, data, n)) {
        CHECK_MSG(0, "cannot write %s", in);
        return;
    }
    const char *cli = SS_CLI;
    struct { const char *cmd, *out_ext; } cmds[] = {
        {"info", NULL}, {"convert", "ktx2"}, {"preview", "png"}, {"prefilter", "ktx2"},
        {"reference", "ktx2"}, {"compare", NULL}, {"sh", "json"}, {"bake", ""},
    };
    /* Under valgrind (SS_VALGRIND=1, make test-valgrind) each CLI run costs about a second:
     * every file still goes through `info`, and the other commands take turns file by file,
     * so each command meets every eighth file. */
    const int rotate = getenv("SS_VALGRIND") != NULL;
    size_t ncmds = sizeof cmds / sizeof cmds[0];
    for (size_t c = 0; c < ncmds; c++) {
        if (rotate && c != 0 && c != 1 + (size_t)ncases % (ncmds - 1))
            continue;
        char *argv[16];
        int a = 0;
        argv[a++] = (char *)cli;
        argv[a++] = (char *)cmds[c].cmd;
        argv[a++] = in;
        if (strcmp(cmds[c].cmd, "compare") == 0)
            argv[a++] = in;
        out[0] = '\0';
        if (cmds[c].out_ext) {
            if (cmds[c].out_ext[0])
                snprintf(out, sizeof out, "%s/out_%s_%s.%s", dir, name, cmds[c].cmd, cmds[c].out_ext);
            else
                snprintf(out, sizeof out, "%s/out_%s_%s", dir, name, cmds[c].cmd);
            argv[a++] = "-o";
            argv[a++] = out;
        }
        if (strcmp(cmds[c].cmd, "prefilter") == 0 || strcmp(cmds[c].cmd, "reference") == 0 ||
            strcmp(cmds[c].cmd, "bake") == 0) {
            argv[a++] = "--size";
            argv[a++] = "4";
        }
        if (strcmp(cmds[c].cmd, "bake") == 0)
            argv[a++] = "--quiet";
        argv[a] = NULL;
        snprintf(errf, sizeof errf, "%s/stderr.txt", dir);
        int st = run_cli(argv, errf);
        size_t en = 0;
        unsigned char *msg = test_read_file(errf, &en);
        char *text = msg ? calloc(en + 1, 1) : NULL;
        if (text)
            memcpy(text, msg, en);
        CHECK_MSG(WIFEXITED(st), "%s %s: killed by signal %d", cmds[c].cmd, in, WIFSIGNALED(st) ? WTERMSIG(st) : 0);
        if (WIFEXITED(st))
            CHECK_MSG(WEXITSTATUS(st) == 1 || WEXITSTATUS(st) == 2, "%s %s: exit %d", cmds[c].cmd, in,
                      WEXITSTATUS(st));
        CHECK_MSG(text && strstr(text, in), "%s %s: stderr does not name the file: %s", cmds[c].cmd, in,
                  text ? text : "(none)");
        if (text && (strstr(text, "AddressSanitizer") || strstr(text, "runtime error")))
            CHECK_MSG(0, "%s %s: sanitizer report:\n%s", cmds[c].cmd, in, text);
        if (out[0]) {
            /* not even an empty folder: bake creates DIR only once its input has loaded */
            CHECK_MSG(!exists(out), "%s %s: left an output %s", cmds[c].cmd, in, out);
            if (is_dir(out))
                rmdir(out);
        }
        CHECK_MSG(count_temporaries(dir) == 0, "%s %s: left a *.tmp-* file in %s", cmds[c].cmd, in, dir);
        free(text);
        free(msg);
    }
    ncases++;
}

/* Truncations of a valid file at several lengths, and single corrupted header bytes. */
static void attack_mutations(const char *name, const unsigned char *valid, size_t n, const char *ext)
{
    size_t cuts[] = {0, 1, 4, 16, 64, n / 3, n / 2, n - 1};
    for (size_t i = 0; i < sizeof cuts / sizeof cuts[0]; i++) {
        if (cuts[i] >= n)
            continue;
        char nm[128];
        snprintf(nm, sizeof nm, "%s_trunc%zu", name, cuts[i]);
        attack(nm, valid, cuts[i], ext);
    }
    unsigned char *bad = malloc(n);
    memcpy(bad, valid, n);
    bad[0] ^= 0x55; /* wrong magic */
    char nm[128];
    snprintf(nm, sizeof nm, "%s_magic", name);
    attack(nm, bad, n, ext);
    free(bad);
}

int main(void)
{
    if (!exists(SS_CLI))
        return test_skip("test_hostile", "CLI not built");
    snprintf(dir, sizeof dir, "%s/hostile", SS_TEST_TMP);
    mkdir(SS_TEST_TMP, 0755);
    mkdir(dir, 0755);

    /* Valid small files made by the library, then broken. */
    ss_cubemap sky;
    ss_error err;
    CHECK(ss_builtin_sky(8, &sky, &err) == SS_OK);
    ss_save_options so;
    ss_save_options_default(&so);
    char path[1200];
    const char *exts[] = {"ktx2", "dds"};
    for (int e = 0; e < 2; e++) {
        snprintf(path, sizeof path, "%s/valid.%s", dir, exts[e]);
        CHECK(ss_save_cubemap(path, &sky, &so, &err) == SS_OK);
        size_t n = 0;
        unsigned char *buf = test_read_file(path, &n);
        CHECK(buf && n > 128);
        if (buf && n > 128) {
            attack_mutations(exts[e], buf, n, exts[e]);
            unsigned char *bad = malloc(n);
            if (e == 0) {
                /* KTX2 header: vkFormat @12, pixelWidth @20, pixelHeight @24, faceCount @36,
                 * levelCount @40, level index from 80: byteOffset (u64), byteLength (u64). */
                struct { const char *nm; size_t off; uint32_t v; } lies[] = {
                    {"ktx2_width_huge", 20, 0x7fffffffu}, {"ktx2_width_zero", 20, 0},
                    {"ktx2_height_diff", 24, 7},         {"ktx2_faces5", 36, 5},
                    {"ktx2_levels40", 40, 40},           {"ktx2_format_r8", 12, 37},
                    {"ktx2_offset_past_end", 80, 0x7ffffff0u}, {"ktx2_length_huge", 88, 0xfffffff0u},
                    {"ktx2_supercompressed", 44, 2},
                };
                for (size_t i = 0; i < sizeof lies / sizeof lies[0]; i++) {
                    memcpy(bad, buf, n);
                    put32(bad + lies[i].off, lies[i].v);
                    attack(lies[i].nm, bad, n, "ktx2");
                }
            } else {
                /* DDS: height @12, width @16, mipMapCount @28, DX10 dxgiFormat @128, arraySize @140. */
                struct { const char *nm; size_t off; uint32_t v; } lies[] = {
                    {"dds_width_huge", 16, 0x40000000u}, {"dds_height_zero", 12, 0},
                    {"dds_mips40", 28, 40},              {"dds_format_bc7", 128, 98},
                    {"dds_array_huge", 140, 0x10000000u},
                };
                for (size_t i = 0; i < sizeof lies / sizeof lies[0]; i++) {
                    memcpy(bad, buf, n);
                    put32(bad + lies[i].off, lies[i].v);
                    attack(lies[i].nm, bad, n, "dds");
                }
            }
            free(bad);
        }
        free(buf);
    }
    /* 2D formats: one face written per format, then broken. */
    const char *exts2[] = {"hdr", "exr"};
    for (int e = 0; e < 2; e++) {
        snprintf(path, sizeof path, "%s/face.%s", dir, exts2[e]);
        CHECK(ss_save_cubemap(path, &sky, &so, &err) == SS_OK);
        snprintf(path, sizeof path, "%s/face_L0_px.%s", dir, exts2[e]);
        size_t n = 0;
        unsigned char *buf = test_read_file(path, &n);
        CHECK_MSG(buf && n > 32, "%s", path);
        if (buf && n > 32)
            attack_mutations(exts2[e], buf, n, exts2[e]);
        free(buf);
    }
    ss_cubemap_free(&sky);

    /* Radiance headers that lie. */
    const char *hdr_huge = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1000000000 +X 1000000000\n";
    attack("hdr_dims_huge", hdr_huge, strlen(hdr_huge), "hdr");
    const char *hdr_zero = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 16\n";
    attack("hdr_dims_zero", hdr_zero, strlen(hdr_zero), "hdr");
    {
        /* An RLE scanline (width 16) whose run claims 127 pixels: past the end of the row. */
        unsigned char rle[256];
        const char *h = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 16\n";
        size_t hn = strlen(h), k = hn;
        memcpy(rle, h, hn);
        rle[k++] = 2; rle[k++] = 2; rle[k++] = 0; rle[k++] = 16;
        rle[k++] = 128 + 127; rle[k++] = 200;
        attack("hdr_rle_overrun", rle, k, "hdr");
    }
    /* Garbage with each magic, and an empty file. */
    unsigned char junk[512];
    uint32_t s = 12345;
    for (size_t i = 0; i < sizeof junk; i++) {
        s = s * 1664525u + 1013904223u;
        junk[i] = (unsigned char)(s >> 24);
    }
    const struct { const char *nm, *ext; const char *magic; size_t mn; } magics[] = {
        {"junk_ktx2", "ktx2", "\xABKTX 20\xBB\r\n\x1A\n", 12}, {"junk_dds", "dds", "DDS ", 4},
        {"junk_exr", "exr", "\x76\x2f\x31\x01", 4},          {"junk_png", "png", "\x89PNG\r\n\x1a\n", 8},
        {"junk_hdr", "hdr", "#?RADIANCE\n", 11},             {"junk_none", "bin", "", 0},
    };
    for (size_t i = 0; i < sizeof magics / sizeof magics[0]; i++) {
        unsigned char buf[512];
        memcpy(buf, junk, sizeof buf);
        memcpy(buf, magics[i].magic, magics[i].mn);
        attack(magics[i].nm, buf, sizeof buf, magics[i].ext);
    }
    attack("empty", "", 0, "hdr");
    printf("hostile inputs: %d files, each run through %s\n", ncases,
           getenv("SS_VALGRIND") ? "info and one other command in turn (SS_VALGRIND)" : "8 commands");
    return test_finish("test_hostile");
}
