/*
 * control_lanes.c: the trot's and gallop's force over a batch's lanes
 * (gait_lane_force, gait_engine.h), for controllers whose force is
 * control.c's builtin_force.
 *
 * Called per lane, the law cost a batched search a seventh of its time:
 * a call per lane and stage, the stage state gathered out of the vectors
 * and the forces put back in.  Here the lanes' parameters and discrete
 * states (phases, contacts, stiffnesses: fixed within a step) are read
 * into a block once per step, structure of arrays, and each stage's
 * forces are one pass over the vectors (control_lanes.h), per lane the
 * scalar law's arithmetic to the last bit: in builds that round every
 * product of control.c on its own (gait__ctrl_has_lanes, control.c).
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "quadruped/gait_quadruped.h"
#include "engine/lanes.h"

enum { LW = 8 };   /* the block's lanes: the widest lane set's */

/* One leg's numbers, lane by lane (a lane's phase as masks). */
typedef struct {
    double vt[LW], w[LW], I[LW], target[LW], len[LW], k[LW], rest[LW], ml[LW];
    long long stance[LW], swing[LW], retract[LW];
} lane_leg;

/* The back's and the neck's. */
typedef struct {
    double k[LW], rest[LW], target[LW], w[LW], I[LW];
} lane_trunk;

/* Every member a multiple of 64 bytes up to the ints, so that each
 * array's lanes load as one aligned vector from a 64-byte aligned block. */
typedef struct {
    lane_leg leg[GAIT_NLEG];
    lane_trunk tj[2];
    double gain[LW], retract_speed[LW], leg_length[LW], pd_leg[LW];
    long long rest_radius[LW];  /* foot_speed_rest: the measured foot speed at L0 */
    long long free[LW];         /* no foot on the ground: the back and neck held */
    int hip_q[GAIT_NLEG], slide_q[GAIT_NLEG], tj_q[2];
    unsigned phases[GAIT_NLEG]; /* bit 1 << phase: some lane's leg in it */
    int any_free;
    /* The run whose numbers each lane holds and the step it was at
     * (prepare_runs): a run's parameters and layout stay as they are
     * from its start to its end, so a lane that goes on with the same run
     * one step on has only its discrete state written again.  A run
     * state's address may come back for another run in a later call of
     * gait_run_batch: the lanes its runs take are all written whole at
     * that call's first step (every run at step 0, which no kept step
     * precedes), and from then on each lane's key is its run's of the
     * step before, so only a padding lane (lane 0 repeated, its results
     * never read) can keep an older call's key.  NULL: the lane was
     * written for a bare controller, or never. */
    const gait_run_state *run[LW];
    long step[LW];
} lane_block;

#define LANES_BODY "quadruped/control_lanes.h"
#include "engine/lanes_each.h"
#undef LANES_BODY

static int fore(int leg) { return leg >= GAIT_FORE_LEFT; }

/* What changes in lane l within a run: the contacts, the legs' phases
 * (and lengthening) and the springs' stiffnesses. */
static void prepare_state(lane_block *B, int l, const gait_controller *c, const gait_model *m, const gait_data *d)
{
    const gait_quad_layout *L = &c->lay;
    const gait_ctrl_params *p = &c->p;
    int any_contact = 0;
    for (int f = 0; f < m->nfoot; f++) any_contact |= d->contact[f].active;
    B->free[l] = any_contact ? 0 : -1;
    B->any_free |= !any_contact;
    for (int k = 0; k < GAIT_NLEG; k++) {
        lane_leg *g = &B->leg[k];
        const gait_leg_state *s = &c->leg[k];
        g->len[l] = s->phase == GAIT_LEG_SWING && !s->lengthening ? (p->swing_length - 1) * L->leg_length : 0;
        g->k[l] = d->stiffness[L->lower[k]];
        g->stance[l] = s->phase == GAIT_LEG_STANCE ? -1 : 0;
        g->swing[l] = s->phase == GAIT_LEG_SWING ? -1 : 0;
        g->retract[l] = s->phase == GAIT_LEG_RETRACT ? -1 : 0;
        B->phases[k] |= 1u << s->phase;
    }
    B->tj[0].k[l] = d->stiffness[L->front];
    B->tj[1].k[l] = d->stiffness[L->head];
}

/* Lane l of the block from controller c on data d: builtin_force's
 * numbers, each computed as it computes them. */
static void prepare_lane(lane_block *B, int l, const gait_controller *c, const gait_model *m, const gait_data *d)
{
    const gait_quad_layout *L = &c->lay;
    const gait_ctrl_params *p = &c->p;
    prepare_state(B, l, c, m, d);
    B->gain[l] = p->gain;
    B->retract_speed[l] = p->retract_speed;
    B->leg_length[l] = L->leg_length;
    B->pd_leg[l] = p->pd_leg;
    B->rest_radius[l] = p->foot_speed_rest ? -1 : 0;
    for (int k = 0; k < GAIT_NLEG; k++) {
        lane_leg *g = &B->leg[k];
        g->vt[l] = fore(k) ? p->fore_target : p->hind_target;
        g->w[l] = fore(k) ? p->pd_shoulder : p->pd_hip;
        g->I[l] = L->leg_inertia[k];
        g->target[l] = fore(k) ? p->shoulder_target : p->hip_target;
        g->rest[l] = m->body[L->lower[k]].rest;
        g->ml[l] = L->lower_mass[k];
    }
    const int body[2] = {L->front, L->head};
    const double target[2] = {p->back_target, p->neck_target}, w[2] = {p->pd_back, p->pd_neck};
    const double I[2] = {L->back_inertia, L->neck_inertia};
    for (int k = 0; k < 2; k++) {
        lane_trunk *j = &B->tj[k];
        j->rest[l] = m->body[body[k]].rest;
        j->target[l] = target[k];
        j->w[l] = w[k];
        j->I[l] = I[k];
    }
}

/* The block of controllers c[0..nl-1] on d (of the runs run[0..nl-1],
 * or NULL): the coordinates are the model's (every lane's layout is found
 * from the same model). */
static void prepare(const gait_controller *const *c, const gait_run_state *const *run, const gait_model *m,
                    gait_data *const *d, int nl, int width, void *block)
{
    lane_block *B = block;
    const gait_quad_layout *L = &c[0]->lay;
    for (int k = 0; k < GAIT_NLEG; k++) {
        B->hip_q[k] = L->hip_q[k];
        B->slide_q[k] = L->slide_q[k];
        B->phases[k] = 0;
    }
    B->tj_q[0] = L->back_q;
    B->tj_q[1] = L->neck_q;
    B->any_free = 0;
    for (int l = 0; l < width; l++) {
        const int k = l < nl ? l : 0;
        const gait_run_state *r = run ? run[k] : NULL;
        if (r && B->run[l] == r && B->step[l] + 1 == r->n) {
            prepare_state(B, l, c[k], m, d[k]);
        } else {
            prepare_lane(B, l, c[k], m, d[k]);
            B->run[l] = r;
        }
        if (r) B->step[l] = r->n;
    }
}

static void prepare_controllers(void *const *ctx, const gait_model *m, gait_data *const *d, int nl, int width,
                                void *block)
{
    const gait_controller *c[LW];
    for (int l = 0; l < nl; l++) c[l] = ctx[l];
    prepare(c, NULL, m, d, nl, width, block);
}

static void prepare_runs(void *const *ctx, const gait_model *m, gait_data *const *d, int nl, int width, void *block)
{
    const gait_controller *c[LW];
    const gait_run_state *r[LW];
    for (int l = 0; l < nl; l++) {
        r[l] = ctx[l];
        c[l] = r[l]->c;
    }
    prepare(c, r, m, d, nl, width, block);
}

/* The forces, and with report the actuators' positive power
 * (gait_controller_positive_power's) at that state. */
static void force(gait_lanes_isa isa, const gait_model *m, const void *block, const double *q, const double *qd,
                  double *act, double *report)
{
    switch (isa) {
#ifdef GAIT_LANES_X86
    case GAIT_LANES_AVX512_8: law_f8(m, block, q, qd, act, report); return;
    case GAIT_LANES_AVX2_4: law_f4(m, block, q, qd, act, report); return;
    case GAIT_LANES_AVX2_2: law_f2(m, block, q, qd, act, report); return;
#endif
    default: law_w2(m, block, q, qd, act, report); return;
    }
}

const gait_lane_force gait__ctrl_lanes = {sizeof(lane_block), prepare_controllers, force};
const gait_lane_force gait__run_lanes = {sizeof(lane_block), prepare_runs, force};
