/*
 * control.c: the trot and gallop controllers of Herr, Huang & McMahon (2002).
 *
 * One state machine per leg: stance, swing (lift and clear, then lengthen),
 * retraction.  Phase changes are events located by the integrator: foot
 * contact (through the contact callback), the lengthening point of a swing
 * (a guard on the hip angle), the retraction clock (guards on time) and, in
 * the gallop, the first leg of a pair crossing perpendicular to the trunk.
 * The laws themselves are smooth between events.
 *
 * Gains are natural frequencies: Kp = w^2 I, Kd = 2 w I (critical damping,
 * the paper's "no overshoot"), with I the inertia the joint moves.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "quadruped/gait_quadruped.h"
#include "engine/internal.h"
#include "engine/lanes.h"

static const char *const leg_names[GAIT_NLEG] = {"hind_left", "hind_right", "fore_left", "fore_right"};

/* Trot: diagonal pairs; pair 0 holds the reference leg (hind left). */
static int pair_of(int leg) { return leg == GAIT_HIND_LEFT || leg == GAIT_FORE_RIGHT ? 0 : 1; }
static int is_fore(int leg) { return leg >= GAIT_FORE_LEFT; }

/* Guards: one per leg for lengthening, then the clock's. */
enum { G_LENGTHEN = 0, G_CLOCK = GAIT_NLEG };
/* Gallop clock guards, after the legs'. */
enum { G_H1 = G_CLOCK, G_F1, G_H2, G_F2, G_GALLOP_END };
/* Gallop legs: the first of each pair retracts by the clock, the second
 * when the first crosses perpendicular to the trunk. */
#define H1 GAIT_HIND_LEFT
#define H2 GAIT_HIND_RIGHT
#define F1 GAIT_FORE_LEFT
#define F2 GAIT_FORE_RIGHT

/* Inertia about body b's joint of b and everything below it, at q = 0
 * (all frames aligned, slides at their origins). */
static double subtree_inertia(const gait_model *m, int b)
{
    double I = 0;
    for (int j = b; j < m->nbody; j++) {
        /* Is j in b's subtree?  Walk up; record j's offset from b's origin. */
        double ox = 0, oy = 0;
        int k = j, inside = 0;
        while (k >= 0) {
            if (k == b) { inside = 1; break; }
            ox += m->body[k].at[0];
            oy += m->body[k].at[1];
            k = m->body[k].parent;
        }
        if (!inside) continue;
        double cx = ox + m->body[j].com[0], cy = oy + m->body[j].com[1];
        I += m->body[j].inertia + m->body[j].mass * (cx * cx + cy * cy);
    }
    return I;
}

/* The one child of body b that is none of the bodies in skip[0..n-1], or
 * -1 if there is none or more than one. */
static int only_other_child(const gait_model *m, int b, const int *skip, int n)
{
    int found = -1;
    for (int j = 0; j < m->nbody; j++) {
        if (m->body[j].parent != b) continue;
        int skipped = 0;
        for (int k = 0; k < n; k++) skipped |= skip[k] == j;
        if (skipped) continue;
        if (found >= 0) return -1;
        found = j;
    }
    return found;
}

/* The quadruped's parts from the model's structure, not from body names:
 * leg l is foot l's body (the sliding lower segment) and its parent (the
 * pinned upper one), feet in the order of gait_leg; the trunk is the hind
 * legs' parent (the free root), the front trunk the fore legs' parent and
 * the head the front trunk's other child. */
static int find_parts(const gait_model *m, gait_quad_layout *L, char *err, size_t errlen)
{
    static const char expect[] = "controller: model: expected the quadruped of gait.quadruped (4 feet, each on a "
                                 "sliding lower leg pinned to a trunk; free rear trunk, pinned front trunk and head)";
    if (m->nfoot != GAIT_NLEG) return gait__fail(err, errlen, "%s, got %d feet", expect, m->nfoot);
    for (int l = 0; l < GAIT_NLEG; l++) {
        L->lower[l] = m->foot[l].body;
        L->upper[l] = m->body[L->lower[l]].parent;
        if (L->upper[l] < 0 || m->body[L->upper[l]].parent < 0)
            return gait__fail(err, errlen, "%s: leg %s has no upper segment on a trunk", expect, leg_names[l]);
    }
    L->trunk = m->body[L->upper[GAIT_HIND_LEFT]].parent;
    L->front = m->body[L->upper[GAIT_FORE_LEFT]].parent;
    if (m->body[L->upper[GAIT_HIND_RIGHT]].parent != L->trunk || m->body[L->upper[GAIT_FORE_RIGHT]].parent != L->front ||
        L->trunk == L->front || m->body[L->front].parent != L->trunk)
        return gait__fail(err, errlen, "%s: the legs are not on a rear and a front trunk", expect);
    const int fore[2] = {L->upper[GAIT_FORE_LEFT], L->upper[GAIT_FORE_RIGHT]};
    L->head = only_other_child(m, L->front, fore, 2);
    if (L->head < 0) return gait__fail(err, errlen, "%s: the front trunk carries no single head", expect);
    return GAIT_OK;
}

int gait_controller_init(gait_controller *c, const gait_model *m, const gait_ctrl_params *p,
                         char *err, size_t errlen)
{
    return gait_controller_init_impl(c, m, p, NULL, NULL, err, errlen);
}

int gait_controller_init_impl(gait_controller *c, const gait_model *m, const gait_ctrl_params *p,
                              const gait_ctrl_impl *impl, const gait_action_host *host,
                              char *err, size_t errlen)
{
    memset(c, 0, sizeof *c);
    if (!impl) impl = p->gait == GAIT_GALLOP ? &gait_ctrl_gallop : &gait_ctrl_trot;
    if (impl->nstate < 0 || impl->nstate > GAIT_CTRL_NSTATE || impl->nparam < 0 || impl->nparam > GAIT_CTRL_NEXTRA)
        return gait__fail(err, errlen, "controller %s: expected at most %d per-leg numbers and %d added "
                          "parameters, got %d and %d", impl->name, GAIT_CTRL_NSTATE, GAIT_CTRL_NEXTRA,
                          impl->nstate, impl->nparam);
    if (impl->contact == gait_ctrl_actions.contact && !(host && host->decide))
        return gait__fail(err, errlen, "controller %s: expected a host that decides its actions", impl->name);
    if (gait_ctrl_params_validate_impl(p, impl, err, errlen)) return GAIT_EINVAL;
    c->impl = impl;
    c->host = host;
    c->p = *p;
    gait_quad_layout *L = &c->lay;
    if (find_parts(m, L, err, errlen)) return GAIT_EINVAL;
    if (m->body[L->trunk].joint != GAIT_JOINT_FREE || m->body[L->front].joint != GAIT_JOINT_PIN ||
        m->body[L->head].joint != GAIT_JOINT_PIN || m->nfoot != GAIT_NLEG)
        return gait__fail(err, errlen, "controller: model: expected the quadruped of gait.quadruped "
                          "(free rear trunk, pinned front trunk and head, 4 feet)");
    L->back_q = m->body[L->front].qadr;
    L->neck_q = m->body[L->head].qadr;
    L->back_inertia = subtree_inertia(m, L->front);
    L->neck_inertia = subtree_inertia(m, L->head);
    for (int l = 0; l < GAIT_NLEG; l++) {
        const gait_body *u = &m->body[L->upper[l]], *lo = &m->body[L->lower[l]];
        if (u->joint != GAIT_JOINT_PIN || lo->joint != GAIT_JOINT_SLIDE || lo->parent != L->upper[l] ||
            m->foot[l].body != L->lower[l])
            return gait__fail(err, errlen, "controller: model: leg %s: expected a pinned upper segment, "
                              "a sliding lower one and foot %d on it", leg_names[l], l + 1);
        L->hip_q[l] = u->qadr;
        L->slide_q[l] = lo->qadr;
        L->hip_at[l][0] = u->at[0];
        L->hip_at[l][1] = u->at[1];
        double fx = lo->at[0] + m->foot[l].at[0], fy = lo->at[1] + m->foot[l].at[1];
        double len = hypot(fx, fy);
        if (l == 0) L->leg_length = len;
        else if (fabs(len - L->leg_length) > 1e-9 * L->leg_length)
            return gait__fail(err, errlen, "controller: model: leg %s: expected length %g like the others, got %g",
                              leg_names[l], L->leg_length, len);
        L->leg_inertia[l] = subtree_inertia(m, L->upper[l]);
        L->lower_mass[l] = lo->mass;
    }
    return GAIT_OK;
}

/* ---- the laws ------------------------------------------------------------ */

static double target_speed(const gait_controller *c, int l)
{
    return is_fore(l) ? c->p.fore_target : c->p.hind_target;
}

/* Leg length used in the measured foot speed r x omega. */
static double speed_radius(const gait_controller *c, const double *q, int l)
{
    return c->p.foot_speed_rest ? c->lay.leg_length : c->lay.leg_length + q[c->lay.slide_q[l]];
}

/* Leg-length PD that cancels the passive leg spring: in the air the leg is
 * positioned, not springy.  In two parts: the one that switches the limb
 * spring off (passive, Table 1's) and the PD's, the actuator's. */
static void slide_parts(const gait_controller *c, const gait_model *m, const gait_data *d,
                        const double *q, const double *qd, int l, double target,
                        double *cancel, double *active)
{
    const int s = c->lay.slide_q[l];
    const gait_body *lo = &m->body[c->lay.lower[l]];
    const double w = c->p.pd_leg, ml = c->lay.lower_mass[l];
    *cancel = d->stiffness[c->lay.lower[l]] * (q[s] - lo->rest);
    *active = ml * (w * w * (target - q[s]) - 2 * w * qd[s]);
}

/* Applies one joint's controller torque: cancel (a passive spring
 * switched off, Table 1's stiffness) plus active (the actuator's).  With
 * tau the sum is added to tau[i]; with pw the active part's positive power
 * is added to *pw.  One routine for both, so that the power counted is the
 * torque applied. */
static void apply(double *tau, double *pw, const double *qd, int i, double cancel, double active)
{
    if (tau) tau[i] += cancel + active;
    if (pw) {
        double p = active * qd[i];
        if (p > 0) *pw += p;
    }
}

static void builtin_force(const gait_controller *c, const gait_model *m, const gait_data *d,
                          const double *q, const double *qd, double *tau, double *pw)
{
    const gait_quad_layout *L = &c->lay;
    const gait_ctrl_params *p = &c->p;
    int any_contact = 0;
    for (int f = 0; f < m->nfoot; f++) any_contact |= d->contact[f].active;

    for (int l = 0; l < GAIT_NLEG; l++) {
        const int h = L->hip_q[l];
        const double vt = target_speed(c, l);
        const double r = speed_radius(c, q, l);
        const double w = is_fore(l) ? p->pd_shoulder : p->pd_hip;
        const double I = L->leg_inertia[l];
        double cancel, active;
        switch (c->leg[l].phase) {
        case GAIT_LEG_STANCE:
            /* The foot sweeps backward at -r omega; a slow foot is driven back. */
            apply(tau, pw, qd, h, 0, -p->gain * (vt + r * qd[h]));
            break;
        case GAIT_LEG_SWING: {
            double target = is_fore(l) ? p->shoulder_target : p->hip_target;
            apply(tau, pw, qd, h, 0, I * (w * w * (target - q[h]) - 2 * w * qd[h]));
            double len = c->leg[l].lengthening ? 0 : (p->swing_length - 1) * L->leg_length;
            slide_parts(c, m, d, q, qd, l, len, &cancel, &active);
            apply(tau, pw, qd, L->slide_q[l], cancel, active);
            break;
        }
        case GAIT_LEG_RETRACT: {
            double omega = -p->retract_speed * vt / r;
            apply(tau, pw, qd, h, 0, 2 * w * I * (omega - qd[h]));
            slide_parts(c, m, d, q, qd, l, 0, &cancel, &active);
            apply(tau, pw, qd, L->slide_q[l], cancel, active);
            break;
        }
        }
    }
    if (!any_contact) {
        const struct { int q, body; double target, w, I; } j[2] = {
            {L->back_q, L->front, p->back_target, p->pd_back, L->back_inertia},
            {L->neck_q, L->head, p->neck_target, p->pd_neck, L->neck_inertia},
        };
        for (int k = 0; k < 2; k++) {
            const gait_body *b = &m->body[j[k].body];
            const int i = j[k].q;
            apply(tau, pw, qd, i, d->stiffness[j[k].body] * (q[i] - b->rest),
                  j[k].I * (j[k].w * j[k].w * (j[k].target - q[i]) - 2 * j[k].w * qd[i]));
        }
    }
}

/* Where the whole build fuses (an -march with FMA), which products the
 * compiler fuses into builtin_force's sums is its own choice (GCC 12
 * fuses the back's spring into its sum, not the leg's, whose parts come
 * back through pointers, nor any actuator's, which the power also
 * reads): the lanes could not be sure to round as it does, so they take
 * the force per lane there. */
int gait__ctrl_has_lanes(const gait_controller *c)
{
    return !GAIT_LANES_PLAIN_FUSES && c->impl->force == builtin_force;
}

void gait_controller_force(void *ctx, const gait_model *m, const gait_data *d, double t,
                           const double *q, const double *qd, double *tau)
{
    (void)t;
    const gait_controller *c = ctx;
    c->impl->force(c, m, d, q, qd, tau, NULL);
}

double gait_controller_positive_power(const gait_controller *c, const gait_model *m, const gait_data *d)
{
    double pw = 0;
    c->impl->force(c, m, d, d->q, d->qd, NULL, &pw);
    return pw;
}

/* ---- events -------------------------------------------------------------- */

static double lengthen_threshold(const gait_controller *c, int l)
{
    return c->p.gait == GAIT_GALLOP && is_fore(l) ? c->p.lengthen_at_fore : c->p.lengthen_at;
}

/* With lengthen_aerial, a trotting swing leg stays short through the other
 * pair's stance, when the body is at its lowest: a lengthened leg waiting
 * ahead of its hip would pass through the ground.  It may lengthen once the
 * aerial phase that ends that stance begins: its pair is then the next to
 * retract. */
static int may_lengthen(const gait_controller *c, const gait_data *d, int l)
{
    if (!(c->p.gait == GAIT_TROT && c->p.lengthen_aerial)) return 1;
    return pair_of(l) == c->next_pair && c->aerial_start > d->contact[l].liftoff_time;
}

/* Positive once the hip has passed its lengthening point: this fraction of
 * its target (doc/design/control-notes.md). */
static double past_lengthening_point(const gait_controller *c, const double *q, int l)
{
    double target = is_fore(l) ? c->p.shoulder_target : c->p.hip_target;
    return q[c->lay.hip_q[l]] - lengthen_threshold(c, l) * target;
}

static void builtin_guard(const gait_controller *c, const gait_model *m, const gait_data *d, double t,
                          const double *q, const double *qd, double *g)
{
    (void)m; (void)d; (void)qd;
    for (int l = 0; l < GAIT_NLEG; l++) {
        const gait_leg_state *s = &c->leg[l];
        g[G_LENGTHEN + l] = -1;
        if (s->phase != GAIT_LEG_SWING || s->lengthening || lengthen_threshold(c, l) >= 1) continue;
        if (!may_lengthen(c, d, l)) continue;
        g[G_LENGTHEN + l] = past_lengthening_point(c, q, l);
    }
    if (c->p.gait == GAIT_TROT) {
        for (int p = 0; p < 2; p++)
            g[G_CLOCK + p] = c->t_retract[p] >= 0 ? t - c->t_retract[p] : -1;
    } else {
        g[G_H1] = t - c->t_clock;
        g[G_F1] = c->t_retract[F1] >= 0 ? t - c->t_retract[F1] : -1;
        g[G_H2] = c->armed[H2] ? -q[c->lay.hip_q[H1]] : -1;
        g[G_F2] = c->armed[F2] ? -q[c->lay.hip_q[F1]] : -1;
    }
}

static int builtin_nguard(const gait_controller *c)
{
    return c->p.gait == GAIT_TROT ? G_CLOCK + 2 : G_GALLOP_END;
}

static void retract(gait_controller *c, const gait_model *m, gait_data *d, int l);

/* Gallop: the second leg of a pair waits for the first to cross the
 * perpendicular; if it already has, the second goes at once. */
static void arm_second(gait_controller *c, const gait_model *m, gait_data *d, int first, int second)
{
    if (d->q[c->lay.hip_q[first]] <= 0) {
        c->armed[second] = 0;
        retract(c, m, d, second);
    } else {
        c->armed[second] = 1;
    }
}

static void retract(gait_controller *c, const gait_model *m, gait_data *d, int l)
{
    gait_leg_state *s = &c->leg[l];
    /* A clock that fires while the leg still stands is missed, as an animal
     * cannot retract a loaded leg; the gait's validity checks see it. */
    if (s->phase != GAIT_LEG_SWING) return;
    s->phase = GAIT_LEG_RETRACT;
    s->lengthening = 1;
    /* From now on the foot meets the ground; one already below it lands at
     * the start of the next step. */
    d->contact[l].ghost = 0;
    if (c->p.gait == GAIT_GALLOP) {
        if (l == H1) arm_second(c, m, d, H1, H2);
        if (l == F1) arm_second(c, m, d, F1, F2);
    }
}

static void builtin_event(gait_controller *c, const gait_model *m, gait_data *d, int which)
{
    if (which < G_CLOCK) {
        c->leg[which - G_LENGTHEN].lengthening = 1;
        return;
    }
    if (c->p.gait == GAIT_TROT) {
        int p = which - G_CLOCK;
        c->t_retract[p] = -1;
        for (int l = 0; l < GAIT_NLEG; l++)
            if (pair_of(l) == p) retract(c, m, d, l);
        return;
    }
    switch (which) {
    case G_H1:
        c->t_clock += c->p.period;
        if (c->p.fore_delay > 0) c->t_retract[F1] = d->t + c->p.fore_delay;
        retract(c, m, d, H1);
        if (c->p.fore_delay <= 0) retract(c, m, d, F1);
        break;
    case G_F1:
        c->t_retract[F1] = -1;
        retract(c, m, d, F1);
        break;
    case G_H2:
        c->armed[H2] = 0;
        retract(c, m, d, H2);
        break;
    case G_F2:
        c->armed[F2] = 0;
        retract(c, m, d, F2);
        break;
    }
}

static void builtin_contact(gait_controller *c, const gait_model *m, gait_data *d, int foot, int down)
{
    gait_leg_state *s = &c->leg[foot];
    if (down) {
        if (s->phase == GAIT_LEG_RETRACT) {
            s->phase = GAIT_LEG_STANCE;
            s->touchdowns++;
            if (foot == GAIT_HIND_LEFT) c->stride_events++;
        }
        return;
    }
    if (s->phase != GAIT_LEG_STANCE) return;
    /* A foot that leaves the ground while its leg is still ahead of the
     * perpendicular has bounced off the stiff ground (the lower leg's mass
     * on the soft leg spring): the stance goes on and the foot comes back. */
    if (d->q[c->lay.hip_q[foot]] > 0) {
        s->bounces++;
        return;
    }
    s->phase = GAIT_LEG_SWING;
    d->contact[foot].ghost = 1;
    s->lengthening = 0;
    s->liftoff_angle = d->q[c->lay.hip_q[foot]];
    if (c->p.gait != GAIT_TROT) return;
    for (int f = 0; f < m->nfoot; f++)
        if (d->contact[f].active) return;
    /* The aerial phase begins: the other pair retracts after the delay. */
    c->aerial_start = d->t;
    int p = 1 - pair_of(foot);
    c->next_pair = p;
    if (c->p.lengthen_aerial) {
        /* Swing legs that passed their lengthening point while the other
         * pair stood lengthen now (their guard saw no crossing). */
        for (int l = 0; l < GAIT_NLEG; l++) {
            gait_leg_state *ls = &c->leg[l];
            if (ls->phase == GAIT_LEG_SWING && !ls->lengthening && lengthen_threshold(c, l) < 1 &&
                pair_of(l) == p && past_lengthening_point(c, d->q, l) >= 0)
                ls->lengthening = 1;
        }
    }
    if (c->p.delay > 0) {
        c->t_retract[p] = d->t + c->p.delay;
    } else {
        for (int l = 0; l < GAIT_NLEG; l++)
            if (pair_of(l) == p) retract(c, m, d, l);
    }
}

/* The clock's start: the run starts in the air, so the first aerial phase
 * begins now.  A clock due at once fires here, as a guard cannot cross at
 * t = 0. */
static void builtin_start(gait_controller *c, const gait_model *m, gait_data *d)
{
    const gait_ctrl_params *p = &c->p;
    if (p->gait == GAIT_TROT) {
        c->t_retract[0] = p->delay;
        c->t_retract[1] = -1;
        if (p->delay <= 0) builtin_event(c, m, d, G_CLOCK);
    } else {
        c->t_clock = p->delay;
        if (p->delay <= 0) builtin_event(c, m, d, G_H1);
    }
}

const gait_ctrl_impl gait_ctrl_trot = {
    .name = "trot", .start = builtin_start, .contact = builtin_contact, .nguard = builtin_nguard,
    .guard = builtin_guard, .event = builtin_event, .force = builtin_force,
};
const gait_ctrl_impl gait_ctrl_gallop = {
    .name = "gallop", .start = builtin_start, .contact = builtin_contact, .nguard = builtin_nguard,
    .guard = builtin_guard, .event = builtin_event, .force = builtin_force,
};

/* ---- the interface's entry points ---------------------------------------- */

void gait_controller_guard(void *ctx, const gait_model *m, const gait_data *d, double t,
                           const double *q, const double *qd, double *g)
{
    const gait_controller *c = ctx;
    c->impl->guard(c, m, d, t, q, qd, g);
}

int gait_controller_nguard(const gait_controller *c) { return c->impl->nguard(c); }

void gait_controller_event(void *ctx, const gait_model *m, gait_data *d, int which)
{
    gait_controller *c = ctx;
    c->impl->event(c, m, d, which);
}

void gait_controller_contact(void *ctx, const gait_model *m, gait_data *d, int foot, int down)
{
    gait_controller *c = ctx;
    c->impl->contact(c, m, d, foot, down);
}

void gait_controller_prestep(gait_controller *c, const gait_model *m, gait_data *d)
{
    if (c->impl->step) c->impl->step(c, m, d);
}

const char *gait_controller_failure(const gait_controller *c)
{
    return c->impl->failure ? c->impl->failure(c) : NULL;
}

/* ---- start --------------------------------------------------------------- */

void gait_controller_hook(gait_controller *c, gait_data *d)
{
    d->control.ctx = c;
    d->control.force = gait_controller_force;
    d->control.guard = gait_controller_guard;
    d->control.event = gait_controller_event;
    d->control.contact = gait_controller_contact;
    d->control.nguard = gait_controller_nguard(c);
    d->control.batchable = 1;
    d->control.lanes = gait__ctrl_has_lanes(c) ? &gait__ctrl_lanes : NULL;
}

void gait_controller_start(gait_controller *c, const gait_model *m, gait_data *d,
                           const gait_start *st)
{
    const gait_quad_layout *L = &c->lay;
    const gait_ctrl_params *p = &c->p;
    gait_data_reset(d);
    double *q = d->q, *qd = d->qd;
    const int tq = m->body[L->trunk].qadr;
    const double swing = (p->swing_length - 1) * L->leg_length;
    for (int l = 0; l < GAIT_NLEG; l++) {
        gait_leg_state *s = &c->leg[l];
        double target = is_fore(l) ? p->shoulder_target : p->hip_target;
        /* Trot: pair 0 lands first, at its targets and full length; pair 1 is
         * mid-swing, shortened, as if it had just left the ground.  Gallop:
         * every leg waits at its target for the clock. */
        int first = p->gait == GAIT_GALLOP || pair_of(l) == 0;
        s->phase = GAIT_LEG_SWING;
        s->lengthening = first;
        s->liftoff_angle = first ? target : -target;
        s->touchdowns = s->bounces = 0;
        d->contact[l].ghost = 1;
        q[L->hip_q[l]] = first ? target : 0;
        q[L->slide_q[l]] = first ? 0 : swing;
        c->t_retract[l] = -1;
        c->armed[l] = 0;
    }
    q[L->back_q] = p->back_target;
    q[L->neck_q] = p->neck_target;
    q[tq] = 0;
    q[tq + 1] = 0;
    q[tq + 2] = 0;
    /* Height: the lowest foot st->height above the ground. */
    gait_kinematics(m, d, q, qd);
    double low = INFINITY;
    for (int f = 0; f < m->nfoot; f++) {
        double pos[2];
        gait_eval_foot(d, f, pos, NULL);
        if (pos[1] < low) low = pos[1];
    }
    q[tq + 1] = st->height - low;
    memset(qd, 0, (size_t)m->nq * sizeof *qd);
    qd[tq] = st->speed;
    qd[tq + 1] = st->vy;
    c->stride_events = 0;
    c->aerial_start = 0;
    c->next_pair = 0;
    memset(c->state, 0, sizeof c->state);
    gait_controller_hook(c, d);
    c->impl->start(c, m, d);
}
