/* PLACEHOLDER: replaced by the real method. */
#include "methods.h"

ss_status ss_method_sampling(const ss_run *run, int level, ss_error *err)
{
    (void)run;
    return ss_error_set(err, SS_ERR_UNSUPPORTED, "prefilter: method for level %d not implemented yet", level);
}
