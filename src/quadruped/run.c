/*
 * run.c: a controlled run of a quadruped, cut into strides and recorded.
 *
 * The run wraps the controller's callbacks so that every touchdown and
 * lift-off, located exactly by the integrator, is also recorded, with the
 * state at that instant.  Between events it watches the centre of mass, the
 * ground forces and the legs' angles once per step, and it stops the run
 * when the animal falls or the state diverges.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "quadruped/gait_quadruped.h"
#include "engine/internal.h"

typedef gait__stance_track stance_track;
typedef gait_run_state run_ctx;

void gait_run_defaults(gait_run_opts *o)
{
    memset(o, 0, sizeof *o);
    o->strides = GAIT_DEFAULT_STRIDES;
    o->settle = GAIT_DEFAULT_SETTLE;
    o->max_time = INFINITY;
    o->disturb_stride = 0;
    o->disturb_time = -1;
    o->disturb_ground = 1;
    o->pitch_limit = GAIT_DEFAULT_PITCH_LIMIT;
    o->energy_tolerance = GAIT_ENERGY_TOLERANCE;
}

int gait_run_validate(const gait_run_opts *o, char *err, size_t errlen)
{
    if (o->strides < 1 || o->strides > 100000)
        return gait__fail(err, errlen, "strides: expected a whole number from 1 to 100000, got %d", o->strides);
    if (o->settle < 0 || o->settle > 100000)
        return gait__fail(err, errlen, "settle: expected a whole number from 0 to 100000, got %d", o->settle);
    if (!(o->max_time > 0))
        return gait__fail(err, errlen, "max_time: expected a positive time in s, got %g", o->max_time);
    if (o->disturb_stride < 0)
        return gait__fail(err, errlen, "disturb.at_stride: expected a whole number >= 0, got %d", o->disturb_stride);
    if (isnan(o->disturb_time))
        return gait__fail(err, errlen, "disturb.at_time: expected a time in s (< 0: none), got %g", o->disturb_time);
    if (!(o->disturb_ground > 0 && isfinite(o->disturb_ground)))
        return gait__fail(err, errlen, "disturb.ground_stiffness: expected a positive factor, got %g", o->disturb_ground);
    if (!(o->pitch_limit > 0))
        return gait__fail(err, errlen, "pitch_limit: expected a positive angle in rad, got %g", o->pitch_limit);
    if (o->sample && !(o->sample_dt >= 0 && isfinite(o->sample_dt)))
        return gait__fail(err, errlen, "sample_dt: expected an interval >= 0 s, got %g", o->sample_dt);
    return GAIT_OK;
}

/* Centre of mass from the kinematics of the last step or event. */
static void com_of(const gait_model *m, const gait_data *d, double c[2])
{
    gait_eval_com(m, d, c);
}

/* Hip-to-toe line of leg l: forward and downward parts. */
static void leg_vector(const run_ctx *x, const gait_data *d, int l, double *dx, double *dy)
{
    double hip[2], foot[2];
    gait__eval_body(d, x->c->lay.upper[l], hip, NULL, NULL);
    gait__eval_foot(d, l, foot, NULL);
    *dx = foot[0] - hip[0];
    *dy = hip[1] - foot[1];
}

static void extreme_set(gait__leg_extreme *e, double dx, double dy, double a)
{
    *e = (gait__leg_extreme){dx, dy, dx / dy, a, 1};
}

static double extreme_angle(gait__leg_extreme *e)
{
    if (!e->have_a) {
        e->a = atan2(e->dx, e->dy);
        e->have_a = 1;
    }
    return e->a;
}

/* The stance's extreme (sign -1: least angle, +1: greatest) offered the
 * leg line dx, dy (r = dx / dy): kept where the angle atan2(dx, dy)
 * passes it, as the angles would decide.  Every step of a stance sweeps
 * the leg to a new extreme, so the angle is not taken each step: with
 * the hip above the foot the order of two angles is that of their
 * tangents dx / dy, which decide alone when they differ by more than
 * 1e-9 (1 + r^2), a billionth of a radian, far beyond atan2's last-bit
 * errors; closer, or with the foot level or above, the angles decide. */
static inline void extreme_offer(gait__leg_extreme *e, double dx, double dy, double r, double sign)
{
    if (dy > 0 && e->dy > 0) {
        const double band = 1e-9 * (1 + e->r * e->r);
        if (sign * (r - e->r) > band) {
            *e = (gait__leg_extreme){dx, dy, r, 0, 0};
            return;
        }
        if (sign * (e->r - r) > band) return;
    }
    const double a = atan2(dx, dy);
    if (sign < 0 ? a < extreme_angle(e) : a > extreme_angle(e)) extreme_set(e, dx, dy, a);
}

static gait_stride *stride_at(run_ctx *x, int k)
{
    return k >= 0 && k < x->r->cap ? &x->r->strides[k] : NULL;
}

static void open_stride(run_ctx *x, const gait_data *d)
{
    const gait_model *m = x->m;
    double com[2];
    com_of(m, d, com);
    gait_stride *prev = stride_at(x, x->current);
    if (prev) {
        prev->t1 = d->t;
        prev->x1 = com[0];
        prev->speed = (prev->x1 - prev->x0) / (prev->t1 - prev->t0);
    }
    if (x->current >= 0) x->r->nstride = x->current + 1;
    x->current++;
    x->t_last_stride = d->t;
    gait_stride *s = stride_at(x, x->current);
    if (!s) return;
    memset(s, 0, sizeof *s);
    s->t0 = d->t;
    s->x0 = com[0];
    s->height = com[1];
    s->pitch = d->q[m->body[x->c->lay.trunk].qadr + 2];
    for (int l = 0; l < GAIT_NLEG; l++) s->leg[l].liftoff = -1;
}

static void run_contact(void *ctx, const gait_model *m, gait_data *d, int foot, int down)
{
    run_ctx *x = ctx;
    gait_controller *c = x->c;
    gait_leg_phase before = c->leg[foot].phase;
    long strides_before = c->stride_events;
    int any_before = 0;
    for (int f = 0; f < m->nfoot; f++) any_before |= f != foot && d->contact[f].active;
    gait_controller_contact(c, m, d, foot, down);

    stance_track *st = &x->st[foot];
    double com[2];
    com_of(m, d, com);
    if (down) {
        if (!any_before && x->t_air >= 0) {
            gait_stride *s = stride_at(x, x->current);
            if (s) s->aerial_time += d->t - x->t_air;
            x->t_air = -1;
        }
        if (c->stride_events != strides_before) open_stride(x, d);
        if (st->active) return;  /* a second contact of the same stance */
        st->active = 1;
        st->stride = x->current;
        st->t_touchdown = d->t;
        st->com_touchdown = st->com_min = com[1];
        double dx, dy;
        leg_vector(x, d, foot, &dx, &dy);
        const double a = atan2(dx, dy), len = hypot(dx, dy);
        extreme_set(&st->angle_min, dx, dy, a);
        extreme_set(&st->angle_max, dx, dy, a);
        gait_stride *s = stride_at(x, st->stride);
        if (s && !s->leg[foot].landed) {
            gait_leg_record *lr = &s->leg[foot];
            lr->landed = 1;
            lr->touchdown = d->t;
            lr->angle_touchdown = a;
            lr->length_touchdown = len;
            lr->length_rate_touchdown = d->qd[c->lay.slide_q[foot]];
            lr->retracting = before == GAIT_LEG_RETRACT;
            double p[2];
            gait__eval_foot(d, foot, p, NULL);
            lr->swing_depth = fmax(0, x->swing_depth[foot] - x->liftoff_depth[foot]);
            lr->touchdown_depth = fmax(0, -p[1]);
        }
    } else {
        int any = 0;
        for (int f = 0; f < m->nfoot; f++) any |= d->contact[f].active;
        if (!any) x->t_air = d->t;
        if (!st->active) return;
        if (c->leg[foot].phase == GAIT_LEG_STANCE) {
            /* A bounce: the stance goes on. */
            gait_stride *s = stride_at(x, st->stride);
            if (s) s->leg[foot].bounces++;
            return;
        }
        st->active = 0;
        double p[2];
        gait__eval_foot(d, foot, p, NULL);
        x->liftoff_depth[foot] = x->swing_depth[foot] = fmax(0, -p[1]);
        gait_stride *s = stride_at(x, st->stride);
        if (s && s->leg[foot].landed && s->leg[foot].liftoff < 0) {
            gait_leg_record *lr = &s->leg[foot];
            lr->liftoff = d->t;
            lr->contact_time = d->t - st->t_touchdown;
            lr->dy = st->com_touchdown - st->com_min;
            lr->excursion = extreme_angle(&st->angle_max) - extreme_angle(&st->angle_min);
        }
    }
}

static void run_force(void *ctx, const gait_model *m, const gait_data *d, double t,
                      const double *q, const double *qd, double *tau)
{
    gait_controller_force(((run_ctx *)ctx)->c, m, d, t, q, qd, tau);
}

static void run_guard(void *ctx, const gait_model *m, const gait_data *d, double t,
                      const double *q, const double *qd, double *g)
{
    gait_controller_guard(((run_ctx *)ctx)->c, m, d, t, q, qd, g);
}

static void run_event(void *ctx, const gait_model *m, gait_data *d, int which)
{
    gait_controller_event(((run_ctx *)ctx)->c, m, d, which);
}

/* The body-support force of leg l: the vertical component of the force
 * its spring and damper carry along its axis onto the hip, while its foot
 * is on the ground (pushing up only).  The ground force differs from it by
 * the lower leg's weight and inertia: the foot stopped by the ground's
 * damper at touchdown is the latter, a transient the body does not feel
 * (doc/measures.md). */
static double support_axial(const run_ctx *x, const gait_data *d, int l)
{
    const gait_quad_layout *L = &x->c->lay;
    const gait_body *lo = &x->m->body[L->lower[l]];
    const int s = L->slide_q[l];
    return d->stiffness[L->lower[l]] * (lo->rest - d->q[s]) - lo->damping * d->qd[s];
}

static double support_force(const run_ctx *x, const gait_data *d, int l, double axial)
{
    if (!d->contact[l].active) return 0;
    const gait_quad_layout *L = &x->c->lay;
    /* The axis is the hip-to-foot line: its cosine from the vertical. */
    double hip[2], foot[2];
    gait__eval_body(d, L->upper[l], hip, NULL, NULL);
    gait__eval_foot(d, l, foot, NULL);
    double len = hypot(foot[0] - hip[0], hip[1] - foot[1]);
    double fy = len > 0 ? axial * (hip[1] - foot[1]) / len : 0;
    return fy > 0 ? fy : 0;
}

/* Per-step bookkeeping: extrema of the stride and of each stance. */
static void watch(run_ctx *x, const gait_data *d)
{
    const gait_model *m = x->m;
    double com[2];
    if (x->energy_given) memcpy(com, x->com_next, sizeof com);
    else com_of(m, d, com);
    double fy = 0, support[GAIT_NLEG] = {0}, support_total = 0;
    for (int f = 0; f < m->nfoot; f++) fy += d->contact[f].force[1];
    gait_stride *s = stride_at(x, x->current);
    /* The support forces only raise peaks: |axial| (1 + 2^-50) bounds a
     * leg's (its axis's cosine is at most 1; hypot is faithful), and the
     * bounds' sum in the same order the total's, so where no bound passes
     * its peak no force is taken (the hypot per leg in stance). */
    double axial[GAIT_NLEG], bound_total = 0;
    int need = 0;
    for (int l = 0; l < GAIT_NLEG; l++) {
        const int on = d->contact[l].active != 0;
        axial[l] = on ? support_axial(x, d, l) : 0;
        const double bound = on ? fabs(axial[l]) * (1 + 0x1p-50) : 0;
        bound_total += bound;
        const gait_stride *ss = x->st[l].active ? stride_at(x, x->st[l].stride) : NULL;
        if (on && ss && !(bound <= ss->leg[l].peak_force)) need = 1;
    }
    if (s && !(bound_total <= s->peak_force)) need = 1;
    for (int l = 0; l < GAIT_NLEG && need; l++) {
        support[l] = support_force(x, d, l, axial[l]);
        support_total += support[l];
    }
    if (s) {
        if (com[1] > s->height) s->height = com[1];
        if (fy > s->peak_force_ground) s->peak_force_ground = fy;
        if (support_total > s->peak_force) s->peak_force = support_total;
        /* fmax's result: slide_rate starts at +0 and is never NaN */
        for (int l = 0; l < GAIT_NLEG; l++) {
            const double v = fabs(d->qd[x->c->lay.slide_q[l]]);
            if (v > s->slide_rate) s->slide_rate = v;
        }
    }
    for (int l = 0; l < GAIT_NLEG; l++) {
        if (x->c->leg[l].phase != GAIT_LEG_STANCE && !d->contact[l].active) {
            double foot[2];
            gait__eval_foot(d, l, foot, NULL);
            if (-foot[1] > x->swing_depth[l]) x->swing_depth[l] = -foot[1];
        }
        stance_track *st = &x->st[l];
        if (!st->active) continue;
        if (com[1] < st->com_min) st->com_min = com[1];
        double dx, dy;
        leg_vector(x, d, l, &dx, &dy);
        const double r = dy > 0 ? dx / dy : 0;   /* read only where dy > 0 */
        extreme_offer(&st->angle_min, dx, dy, r, -1);
        extreme_offer(&st->angle_max, dx, dy, r, 1);
        gait_stride *ss = stride_at(x, st->stride);
        if (ss && d->contact[l].force[1] > ss->leg[l].peak_force_ground)
            ss->leg[l].peak_force_ground = d->contact[l].force[1];
        if (ss && support[l] > ss->leg[l].peak_force) ss->leg[l].peak_force = support[l];
    }
}

/* Why the run must stop as a fall, or NULL: the animal's posture and a
 * stance that never ends (gait_fall_reason), then what only a run can see
 * (a stride that never ends, the time limit). */
static const char *fallen(run_ctx *x, const gait_data *d, const gait_run_opts *o, char *buf, size_t n)
{
    const char *why = gait__fall_reason_at(x->m, d, x->c, o->pitch_limit, x->tscale, buf, n);
    if (why) return why;
    if (d->t - x->t_last_stride > 20 * x->tscale) {
        snprintf(buf, n, "no stride for %.3g s", d->t - x->t_last_stride);
        return buf;
    }
    if (d->t > o->max_time) {
        snprintf(buf, n, "time limit %.3g s reached", o->max_time);
        return buf;
    }
    return NULL;
}

int gait_run_begin(gait_run_state *s, const gait_model *m, gait_data *d, gait_controller *c,
                   const gait_run_opts *o, gait_run_result *r)
{
    memset(s, 0, sizeof *s);
    s->c = c;
    s->r = r;
    s->m = m;
    s->d = d;
    s->o = o;
    s->current = -1;
    s->t_air = d->t;
    s->t_last_stride = d->t;
    s->tscale = gait_time_unit(m, c);
    gait__runaway_limits(m, c, &s->v_max, &s->w_max);
    r->status = GAIT_RUN_OK;
    r->reason[0] = 0;
    r->nstride = 0;
    d->control.ctx = s;
    d->control.force = run_force;
    d->control.guard = run_guard;
    d->control.event = run_event;
    d->control.contact = run_contact;
    d->control.nguard = gait_controller_nguard(c);
    d->control.batchable = 1;   /* run_force and run_guard only pass the controller's on */
    d->control.lanes = gait__ctrl_has_lanes(c) ? &gait__run_lanes : NULL;

    gait_energy_watch_start(&s->ew, m, d);
    s->want = o->settle + o->strides;
    s->next_sample = d->t;
    if (o->sample) { o->sample(o->sample_ctx, m, d); s->next_sample += o->sample_dt; }
    /* The actuators' positive work, by the trapezoid between step ends
     * (the power is a function of the state, so no stage sums are
     * needed); a step goes to the stride it began in. */
    s->power = gait_controller_positive_power(c, m, d);
    s->t_prev = d->t;
    /* A controller that failed as the run started (its start decision)
     * runs no step. */
    const char *failed = gait_controller_failure(c);
    if (failed) {
        r->status = d->interrupt && *d->interrupt ? GAIT_RUN_INTERRUPTED : GAIT_RUN_ERROR;
        snprintf(r->reason, sizeof r->reason, "%s at t = %.4g s", failed, d->t);
    }
    s->done = failed || s->current >= s->want;
    return s->done;
}

void gait_run_before_step(gait_run_state *s)
{
    s->began_in = s->current;
    gait_controller_prestep(s->c, s->m, s->d);
}

/* The checks after a step; 1 when the run stops there. */
static int after_step(run_ctx *x, int rc)
{
    const gait_model *m = x->m;
    gait_data *d = x->d;
    gait_controller *c = x->c;
    gait_run_result *r = x->r;
    const gait_run_opts *o = x->o;
    /* A controller that failed in this step: its reason, before the
     * state it may have spoiled is judged. */
    const char *failed = gait_controller_failure(c);
    if (failed) {
        r->status = d->interrupt && *d->interrupt ? GAIT_RUN_INTERRUPTED : GAIT_RUN_ERROR;
        snprintf(r->reason, sizeof r->reason, "%s at t = %.4g s", failed, d->t);
        return 1;
    }
    const double p1 = x->power_given ? x->power_next : gait_controller_positive_power(c, m, d);
    x->power_given = 0;
    gait_stride *ws = stride_at(x, x->began_in);
    if (ws) ws->positive_work += gait_positive_work_step(x->power, p1, d->t - x->t_prev);
    x->power = p1;
    x->t_prev = d->t;
    /* The energy balance first: a blow-up breaks it before speeds
     * run away. */
    char broken[200];
    const char *runaway = gait__energy_reason_at(&x->ew, m, d, rc, o->energy_tolerance,
                                                 x->energy_given ? &x->energy_next : NULL, broken, sizeof broken);
    if (!runaway)
        runaway = x->energy_given ? gait__runaway_reason_of(x->top_next, x->v_max, x->w_max)
                                  : gait__runaway_reason_at(m, d, rc, x->v_max, x->w_max);
    if (runaway) {
        r->status = GAIT_RUN_DIVERGED;
        snprintf(r->reason, sizeof r->reason, "%s at t = %.6g s", runaway, d->t);
        return 1;
    }
    watch(x, d);
    x->energy_given = 0;
    if (o->sample && d->t >= x->next_sample) {
        o->sample(o->sample_ctx, m, d);
        x->next_sample += o->sample_dt;
    }
    if (!x->disturbed && ((o->disturb_stride > 0 && x->current + 1 >= o->disturb_stride) ||
                          (o->disturb_time >= 0 && d->t >= o->disturb_time))) {
        d->ground.stiffness *= o->disturb_ground;
        d->ground.stiffness_x *= o->disturb_ground;
        x->disturbed = 1;
    }
    char buf[120];
    const char *why = fallen(x, d, o, buf, sizeof buf);
    if (why) {
        r->status = GAIT_RUN_FELL;
        snprintf(r->reason, sizeof r->reason, "%s at t = %.4g s", why, d->t);
        return 1;
    }
    if (++x->n % 256 == 0 && d->interrupt && *d->interrupt) {
        r->status = GAIT_RUN_INTERRUPTED;
        snprintf(r->reason, sizeof r->reason, "interrupted at t = %.4g s", d->t);
        return 1;
    }
    return x->current >= x->want;
}

int gait_run_after_step(gait_run_state *s, int step_rc, int *done)
{
    if (step_rc == GAIT_ENOMEM) { *done = s->done = 1; return GAIT_ENOMEM; }
    *done = s->done = after_step(s, step_rc);
    return GAIT_OK;
}

void gait_run_end(gait_run_state *s)
{
    gait_run_result *r = s->r;
    r->time = s->d->t;
    r->energy_error = s->ew.on ? s->ew.worst : NAN;
    if (r->nstride > r->cap) r->nstride = r->cap;
    gait_controller_hook(s->c, s->d);
}

int gait_run(const gait_model *m, gait_data *d, gait_controller *c,
             const gait_run_opts *o, gait_run_result *r)
{
    gait_run_state s;
    int done = gait_run_begin(&s, m, d, c, o, r);
    while (!done) {
        gait_run_before_step(&s);
        if (gait_run_after_step(&s, gait_step(m, d), &done) != GAIT_OK) return GAIT_ENOMEM;
    }
    gait_run_end(&s);
    return GAIT_OK;
}

/* The lanes go to the runs that have taken the fewest steps (batch_plan.c),
 * so that a generation's runs of like length end together.  Each run sees
 * the steps gait_run would take, and no more. */
int gait_run_batch(gait_batch *b, const gait_model *m, gait_data *const *d, gait_controller *const *c,
                   const gait_run_opts *o, gait_run_result *const *r, int n)
{
    if (n <= 0) return n == 0 ? GAIT_OK : GAIT_EINVAL;
    for (int i = 0; i < n; i++)
        if (!d[i] || d[i]->m != m) return GAIT_EINVAL;
    const int W = gait_batch_width(b);
    gait__batch_plan plan;
    if (gait__plan_init(&plan, n, W)) return GAIT_ENOMEM;
    gait_run_state *s = malloc((size_t)n * sizeof *s);
    gait_data **lane = malloc((size_t)W * sizeof *lane);
    int *src = malloc((size_t)W * sizeof *src), rc = GAIT_OK, begun = 0;
    /* After a step the checks read these bodies' poses (gait__fall_reason_at,
     * the watch's legs), every velocity they need is the energy the batch
     * hands over; every run's layout is the model's.  A sample callback
     * may read any body (gait_eval_body), so with one the lanes hand back
     * the whole kinematics. */
    unsigned char *read = calloc((size_t)m->nbody, 1);
    const unsigned char *poses_was = read && !o->sample ? gait__batch_poses_only(b, read) : NULL;
    if (!s || !lane || !src || !read) { rc = GAIT_ENOMEM; goto out; }
    const gait_quad_layout *L = &c[0]->lay;
    read[L->trunk] = read[L->front] = read[L->head] = 1;
    for (int l = 0; l < GAIT_NLEG; l++) read[L->upper[l]] = 1;
    gait__plan_start(&plan);
    for (int i = 0; i < n; i++) {
        if (gait_run_begin(&s[i], m, d[i], c[i], o, r[i])) gait_run_end(&s[i]);
        else gait__plan_add(&plan, i, d[i]);
        begun = i + 1;
    }
    for (int k; (k = gait__plan_group(&plan)) > 0;) {
        for (int j = 0; j < k; j++) {
            gait_run_before_step(&s[plan.slot[j]]);
            lane[j] = d[plan.slot[j]];
            src[j] = GAIT_ENOMEM;   /* unless the batch steps it */
        }
        if (gait_batch_step(b, lane, k, src) == GAIT_EINVAL) { rc = GAIT_EINVAL; break; }
        for (int j = 0; j < k; j++) {
            gait_run_state *x = &s[plan.slot[j]];
            int done;
            /* the lane law's report is gait_controller_positive_power's */
            x->power_given = gait_batch_report(b, j, &x->power_next);
            x->energy_given = gait__batch_energy(b, j, &x->energy_next, x->com_next, x->top_next);
            if (gait_run_after_step(x, src[j], &done) != GAIT_OK) { rc = GAIT_ENOMEM; goto out; }
            if (done) { gait_run_end(x); gait__plan_end(&plan, j); }
        }
    }
out:
    /* Stopped early: the runs under way end as errors, their data handed
     * back to their controllers (not to the run states freed here). */
    for (int i = 0; i < begun; i++) {
        if (!gait__plan_under_way(&plan, i)) continue;
        r[i]->status = GAIT_RUN_ERROR;
        snprintf(r[i]->reason, sizeof r[i]->reason, "run stopped at t = %.4g s: %s", d[i]->t,
                 rc == GAIT_EINVAL ? "the batch refused the data (one data twice?)" : "out of memory");
        gait_run_end(&s[i]);
    }
    if (read && !o->sample) gait__batch_poses_only(b, poses_was);
    free(read);
    free(s);
    free(lane);
    free(src);
    gait__plan_free(&plan);
    return rc;
}
