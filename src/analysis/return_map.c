/*
 * return_map.c: the quadruped's stride return map on snapshots
 * (snapshot.c), and its limit cycle: settling to the section, Newton
 * (shooting.c) on the map, and the checks of the orbit found, judged as
 * any run (gait_run_measured).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "analysis/gait_analysis.h"
#include "analysis/cycle_internal.h"
#include "engine/internal.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Counters that tell a section crossing from one step to the next. */
typedef struct { long strides; double clock, aerial; } section_marks;

static void marks_of(const gait_controller *c, section_marks *k)
{
    k->strides = c->stride_events;
    k->clock = c->t_clock;
    k->aerial = c->aerial_start;
}

/* 1 if the step just taken ended on the section.  The integrator cuts a step
 * at every event, so the state is then exactly at the crossing. */
static int crossed(gait_section s, const gait_controller *c, section_marks *k)
{
    int hit = 0;
    switch (s) {
    case GAIT_SECTION_TOUCHDOWN: hit = c->stride_events != k->strides; break;
    case GAIT_SECTION_CLOCK: hit = c->t_clock != k->clock; break;
    /* The aerial phase after the reference pair's stance: the other pair
     * (1) is the one the clock retracts next. */
    case GAIT_SECTION_AERIAL: hit = c->aerial_start != k->aerial && c->next_pair == 1; break;
    default: break;
    }
    marks_of(c, k);
    return hit;
}

/* A run to the section in progress: gait_run_to_section's loop in pieces,
 * so that many can step together on a batch (the Jacobian's columns). */
typedef struct {
    const gait_model *m;
    gait_data *d;
    gait_controller *c;
    gait_section s;
    int returns, hits;
    double max_time, pitch_limit, t0;
    section_marks k;
    gait_energy_watch ew;
    long steps;
    char *reason;
    size_t reasonlen;
} section_run;

static void section_begin(section_run *r, const gait_model *m, gait_data *d, gait_controller *c, gait_section s,
                          int returns, double max_time, double pitch_limit, char *reason, size_t reasonlen)
{
    r->m = m;
    r->d = d;
    r->c = c;
    r->s = gait_section_resolve(s, c->p.gait);
    r->returns = returns;
    r->hits = 0;
    r->max_time = max_time;
    r->pitch_limit = pitch_limit;
    r->reason = reason;
    r->reasonlen = reasonlen;
    marks_of(c, &r->k);
    r->t0 = d->t;
    gait_energy_watch_start(&r->ew, m, d);
    r->steps = 0;
}

/* After a step that returned rc: 1 when the run failed (its reason set),
 * 0 when it has made its returns, -1 to go on. */
static int section_after(section_run *r, int rc)
{
    const gait_model *m = r->m;
    gait_data *d = r->d;
    gait_controller *c = r->c;
    char *reason = r->reason;
    const size_t reasonlen = r->reasonlen;
    char buf[120];
    const char *failed = gait_controller_failure(c);
    if (failed) {
        snprintf(reason, reasonlen, "%s at t = %.4g s", failed, d->t);
        return 1;
    }
    /* A run stops as gait_run stops one: the energy balance, then a
     * runaway state, then a fall. */
    char broken[200];
    const char *runaway = rc == GAIT_ENOMEM ? "out of memory"
                          : gait_energy_reason(&r->ew, m, d, rc, GAIT_ENERGY_TOLERANCE, broken, sizeof broken);
    if (!runaway) runaway = gait_runaway_reason(m, d, c, rc);
    if (runaway) {
        snprintf(reason, reasonlen, "%s at t = %.6g s", runaway, d->t);
        return 1;
    }
    r->hits += crossed(r->s, c, &r->k);
    /* The step's kinematics are current: gait_step ends with them.  A
     * fall is judged as in any run (gait_fall_reason). */
    const char *why = gait_fall_reason(m, d, c, r->pitch_limit, buf, sizeof buf);
    if (why) { snprintf(reason, reasonlen, "%s at t = %.4g s", why, d->t); return 1; }
    if (d->t - r->t0 > r->max_time) {
        /* A return to the touchdown section is a stride: said as gait_run
         * says it, so that the two agree on a run that stalls. */
        if (r->s == GAIT_SECTION_TOUCHDOWN)
            snprintf(reason, reasonlen, "no stride for %.3g s at t = %.4g s", d->t - r->t0, d->t);
        else
            snprintf(reason, reasonlen, "no return to the %s section within %.3g s", gait_section_name(r->s), r->max_time);
        return 1;
    }
    if (++r->steps % 256 == 0 && d->interrupt && *d->interrupt) {
        snprintf(reason, reasonlen, "interrupted at t = %.4g s", d->t);
        return 1;
    }
    return r->hits >= r->returns ? 0 : -1;
}

int gait_run_to_section(const gait_model *m, gait_data *d, gait_controller *c, gait_section s,
                        int returns, double max_time, double pitch_limit,
                        char *reason, size_t reasonlen)
{
    section_run r;
    section_begin(&r, m, d, c, s, returns, max_time, pitch_limit, reason, reasonlen);
    if (r.hits >= r.returns) return 0;
    for (;;) {
        gait_controller_prestep(c, m, d);
        const int v = section_after(&r, gait_step(m, d));
        if (v >= 0) return v;
    }
}

/* gait_run_to_section on each of r[0..n-1], stepped together on b, the
 * lanes given by plan (n runs, b's width): res[i] its result.  live, rc:
 * scratch of b's width.  GAIT_OK, or GAIT_EINVAL when the batch refuses
 * the data. */
static int sections_batch(gait_batch *b, gait__batch_plan *plan, section_run *r, int n, int *res, gait_data **live,
                          int *rc)
{
    gait__plan_start(plan);
    for (int i = 0; i < n; i++) {
        if (r[i].hits >= r[i].returns) res[i] = 0;
        else gait__plan_add(plan, i, r[i].d);
    }
    for (int k; (k = gait__plan_group(plan)) > 0;) {
        for (int j = 0; j < k; j++) {
            section_run *rj = &r[plan->slot[j]];
            gait_controller_prestep(rj->c, rj->m, rj->d);
            live[j] = rj->d;
            rc[j] = GAIT_ENOMEM;   /* unless the batch steps it */
        }
        if (gait_batch_step(b, live, k, rc) == GAIT_EINVAL) return GAIT_EINVAL;
        for (int j = 0; j < k; j++) {
            const int v = section_after(&r[plan->slot[j]], rc[j]);
            if (v >= 0) { res[plan->slot[j]] = v; gait__plan_end(plan, j); }
        }
    }
    return GAIT_OK;
}

static const char *const leg_name[GAIT_NLEG] = {"hind_left", "hind_right", "fore_left", "fore_right"};
static const char *const phase_name[] = {"stance", "swing", "retraction"};

/* The discrete state that a periodic gait repeats at its section: leg
 * phases and lengthening, contacts and swing ghosts, the clock's pending
 * schedule.  Counters (touchdowns, bounces, strides) only grow. */
static int same_discrete(const gait_snapshot *s, const gait_data *d, const gait_controller *c,
                         char *why, size_t n)
{
    for (int l = 0; l < GAIT_NLEG; l++) {
        const gait_leg_state *a = &s->c.leg[l], *b = &c->leg[l];
        if (a->phase != b->phase) {
            snprintf(why, n, "the return ended in another discrete state: leg %s in %s, not %s",
                     leg_name[l], phase_name[b->phase], phase_name[a->phase]);
            return 0;
        }
        if (a->phase == GAIT_LEG_SWING && a->lengthening != b->lengthening) {
            snprintf(why, n, "the return ended in another discrete state: leg %s %s lengthening",
                     leg_name[l], b->lengthening ? "already" : "not yet");
            return 0;
        }
        if (s->contact[l].active != d->contact[l].active) {
            snprintf(why, n, "the return ended in another discrete state: foot %s %s the ground",
                     leg_name[l], d->contact[l].active ? "on" : "off");
            return 0;
        }
        if ((s->c.t_retract[l] >= 0) != (c->t_retract[l] >= 0) || s->c.armed[l] != c->armed[l]) {
            snprintf(why, n, "the return ended in another discrete state: the clock's schedule for %s", leg_name[l]);
            return 0;
        }
    }
    /* A held-action controller's schedule and its per-leg numbers (which
     * a periodic gait repeats: doc/controllers.md). */
    for (int k = 0; k < GAIT_ACT_NSLOT; k++) {
        if ((s->c.hold.at[k] >= 0) != (c->hold.at[k] >= 0) || s->c.hold.cross_dir[k] != c->hold.cross_dir[k]) {
            snprintf(why, n, "the return ended in another discrete state: the controller's slot %d", k + 1);
            return 0;
        }
    }
    for (int l = 0; l < GAIT_NLEG; l++)
        for (int k = 0; k < c->impl->nstate; k++)
            if (s->c.state[l][k] != c->state[l][k]) {
                snprintf(why, n, "the return ended in another discrete state: leg %s's %s", leg_name[l],
                         c->impl->state_names[k]);
                return 0;
            }
    if (s->c.next_pair != c->next_pair) {
        snprintf(why, n, "the return ended in another discrete state: pair %d next, not %d", c->next_pair + 1, s->c.next_pair + 1);
        return 0;
    }
    return 1;
}

int gait_cycle_map(const gait_model *m, const gait_snapshot *s, int returns, double dt,
                   double pitch_limit, gait_data *d, gait_controller *c, const double *x, double *px,
                   double *period, char *reason, size_t reasonlen)
{
    gait_snapshot_restore(s, m, d, c);
    d->dt = dt;
    d->integrator = GAIT_RK4;
    gait__unpack_into(s, m, x, d, c);
    /* A foot pushed below the ground by the perturbation touches down at
     * the next step's start as in any run. */
    double tmax = 20 * gait_time_unit(m, c) * returns;
    if (s->period > 0 && 3 * s->period * returns < tmax) tmax = 3 * s->period * returns;
    if (gait_run_to_section(m, d, c, s->section, returns, tmax, pitch_limit, reason, reasonlen)) return 1;
    *period = d->t - s->t;
    if (!same_discrete(s, d, c, reason, reasonlen)) return 1;
    gait__pack_from(s, m, d, c, px);
    return 0;
}

typedef struct {
    const gait_model *m;
    const gait_snapshot *s;
    int returns;
    double dt, pitch_limit;
    gait_data *d;
    gait_controller c;
} quad_worker;

static int quad_map(void *ctx, const double *x, double *px, double *period, char *reason, size_t n)
{
    quad_worker *w = ctx;
    return gait_cycle_map(w->m, w->s, w->returns, w->dt, w->pitch_limit, w->d, &w->c, x, px, period, reason, n);
}

static void set_limb_stiffness(const gait_cycle_opts *o, const gait_controller *c, gait_data *d);

/* The Jacobian's maps of one worker at once: a lane (data, controller,
 * run) each, on the worker's own batch.  Each map is gait_cycle_map's to
 * the last bit. */
typedef struct {
    const quad_worker *w;        /* the model, snapshot and options */
    gait_batch *b;
    int cap;                     /* lanes */
    gait_data **d;
    gait_controller *c;
    section_run *r;
    int *res, *rc;
    gait_data **live;
    gait__batch_plan plan;
} quad_many;

static void quad_many_free(quad_many *q)
{
    for (int i = 0; q->d && i < q->cap; i++) gait_data_free(q->d[i]);
    free(q->d);
    free(q->c);
    free(q->r);
    free(q->res);
    free(q->live);
    gait__plan_free(&q->plan);
    gait_batch_free(q->b);
    memset(q, 0, sizeof *q);
}

static int quad_many_new(quad_many *q, const quad_worker *w, const gait_cycle_opts *o, int cap)
{
    memset(q, 0, sizeof *q);
    q->w = w;
    q->cap = cap;
    const size_t k = (size_t)cap;
    q->d = calloc(k, sizeof *q->d);
    q->c = calloc(k, sizeof *q->c);
    q->r = calloc(k, sizeof *q->r);
    q->res = malloc(2 * k * sizeof *q->res);
    q->live = malloc(k * sizeof *q->live);
    char why[160];
    if (!q->d || !q->c || !q->r || !q->res || !q->live || !(q->b = gait_batch_new(w->m, 0, why, sizeof why)) ||
        gait__plan_init(&q->plan, cap, gait_batch_width(q->b)))
        return 1;
    q->rc = q->res + k;
    for (int i = 0; i < cap; i++) {
        if (!(q->d[i] = gait_data_new(w->m))) return 1;
        q->d[i]->interrupt = w->d->interrupt;
        set_limb_stiffness(o, &w->c, q->d[i]);
    }
    return 0;
}

static int quad_map_many(void *ctx, int count, const double *x, double *px, int *failed, char *reason,
                         size_t reasonlen)
{
    quad_many *q = ctx;
    const quad_worker *w = q->w;
    const gait_model *m = w->m;
    const gait_snapshot *s = w->s;
    if (count > q->cap) return GAIT_EINVAL;
    for (int i = 0; i < count; i++) {
        gait_data *d = q->d[i];
        gait_controller *c = &q->c[i];
        gait_snapshot_restore(s, m, d, c);
        d->dt = w->dt;
        d->integrator = GAIT_RK4;
        gait__unpack_into(s, m, x + (size_t)i * (size_t)s->n, d, c);
        double tmax = 20 * gait_time_unit(m, c) * w->returns;
        if (s->period > 0 && 3 * s->period * w->returns < tmax) tmax = 3 * s->period * w->returns;
        section_begin(&q->r[i], m, d, c, s->section, w->returns, tmax, w->pitch_limit,
                      reason + (size_t)i * reasonlen, reasonlen);
    }
    int rc = sections_batch(q->b, &q->plan, q->r, count, q->res, q->live, q->rc);
    if (rc) return rc;
    for (int i = 0; i < count; i++) {
        char *why = reason + (size_t)i * reasonlen;
        failed[i] = q->res[i] || !same_discrete(s, q->d[i], &q->c[i], why, reasonlen);
        if (!failed[i]) gait__pack_from(s, m, q->d[i], &q->c[i], px + (size_t)i * (size_t)s->n);
    }
    return GAIT_OK;
}

void gait_cycle_defaults(gait_cycle_opts *o)
{
    memset(o, 0, sizeof *o);
    o->section = GAIT_SECTION_DEFAULT;
    o->settle = 10;
    o->returns = 1;
    o->dt = GAIT_DEFAULT_DT;
    o->pitch_limit = GAIT_DEFAULT_PITCH_LIMIT;
    o->check_strides = 4;
    gait_shoot_defaults(&o->shoot);
}

int gait_cycle_validate(const gait_cycle_opts *o, int from_state, char *err, size_t errlen)
{
    if (!(o->dt > 0 && o->dt <= GAIT_MAX_DT))
        return gait__fail(err, errlen, "dt: expected a step in (0, %g] s, got %g", GAIT_MAX_DT, o->dt);
    if (!(o->pitch_limit > 0))
        return gait__fail(err, errlen, "pitch_limit: expected a positive angle in rad, got %g", o->pitch_limit);
    if (o->settle < (from_state ? 0 : 1) || o->settle > 100000)
        return gait__fail(err, errlen, "settle: expected a whole number of strides from %d to 100000, got %d",
                          from_state ? 0 : 1, o->settle);
    if (o->returns < 1 || o->returns > 8)
        return gait__fail(err, errlen, "returns: expected a whole number from 1 to 8, got %d", o->returns);
    if (o->check_strides < 0 || o->check_strides > 1000)
        return gait__fail(err, errlen, "check_strides: expected a whole number from 0 to 1000, got %d", o->check_strides);
    return gait_shoot_validate(&o->shoot, err, errlen);
}

/* Runs check_strides strides from the fixed point and judges them as
 * any run is judged (gait_run_measured): the orbit's validity
 * (touchdowns, leg length, phases, alternation). */
static int check_orbit(const gait_model *m, const gait_snapshot *fixed, const gait_cycle_opts *o,
                       gait_data *d, gait_controller *c, gait_cycle_orbit *orbit, char *err, size_t errlen)
{
    const int n = o->check_strides;
    if (n <= 0) return GAIT_OK;
    gait_stride *st = calloc((size_t)n + 1, sizeof *st);
    if (!st) return gait__fail(err, errlen, "cycle: out of memory");
    gait_snapshot_restore(fixed, m, d, c);
    gait_measured_opts mo;
    gait_measured_defaults(&mo);
    mo.run.settle = 0;
    mo.run.strides = n;
    mo.run.pitch_limit = o->pitch_limit;
    mo.dt = o->dt;
    gait_measured r;
    int rc = gait_run_measured(m, d, c, &mo, st, n + 1, &r, err, errlen);
    if (rc == GAIT_OK) {
        if (r.run.status != GAIT_RUN_OK) snprintf(orbit->run_reason, sizeof orbit->run_reason, "%s", r.run.reason);
        if (r.have_measures) {
            orbit->measures = r.measures;
            orbit->measured = r.n;
        }
    }
    free(st);
    return rc;
}

/* The limb springs a search has put in force, in place of the model's. */
static void set_limb_stiffness(const gait_cycle_opts *o, const gait_controller *c, gait_data *d)
{
    for (int l = 0; l < GAIT_NLEG; l++) {
        double k = l >= GAIT_FORE_LEFT ? o->fore_stiffness : o->hind_stiffness;
        if (k > 0) d->stiffness[c->lay.lower[l]] = k;
    }
}

int gait_cycle_find(const gait_model *m, const gait_ctrl_params *p, const gait_start *st,
                    const gait_snapshot *start, const gait_cycle_opts *o,
                    gait_cycle_result *out, gait_cycle_orbit *orbit, char *err, size_t errlen)
{
    const double t0 = now();
    memset(out, 0, sizeof *out);
    memset(orbit, 0, sizeof *orbit);
    int rc = gait_cycle_validate(o, start != NULL, err, errlen);
    if (rc) return rc;

    const int nw = o->shoot.threads;
    if (o->host && nw > 1)
        return gait__fail(err, errlen, "threads: a controller decided by a host runs on 1 thread, got %d", nw);
    quad_worker w[16];
    quad_many qm[16];
    void *ctx[16], *mctx[16];
    int nq = 0;                  /* qm made */
    memset(w, 0, sizeof w);
    for (int k = 0; k < nw; k++) {
        w[k].m = m;
        w[k].returns = o->returns;
        w[k].dt = o->dt;
        w[k].pitch_limit = o->pitch_limit;
        w[k].d = gait_data_new(m);
        ctx[k] = &w[k];
        if (!w[k].d) { rc = gait__fail(err, errlen, "cycle: out of memory"); goto out_free; }
        w[k].d->interrupt = o->shoot.interrupt;
        if (gait_controller_init_impl(&w[k].c, m, p, o->impl, o->host, err, errlen)) { rc = GAIT_EINVAL; goto out_free; }
        set_limb_stiffness(o, &w[k].c, w[k].d);
    }
    gait_snapshot *s = &orbit->fixed;
    gait_section sec = start ? start->section : o->section;
    /* The aerial and clock sections read the built-in controllers' clocks;
     * any controller sets the phases the touchdown section counts. */
    if (o->host && sec == GAIT_SECTION_DEFAULT) sec = GAIT_SECTION_TOUCHDOWN;
    sec = gait_section_resolve(sec, p->gait);
    if (o->host && sec != GAIT_SECTION_TOUCHDOWN) {
        rc = gait__fail(err, errlen, "section: a controller decided by a host has the touchdown section only");
        goto out_free;
    }
    if (sec == GAIT_SECTION_CLOCK && p->gait != GAIT_GALLOP) {
        rc = gait__fail(err, errlen, "section: the clock section is the gallop's (the trot's clock follows the aerial phase)");
        goto out_free;
    }
    if (sec == GAIT_SECTION_AERIAL && p->gait != GAIT_TROT) {
        rc = gait__fail(err, errlen, "section: the aerial section is the trot's");
        goto out_free;
    }
    {
        /* From the given state or the animal's start, settle, then take the
         * snapshot at the section. */
        gait_data *d = w[0].d;
        gait_controller *c = &w[0].c;
        if (start) {
            /* The state's discrete part with these parameters (which may
             * differ from those it was taken with: continuation). */
            if (start->nq != m->nq || start->c.p.gait != p->gait) {
                rc = gait__fail(err, errlen, "state: expected a %s state of this model (%d coordinates), got a %s state of %d",
                                p->gait == GAIT_TROT ? "trot" : "gallop", m->nq,
                                start->c.p.gait == GAIT_TROT ? "trot" : "gallop", start->nq);
                goto out_free;
            }
            gait_ctrl_params keep = c->p;
            gait_quad_layout lay = c->lay;
            gait_snapshot_restore(start, m, d, c);
            c->p = keep;
            c->lay = lay;
            gait_controller_hook(c, d);
        } else {
            gait_controller_start(c, m, d, st);
            set_limb_stiffness(o, c, d);  /* the start reset them to the model's */
        }
        d->dt = o->dt;
        char why[140];
        double last = d->t, tmax = 20 * gait_time_unit(m, c);
        for (int i = 0; i < o->settle; i++) {
            last = d->t;
            if (gait_run_to_section(m, d, c, sec, 1, tmax, o->pitch_limit, why, sizeof why)) {
                snprintf(out->reason, sizeof out->reason, "the animal did not settle: return %d of %d: %s",
                         i + 1, o->settle, why);
                out->wall = now() - t0;
                goto out_free;
            }
        }
        if ((rc = gait_snapshot_take(s, m, d, c, sec, err, errlen))) goto out_free;
        s->period = o->settle > 1 ? d->t - last : (start ? start->period : 0);
    }
    for (int k = 0; k < nw; k++) w[k].s = s;

    /* The Jacobian's columns in the lanes of a batch per worker (each map
     * as gait_cycle_map's); a host decides one run at a time. */
    gait_shoot_opts so = o->shoot;
    int widths[8];
    if (!o->no_batch && !o->host && gait_batch_widths(widths, 8) > 1) {
        const int cols = (s->n + nw - 1) / nw;
        for (; nq < nw; nq++) {
            if (quad_many_new(&qm[nq], &w[nq], o, 2 * cols)) {
                quad_many_free(&qm[nq]);
                rc = gait__fail(err, errlen, "cycle: out of memory");
                goto out_free;
            }
            mctx[nq] = &qm[nq];
        }
        so.map_many = quad_map_many;
        so.many_ctx = mctx;
    }
    double x0[GAIT_CYCLE_NMAX], scale[GAIT_CYCLE_NMAX];
    gait_snapshot_pack(s, m, x0);
    gait_snapshot_scale(s, m, scale);
    rc = gait_shoot(s->n, quad_map, ctx, nw, x0, scale, &so, out, err, errlen);
    if (rc) goto out_free;
    /* The fixed point as a starting state: at time 0, forward position 0. */
    gait_snapshot_unpack(s, m, out->x);
    s->period = out->period;
    gait_snapshot_shift(s, m, -s->t, -s->q[gait__forward_q(&s->c, m)]);
    if (out->found) rc = check_orbit(m, s, o, w[0].d, &w[0].c, orbit, err, errlen);
    out->wall = now() - t0;
out_free:
    for (int k = 0; k < nq; k++) quad_many_free(&qm[k]);
    for (int k = 0; k < nw; k++) gait_data_free(w[k].d);
    return rc;
}

