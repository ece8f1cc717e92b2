/*
 * code_class.c: which compiled version of the hot functions this
 * processor runs.
 *
 * internal.h compiles the evaluation's hot functions twice, for any x86-64
 * and for x86-64-v3 (AVX2, FMA), and the loader picks one per processor.
 * An FMA rounds once where a multiply and an add round twice, so the last
 * bits of a run, and of a search's result, depend on which one ran: a
 * stored gait reproduces to round-off only on the class it was found on.
 * The condition below is internal.h's.
 */
#include "engine/gait_engine.h"

const char *gait_code_class(void)
{
#if defined(__x86_64__) && defined(__GLIBC__) && defined(__has_attribute) && !defined(GAIT_NO_CLONES)
#if __has_attribute(target_clones)
    __builtin_cpu_init();
#if defined(__clang__)
    /* clang 14 has no "x86-64-v3" here: the level's features that its
     * resolver tests, the vector and FMA ones deciding the arithmetic. */
    int v3 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
             __builtin_cpu_supports("bmi2");
#else
    int v3 = __builtin_cpu_supports("x86-64-v3");
#endif
    return v3 ? "x86-64-v3" : "x86-64";
#endif
#endif
    return "single";
}
