/* Small helpers shared by the CLI commands: option matching, number parsing, errors. */
#ifndef SS_CLI_ARGS_H
#define SS_CLI_ARGS_H

#include "splitsum/error.h"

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

/* Returns 1 when argv[i] is -h or --help. */
int cli_is_help(const char *arg);

/* Exit codes: 0 ok, 1 runtime failure (bad input file, I/O), 2 usage error. */
enum { CLI_OK = 0, CLI_FAIL = 1, CLI_USAGE = 2 };

#endif

/* Loader limits shared by every command that reads an environment: --max-face-size N and
 * --memory-budget SIZE[K|M|G] (docs/robustness.md). cli_take_limit_options removes them from
 * argv (argc updated) before the command parses the rest; returns 0 after printing an error.
 * cli_apply_limits copies what was given into a command's ss_limits. */
#include "splitsum/io.h"
int cli_take_limit_options(int *argc, char **argv);
void cli_apply_limits(ss_limits *lim);
