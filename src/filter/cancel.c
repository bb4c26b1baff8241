/* See cancel.h. */
#include "cancel.h"

#include "methods.h"

int ss_run_cancelled(const ss_run *run)
{
    return run->opt->cancel && *run->opt->cancel;
}
