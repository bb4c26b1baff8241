/* Interrupt safety for the long-running commands (reference, prefilter, bake).
 *
 * cli_signals_install() turns the first SIGINT / SIGTERM into a cancel request: the handler
 * sets a flag that the library polls through ss_prefilter_options.cancel, so the run stops
 * between work items with SS_ERR_INTERRUPTED and the command exits 130 (128 + SIGINT; 143
 * after SIGTERM) without writing anything. The first signal also restores the default
 * action, so a second Ctrl-C while the run winds down kills the process at once.
 *
 * Around a save, cli_signals_block() holds both signals: the atomic temporary-file + rename
 * always completes (or fails and removes its temporary) before a pending signal is handled,
 * so an interrupt never leaves a partial file or a stray "*.tmp-*" behind. After
 * cli_signals_unblock() the command checks cli_interrupted() and exits with
 * cli_interrupt_status().
 *
 * A SIGINT that was ignored when the process started (a background job of a shell without job
 * control) stays ignored. Call these from the main thread only, while no worker threads run
 * (ss_parallel_for joins its workers before returning, so between library calls there are
 * none). */
#ifndef SS_CLI_SIGNALS_H
#define SS_CLI_SIGNALS_H

#include "splitsum/error.h"

/* Exit status of a command stopped by SIGINT (shell convention 128 + signal number). */
enum { CLI_INTERRUPTED = 130 };

/* Installs the SIGINT / SIGTERM handlers and clears the flag. Returns 0, or -1 if sigaction
 * failed (the command then simply runs without interrupt handling). */
int cli_signals_install(void);

/* The cancel flag for ss_prefilter_options.cancel: nonzero once a signal arrived. */
volatile const int *cli_cancel_flag(void);

/* 1 once SIGINT or SIGTERM arrived. */
int cli_interrupted(void);

/* 128 + the signal that arrived (130 for SIGINT, 143 for SIGTERM), CLI_INTERRUPTED if none. */
int cli_interrupt_status(void);

/* Prints "splitsum: interrupted by SIGINT" (or SIGTERM) and returns cli_interrupt_status(). */
int cli_exit_interrupted(void);

/* After a failed library call: cli_exit_interrupted() when the failure is SS_ERR_INTERRUPTED
 * or a signal arrived, else cli_fail(err). */
int cli_fail_or_interrupted(const ss_error *err);

/* Holds SIGINT / SIGTERM (pending signals wait) until cli_signals_unblock(). Not nested. */
void cli_signals_block(void);
void cli_signals_unblock(void);

#endif
