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
#include <string.h>

#include "gait.h"
#include "internal.h"

/* A stance in progress: where its record lives and what it has seen. */
typedef struct {
    int active;
    int stride;              /* index of the stride whose record it fills, -1: none */
    double com_touchdown, com_min;
    double angle_min, angle_max;
    double t_touchdown;
} stance_track;

typedef struct {
    gait_controller *c;
    gait_run_result *r;
    const gait_model *m;
    int current;             /* stride being recorded, -1 before the first */
    stance_track st[GAIT_NLEG];
    double swing_depth[GAIT_NLEG];    /* deepest below ground of each swinging foot */
    double liftoff_depth[GAIT_NLEG];  /* below ground at its last lift-off: a damped
                                         ground lets go of a rising foot still inside it */
    double t_air;            /* start of the current aerial phase, -1 if on the ground */
    double t_last_stride;
} run_ctx;

void gait_run_defaults(gait_run_opts *o)
{
    memset(o, 0, sizeof *o);
    o->strides = 20;
    o->settle = 10;
    o->max_time = INFINITY;
    o->disturb_stride = 0;
    o->disturb_time = -1;
    o->disturb_ground = 1;
    o->pitch_limit = 0.8;
    o->energy_tolerance = GAIT_ENERGY_TOLERANCE;
}

/* The energy balance (GAIT_ENERGY_TOLERANCE in gait.h), as of the last
 * step: E is motion energy, W the work of the non-gravity forces; gross
 * sums each step's |work|, the energy the forces moved. */
typedef struct {
    double e0, w0, peak, worst, wlast, gross;
    int on;
} energy_watch;

static void energy_start(energy_watch *ew, const gait_model *m, gait_data *d)
{
    gait_energy e;
    gait_energy_of(m, d, &e);
    ew->e0 = e.kinetic + e.gravity;
    ew->w0 = d->work_done;
    ew->peak = fabs(ew->e0);
    ew->worst = 0;
    ew->wlast = ew->w0;
    ew->gross = 0;
    ew->on = isfinite(ew->e0) && isfinite(ew->w0) && d->integrator == GAIT_RK4;
}

/* Nonzero when the balance is broken; the relative error is kept. */
static int energy_broken(energy_watch *ew, const gait_model *m, const gait_data *d, double tol,
                         double *residual)
{
    if (!ew->on) return 0;
    double e = gait__motion_energy(m, d);
    if (fabs(e) > ew->peak) ew->peak = fabs(e);
    ew->gross += fabs(d->work_done - ew->wlast);
    ew->wlast = d->work_done;
    *residual = e - ew->e0 - (d->work_done - ew->w0);
    double rel = fabs(*residual) / (ew->peak + ew->gross);
    if (!(rel <= ew->worst)) ew->worst = rel;   /* NaN too */
    return tol > 0 && !(rel <= tol);
}

/* Centre of mass from the workspace kinematics (current after every step
 * and at every event). */
static void com_of(const gait_model *m, const gait_data *d, double c[2])
{
    const gait__work *w = GAIT__W(d);
    double x = 0, y = 0;
    for (int i = 0; i < m->nbody; i++) {
        x += m->body[i].mass * w->b[i].cw[0];
        y += m->body[i].mass * w->b[i].cw[1];
    }
    c[0] = x / m->total_mass + w->o[0];
    c[1] = y / m->total_mass + w->o[1];
}

/* Hip-to-toe line of leg l: angle from the vertical (+ foot forward), length. */
static void leg_line(const run_ctx *x, const gait_data *d, int l, double *angle, double *length)
{
    double hip[2], foot[2];
    gait_eval_body(d, x->c->lay.upper[l], hip, NULL, NULL);
    gait_eval_foot(d, l, foot, NULL);
    double dx = foot[0] - hip[0], dy = hip[1] - foot[1];
    *angle = atan2(dx, dy);
    *length = hypot(dx, dy);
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
        double a, len;
        leg_line(x, d, foot, &a, &len);
        st->angle_min = st->angle_max = a;
        gait_stride *s = stride_at(x, st->stride);
        if (s && !s->leg[foot].landed) {
            gait_leg_record *lr = &s->leg[foot];
            lr->landed = 1;
            lr->touchdown = d->t;
            lr->angle_touchdown = a;
            lr->length_touchdown = len;
            lr->retracting = before == GAIT_LEG_RETRACT;
            double p[2];
            gait_eval_foot(d, foot, p, NULL);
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
        gait_eval_foot(d, foot, p, NULL);
        x->liftoff_depth[foot] = x->swing_depth[foot] = fmax(0, -p[1]);
        gait_stride *s = stride_at(x, st->stride);
        if (s && s->leg[foot].landed && s->leg[foot].liftoff < 0) {
            gait_leg_record *lr = &s->leg[foot];
            lr->liftoff = d->t;
            lr->contact_time = d->t - st->t_touchdown;
            lr->dy = st->com_touchdown - st->com_min;
            lr->excursion = st->angle_max - st->angle_min;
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

/* Per-step bookkeeping: extrema of the stride and of each stance. */
static void watch(run_ctx *x, const gait_data *d)
{
    const gait_model *m = x->m;
    double com[2];
    com_of(m, d, com);
    double fy = 0;
    for (int f = 0; f < m->nfoot; f++) fy += d->contact[f].force[1];
    gait_stride *s = stride_at(x, x->current);
    if (s) {
        if (com[1] > s->height) s->height = com[1];
        if (fy > s->peak_force) s->peak_force = fy;
    }
    for (int l = 0; l < GAIT_NLEG; l++) {
        if (x->c->leg[l].phase != GAIT_LEG_STANCE && !d->contact[l].active) {
            double foot[2];
            gait_eval_foot(d, l, foot, NULL);
            if (-foot[1] > x->swing_depth[l]) x->swing_depth[l] = -foot[1];
        }
        stance_track *st = &x->st[l];
        if (!st->active) continue;
        if (com[1] < st->com_min) st->com_min = com[1];
        double a, len;
        leg_line(x, d, l, &a, &len);
        if (a < st->angle_min) st->angle_min = a;
        if (a > st->angle_max) st->angle_max = a;
        gait_stride *ss = stride_at(x, st->stride);
        if (ss && d->contact[l].force[1] > ss->leg[l].peak_force) ss->leg[l].peak_force = d->contact[l].force[1];
    }
}

/* Why the animal has fallen, or NULL. */
static const char *fallen(run_ctx *x, const gait_data *d, const gait_run_opts *o, char *buf, size_t n)
{
    const gait_model *m = x->m;
    const gait_quad_layout *L = &x->c->lay;
    const double L0 = L->leg_length, tscale = sqrt(L0 / fmax(m->gravity, 1e-9));
    double p[2], cs, sn;
    gait_eval_body(d, L->trunk, p, &cs, &sn);
    if (p[1] < 0) return "the hip touched the ground";
    gait_eval_body(d, L->front, p, &cs, &sn);
    if (p[1] < 0) return "the back touched the ground";
    double sy = p[1] + sn * L->hip_at[GAIT_FORE_LEFT][0] + cs * L->hip_at[GAIT_FORE_LEFT][1];
    if (sy < 0) return "the shoulder touched the ground";
    const gait__work *w = GAIT__W(d);
    if (w->b[L->head].cw[1] + w->o[1] < 0) return "the head touched the ground";
    for (int l = 0; l < GAIT_NLEG; l++) {
        /* A telescoping leg has no stop: one squeezed below half its length
         * has collapsed under the animal. */
        if (d->q[L->slide_q[l]] < -0.5 * L0) {
            snprintf(buf, n, "leg %d collapsed to %.2g of its length", l + 1, 1 + d->q[L->slide_q[l]] / L0);
            return buf;
        }
    }
    double pitch = d->q[m->body[L->trunk].qadr + 2];
    if (fabs(pitch) > o->pitch_limit) {
        snprintf(buf, n, "the trunk pitched to %.3g rad (limit %.3g)", pitch, o->pitch_limit);
        return buf;
    }
    for (int l = 0; l < GAIT_NLEG; l++) {
        if (x->st[l].active && d->t - x->st[l].t_touchdown > 10 * tscale) {
            snprintf(buf, n, "foot %d stayed on the ground for %.3g s", l + 1, d->t - x->st[l].t_touchdown);
            return buf;
        }
    }
    if (d->t - x->t_last_stride > 20 * tscale) {
        snprintf(buf, n, "no stride for %.3g s", d->t - x->t_last_stride);
        return buf;
    }
    if (d->t > o->max_time) {
        snprintf(buf, n, "time limit %.3g s reached", o->max_time);
        return buf;
    }
    return NULL;
}

/* A state far beyond any running speed: the integration has blown up. */
static int exploded(const gait_model *m, const gait_data *d, double L0)
{
    const double v = 100 * sqrt(m->gravity * L0), w = 1000 * sqrt(m->gravity / L0);
    for (int i = 0; i < m->nbody; i++) {
        const gait_body *b = &m->body[i];
        for (int k = 0; k < b->nq; k++) {
            int angular = b->joint == GAIT_JOINT_PIN || (b->joint == GAIT_JOINT_FREE && k == 2);
            if (fabs(d->qd[b->qadr + k]) > (angular ? w : v)) return 1;
        }
    }
    return 0;
}

int gait_run(const gait_model *m, gait_data *d, gait_controller *c,
             const gait_run_opts *o, gait_run_result *r)
{
    run_ctx x;
    memset(&x, 0, sizeof x);
    x.c = c;
    x.r = r;
    x.m = m;
    x.current = -1;
    x.t_air = d->t;
    x.t_last_stride = d->t;
    r->status = GAIT_RUN_OK;
    r->reason[0] = 0;
    r->nstride = 0;
    d->control.ctx = &x;
    d->control.force = run_force;
    d->control.guard = run_guard;
    d->control.event = run_event;
    d->control.contact = run_contact;
    d->control.nguard = gait_controller_nguard(c);

    energy_watch ew;
    energy_start(&ew, m, d);
    const int want = o->settle + o->strides;
    const double L0 = c->lay.leg_length;
    int disturbed = 0;
    long n = 0;
    double next_sample = d->t;
    if (o->sample) { o->sample(o->sample_ctx, m, d); next_sample += o->sample_dt; }
    while (x.current < want) {
        int rc = gait_step(m, d);
        if (rc == GAIT_ENOMEM) return rc;
        double residual = 0;
        if (rc == GAIT_OK && energy_broken(&ew, m, d, o->energy_tolerance, &residual)) {
            r->status = GAIT_RUN_DIVERGED;
            snprintf(r->reason, sizeof r->reason,
                     "energy not conserved: %.3g J beyond the work done (%.2g of the %.3g J of peak "
                     "energy and work moved; bound %.2g) at t = %.6g s", residual,
                     fabs(residual) / (ew.peak + ew.gross), ew.peak + ew.gross, o->energy_tolerance, d->t);
            break;
        }
        if (rc == GAIT_EDIVERGED || exploded(m, d, L0)) {
            r->status = GAIT_RUN_DIVERGED;
            snprintf(r->reason, sizeof r->reason, "%s at t = %.6g s",
                     rc == GAIT_EDIVERGED ? "state not finite" : "speeds beyond any running", d->t);
            break;
        }
        watch(&x, d);
        if (o->sample && d->t >= next_sample) {
            o->sample(o->sample_ctx, m, d);
            next_sample += o->sample_dt;
        }
        if (!disturbed && ((o->disturb_stride > 0 && x.current + 1 >= o->disturb_stride) ||
                           (o->disturb_time >= 0 && d->t >= o->disturb_time))) {
            d->ground.stiffness *= o->disturb_ground;
            d->ground.stiffness_x *= o->disturb_ground;
            disturbed = 1;
        }
        char buf[120];
        const char *why = fallen(&x, d, o, buf, sizeof buf);
        if (why) {
            r->status = GAIT_RUN_FELL;
            snprintf(r->reason, sizeof r->reason, "%s at t = %.4g s", why, d->t);
            break;
        }
        if (++n % 256 == 0 && d->interrupt && *d->interrupt) {
            r->status = GAIT_RUN_INTERRUPTED;
            snprintf(r->reason, sizeof r->reason, "interrupted at t = %.4g s", d->t);
            break;
        }
    }
    r->time = d->t;
    r->energy_error = ew.on ? ew.worst : NAN;
    if (r->nstride > r->cap) r->nstride = r->cap;
    gait_controller_hook(c, d);
    return GAIT_OK;
}
