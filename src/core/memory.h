/* Large working buffers (cubes, pyramids): internal header. */
#ifndef SS_CORE_MEMORY_H
#define SS_CORE_MEMORY_H

#include <stddef.h>

/* malloc for buffers of megabytes: from 1 MiB up (a 128 cube with its mips is just under
 * 2 MiB), rounded up to and aligned on 2 MiB and offered to Linux's
 * transparent huge pages (madvise), so that first touching them costs one fault per 2 MiB
 * instead of one per 4 KiB page (on the 2-core VM a fault costs 1-2 us: a 256 prefilter from a
 * 1k map took 27 k of them). Smaller requests are aligned to a cache line (64 bytes). Free with
 * free(); NULL when out of memory. */
void *ss_alloc_large(size_t bytes);

#endif
