/*
 * actions.c: the held-action controller (gait_ctrl_actions), for
 * controllers whose decisions are made outside the core, by a host (the
 * Lua binding calls a Lua function).
 *
 * The host is asked only at events: the start, each touchdown and
 * lift-off, a time it scheduled, an angle crossing it asked to watch.  It
 * answers with one action per joint, which this file then applies at
 * every force evaluation until the next event, with the same arithmetic
 * as the built-in laws of control.c (so a host that makes the built-in
 * trot's decisions runs the built-in trot).  Between events nothing is
 * asked, nothing allocated.
 */
#include <math.h>
#include <string.h>

#include "quadruped/gait_quadruped.h"
#include "engine/internal.h"

/* The coordinate, the body (whose passive spring a PD cancels) and the
 * inertia of actuated joint j, as control.c's laws take them. */
static int coord_of(const gait_controller *c, int j)
{
    const gait_quad_layout *L = &c->lay;
    if (j < GAIT_AJ_LENGTH) return L->hip_q[j];
    if (j < GAIT_AJ_BACK) return L->slide_q[j - GAIT_AJ_LENGTH];
    return j == GAIT_AJ_BACK ? L->back_q : L->neck_q;
}

static int body_of(const gait_controller *c, int j)
{
    const gait_quad_layout *L = &c->lay;
    if (j < GAIT_AJ_LENGTH) return L->upper[j];
    if (j < GAIT_AJ_BACK) return L->lower[j - GAIT_AJ_LENGTH];
    return j == GAIT_AJ_BACK ? L->front : L->head;
}

static double inertia_of(const gait_controller *c, int j)
{
    const gait_quad_layout *L = &c->lay;
    if (j < GAIT_AJ_LENGTH) return L->leg_inertia[j];
    if (j < GAIT_AJ_BACK) return L->lower_mass[j - GAIT_AJ_LENGTH];
    return j == GAIT_AJ_BACK ? L->back_inertia : L->neck_inertia;
}

/* One joint's torque in two parts, as control.c's apply takes them: the
 * part that switches its passive spring off, and the actuator's. */
static int held_torque(const gait_controller *c, const gait_model *m, const gait_data *d, const double *q,
                       const double *qd, int j, double *cancel, double *active)
{
    const gait_action *a = &c->hold.act[j];
    const int i = coord_of(c, j);
    *cancel = 0;
    switch (a->kind) {
    case GAIT_ACT_PASSIVE: return 0;
    case GAIT_ACT_TORQUE: *active = a->a; return 1;
    case GAIT_ACT_SPRING: *active = a->a * (a->b - q[i]); return 1;
    case GAIT_ACT_PD: {
        const int b = body_of(c, j);
        const double w = a->b, I = inertia_of(c, j);
        *cancel = d->stiffness[b] * (q[i] - m->body[b].rest);
        *active = I * (w * w * (a->a - q[i]) - 2 * w * qd[i]);
        return 1;
    }
    case GAIT_ACT_SPEED:
    case GAIT_ACT_SPEED_AIR: {
        /* Hips only (the reader refuses others): the foot speed r omega. */
        const double L0 = c->lay.leg_length;
        const double r = a->rest ? L0 : L0 + q[c->lay.slide_q[j]];
        if (a->kind == GAIT_ACT_SPEED) {
            *active = -a->b * (a->a + r * qd[i]);
        } else {
            const double omega = -a->a / r, w = a->b;
            *active = 2 * w * inertia_of(c, j) * (omega - qd[i]);
        }
        return 1;
    }
    }
    return 0;
}

static void actions_force(const gait_controller *c, const gait_model *m, const gait_data *d,
                          const double *q, const double *qd, double *tau, double *pw)
{
    const int stepping = c->host && c->host->step;
    /* control.c's order (each leg's hip, then its length; back, neck), so
     * that the power sums in the same order. */
    static const int order[GAIT_NAJ] = {
        GAIT_AJ_HIP + 0, GAIT_AJ_LENGTH + 0, GAIT_AJ_HIP + 1, GAIT_AJ_LENGTH + 1,
        GAIT_AJ_HIP + 2, GAIT_AJ_LENGTH + 2, GAIT_AJ_HIP + 3, GAIT_AJ_LENGTH + 3,
        GAIT_AJ_BACK, GAIT_AJ_NECK,
    };
    for (int k = 0; k < GAIT_NAJ; k++) {
        const int j = order[k], i = coord_of(c, j);
        double cancel = 0, active = 0;
        int on = held_torque(c, m, d, q, qd, j, &cancel, &active);
        if (stepping && c->hold.step_tau[j] != 0) {
            active += c->hold.step_tau[j];
            on = 1;
        }
        if (!on) continue;
        if (tau) tau[i] += cancel + active;
        if (pw) {
            double p = active * qd[i];
            if (p > 0) *pw += p;
        }
    }
}

static int actions_nguard(const gait_controller *c)
{
    (void)c;
    return 2 * GAIT_ACT_NSLOT;
}

/* Crossings first, then times: a crossing of slot k is guard k, the time of
 * slot k guard GAIT_ACT_NSLOT + k. */
static void actions_guard(const gait_controller *c, const gait_model *m, const gait_data *d, double t,
                          const double *q, const double *qd, double *g)
{
    (void)m; (void)d; (void)qd;
    const gait_action_state *h = &c->hold;
    for (int k = 0; k < GAIT_ACT_NSLOT; k++) {
        const double x = q[coord_of(c, h->cross_joint[k])];
        g[k] = h->cross_dir[k] > 0 ? x - h->cross_at[k] : h->cross_dir[k] < 0 ? h->cross_at[k] - x : -1;
        g[GAIT_ACT_NSLOT + k] = h->at[k] >= 0 ? t - h->at[k] : -1;
    }
}

static void ask(gait_controller *c, const gait_model *m, gait_data *d, gait_event_kind kind, int leg, int slot,
                double at)
{
    if (c->hold.failed) return;
    const gait_ctrl_event ev = {kind, leg, slot, at};
    if (c->host->decide(c->host->ctx, c, m, d, &ev)) c->hold.failed = 1;
}

static void actions_event(gait_controller *c, const gait_model *m, gait_data *d, int which)
{
    /* Each slot fires once: it stays off until the host sets it again. */
    if (which < GAIT_ACT_NSLOT) {
        c->hold.cross_dir[which] = 0;
        ask(c, m, d, GAIT_EV_CROSS, -1, which, NAN);
    } else {
        const int k = which - GAIT_ACT_NSLOT;
        const double at = c->hold.at[k];
        c->hold.at[k] = -1;
        ask(c, m, d, GAIT_EV_TIMER, -1, k, at);
    }
}

static void actions_contact(gait_controller *c, const gait_model *m, gait_data *d, int foot, int down)
{
    const gait_leg_phase before = c->leg[foot].phase;
    ask(c, m, d, down ? GAIT_EV_TOUCHDOWN : GAIT_EV_LIFTOFF, foot, -1, NAN);
    if (!down && before == GAIT_LEG_STANCE && c->leg[foot].phase == GAIT_LEG_STANCE) c->leg[foot].bounces++;
}

static void actions_start(gait_controller *c, const gait_model *m, gait_data *d)
{
    gait_action_state *h = &c->hold;
    memset(h, 0, sizeof *h);
    for (int k = 0; k < GAIT_ACT_NSLOT; k++) h->at[k] = -1;
    ask(c, m, d, GAIT_EV_START, -1, -1, NAN);
}

static void actions_step(gait_controller *c, const gait_model *m, gait_data *d)
{
    if (c->hold.failed || !c->host->step) return;
    if (c->host->step(c->host->ctx, c, m, d)) c->hold.failed = 1;
}

static const char *actions_failure(const gait_controller *c)
{
    if (!c->hold.failed) return NULL;
    const char *why = c->host->why ? c->host->why(c->host->ctx) : NULL;
    return why ? why : "the controller failed";
}

const gait_ctrl_impl gait_ctrl_actions = {
    .name = "actions", .start = actions_start, .contact = actions_contact, .nguard = actions_nguard,
    .guard = actions_guard, .event = actions_event, .force = actions_force, .step = actions_step,
    .failure = actions_failure,
};

void gait_action_set_phase(gait_controller *c, gait_data *d, int l, gait_leg_phase phase)
{
    gait_leg_state *s = &c->leg[l];
    if (phase == GAIT_LEG_STANCE && s->phase == GAIT_LEG_RETRACT) {
        s->touchdowns++;
        if (l == GAIT_HIND_LEFT) c->stride_events++;
    }
    if (phase == GAIT_LEG_SWING && s->phase != GAIT_LEG_SWING) {
        d->contact[l].ghost = 1;
        s->lengthening = 0;
        s->liftoff_angle = d->q[c->lay.hip_q[l]];
    }
    if (phase == GAIT_LEG_RETRACT) {
        s->lengthening = 1;
        d->contact[l].ghost = 0;
    }
    s->phase = phase;
}
