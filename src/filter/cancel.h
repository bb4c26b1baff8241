/* The cancel poll shared by the dispatcher (prefilter.c) and the methods that it calls: a file
 * of its own so that the methods depend on it rather than on the dispatcher. Internal header. */
#ifndef SS_FILTER_CANCEL_H
#define SS_FILTER_CANCEL_H

struct ss_run;

/* Nonzero when the caller asked to stop (ss_prefilter_options.cancel raised). */
int ss_run_cancelled(const struct ss_run *run);

#endif
