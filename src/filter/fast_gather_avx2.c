/* The x86-64 gather with AVX2 + FMA (fast_gather_x86.h). */
#define SS_GATHER_TARGET "avx2,fma"
#define SS_GATHER_CPU (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
#define SS_GATHER_GET ss_fast_gather_avx2
#include "fast_gather_x86.h"
