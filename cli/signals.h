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
 * Call these from the main thread only, while no worker threads run (ss_parallel_for joins
 * its workers before returning, so between library calls there are none). */
#ifndef SS_CLI_SIGNALS_H
#define SS_CLI_SIGNALS_H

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

/* Holds SIGINT / SIGTERM (pending signals wait) until cli_signals_unblock(). Not nested. */
void cli_signals_block(void);
void cli_signals_unblock(void);

#endif
