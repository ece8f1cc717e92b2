/*
 * lanes_ops.h: the vector types and helpers of the code written once over
 * lanes (batch_lanes.h, the controller's lane law in quadruped/), included
 * once per lane width with the macros of batch_lanes.h:
 *   BW       lanes per vector,
 *   BN(x)    x with the width's suffix,
 *   BATTR    the instruction set (a target attribute, or nothing),
 *   BPLAIN   1 where code compiled as the whole build rounds each product
 *            on its own while this instruction set would fuse it.
 * The includer #undefs VD, BFN and BIN when done.
 */

typedef double BN(vd) __attribute__((vector_size(8 * BW)));
typedef long long BN(vm) __attribute__((vector_size(8 * BW)));
#define VD BN(vd)

#define BFN BATTR static
#define BIN BATTR static inline __attribute__((always_inline))
#define BOUT BATTR static __attribute__((noinline))

/* Whether a comparison held in any lane: the sign bits in one move where
 * the instruction set has it, else a store and one OR per lane (cheaper
 * than taking the lanes out one by one). */
BIN int BN(any)(const BN(vm) *m)
{
#if defined(__x86_64__) && BW == 8
    return _mm512_movepi64_mask((__m512i)*m) != 0;
#elif defined(__x86_64__) && BW == 4
    return _mm256_movemask_pd((__m256d)*m) != 0;
#elif defined(__x86_64__) && BW == 2
    return _mm_movemask_pd((__m128d)*m) != 0;
#else
    long long a[BW], r = 0;
    memcpy(a, m, sizeof a);
    for (int l = 0; l < BW; l++) r |= a[l];
    return r != 0;
#endif
}

/* A product as code outside the hot clones rounds it. */
#if BPLAIN
BIN VD BN(plain)(VD x)
{
#if BW > 8
    __asm__("" : "+m"(x));  /* wider than a register */
#else
    __asm__("" : "+x"(x));
#endif
    return x;
}
BIN double BN(plain1)(double x)
{
    __asm__("" : "+x"(x));
    return x;
}
#else
BIN VD BN(plain)(VD x) { return x; }
BIN double BN(plain1)(double x) { return x; }
#endif

/* a where the mask m is set, else b: a choice, no arithmetic. */
BIN VD BN(pick)(BN(vm) m, VD a, VD b)
{
    return (VD)(((BN(vm))a & m) | ((BN(vm))b & ~m));
}
