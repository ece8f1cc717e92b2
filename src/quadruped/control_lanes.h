/*
 * control_lanes.h: builtin_force (control.c) written once over lanes,
 * included by control_lanes.c once per lane set with the macros of
 * engine/lanes_ops.h (BW, BN, BATTR, BPLAIN).
 *
 * Each lane repeats builtin_force's operations in its order: the same
 * expressions, through the same small functions (apply, slide_parts), so
 * that the compiler fuses them where it fuses the scalar law (BPLAIN: not
 * at all, each product rounded as control.c, compiled as the whole build,
 * rounds it).  A leg's laws are taken for the phases some lane is in, and
 * each lane keeps its own phase's.  A change in control.c's laws must be
 * made here too; tests/batch.lua compares the two bit for bit.
 */

#include "engine/lanes_ops.h"

#define X(e) BN(plain)(e)
#define LD(a) (*(const VD *)(a))
#define LDM(a) (*(const BN(vm) *)(a))

/* apply (control.c), the torque part. */
BIN void BN(apply)(VD *tau, VD cancel, VD active) { *tau += cancel + active; }

/* apply's power part, in the lanes of mask on. */
BIN void BN(power)(VD *pw, BN(vm) on, VD active, VD qd)
{
    const VD p = X(active * qd);
    *pw = BN(pick)(on & (p > 0.0), *pw + p, *pw);
}

/* slide_parts (control.c). */
BIN void BN(slide_parts)(VD k, VD rest, VD w, VD ml, VD q, VD qd, VD target, VD *cancel, VD *active)
{
    *cancel = X(k * (q - rest));
    *active = X(ml * (X(X(w * w) * (target - q)) - X(X(2.0 * w) * qd)));
}

BFN void BN(law)(const gait_model *m, const lane_block *B, const double *qv, const double *qdv, double *actv,
                 double *report)
{
    const VD *q = (const VD *)qv, *qd = (const VD *)qdv;
    VD *act = (VD *)actv;
    const VD zero = {0};
    for (int i = 0; i < m->nq; i++) act[i] = zero;
    const VD gain = LD(B->gain), rs = LD(B->retract_speed), L0 = LD(B->leg_length), pdl = LD(B->pd_leg);
    const BN(vm) all = ~(BN(vm)){0};
    VD pw = zero;  /* the actuators' positive power (report) */
    for (int l = 0; l < GAIT_NLEG; l++) {
        const lane_leg *g = &B->leg[l];
        const int h = B->hip_q[l], s = B->slide_q[l];
        const unsigned ph = B->phases[l];
        const VD vt = LD(g->vt);
        const VD r = BN(pick)(LDM(B->rest_radius), L0, L0 + q[s]);
        const VD w = LD(g->w), I = LD(g->I);
        VD hip = zero, slide = zero, hact = zero, sact = zero;
        if (ph & 1u << GAIT_LEG_STANCE) {
            VD a = zero;
            const VD active = X(-gain * (vt + X(r * qd[h])));
            BN(apply)(&a, zero, active);
            hip = BN(pick)(LDM(g->stance), a, hip);
            hact = BN(pick)(LDM(g->stance), active, hact);
        }
        if (ph & 1u << GAIT_LEG_SWING) {
            const VD target = LD(g->target);
            VD a = zero;
            const VD active = X(I * (X(X(w * w) * (target - q[h])) - X(X(2.0 * w) * qd[h])));
            BN(apply)(&a, zero, active);
            hip = BN(pick)(LDM(g->swing), a, hip);
            hact = BN(pick)(LDM(g->swing), active, hact);
        }
        if (ph & 1u << GAIT_LEG_RETRACT) {
            const VD omega = X(-rs * vt) / r;
            VD a = zero;
            const VD active = X(X(X(2.0 * w) * I) * (omega - qd[h]));
            BN(apply)(&a, zero, active);
            hip = BN(pick)(LDM(g->retract), a, hip);
            hact = BN(pick)(LDM(g->retract), active, hact);
        }
        if (ph & (1u << GAIT_LEG_SWING | 1u << GAIT_LEG_RETRACT)) {
            /* the same law in both, to its own target (a retracting leg's: 0) */
            VD cancel, active, a = zero;
            BN(slide_parts)(LD(g->k), LD(g->rest), pdl, LD(g->ml), q[s], qd[s], LD(g->len), &cancel, &active);
            BN(apply)(&a, cancel, active);
            slide = BN(pick)(LDM(g->stance), slide, a);
            sact = active;
        }
        act[h] = hip;
        act[s] = slide;
        if (report) {
            /* the hip's, then (off the ground's stance) the length's */
            BN(power)(&pw, all, hact, qd[h]);
            if (ph & (1u << GAIT_LEG_SWING | 1u << GAIT_LEG_RETRACT)) BN(power)(&pw, ~LDM(g->stance), sact, qd[s]);
        }
    }
    if (B->any_free) {
        const BN(vm) free_ = LDM(B->free);
        for (int k = 0; k < 2; k++) {
            const lane_trunk *j = &B->tj[k];
            const int i = B->tj_q[k];
            const VD w = LD(j->w), I = LD(j->I);
            VD a = zero;
            const VD active = X(I * (X(X(w * w) * (LD(j->target) - q[i])) - X(X(2.0 * w) * qd[i])));
            BN(apply)(&a, X(LD(j->k) * (q[i] - LD(j->rest))), active);
            act[i] = BN(pick)(free_, a, zero);
            if (report) BN(power)(&pw, free_, active, qd[i]);
        }
    }
    if (report) *(VD *)report = pw;
}

#undef X
#undef LD
#undef LDM
#undef VD
#undef BFN
#undef BIN
#undef BOUT
