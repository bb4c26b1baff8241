/* The x86-64 gather with AVX-512: 16 kernel entries per block on 512-bit registers, and 32
 * registers for the rest (fast_gather_x86.h). */
#define SS_GATHER_TARGET "avx2,fma,avx512f,avx512vl"
#define SS_GATHER_512 1
#define SS_GATHER_CPU                                                                              \
    (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("avx512f") && \
     __builtin_cpu_supports("avx512vl"))
#define SS_GATHER_GET ss_fast_gather_avx512
#include "fast_gather_x86.h"
