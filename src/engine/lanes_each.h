/*
 * lanes_each.h: the body of a lane-set file, once per lane set.
 *
 * The includer names the body, a header written over BW lanes with names
 * BN(x), by defining LANES_BODY (a quoted header name) before including
 * this: the portable two-lane set, and on x86-64 the FMA sets of two,
 * four and eight lanes, each under its target attribute BATTR, with
 * BPLAIN saying whether the set may take the lanes' own laws (those that
 * need plain products).  One list of the sets, so that every lane-set
 * file compiles the same ones.  No include guard: included once per body.
 */
#ifndef LANES_BODY
#error "lanes_each.h: define LANES_BODY, the header to instantiate per lane set"
#endif

#define BN(x) x##_w2
#define BW 2
#define BATTR
#define BPLAIN 0
#include LANES_BODY
#undef BN
#undef BW
#undef BATTR
#undef BPLAIN

#ifdef GAIT_LANES_X86
#define BPLAIN (!GAIT_LANES_PLAIN_FUSES)
#define BN(x) x##_f2
#define BW 2
#define BATTR __attribute__((target("avx2,fma")))
#include LANES_BODY
#undef BN
#undef BW
#undef BATTR
#define BN(x) x##_f4
#define BW 4
#define BATTR __attribute__((target("avx2,fma")))
#include LANES_BODY
#undef BN
#undef BW
#undef BATTR
#define BN(x) x##_f8
#define BW 8
#define BATTR __attribute__((target("avx512f,avx512dq,avx512vl,avx2,fma")))
#include LANES_BODY
#undef BN
#undef BW
#undef BATTR
#undef BPLAIN
#endif
