/* Small helpers shared by the CLI commands: option matching, number parsing, errors. */
#ifndef SS_CLI_ARGS_H
#define SS_CLI_ARGS_H

#include <stdio.h>

#include "splitsum/error.h"
#include "splitsum/io.h"

/* Prints "splitsum: <message>" to stderr. */
void cli_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* Prints "splitsum: <err->message>" to stderr and returns the exit code for that status. */
int cli_fail(const ss_error *err);

/* Matches argv[*i] against option `name` (e.g. "--size"), in the forms "--size V" and
 * "--size=V". On a match stores V in *value, advances *i past what it consumed and returns 1;
 * returns -1 (after printing an error) when the value is missing, 0 when it does not match. */
int cli_opt(int argc, char **argv, int *i, const char *name, const char **value);

/* Matches a flag without a value. */
int cli_flag(char **argv, int i, const char *name);

/* Strict integer / float parsing within [lo, hi]; prints an error naming the option. */
int cli_int(const char *opt, const char *text, long lo, long hi, int *out);
int cli_float(const char *opt, const char *text, double lo, double hi, double *out);

/* An FGD table's texel placement (lut --texel, bake --lut-texel): "centres" -> 0, "endpoints"
 * -> 1 into *endpoints; prints an error naming the option otherwise. */
int cli_texel(const char *opt, const char *text, int *endpoints);

/* The last branch of a command's option loop for commands with one input: the first argument
 * that is not an option becomes *in; an unknown option (after printing usage) or a second input
 * is an error. Returns 1 to go on, 0 after printing the error. */
int cli_positional(const char *cmd, const char *arg, const char **in, void (*usage)(FILE *out));

/* Returns 1 when argv[i] is -h or --help. */
int cli_is_help(const char *arg);

/* Exit codes: 0 ok, 1 runtime failure (bad input file, I/O), 2 usage error. */
enum { CLI_OK = 0, CLI_FAIL = 1, CLI_USAGE = 2 };

#endif

/* Loader limits shared by every command that reads an environment: --max-face-size N and
 * --memory-budget SIZE[K|M|G] (docs/robustness.md). cli_take_limit_options removes them from
 * argv (argc updated) before the command parses the rest; returns 0 after printing an error.
 * cli_apply_limits copies what was given into a command's ss_limits. */
int cli_take_limit_options(int *argc, char **argv);
void cli_apply_limits(ss_limits *lim);

/* The fast method's table cache folder (docs/fast.md): $SPLITSUM_CACHE_DIR, else
 * $XDG_CACHE_HOME/splitsum, else $HOME/.cache/splitsum (the XDG base directory rule); NULL when
 * none can be named. */
const char *cli_cache_dir(char *buf, size_t n);

/* DIR/NAME.EXT into buf for input `in` (NAME: its file name less the extension; builtin:sky ->
 * sky), or DIR/NAME when ext is NULL: the per-input outputs of a call with several inputs. 0
 * when it does not fit. */
int cli_output_for(const char *dir, const char *in, const char *ext, char *buf, size_t n);

/* ss_prefilter_options.warning for the commands: "splitsum: warning: MESSAGE" on stderr. */
void cli_warning(void *user, const char *message);
