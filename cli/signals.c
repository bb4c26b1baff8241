/* SIGINT / SIGTERM as a cancel request (see signals.h). The CLI is a process of its own, so
 * this file-scope state is the process's signal disposition, not library state. */
#include "signals.h"

#include "args.h"

#include <pthread.h>
#include <signal.h>
#include <string.h>

/* The library polls a `volatile const int *`; POSIX guarantees only that volatile
 * sig_atomic_t objects may be written from a handler. On every platform we build for
 * sig_atomic_t is int, so the flag is declared as both at once; the assertion keeps that
 * honest elsewhere. The flag only goes 0 -> 1, so a torn or reordered read is harmless: the
 * library sees the cancel at its next poll. */
_Static_assert(sizeof(sig_atomic_t) == sizeof(int), "sig_atomic_t must be an int for the cancel flag");
static volatile sig_atomic_t cancel_flag;
static volatile sig_atomic_t cancel_signal;
static sigset_t saved_mask;
static int blocked;

static void on_signal(int sig)
{
    if (!cancel_flag) {
        cancel_signal = sig;
        cancel_flag = 1;
    }
    /* From now on a further SIGINT / SIGTERM takes the default action (terminate): the user
     * asked twice. signal() is async-signal-safe for SIG_DFL; use sigaction to be explicit. */
    struct sigaction dfl;
    memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    struct sigaction cur;
    if (sigaction(SIGINT, NULL, &cur) == 0 && cur.sa_handler != SIG_IGN)
        sigaction(SIGINT, &dfl, NULL);
    sigaction(SIGTERM, &dfl, NULL);
}

int cli_signals_install(void)
{
    cancel_flag = 0;
    cancel_signal = 0;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    sa.sa_flags = SA_RESTART; /* an interrupted read or write resumes instead of failing */
    /* A shell without job control starts background jobs with SIGINT ignored, so Ctrl-C
     * reaches only the foreground; keep that disposition. */
    struct sigaction old;
    if (sigaction(SIGINT, NULL, &old) != 0)
        return -1;
    if (old.sa_handler != SIG_IGN && sigaction(SIGINT, &sa, NULL) != 0)
        return -1;
    if (sigaction(SIGTERM, &sa, NULL) != 0)
        return -1;
    return 0;
}

volatile const int *cli_cancel_flag(void)
{
    return (volatile const int *)&cancel_flag;
}

int cli_interrupted(void)
{
    return cancel_flag != 0;
}

int cli_interrupt_status(void)
{
    return cancel_signal > 0 ? 128 + (int)cancel_signal : CLI_INTERRUPTED;
}

void cli_signals_block(void)
{
    if (blocked)
        return;
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    if (pthread_sigmask(SIG_BLOCK, &set, &saved_mask) == 0)
        blocked = 1;
}

void cli_signals_unblock(void)
{
    if (!blocked)
        return;
    blocked = 0;
    pthread_sigmask(SIG_SETMASK, &saved_mask, NULL);
}

int cli_exit_interrupted(void)
{
    cli_error("interrupted by %s", cancel_signal == SIGTERM ? "SIGTERM" : "SIGINT");
    return cli_interrupt_status();
}

int cli_fail_or_interrupted(const ss_error *err)
{
    if (cancel_flag || err->code == SS_ERR_INTERRUPTED)
        return cli_exit_interrupted();
    return cli_fail(err);
}
