/*
 * lanes.h: which lane sets a build compiles (batch.c and the lane laws of
 * the layers above build the same ones, gait_lanes_isa names them).
 */
#ifndef GAIT_LANES_H
#define GAIT_LANES_H

#if defined(__x86_64__)
#include <immintrin.h>
#endif

/* The x86 lane sets, compiled for their instruction sets by target
 * attributes (GAIT_NO_BATCH_ISA: the portable one alone). */
#if defined(__x86_64__) && defined(__GNUC__) && defined(__has_attribute) && !defined(GAIT_NO_BATCH_ISA)
#if __has_attribute(target)
#define GAIT_LANES_X86 1
#endif
#endif

/* The code outside the hot clones fuses only where the whole build does. */
#if defined(__FMA__)
#define GAIT_LANES_PLAIN_FUSES 1
#else
#define GAIT_LANES_PLAIN_FUSES 0
#endif

#endif
