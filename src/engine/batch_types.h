/*
 * batch_types.h: the private types of the batched step (batch.c, and the
 * lane arithmetic it includes, batch_lanes.h and batch_ground.h).
 */
#ifndef GAIT_BATCH_TYPES_H
#define GAIT_BATCH_TYPES_H

#include <string.h>

#include "engine/gait_engine.h"
#include "engine/internal.h"
#include "engine/lanes.h"

#define GAIT__BATCH_MAX 8
/* What a lane hands its run after a step (gait__batch_energy): the motion
 * energy, the centre of mass (2) and the largest speeds (2). */
#define GAIT__BATCH_EN 5

/* A few doubles copied, and compared bit for bit, lane by lane each step:
 * loops the compiler keeps inline, where a call to the library's memcpy
 * or memcmp for a lane's 13 coordinates was 2 % of a batched search. */
static inline void gait__copy(double *restrict dst, const double *restrict src, int n)
{
    for (int i = 0; i < n; i++) dst[i] = src[i];
}

static inline int gait__same_bits(const void *a, const void *b, size_t words)
{
    const unsigned char *x = a, *y = b;
    unsigned long long diff = 0;
    for (size_t i = 0; i < words; i++) {
        unsigned long long u, v;
        memcpy(&u, x + 8 * i, 8);
        memcpy(&v, y + 8 * i, 8);
        diff |= u ^ v;
    }
    return diff == 0;
}

/* One group of lanes in flight: what the arithmetic reads and writes. */
typedef struct gait__bctx {
    const gait_model *m;
    const gait__work *pw;          /* the lists of the model (child, springs) */
    gait_data *lane[GAIT__BATCH_MAX];
    int nl;                        /* lanes in use; the others repeat lane 0 */
    double h[GAIT__BATCH_MAX];
    void *ws;                      /* the lanes' workspace (batch_lanes.h) */
    int kin_x1, kin_nl;            /* ws holds the kinematics of its x1, of kin_nl lanes */
    unsigned char *down;           /* nfoot: the foot is down in some lane */
    int anydown;
    /* per lane, lane-major: feet at the start, feet and origin at the end,
     * the end state, the last stage's joint forces, the step's work */
    double *fp0, *fp1, *fv1, *o1, *x1, *tau, work[GAIT__BATCH_MAX];
    /* the feet's ground forces at the end (2 nfoot a lane; fend_ok: taken
     * over lanes for the feet down in some lane, the others' are 0) */
    double *fend;
    int fend_ok;
    int finite[GAIT__BATCH_MAX];
    /* lanes under a controller: its force called (forced, anyforce: some
     * lane's), its kinematics written back (kout); each lane's start time
     * and (2 nq, lane-major) the stage state the force is called on */
    int anyforce;
    unsigned char forced[GAIT__BATCH_MAX], kout[GAIT__BATCH_MAX];
    double t0[GAIT__BATCH_MAX], *sq;
    /* the lanes' force over lanes, when every lane has the same one
     * (gait_control.lanes; NULL: per lane), its block and the lane set */
    const gait_lane_force *law;
    void *law_block;
    gait_lanes_isa isa;
    double report[GAIT__BATCH_MAX];  /* the law's report at the end state */
    double energy[GAIT__BATCH_MAX];  /* gait__motion_energy there, if energy_ok, */
    double com[2][GAIT__BATCH_MAX];  /* and gait_eval_com, */
    double top[2][GAIT__BATCH_MAX];  /* and the largest |qd| of a length, of an angle */
    int energy_ok;
    const unsigned char *poses_only; /* gait__batch_poses_only's bodies */
    /* the ground of each lane (gnd: stiffness, damping, dissipation,
     * stiffness_x, damping_x, friction), which law and whether friction
     * bounds; each foot's anchor and contact (nfoot x 8), for the force
     * over lanes (GAIT_LANES_GROUND) */
    double gnd[6][GAIT__BATCH_MAX], *anchor;
    long long hunt[GAIT__BATCH_MAX], bounded[GAIT__BATCH_MAX], *on;
    int anyhunt, anybounded;
} gait__bctx;

/* A lane slot's last contact step limit, and what it was computed from:
 * on the linear ground it depends on nothing else. */
typedef struct {
    const gait_data *d;
    unsigned down;
    double dt, hc;
    gait_ground ground;
} step_limit;
/* compared word by word (gait__same_bits): no padding at its end */
_Static_assert(sizeof(gait_ground) % 8 == 0, "gait_ground: a whole number of 8-byte words");

/* The ground's force is taken over lanes where the code outside the hot
 * clones rounds every product on its own, as the lane arithmetic then
 * does too; where it fuses, which products it fuses is the compiler's
 * choice, and each lane calls ground.c's own function. */
#define GAIT_LANES_GROUND (!GAIT_LANES_PLAIN_FUSES)

#endif
